"""UF2: the USB mass-storage flashing format (Microsoft's uf2 spec).

Each 512-byte block: magic0 0x0A324655 "UF2\\n", magic1 0x9E5D5157, flags, target address,
payload size, block number, block count, family id (or file size), 476 data bytes, and the
final magic 0x0AB16F30. All little-endian.
"""
from __future__ import annotations

import re
import struct
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional, Set, Tuple

from fixel.errors import InputError, UsageError
from fixel.outfile import named, replace_with

MAGIC0 = 0x0A324655
MAGIC1 = 0x9E5D5157
MAGIC_END = 0x0AB16F30
BLOCK_SIZE = 512
DATA_SIZE = 476
PAYLOAD_SIZE = 256

FLAG_NOT_MAIN_FLASH = 0x00000001
FLAG_FILE_CONTAINER = 0x00001000
FLAG_FAMILY_ID = 0x00002000
FLAG_MD5 = 0x00004000
FLAG_EXTENSIONS = 0x00008000

FAMILIES: Dict[str, int] = {
    "rp2040": 0xE48BFF56,
    "samd21": 0x68ED2B88,
    "samd51": 0x55114460,
    "nrf52840": 0xADA52840,
}
#: Where each family's application usually starts (RP2040: XIP flash; SAMD: after the
#: 8 KiB / 16 KiB UF2 bootloader; nRF52840: after the SoftDevice, Adafruit layout).
DEFAULT_BASE: Dict[str, int] = {
    "rp2040": 0x10000000,
    "samd21": 0x00002000,
    "samd51": 0x00004000,
    "nrf52840": 0x00026000,
}

_HEAD = struct.Struct("<8I")

#: What the RP2040 boot ROM writes (datasheet, "UF2 Format Details"): every block inside one
#: of these ranges, 256-byte payloads, and in flash at 256-byte aligned addresses. Other
#: blocks are dropped, so the copy seems to succeed with part of the image missing.
RP2040_RANGES = ((0x10000000, 0x11000000, "flash", 256), (0x20000000, 0x20042000, "RAM", 1),
                 (0x15000000, 0x15004000, "XIP cache RAM", 1))


def family_id(name_or_number: str) -> int:
    """A family by name (rp2040, samd21, samd51, nrf52840) or as a number (0x...)."""
    key = name_or_number.strip().lower()
    if key in FAMILIES:
        return FAMILIES[key]
    try:
        v = int(key, 0)
    except ValueError:
        raise UsageError(f"unknown UF2 family {name_or_number!r}; use one of "
                         f"{', '.join(FAMILIES)} or a number like 0xe48bff56") from None
    if not 0 <= v <= 0xFFFFFFFF:
        raise UsageError(f"UF2 family id {name_or_number} does not fit in 32 bits")
    return v


_MAGICS = struct.pack("<II", MAGIC0, MAGIC1)
_HEX_RECORD = re.compile(rb"\A:[0-9A-Fa-f]{10,}\r?\n")
_SREC_RECORD = re.compile(rb"\AS[0-9][0-9A-Fa-f]{8,}\r?\n")


def image_kind(data: bytes) -> Optional[str]:
    """What a firmware file is when it is not a raw image (UF2, ELF, Intel HEX, S-record), or
    None: such a file copied to flash as it is would be its text or its headers."""
    if data[:8] == _MAGICS:
        return "a UF2 file"  # also cut short or with a damaged first block: never raw code
    if data[:4] == b"\x7fELF":
        return "an ELF file"
    if _HEX_RECORD.match(data):
        return "an Intel HEX file"
    if _SREC_RECORD.match(data):
        return "a Motorola S-record file"
    return None


def require_raw(data: bytes, name: str) -> bytes:
    """data, or InputError when it is a UF2, ELF, HEX or S-record file rather than raw bytes."""
    kind = image_kind(data)
    if kind is not None:
        raise InputError(f"{name}: {kind}, not a raw firmware image; give the .bin (for example "
                         f"from objcopy -O binary)")
    return data


def encode(data: bytes, base: int, family: Optional[int], payload_size: int = PAYLOAD_SIZE) -> bytes:
    """Image bytes at address `base` as UF2 blocks of payload_size bytes (the last one padded
    with 0x00 only up to its own length: each block carries exactly what it says)."""
    if not 0 < payload_size <= DATA_SIZE or payload_size % 4:
        raise UsageError(f"UF2 payload size must be a multiple of 4 in 4..{DATA_SIZE}")
    if base % 4 or base < 0 or base + len(data) > 0x1_0000_0000:
        raise UsageError(f"UF2 base address {base:#x} must be word aligned and the image must "
                         f"end below 4 GiB")
    if not data:
        raise InputError("the firmware image is empty")
    count = (len(data) + payload_size - 1) // payload_size
    if family == FAMILIES["rp2040"]:
        _check_rp2040(base, count * payload_size, payload_size)
    flags = FLAG_FAMILY_ID if family is not None else 0
    out = bytearray()
    for n in range(count):
        chunk = data[n * payload_size:(n + 1) * payload_size]
        chunk = chunk.ljust(payload_size, b"\0")
        head = _HEAD.pack(MAGIC0, MAGIC1, flags, base + n * payload_size, payload_size, n, count,
                          family if family is not None else 0)
        out += head + chunk.ljust(DATA_SIZE, b"\0") + struct.pack("<I", MAGIC_END)
    return bytes(out)


def _check_rp2040(base: int, size: int, payload_size: int) -> None:
    where = next((r for r in RP2040_RANGES if r[0] <= base < r[1]), None)
    ranges = ", ".join(f"{r[2]} {r[0]:#010x}..{r[1]:#010x}" for r in RP2040_RANGES)
    if where is None or base + size > where[1]:
        raise UsageError(f"an RP2040 image of {size} bytes at {base:#010x} does not fit inside "
                         f"one of {ranges}; the boot ROM drops blocks outside them")
    if payload_size != 256 or base % where[3]:
        raise UsageError(f"RP2040 UF2 blocks carry 256 bytes each, at 256-byte aligned addresses "
                         f"in flash; {base:#010x} with {payload_size}-byte payloads would be "
                         f"dropped by the boot ROM")


@dataclass(frozen=True)
class Block:
    flags: int
    address: int
    payload: bytes
    number: int
    count: int
    family: Optional[int]  # None without FLAG_FAMILY_ID

    @property
    def end(self) -> int:
        return self.address + len(self.payload)


def parse_block(raw: bytes) -> Optional[Block]:
    """One 512-byte block, or None if it is not a valid UF2 block (bad magic or sizes)."""
    if len(raw) != BLOCK_SIZE:
        return None
    m0, m1, flags, addr, size, num, count, fam = _HEAD.unpack_from(raw, 0)
    (mend,) = struct.unpack_from("<I", raw, BLOCK_SIZE - 4)
    if m0 != MAGIC0 or m1 != MAGIC1 or mend != MAGIC_END:
        return None
    if size > DATA_SIZE or count == 0 or num >= count:
        return None
    return Block(flags, addr, bytes(raw[32:32 + size]), num, count,
                 fam if flags & FLAG_FAMILY_ID else None)


#: Image.missing lists at most this many block numbers; Image.missing_count counts them all.
MISSING_LISTED = 1024


def _gaps(count: int, nums: Set[int], limit: int) -> List[int]:
    """The first `limit` numbers of range(count) that are not in nums, without building the
    range: a block that says it is one of 4294967295 made set(range(count)) take minutes and
    gigabytes."""
    out: List[int] = []
    expect = 0
    for n in sorted(nums) + [count]:
        out += range(expect, min(n, expect + limit - len(out)))
        if len(out) >= limit:
            break
        expect = n + 1
    return out


@dataclass
class Image:
    """What a UF2 file writes to flash: contiguous segments, with a report of what was skipped."""

    segments: List[Tuple[int, bytes]] = field(default_factory=list)
    blocks: int = 0
    duplicates: int = 0
    foreign: int = 0
    invalid: int = 0
    missing: List[int] = field(default_factory=list)  # the first MISSING_LISTED numbers
    missing_count: int = 0  # every missing block number (a count can say 4294967295)

    @property
    def base(self) -> int:
        return self.segments[0][0] if self.segments else 0

    def flat(self, fill: int = 0xFF) -> bytes:
        """Every segment laid out from the lowest address, gaps filled (as erased flash)."""
        if not self.segments:
            return b""
        lo = self.segments[0][0]
        hi = max(a + len(d) for a, d in self.segments)
        out = bytearray([fill]) * (hi - lo)
        for a, d in self.segments:
            out[a - lo:a - lo + len(d)] = d
        return bytes(out)


def decode(data: bytes, family: Optional[int] = None, strict: bool = False) -> Image:
    """Read UF2 blocks in any order: repeated blocks are kept once (a repeat with other bytes
    at the same address is an error), blocks of another family and non-flash blocks are
    skipped, and invalid 512-byte blocks are counted and skipped. With strict, a missing
    block number in the family's sequence is an error."""
    if len(data) % BLOCK_SIZE:
        if data[:8] != _MAGICS:  # a valid first block starts with them
            raise InputError(f"not a UF2 file: its first {BLOCK_SIZE} bytes are not a UF2 block")
        raise InputError(f"UF2 data is {len(data)} bytes, not a whole number of {BLOCK_SIZE}-byte "
                         f"blocks (truncated?)")
    img = Image()
    by_addr: Dict[int, bytes] = {}
    seen_numbers: Dict[int, Set[int]] = {}
    for off in range(0, len(data), BLOCK_SIZE):
        b = parse_block(data[off:off + BLOCK_SIZE])
        if b is None:
            img.invalid += 1
            continue
        if b.flags & (FLAG_NOT_MAIN_FLASH | FLAG_FILE_CONTAINER):
            img.foreign += 1
            continue
        if family is not None and b.family is not None and b.family != family:
            img.foreign += 1
            continue
        img.blocks += 1
        seen_numbers.setdefault(b.count, set()).add(b.number)
        prev = by_addr.get(b.address)
        if prev is not None:
            if prev != b.payload:
                raise InputError(f"UF2 blocks disagree about the data at {b.address:#010x}")
            img.duplicates += 1
            continue
        by_addr[b.address] = b.payload
    if not by_addr and not img.foreign:
        raise InputError(f"not a UF2 file: none of its {img.invalid} {BLOCK_SIZE}-byte blocks "
                         f"is a UF2 block" if data else "not a UF2 file: it is empty")
    if not by_addr:
        raise InputError("no UF2 blocks for this family" if family is not None
                         else "no UF2 blocks for the main flash")
    for count, nums in seen_numbers.items():
        img.missing += _gaps(count, nums, MISSING_LISTED - len(img.missing))
        img.missing_count += count - len(nums)
    if strict and img.missing_count:
        raise InputError(f"UF2 blocks missing: {img.missing_count}, numbers {img.missing[:8]}"
                         f"{' ...' if img.missing_count > 8 else ''}")
    segs: List[Tuple[int, bytearray]] = []
    last_end = None
    for addr in sorted(by_addr):
        payload = by_addr[addr]
        if last_end is not None and addr < last_end:
            raise InputError(f"UF2 blocks overlap at {addr:#010x}")
        if segs and addr == last_end:
            segs[-1][1].extend(payload)
        else:
            segs.append((addr, bytearray(payload)))
        last_end = addr + len(payload)
    img.segments = [(a, bytes(d)) for a, d in segs]
    return img


def main_families(data: bytes) -> List[int]:
    """The family ids of the file's main-flash blocks, in order: each is an image of its own."""
    return sorted({b.family for b in blocks(data) if b is not None and b.family is not None
                   and not b.flags & (FLAG_NOT_MAIN_FLASH | FLAG_FILE_CONTAINER)})


def family_name(fam: int) -> str:
    """'0x68ed2b88 (samd21)', or the number alone for a family not in FAMILIES."""
    name = next((k for k, v in FAMILIES.items() if v == fam), None)
    return f"{fam:#010x} ({name})" if name else f"{fam:#010x}"


def check_whole(data: bytes) -> None:
    """InputError unless data is UF2 that a bootloader can write in full: whole blocks and,
    for each family in it, every block of its sequence, none disagreeing with another. A
    bootloader writes the blocks that arrive, so a file cut short leaves part of an image.
    Only main-flash blocks' families count: a family that only names non-flash or
    file-container blocks has no image to check (decode skips those blocks)."""
    families: List[Optional[int]] = list(main_families(data)) or [None]
    for fam in families:
        try:
            decode(data, fam, strict=True)
        except InputError as e:
            raise InputError(f"{e} (family {fam:#010x})" if fam is not None else str(e)) from None


def convert_file(src: str, dst: str, family: str, base: Optional[int] = None) -> Tuple[int, int]:
    """`fixel uf2`: returns (blocks written, family id)."""
    fam = family_id(family)
    if base is None:
        key = family.strip().lower()
        if key not in DEFAULT_BASE:
            raise UsageError(f"give --base for family {family}: it has no default address")
        base = DEFAULT_BASE[key]
    try:
        with open(src, "rb") as fh:
            data = fh.read()
    except OSError as e:
        raise InputError(f"{src}: cannot read: {e.strerror or e}") from None
    if src.endswith(".uf2") or data[:4] == struct.pack("<I", MAGIC0):
        raise InputError(f"{src}: already a UF2 file; give the raw .bin image")
    out = encode(require_raw(data, src), base, fam)
    replace_with(dst, out)
    return len(out) // BLOCK_SIZE, fam


def blocks(data: bytes) -> Iterable[Optional[Block]]:
    for off in range(0, len(data) - BLOCK_SIZE + 1, BLOCK_SIZE):
        yield parse_block(data[off:off + BLOCK_SIZE])


# ---------------------------------------------------------------------------------------------
# UF2 bootloader volumes: a USB drive whose root holds INFO_UF2.TXT; copying a .uf2 file onto
# it flashes the board.

@dataclass(frozen=True)
class Volume:
    path: str
    info: Dict[str, str]

    @property
    def board(self) -> str:
        return self.info.get("Board-ID") or self.info.get("Model") or "?"


def read_info(text: str) -> Dict[str, str]:
    """INFO_UF2.TXT: 'Key: value' lines (UF2 Bootloader v3.0, Model: ..., Board-ID: ...)."""
    out: Dict[str, str] = {}
    for line in text.splitlines():
        if ":" in line:
            k, v = line.split(":", 1)
            out[k.strip()] = v.strip()
        elif line.strip():
            out.setdefault("Bootloader", line.strip())
    return out


def volume_roots() -> List[str]:
    """Where removable drives are mounted; FIXEL_UF2_ROOTS (os.pathsep-separated) overrides."""
    import getpass
    import os

    env = os.environ.get("FIXEL_UF2_ROOTS")
    if env:
        return [r for r in env.split(os.pathsep) if r]
    try:
        user = getpass.getuser()
    except Exception:
        user = ""
    return [f"/media/{user}", f"/run/media/{user}", "/media", "/Volumes", "/mnt"]


def find_volumes(roots: Optional[Iterable[str]] = None) -> List[Volume]:
    """Mounted UF2 bootloader volumes under the roots (their direct children)."""
    import os

    found: List[Volume] = []
    seen = set()
    for root in roots if roots is not None else volume_roots():
        try:
            entries = sorted(os.listdir(root))
        except OSError:
            continue
        for e in entries:
            d = os.path.join(root, e)
            info = os.path.join(d, "INFO_UF2.TXT")
            if d in seen or not os.path.isfile(info):
                continue
            seen.add(d)
            try:
                with open(info, encoding="utf-8", errors="replace") as fh:
                    found.append(Volume(d, read_info(fh.read())))
            except OSError:
                continue
    return found


#: How long deploy waits for the volume to go away after a flush or close that failed.
SETTLE_SECONDS = 3.0


def _volume_gone(volume: str, dev: int) -> bool:
    """True when the volume is no longer mounted: its directory is gone or on another device
    (the mount point left behind), or INFO_UF2.TXT cannot be reached."""
    import os

    try:
        if os.stat(volume).st_dev != dev:
            return True
        os.stat(os.path.join(volume, "INFO_UF2.TXT"))
    except OSError:
        return True
    return False


def _rebooted(volume: str, dev: int, settle: float) -> bool:
    """Waits up to settle seconds for the volume to disappear."""
    import time

    deadline = time.monotonic() + settle
    while True:
        if _volume_gone(volume, dev):
            return True
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.05)


def deploy(uf2_data: bytes, volume: Optional[str] = None, name: str = "fixel.uf2",
           settle: Optional[float] = None) -> str:
    """Copy UF2 data onto a bootloader volume (the one found, or `volume`); returns the path.
    The board flashes and usually resets as the file is closed. Data with blocks missing or
    disagreeing (check_whole) is refused before anything is copied.

    A board resets once it has every block, often before the host's flush and close are
    through, which then fail. So an error while the data is handed over (open, write) is a
    failure; an error after every byte was handed over (fsync, close) is taken for the reset
    when the volume disappears within `settle` seconds (None: SETTLE_SECONDS), and is a
    failure when it stays."""
    import os

    from fixel.errors import NoDeviceError

    if volume is None:
        vols = find_volumes()
        if not vols:
            raise NoDeviceError("no UF2 bootloader volume (a drive with INFO_UF2.TXT) is mounted; "
                                "double-tap reset or hold BOOTSEL while plugging the board in")
        if len(vols) > 1:
            raise UsageError("several UF2 volumes: " + ", ".join(f"{v.path} ({v.board})" for v in vols)
                             + "; choose one with --volume DIR")
        volume = vols[0].path
    if not os.path.isfile(os.path.join(volume, "INFO_UF2.TXT")):
        raise NoDeviceError(f"{volume} is not a UF2 bootloader volume (no INFO_UF2.TXT)")
    check_whole(uf2_data)
    dst = os.path.join(volume, name)
    try:
        dev = os.stat(volume).st_dev
        fd = os.open(dst, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    except OSError as e:
        raise named(dst, e) from None
    try:
        view = memoryview(uf2_data)
        while view:
            view = view[os.write(fd, view):]
    except OSError as e:
        try:
            os.close(fd)
        except OSError:
            pass
        raise named(dst, e) from None
    try:
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError as e:
        if not _rebooted(volume, dev, SETTLE_SECONDS if settle is None else settle):
            raise named(dst, e) from None
    return dst

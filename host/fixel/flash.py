"""Firmware upload through the Fixel bootloader (messages 0x40-0x45, fixel/boot_proto.h).

    with open_transport("sim://?flash=/tmp/fl.bin") as t:
        link = BootLink(t)
        result = flash_image(link, Path("fw.bin").read_bytes(), progress=print)

The image goes into the flash slot that is not bootable, in offset-addressed chunks; the
device answers every chunk with the next offset it expects, so an interrupted upload (a
power cut, a lost link) resumes where flash holds complete pages (IMAGE_BEGIN of the same
image returns that offset). The device then hashes what it wrote (IMAGE_VERIFY, SHA-256 by
default, or CRC-32); only a verified image can be committed, and the old image stays
bootable until the commit. A mismatch raises VerifyError (exit code 5). A refused request
raises BootError: exit code 2 when the device refuses the image or the hash chosen (too large,
built for another board, unknown hash type), 4 for every other status. An IMAGE_STATUS that
names a hash type this host does not know is a ProtocolError (exit code 4), not a guess.
An IMAGE_WRITE answered "not the next offset" resumes at the offset the device names, never
twice in a row, and going back at most once per upload: a device that goes back again without
a reset loses what it is sent, and the upload ends with a LinkIOError (exit code 4).
flash_resuming (what `fixel flash` uses) carries on after a device reset: HELLO again and
resume. It takes 3 resets in one call, those while saying HELLO again included; a fourth is a
LinkIOError (exit code 4) naming how many there were and the request the last one interrupted.
A reset after IMAGE_COMMIT does not upload the image again once the device reports it
bootable, and a reset at REBOOT (its ACK lost on the way) is taken as that reboot.
A device whose last reset could not read the upload in progress (IMAGE_STATUS flag 0x10)
takes the upload from 0; `fixel flash` says so once it is committed.
first_hello (`fixel flash` connects with it) says HELLO again when the device resets before
the connection is open, at most twice.

BootLink sends the requests over fixel.link (sequence numbers, retransmission, the device's
cached reply for a duplicate), one at a time.
"""
from __future__ import annotations

import argparse
import hashlib
import struct
import zlib
from dataclasses import dataclass
from typing import Callable, Optional

from . import protocol as P
from .errors import EXIT_IO, EXIT_USAGE, FixelError, LinkIOError, UsageError, VerifyError
from .link import DeviceReset, Link
from .transport import Transport

IMAGE_BEGIN, IMAGE_WRITE, IMAGE_STATUS = 0x40, 0x41, 0x42
IMAGE_VERIFY, IMAGE_COMMIT, REBOOT = 0x43, 0x44, 0x45

HASH_CRC32, HASH_SHA256 = 1, 2
HASH_NAMES = {"crc32": HASH_CRC32, "sha256": HASH_SHA256}
HASH_LENGTHS = {HASH_CRC32: 4, HASH_SHA256: 32}  # fxl_boot_hash_len

# fxl_boot_status_t
STATUS_NAMES = {
    0: "ok", 1: "no upload in progress", 2: "not the next offset", 3: "image too large",
    4: "image built for another board", 5: "unknown hash type", 6: "misaligned write",
    7: "image incomplete", 8: "hash of the written image does not match",
    9: "image not verified", 10: "flash failure", 11: "flash too small for the layout",
    12: "malformed request",
}
ST_OK, ST_EOFFSET, ST_EVERIFY = 0, 2, 8

F_ACTIVE, F_SESSION, F_VERIFIED, F_FAULT, F_SESSION_LOST = 1, 2, 4, 8, 16
ST_EFLASH = 10

ProgressFn = Callable[[int], None]


#: Refusals of the image or of an option the user chose (exit code 2, as the host's own check
#: of the image's size); every other refusal is the device's or the link's (exit code 4).
ST_BAD_INPUT = frozenset({3, 4, 5})  # image too large, built for another board, hash type


class BootError(FixelError):
    """The bootloader refused a request; .status is its fxl_boot_status_t."""

    def __init__(self, what: str, status: int) -> None:
        super().__init__(f"{what}: {STATUS_NAMES.get(status, f'status {status}')}")
        self.status = status
        self.exit_code = EXIT_USAGE if status in ST_BAD_INPUT else EXIT_IO


def image_hash(image: bytes, hash_type: int) -> bytes:
    """The hash the device computes over the written image (CRC-32 as 4 bytes LE)."""
    if hash_type == HASH_SHA256:
        return hashlib.sha256(image).digest()
    if hash_type == HASH_CRC32:
        return struct.pack("<I", zlib.crc32(image) & 0xFFFFFFFF)
    raise UsageError(f"unknown hash type {hash_type}")


@dataclass
class BootStatus:
    """IMAGE_STATUS: the bootable image and the upload in progress."""

    has_active: bool
    has_session: bool
    session_verified: bool
    active_slot: int
    active_hash_type: int
    session_hash_type: int
    board_id: int
    slot_size: int
    active_seq: int
    active_size: int
    next_offset: int
    session_size: int
    page_size: int
    active_hash: bytes
    session_hash: bytes
    fault: bool = False     # flash could not be read at the last reset: uploads are refused
    session_lost: bool = False  # the upload in progress could not be read at the last reset

    @classmethod
    def unpack(cls, p: bytes) -> "BootStatus":
        if len(p) != 96:
            raise P.ProtocolError(P.E_LENGTH, f"IMAGE_STATUS reply of {len(p)} bytes, expected 96")
        flags, slot, aht, sht = p[0], p[1], p[2], p[3]
        board, slot_size, seq, asize, nxt, ssize, page = struct.unpack_from("<7I", p, 4)
        ahl = _hash_len("bootable image", aht, bool(flags & F_ACTIVE))
        shl = _hash_len("upload in progress", sht, bool(flags & F_SESSION))
        return cls(bool(flags & F_ACTIVE), bool(flags & F_SESSION), bool(flags & F_VERIFIED),
                   slot, aht, sht, board, slot_size, seq, asize, nxt, ssize, page,
                   bytes(p[32:32 + ahl]), bytes(p[64:64 + shl]), bool(flags & F_FAULT),
                   bool(flags & F_SESSION_LOST))

    def active_is(self, image: bytes) -> bool:
        """True when the bootable image is exactly this one."""
        return (self.has_active and self.active_size == len(image)
                and self.active_hash == image_hash(image, self.active_hash_type))


def _hash_len(what: str, hash_type: int, present: bool) -> int:
    """Bytes of an IMAGE_STATUS hash field; an image that is not there has hash type 0 and no
    hash. A hash type this host does not know is refused: its length is unknown, so the hash
    read would be wrong and the image taken for another."""
    if hash_type in HASH_LENGTHS:
        return HASH_LENGTHS[hash_type]
    if hash_type == 0 and not present:
        return 0
    known = ", ".join(f"{v} {k}" for k, v in HASH_NAMES.items())
    raise P.ProtocolError(P.E_ARG, f"IMAGE_STATUS: the {what} has hash type {hash_type}, which "
                                   f"this host does not know ({known}); a newer bootloader "
                                   f"needs a newer fixel")


class BootLink:
    """Bootloader requests over fixel.link's reliable link, one at a time: each IMAGE_WRITE
    waits for its reply (the next offset), which the flash programming takes anyway."""

    def __init__(self, transport: Transport, timeout: float = 2.0, max_payload: int = 1024) -> None:
        self.link = Link(transport, max_payload=max_payload)
        self.timeout = timeout
        self.info: Optional[P.HelloInfo] = None

    @property
    def max_payload(self) -> int:
        return self.link.max_payload

    def hello(self) -> P.HelloInfo:
        """HELLO until answered (bytes sent before the host opened the port are lost)."""
        self.info = self.link.connect()
        return self.info

    def request(self, typ: int, payload: bytes = b"", want_reply: bool = True,
                timeout: Optional[float] = None, work: float = 0.0) -> bytes:
        """Sends one request; returns the reply payload, or b"" once acknowledged when
        want_reply is False. A rejected request raises fixel.link.DeviceError."""
        if self.info is None:
            self.hello()
        wait = (timeout if timeout is not None else self.timeout) + work
        frame = self.link.send(typ, payload, reply=want_reply, work=work, timeout=wait)
        if not want_reply:
            self.link.flush(timeout=wait)
            return b""
        assert frame is not None
        return frame.payload


def _result(what: str, payload: bytes) -> "tuple[int, int]":
    if len(payload) != 8:
        raise P.ProtocolError(P.E_LENGTH, f"{what} reply of {len(payload)} bytes, expected 8")
    return payload[0], struct.unpack_from("<I", payload, 4)[0]


def status(link: BootLink) -> BootStatus:
    return BootStatus.unpack(link.request(IMAGE_STATUS))


class _Monotonic:
    """Turns absolute offsets into progress increments, never counting a byte twice (a
    resumed upload reports its resumed part once, across device resets too)."""

    def __init__(self, progress: Optional[ProgressFn]) -> None:
        self.progress = progress
        self.done = 0

    def at(self, offset: int) -> None:
        if offset > self.done:
            if self.progress:
                self.progress(offset - self.done)
            self.done = offset


class _Stage:
    """Where an upload is (a request's name and, for a write, its offset): what a device
    reset interrupted, for the error that ends flash_resuming. committed: an IMAGE_COMMIT of
    the image was sent (it may have taken before a reset); result: the upload's, once it is
    committed and checked."""

    def __init__(self) -> None:
        self.name = "IMAGE_STATUS"
        self.committed = False
        self.result: "Optional[FlashResult]" = None

    def at(self, name: str) -> None:
        self.name = name


@dataclass
class FlashResult:
    size: int
    resumed_from: int       # 0 for a fresh upload
    bytes_sent: int
    chunks: int
    status: BootStatus      # after the commit


def flash_image(link: BootLink, image: bytes, hash_name: str = "sha256",
                board_id: Optional[int] = None, chunk: Optional[int] = None,
                progress: "Optional[ProgressFn | _Monotonic]" = None, reboot: bool = False,
                stop_after: Optional[int] = None) -> FlashResult:
    """Uploads, verifies and commits image. board_id None: the device's own (IMAGE_STATUS).
    progress(n) is called with the bytes each chunk adds (resumed bytes count at once).
    stop_after: stop once at least this many bytes are written (tests of resume)."""
    return _flash(link, image, _Stage(), hash_name, board_id, chunk, progress, reboot, stop_after)


def _flash(link: BootLink, image: bytes, stage: _Stage, hash_name: str = "sha256",
           board_id: Optional[int] = None, chunk: Optional[int] = None,
           progress: "Optional[ProgressFn | _Monotonic]" = None, reboot: bool = False,
           stop_after: Optional[int] = None) -> FlashResult:
    """flash_image, naming in stage the request in progress."""
    if not image:
        raise UsageError("the image is empty")
    if hash_name not in HASH_NAMES:
        raise UsageError(f"hash must be one of {', '.join(HASH_NAMES)}")
    htype = HASH_NAMES[hash_name]
    digest = image_hash(image, htype)
    stage.at("IMAGE_STATUS")
    st = status(link)
    if stage.committed and st.active_is(image):
        # a reset after the IMAGE_COMMIT, which took: uploading it again would overwrite the
        # slot that holds the old image with a second copy
        return _done(link, stage, FlashResult(len(image), len(image), 0, 0, st), reboot)
    if st.fault:
        raise BootError("the device could not read its flash at its last reset and refuses "
                        "uploads until a reset reads it", ST_EFLASH)
    board = st.board_id if board_id is None else board_id
    if len(image) > st.slot_size:
        raise UsageError(f"image of {len(image)} bytes does not fit a {st.slot_size}-byte slot")
    begin = struct.pack("<IIB3x", len(image), board, htype) + digest
    stage.at("IMAGE_BEGIN")
    code, nxt = _result("IMAGE_BEGIN", link.request(IMAGE_BEGIN, begin))
    if code != ST_OK:
        raise BootError("IMAGE_BEGIN", code)
    if nxt > len(image):
        raise LinkIOError(f"IMAGE_BEGIN: the device resumes at offset {nxt}, past the end of the "
                          f"{len(image)}-byte image")
    resumed = nxt
    bar = progress if isinstance(progress, _Monotonic) else _Monotonic(progress)
    bar.at(nxt)
    size = chunk or max(8, (link.max_payload - 4) // 8 * 8)
    off, sent, chunks = nxt, 0, 0
    resynced, went_back = False, False
    while off < len(image):
        if stop_after is not None and off >= stop_after:
            raise LinkIOError(f"stopped at offset {off} as asked")
        piece = image[off:off + size]
        stage.at(f"IMAGE_WRITE at offset {off}")
        code, nxt = _result("IMAGE_WRITE", link.request(IMAGE_WRITE, struct.pack("<I", off) + piece))
        if code == ST_EOFFSET and nxt < off and went_back:
            # without a reset the device only goes back when it loses what it was sent: going
            # on would erase and write the same pages again, round after round
            raise LinkIOError(f"IMAGE_WRITE at {off}: the device went back to offset {nxt} a "
                              f"second time in this upload without a reset; it loses what it "
                              f"is sent")
        if code == ST_EOFFSET and nxt <= len(image) and nxt != off and not resynced:
            went_back |= nxt < off
            bar.at(nxt)
            off = nxt  # resynchronise on the device's next offset, once
            resynced = True
            continue
        if code != ST_OK:
            raise BootError(f"IMAGE_WRITE at {off}", code)
        if nxt != off + len(piece):
            raise LinkIOError(f"IMAGE_WRITE at {off}: the device took {len(piece)} bytes but "
                              f"answered next offset {nxt}, not {off + len(piece)}")
        resynced = False
        bar.at(nxt)
        sent += len(piece)
        chunks += 1
        off = nxt
    # Hashing the image takes the device a while: give it time in proportion.
    work = len(image) / 200_000
    stage.at("IMAGE_VERIFY")
    code, _ = _result("IMAGE_VERIFY", link.request(IMAGE_VERIFY, work=work))
    if code == ST_EVERIFY:
        raise VerifyError(f"the device's {hash_name} of the {len(image)} bytes it wrote does "
                          "not match the image; it stays unbootable and the old image boots")
    if code != ST_OK:
        raise BootError("IMAGE_VERIFY", code)
    stage.at("IMAGE_COMMIT")
    stage.committed = True
    code, _ = _result("IMAGE_COMMIT", link.request(IMAGE_COMMIT, work=work))
    if code != ST_OK:
        raise BootError("IMAGE_COMMIT", code)
    stage.at("IMAGE_STATUS after the commit")
    after = status(link)
    if not after.active_is(image):
        raise VerifyError("after the commit the device reports another bootable image")
    return _done(link, stage, FlashResult(len(image), resumed, sent, chunks, after), reboot)


def _done(link: BootLink, stage: _Stage, result: FlashResult, reboot: bool) -> FlashResult:
    if reboot:
        stage.at("REBOOT")
        stage.result = result
        link.request(REBOOT, struct.pack("<I", 0), want_reply=False)
    return result


def flash_resuming(link: BootLink, image: bytes, resets: int = 3, **kw: object) -> FlashResult:
    """flash_image, carrying on after the device resets mid-upload (a brown-out, a watchdog):
    HELLO again and resume from the offset the device reports. At most `resets` resets in the
    whole call, those while saying HELLO again included; one more is a LinkIOError saying how
    many there were and what the last interrupted. A reset while saying HELLO again escaped as
    a bare DeviceReset, and so did the last one. A reset after the IMAGE_COMMIT, once the
    device reports this image bootable, ends the upload (it was uploaded a second time, over
    the old image's slot), and a reset at REBOOT is the reboot asked for."""
    bar = _Monotonic(kw.pop("progress", None))  # type: ignore[arg-type]
    stage = _Stage()
    seen, reconnect = 0, False
    while True:
        try:
            if reconnect:
                stage.at("HELLO after a reset")
                link.hello()
                reconnect = False
            return _flash(link, image, stage, progress=bar, **kw)  # type: ignore[arg-type]
        except DeviceReset as e:
            if stage.name == "REBOOT" and stage.result is not None:
                return stage.result  # the reset asked for, its ACK lost on the way
            seen += 1
            if seen > resets:
                raise LinkIOError(f"the device was reset {seen} times during one flash, the last "
                                  f"during {stage.name}; giving up: is something resetting it "
                                  f"(power, a watchdog)? [{e}]") from e
            reconnect = True


def first_hello(link: BootLink, resets: int = 2) -> P.HelloInfo:
    """link.hello(), said again when the device resets before the connection is open (at its
    NOP: a board that restarts as its port opens): that escaped as a bare DeviceReset. Nothing
    is lost, nothing having been sent yet. More than `resets` is a LinkIOError."""
    for seen in range(1, resets + 2):
        try:
            return link.hello()
        except DeviceReset as e:
            if seen > resets:
                raise LinkIOError(f"the device was reset {seen} times while it was being connected "
                                  f"to; giving up: is something resetting it (power, a watchdog)? "
                                  f"[{e}]") from e
    raise AssertionError("unreachable")


def cli_flash(args: argparse.Namespace, image: bytes) -> int:
    """`fixel flash IMAGE --port URL [--hash crc32|sha256] [--no-reboot]`."""
    from .cli import note
    from .cli.progress import progress as bar_for
    from .ports import choose
    from .transport import open_transport

    url = choose(getattr(args, "port", None))
    timeout = float(getattr(args, "timeout", 2.0) or 2.0)
    hash_name = getattr(args, "hash", None) or "sha256"
    with open_transport(url) as t:
        link = BootLink(t, timeout=timeout)
        info = first_hello(link)
        if not info.features & P.FEAT_BOOT:
            raise UsageError(f"the device on {url} has no bootloader (HELLO_INFO features "
                             f"0x{info.features:x})")
        with bar_for(args, len(image), "flash") as bar:
            res = flash_resuming(link, image, hash_name=hash_name, progress=bar.update,
                                 reboot=not getattr(args, "no_reboot", False))
    note(args, summary(res, hash_name))
    return 0


def summary(res: FlashResult, hash_name: str) -> str:
    """What `fixel flash` says once the image is committed."""
    how = f"resumed at {res.resumed_from}" if res.resumed_from else "fresh upload"
    text = (f"flashed {res.size} bytes ({how}), {hash_name} verified on the device, "
            f"committed as image {res.status.active_seq} in slot {'AB'[res.status.active_slot]}")
    if res.status.session_lost:
        text += ("; the device could not read its upload in progress at its last reset, so "
                 "this one started again from 0 (a flash read failed: if it happens again, "
                 "check the board's supply and flash)")
    return text

"""UF2 writer and a reader that survives reordered, repeated and foreign blocks."""
from __future__ import annotations

import os
import random
import re
import struct
from pathlib import Path

import pytest

from fixel import uf2
from fixel.errors import InputError, UsageError


def _image(n: int = 1000, seed: int = 1) -> bytes:
    return random.Random(seed).randbytes(n)


def test_block_layout_by_hand() -> None:
    data = _image(300)
    out = uf2.encode(data, 0x10000000, uf2.FAMILIES["rp2040"])
    assert len(out) == 2 * 512
    for n in range(2):
        blk = out[n * 512:(n + 1) * 512]
        m0, m1, flags, addr, size, num, count, fam = struct.unpack_from("<8I", blk)
        assert (m0, m1) == (0x0A324655, 0x9E5D5157)
        assert struct.unpack_from("<I", blk, 508)[0] == 0x0AB16F30
        assert flags == 0x2000 and fam == 0xE48BFF56
        assert addr == 0x10000000 + 256 * n and size == 256 and num == n and count == 2
    assert out[32:32 + 256] == data[:256]
    assert out[512 + 32:512 + 32 + 44] == data[256:] and out[512 + 32 + 44:512 + 508] == bytes(508 - 32 - 44)


@pytest.mark.parametrize("name,fid", [("rp2040", 0xE48BFF56), ("samd21", 0x68ED2B88),
                                      ("samd51", 0x55114460), ("nrf52840", 0xADA52840),
                                      ("0x12345678", 0x12345678)])
def test_family_ids(name: str, fid: int) -> None:
    assert uf2.family_id(name) == fid


def test_unknown_family() -> None:
    with pytest.raises(UsageError, match="unknown UF2 family"):
        uf2.family_id("esp8266")


def test_roundtrip() -> None:
    data = _image(5000)
    img = uf2.decode(uf2.encode(data, 0x2000, uf2.FAMILIES["samd21"]), uf2.FAMILIES["samd21"])
    assert img.base == 0x2000 and len(img.segments) == 1
    assert img.flat()[:len(data)] == data
    assert img.missing == [] and img.duplicates == 0


def test_reordered_duplicated_foreign_and_junk() -> None:
    fam = uf2.FAMILIES["rp2040"]
    data = _image(4096 + 100, seed=7)
    good = uf2.encode(data, 0x10000000, fam)
    blocks = [good[i:i + 512] for i in range(0, len(good), 512)]
    other = uf2.encode(_image(2048, seed=9), 0x10000000, uf2.FAMILIES["samd51"])
    foreign = [other[i:i + 512] for i in range(0, len(other), 512)]
    junk = bytearray(blocks[0])
    junk[0] ^= 0xFF  # bad magic
    mixed = blocks + blocks[3:6] + foreign + [bytes(junk)]
    random.Random(3).shuffle(mixed)
    img = uf2.decode(b"".join(mixed), fam, strict=True)
    assert img.flat()[:len(data)] == data
    assert img.duplicates == 3 and img.foreign == len(foreign) and img.invalid == 1
    # the foreign family alone gives its own image
    assert uf2.decode(b"".join(mixed), uf2.FAMILIES["samd51"]).flat() == _image(2048, seed=9)


def test_missing_block_reported() -> None:
    fam = uf2.FAMILIES["rp2040"]
    good = uf2.encode(_image(1024), 0x10000000, fam)
    holed = good[:512] + good[1024:]
    assert uf2.decode(holed, fam).missing == [1]
    with pytest.raises(InputError, match="missing"):
        uf2.decode(holed, fam, strict=True)


def test_conflicting_duplicate_is_an_error() -> None:
    fam = uf2.FAMILIES["rp2040"]
    a = uf2.encode(_image(256, 1), 0x10000000, fam)
    b = uf2.encode(_image(256, 2), 0x10000000, fam)
    with pytest.raises(InputError, match="disagree"):
        uf2.decode(a + b, fam)


def test_truncated_file() -> None:
    with pytest.raises(InputError, match="whole number"):
        uf2.decode(uf2.encode(_image(600), 0, None)[:-1])


def test_bad_arguments() -> None:
    with pytest.raises(UsageError):
        uf2.encode(b"x", 0x1001, None)
    with pytest.raises(InputError):
        uf2.encode(b"", 0, None)


def test_convert_file(tmp_path: Path) -> None:
    src = tmp_path / "fw.bin"
    src.write_bytes(_image(777))
    n, fam = uf2.convert_file(str(src), str(tmp_path / "fw.uf2"), "samd51", None)
    assert n == 4 and fam == 0x55114460
    img = uf2.decode((tmp_path / "fw.uf2").read_bytes(), fam)
    assert img.base == 0x4000 and img.flat()[:777] == src.read_bytes()
    assert os.path.getsize(tmp_path / "fw.uf2") == 4 * 512


def _volume(root: Path, name: str, board: str) -> Path:
    v = root / name
    v.mkdir(parents=True)
    (v / "INFO_UF2.TXT").write_text(f"UF2 Bootloader v3.0\nModel: Raspberry Pi RP2\nBoard-ID: {board}\n")
    return v


def test_find_volumes(tmp_path: Path) -> None:
    _volume(tmp_path, "RPI-RP2", "RPI-RP2")
    (tmp_path / "USBSTICK").mkdir()
    vols = uf2.find_volumes([str(tmp_path), str(tmp_path / "missing")])
    assert [Path(v.path).name for v in vols] == ["RPI-RP2"]
    assert vols[0].board == "RPI-RP2" and vols[0].info["Bootloader"] == "UF2 Bootloader v3.0"


def test_flash_uf2_to_volume(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from fixel.cli import main

    vol = _volume(tmp_path / "media", "RPI-RP2", "RPI-RP2")
    monkeypatch.setenv("FIXEL_UF2_ROOTS", str(tmp_path / "media"))
    img = _image(1000, seed=11)
    (tmp_path / "fw.bin").write_bytes(img)
    assert main(["-q", "flash", "--uf2", "--family", "rp2040", str(tmp_path / "fw.bin")]) == 0
    copied = uf2.decode((vol / "fixel.uf2").read_bytes(), uf2.FAMILIES["rp2040"])
    assert copied.base == 0x10000000 and copied.flat()[:1000] == img
    # a .uf2 file is copied as it is, to an explicit volume
    (tmp_path / "fw.uf2").write_bytes(uf2.encode(img, 0x2000, uf2.FAMILIES["samd21"]))
    assert main(["-q", "flash", "--volume", str(vol), str(tmp_path / "fw.uf2")]) == 0
    assert (vol / "fixel.uf2").read_bytes() == (tmp_path / "fw.uf2").read_bytes()
    # none or two volumes: exit 3 and 2
    monkeypatch.setenv("FIXEL_UF2_ROOTS", str(tmp_path / "nothing"))
    assert main(["-q", "flash", "--uf2", str(tmp_path / "fw.bin")]) == 3
    _volume(tmp_path / "media", "OTHER", "SAMD21")
    monkeypatch.setenv("FIXEL_UF2_ROOTS", str(tmp_path / "media"))
    assert main(["-q", "flash", "--uf2", str(tmp_path / "fw.bin")]) == 2
    assert main(["-q", "flash", "--uf2", "--volume", str(tmp_path), str(tmp_path / "fw.bin")]) == 3


def test_flash_uf2_refuses_a_file_the_bootloader_would_write_in_part(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A .uf2 with blocks missing (a download cut short, a damaged block) or blocks that
    disagree was copied as it is: the bootloader wrote what arrived, the image was left
    incomplete, and `fixel flash --uf2` said it copied the file."""
    from fixel.cli import main

    vol = _volume(tmp_path / "media", "RPI-RP2", "RPI-RP2")
    rp, samd = uf2.FAMILIES["rp2040"], uf2.FAMILIES["samd21"]
    good = uf2.encode(_image(2048, seed=3), 0x10000000, rp)
    damaged = bytearray(good)
    damaged[512 * 5] ^= 0xFF  # block 5's magic
    other = uf2.encode(_image(256, seed=4), 0x10000000, rp)
    for name, data, why in [("cut.uf2", good[:512 * 6], r"missing: 2, numbers \[6, 7\]"),
                            ("holed.uf2", good[:512 * 3] + good[512 * 4:], r"numbers \[3\]"),
                            ("damaged.uf2", bytes(damaged), r"numbers \[5\]"),
                            ("disagree.uf2", good + other, "disagree")]:
        (tmp_path / name).write_bytes(data)
        assert main(["-q", "flash", "--volume", str(vol), str(tmp_path / name)]) == 2, name
        err = capsys.readouterr().err
        assert name in err and re.search(why, err), err
        assert not (vol / "fixel.uf2").exists()
    # whole files are copied: one family, or several at the same address (one per chip)
    both = good + uf2.encode(_image(1000, seed=5), 0x10000000, samd)
    for data in (good, both):
        (tmp_path / "ok.uf2").write_bytes(data)
        assert main(["-q", "flash", "--volume", str(vol), str(tmp_path / "ok.uf2")]) == 0
        assert (vol / "fixel.uf2").read_bytes() == data


def test_damaged_uf2_is_not_taken_for_a_raw_image(tmp_path: Path) -> None:
    """A .uf2 cut inside its first block, or whose first block is damaged, was not recognised
    as UF2: `fixel flash --uf2` wrapped its bytes in new UF2 blocks as a raw image and copied
    that, and `fixel flash --port` / `--dfu` would have written it to flash as it is."""
    from fixel.cli import main

    vol = _volume(tmp_path / "media", "RPI-RP2", "RPI-RP2")
    good = uf2.encode(_image(2048, seed=3), 0x10000000, uf2.FAMILIES["rp2040"])
    end_magic = bytearray(good)
    end_magic[508] ^= 0x01  # block 0's final magic
    big_payload = bytearray(good)
    struct.pack_into("<I", big_payload, 16, 1000)  # block 0's payload size past 476
    for name, data in [("cut.uf2", good[:300]), ("end.uf2", bytes(end_magic)),
                       ("size.uf2", bytes(big_payload))]:
        assert uf2.image_kind(data) == "a UF2 file", name
        with pytest.raises(InputError, match="a UF2 file, not a raw firmware image"):
            uf2.require_raw(data, name)
        (tmp_path / name).write_bytes(data)
        assert main(["-q", "flash", "--volume", str(vol), str(tmp_path / name)]) == 2, name
        assert not (vol / "fixel.uf2").exists()
        assert main(["-q", "flash", "--dfu", "0483:df11", str(tmp_path / name)]) == 2, name


NOT_RAW = [
    (b":020000040800F2\n:10000000000102030405060708090A0B0C0D0E0F78\n:00000001FF\n", "an Intel HEX file"),
    (b"\x7fELF\x01\x01\x01" + bytes(57), "an ELF file"),
    (b"S00600004844521B\r\nS1130000000102030405060708090A0B0C0D0E0F74\r\n", "a Motorola S-record file"),
]


@pytest.mark.parametrize("data, kind", NOT_RAW, ids=["hex", "elf", "srec"])
def test_image_that_is_not_raw_refused(tmp_path: Path, data: bytes, kind: str) -> None:
    """A HEX, ELF or S-record file was encoded as it is: its text or headers went to flash."""
    from fixel.cli import main

    src = tmp_path / "fw.img"
    src.write_bytes(data)
    with pytest.raises(InputError, match=f"fw.img: {kind}, not a raw firmware image"):
        uf2.convert_file(str(src), str(tmp_path / "fw.uf2"), "rp2040")
    assert not (tmp_path / "fw.uf2").exists()
    vol = _volume(tmp_path / "media", "RPI-RP2", "RPI-RP2")
    assert main(["-q", "flash", "--uf2", "--volume", str(vol), str(src)]) == 2
    assert not (vol / "fixel.uf2").exists()


@pytest.mark.parametrize("base, size, payload, message", [
    (0x10000004, 300, 256, "256-byte aligned"),
    (0x10000000, 300, 128, "256-byte aligned"),
    (0x10FFFF00, 512, 256, "does not fit"),
    (0x08000000, 300, 256, "does not fit"),
], ids=["unaligned", "payload", "past-flash", "not-rp2040-memory"])
def test_rp2040_blocks_the_boot_rom_would_drop(base: int, size: int, payload: int, message: str) -> None:
    """Such blocks were written; the RP2040 boot ROM ignores them, and the copy seemed fine."""
    with pytest.raises(UsageError, match=message):
        uf2.encode(_image(size), base, uf2.FAMILIES["rp2040"], payload)
    # aligned, in flash or byte-aligned in RAM: accepted
    assert len(uf2.encode(_image(size), 0x10FFFE00, uf2.FAMILIES["rp2040"])) == 2 * 512
    assert len(uf2.encode(_image(size), 0x20000004, uf2.FAMILIES["rp2040"])) == 2 * 512


def test_huge_block_count_reported_without_listing_it() -> None:
    """A block that says it is one of 4294967295 (a corrupt or hostile file) made decode build
    set(range(count)): minutes and hundreds of gigabytes for `fixel uf2 --info`. The missing
    numbers are counted, and only the first MISSING_LISTED listed (4M here keeps the old
    code's failure short)."""
    block = bytearray(uf2.encode(_image(256), 0x10000000, uf2.FAMILIES["rp2040"]))
    struct.pack_into("<I", block, 24, 1 << 22)
    img = uf2.decode(bytes(block))
    assert img.missing_count == (1 << 22) - 1
    assert img.missing == list(range(1, uf2.MISSING_LISTED + 1))
    with pytest.raises(InputError, match=r"missing: 4194303, numbers \[1, 2, 3, 4, 5, 6, 7, 8\] \.\.\."):
        uf2.decode(bytes(block), strict=True)
    struct.pack_into("<I", block, 24, 0xFFFFFFFF)
    assert uf2.decode(bytes(block)).missing_count == 0xFFFFFFFE


def _flagged(block: bytes, flags: int, family: int) -> bytes:
    """block with its flags word and family id replaced."""
    out = bytearray(block)
    struct.pack_into("<I", out, 8, flags)
    struct.pack_into("<I", out, 28, family)
    return bytes(out)


def test_family_only_in_non_flash_blocks_does_not_refuse_the_file(tmp_path: Path) -> None:
    """check_whole took family ids also from not-main-flash and file-container blocks: a
    family only there made decode raise "no UF2 blocks for this family", so `fixel flash`
    refused a whole file (exit 2) that a bootloader writes in full."""
    from fixel.cli import main

    rp, samd = uf2.FAMILIES["rp2040"], uf2.FAMILIES["samd21"]
    good = uf2.encode(_image(1024, seed=6), 0x10000000, rp)
    extra = uf2.encode(_image(300, seed=8), 0, None)
    for flags in (uf2.FLAG_NOT_MAIN_FLASH, uf2.FLAG_FILE_CONTAINER):
        data = good + b"".join(_flagged(extra[i:i + 512], flags | uf2.FLAG_FAMILY_ID, samd)
                               for i in range(0, len(extra), 512))
        assert uf2.main_families(data) == [rp]
        uf2.check_whole(data)
        vol = _volume(tmp_path / f"media{flags}", "RPI-RP2", "RPI-RP2")
        (tmp_path / "fw.uf2").write_bytes(data)
        assert main(["-q", "flash", "--volume", str(vol), str(tmp_path / "fw.uf2")]) == 0
        assert (vol / "fixel.uf2").read_bytes() == data
    # a file of nothing but such blocks still has no image for the main flash
    only = _flagged(extra[:512], uf2.FLAG_FILE_CONTAINER | uf2.FLAG_FAMILY_ID, samd)
    with pytest.raises(InputError, match="no UF2 blocks for the main flash"):
        uf2.check_whole(only)

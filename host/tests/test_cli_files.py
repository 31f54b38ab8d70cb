"""CLI commands that need no board: convert, uf2, flash --dfu, ports; exit codes for bad input."""
from __future__ import annotations

import random
import subprocess
import sys
from pathlib import Path
from typing import Any, Callable, Dict, List

import pytest

from fakeusb import DfuModel, FakeBackend
from fixel import uf2
from fixel.cli import COMMANDS, build_parser, main
from meshgen import stl_bytes, write_big_obj

DATA = Path(__file__).parent / "data"


def run_cli(*argv: str) -> int:
    return main(list(argv))


def test_every_command_has_help(capsys: pytest.CaptureFixture) -> None:
    build_parser()
    for name in COMMANDS:
        assert run_cli(name, "--help") == 0
        out = capsys.readouterr().out
        assert out.startswith(f"usage: fixel {name}")
    assert run_cli("--help") == 0


def test_usage_errors_exit_2(capsys: pytest.CaptureFixture) -> None:
    assert run_cli() == 2
    assert run_cli("nonsense") == 2
    assert run_cli("uf2") == 2  # missing argument
    assert run_cli("convert", str(DATA / "tetra.obj")) == 2  # -o is required


def test_console_script_entry_point(tmp_path: Path) -> None:
    exe = Path(sys.executable).parent / "fixel"
    r = subprocess.run([str(exe), "convert", str(DATA / "tetra.obj"), "-o", str(tmp_path / "m.h")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "centred on (0.5, 0.5, 0.5), scaled by 2" in r.stderr  # the fit is reported
    assert "extern const fxl_mesh_t m_mesh;" in (tmp_path / "m.h").read_text()


def test_convert_note_of_one_triangle(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """The note of convert (and check's summary) said "3 vertices, 1 triangles"."""
    tri = tmp_path / "tri.obj"
    tri.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert run_cli("convert", str(tri), "-o", str(tmp_path / "tri.h")) == 0
    assert f"{tri}: 3 vertices, 1 triangle; normals computed" in capsys.readouterr().err
    assert run_cli("check", str(tri)) == 0
    assert f"{tri}: ok: 3 vertices, 1 triangle; " in capsys.readouterr().out


def test_convert_split_and_no_fit(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    big = write_big_obj(tmp_path / "big.obj", 70_000)
    assert run_cli("convert", str(big), "-o", str(tmp_path / "big.h")) == 2
    assert "--split" in capsys.readouterr().err
    assert not (tmp_path / "big.h").exists()
    assert run_cli("-q", "convert", str(big), "--split", "-o", str(tmp_path / "big.h")) == 0
    assert "#define BIG_MESH_COUNT 3u" in (tmp_path / "big.h").read_text()
    assert run_cli("convert", str(DATA / "tetra.obj"), "--no-fit", "-o", str(tmp_path / "t.h")) == 0
    assert "{ 65536, 0, 0 }" in (tmp_path / "t.h").read_text()


BAD: Dict[str, Callable[[Path], object]] = {
    "nan.obj": lambda p: p.write_text("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"),
    "oor.obj": lambda p: p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"),
    "empty.stl": lambda p: p.write_bytes(b""),
    "cut.stl": lambda p: p.write_bytes(stl_bytes([((0, 0, 0), (1, 0, 0), (0, 1, 0))] * 3)[:-20]),
    "big.obj": lambda p: write_big_obj(p, 100_000),
}
MESSAGES = {"nan.obj": "non-finite", "oor.obj": "refers to vertex 9", "empty.stl": "empty",
            "cut.stl": "truncated", "big.obj": "100000 vertices"}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_mesh_convert(tmp_path: Path, capsys: pytest.CaptureFixture, name: str) -> None:
    p = tmp_path / name
    BAD[name](p)
    out = tmp_path / "out.h"
    assert run_cli("convert", str(p), "-o", str(out)) == 2
    err = capsys.readouterr().err
    assert f"fixel: error: {p}" in err and MESSAGES[name] in err
    assert not out.exists()  # nothing written half-way


def test_uf2_command(tmp_path: Path) -> None:
    img = random.Random(2).randbytes(3000)
    (tmp_path / "fw.bin").write_bytes(img)
    out = tmp_path / "fw.uf2"
    assert run_cli("uf2", str(tmp_path / "fw.bin"), "--family", "rp2040", "-o", str(out)) == 0
    data = out.read_bytes()
    assert len(data) == 12 * 512
    dec = uf2.decode(data, 0xE48BFF56)
    assert dec.base == 0x10000000 and dec.flat()[:3000] == img
    assert run_cli("uf2", str(tmp_path / "fw.bin"), "--family", "nrf52840", "--base", "0x27000",
                   "-o", str(out)) == 0
    assert uf2.decode(out.read_bytes(), 0xADA52840).base == 0x27000
    assert run_cli("uf2", str(tmp_path / "fw.bin"), "--family", "z80", "-o", str(out)) == 2
    assert run_cli("uf2", str(tmp_path / "missing.bin"), "-o", str(out)) == 2


def test_uf2_info(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    data = uf2.encode(bytes(600), 0x2000, uf2.FAMILIES["samd21"])
    (tmp_path / "a.uf2").write_bytes(data + data[:512])
    assert run_cli("uf2", "--info", "--family", "samd21", str(tmp_path / "a.uf2")) == 0
    out = capsys.readouterr().out
    assert "0x00002000..0x00002300" in out and "1 repeated" in out


def test_uf2_info_counts_missing_blocks(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    block = bytearray(uf2.encode(bytes(256), 0x2000, uf2.FAMILIES["samd21"]))
    block[24:28] = (0xFFFFFFFF).to_bytes(4, "little")  # "block 0 of 4294967295"
    (tmp_path / "a.uf2").write_bytes(bytes(block))
    assert run_cli("uf2", "--info", str(tmp_path / "a.uf2")) == 0
    assert "4294967294 missing" in capsys.readouterr().out


def test_uf2_info_without_family(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """--info without --family filtered by the conversion default, rp2040: a SAMD21 file was
    'no UF2 blocks for this family' (exit 2), and a mixed file hid the other families. Each
    family in the file is listed on its own, in the order of its id."""
    samd = uf2.encode(bytes(600), 0x2000, uf2.FAMILIES["samd21"])
    rp = uf2.encode(bytes(256), 0x10000000, uf2.FAMILIES["rp2040"])
    (tmp_path / "a.uf2").write_bytes(samd)
    assert run_cli("uf2", "--info", str(tmp_path / "a.uf2")) == 0
    assert "0x00002000..0x00002300  768 bytes" in capsys.readouterr().out
    (tmp_path / "b.uf2").write_bytes(samd + rp)
    assert run_cli("uf2", "--info", str(tmp_path / "b.uf2")) == 0
    out = capsys.readouterr().out
    assert out == ("family 0x68ed2b88 (samd21)\n"
                   "  0x00002000..0x00002300  768 bytes\n"
                   "  3 blocks, 0 repeated, 1 of other families, 0 invalid, 0 missing\n"
                   "family 0xe48bff56 (rp2040)\n"
                   "  0x10000000..0x10000100  256 bytes\n"
                   "  1 blocks, 0 repeated, 3 of other families, 0 invalid, 0 missing\n")
    assert run_cli("uf2", "--info", "--family", "rp2040", str(tmp_path / "b.uf2")) == 0
    out = capsys.readouterr().out
    assert "0x00002000" not in out and "3 of other families" in out


def test_uf2_info_lists_families_at_one_address_each(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture) -> None:
    """Without --family every family was merged into one listing, so a file with images for
    two families at the same address failed: 'UF2 blocks disagree about the data at
    0x00002000' (exit 2). Each family is an image of its own and is now listed as one."""
    samd21 = uf2.encode(bytes(300), 0x2000, uf2.FAMILIES["samd21"])
    samd51 = uf2.encode(bytes([1]) * 512, 0x2000, uf2.FAMILIES["samd51"])
    (tmp_path / "a.uf2").write_bytes(samd21 + samd51)
    assert run_cli("uf2", "--info", str(tmp_path / "a.uf2")) == 0
    out = capsys.readouterr().out
    assert out == ("family 0x55114460 (samd51)\n"
                   "  0x00002000..0x00002200  512 bytes\n"
                   "  2 blocks, 0 repeated, 2 of other families, 0 invalid, 0 missing\n"
                   "family 0x68ed2b88 (samd21)\n"
                   "  0x00002000..0x00002200  512 bytes\n"
                   "  2 blocks, 0 repeated, 2 of other families, 0 invalid, 0 missing\n")


@pytest.mark.parametrize("size", [1024, 1000, 0])
def test_uf2_info_on_a_file_that_is_not_uf2(size: int, tmp_path: Path,
                                           capsys: pytest.CaptureFixture) -> None:
    """--info on a raw image said 'no valid UF2 blocks found' (or that its size was not a whole
    number of blocks), naming neither the file nor that it is not UF2 at all."""
    src = tmp_path / "fw.bin"
    src.write_bytes((bytes(range(256)) * 4)[:size])
    assert run_cli("uf2", "--info", str(src)) == 2
    assert f"fixel: error: {src}: not a UF2 file" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["convert", "uf2"])
def test_write_error_names_the_file(command: str, tmp_path: Path,
                                    capsys: pytest.CaptureFixture) -> None:
    """-o /dev/full said only '[Errno 28] No space left on device' (exit 4), not which file."""
    if command == "convert":
        src, out = str(DATA / "tetra.obj"), tmp_path / "full.h"
        out.symlink_to("/dev/full")  # convert wants a *.h name
    else:
        (tmp_path / "fw.bin").write_bytes(bytes(range(256)) * 3)
        src, out = str(tmp_path / "fw.bin"), Path("/dev/full")
    assert run_cli("-q", command, src, "-o", str(out)) == 4
    assert f"fixel: error: cannot write {out}: No space left on device" in capsys.readouterr().err


def test_uf2_deploy_write_error_names_the_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "INFO_UF2.TXT").write_text("UF2 Bootloader v1.0\n")
    (tmp_path / "fixel.uf2").symlink_to("/dev/full")
    data = uf2.encode(bytes(256), 0x10000000, uf2.FAMILIES["rp2040"])
    with pytest.raises(OSError, match=f"cannot write {tmp_path / 'fixel.uf2'}: No space left"):
        uf2.deploy(data, str(tmp_path))


def _uf2_volume(root: Path) -> Path:
    vol = root / "RPI-RP2"
    vol.mkdir()
    (vol / "INFO_UF2.TXT").write_text("UF2 Bootloader v3.0\nModel: Raspberry Pi RP2\n")
    return vol


def test_uf2_deploy_board_resetting_at_the_flush_is_a_success(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The board resets once it has the last block, and the drive goes with it: fsync got
    EIO and deploy reported an I/O error (exit 4) for a copy that worked."""
    import errno
    import os
    import shutil

    vol = _uf2_volume(tmp_path)
    data = uf2.encode(bytes(range(256)) * 4, 0x10000000, uf2.FAMILIES["rp2040"])
    written: List[int] = []

    def reset_at_fsync(fd: int) -> None:
        written.append(os.fstat(fd).st_size)
        shutil.rmtree(vol)  # unmounted as the board resets
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(os, "fsync", reset_at_fsync)
    monkeypatch.setattr(uf2, "SETTLE_SECONDS", 0.5, raising=False)
    assert uf2.deploy(data, str(vol)) == str(vol / "fixel.uf2")
    assert written == [len(data)]


def test_uf2_deploy_flush_error_with_the_volume_still_there_fails(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The same error while the drive stays mounted is a real failure, naming the file."""
    import errno
    import os

    vol = _uf2_volume(tmp_path)
    data = uf2.encode(bytes(256), 0x10000000, uf2.FAMILIES["rp2040"])

    def fails(fd: int) -> None:
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(os, "fsync", fails)
    monkeypatch.setattr(uf2, "SETTLE_SECONDS", 0.2, raising=False)
    with pytest.raises(OSError, match=f"cannot write {vol / 'fixel.uf2'}: Input/output error"):
        uf2.deploy(data, str(vol))


@pytest.fixture
def dfu_device(monkeypatch: pytest.MonkeyPatch) -> DfuModel:
    import fixel.usbutil

    model = DfuModel(transfer_size=128, poll_ms=2)
    monkeypatch.setattr(fixel.usbutil, "default_backend", lambda: FakeBackend([model]))
    return model


def test_flash_dfu_command(tmp_path: Path, dfu_device: DfuModel) -> None:
    img = random.Random(3).randbytes(1000)
    (tmp_path / "fw.bin").write_bytes(img)
    assert run_cli("flash", "--dfu", "0483:df11", str(tmp_path / "fw.bin")) == 0
    assert bytes(dfu_device.memory) == img


def test_flash_dfu_failures(tmp_path: Path, dfu_device: DfuModel, capsys: pytest.CaptureFixture) -> None:
    (tmp_path / "fw.bin").write_bytes(bytes(500))
    assert run_cli("flash", "--dfu", "1234:5678", str(tmp_path / "fw.bin")) == 3
    assert "no USB device 1234:5678" in capsys.readouterr().err
    dfu_device.fail_block = 1
    assert run_cli("flash", "--dfu", "0483:df11", str(tmp_path / "fw.bin")) == 4
    assert "errWRITE" in capsys.readouterr().err
    dfu_device.fail_block, dfu_device.corrupt_upload = None, True
    assert run_cli("flash", "--dfu", "0483:df11", str(tmp_path / "fw.bin")) == 5
    assert "read back differs" in capsys.readouterr().err
    assert run_cli("flash", "--dfu", "0483", str(tmp_path / "fw.bin")) == 2


def test_ports_command(capsys: pytest.CaptureFixture) -> None:
    assert run_cli("ports", "--all") == 0


def test_flash_dfu_detaches_a_running_device(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import fixel.usbutil

    model = DfuModel(transfer_size=128, poll_ms=1, runtime=True)
    monkeypatch.setattr(fixel.usbutil, "default_backend", lambda: FakeBackend([model]))
    img = random.Random(8).randbytes(700)
    (tmp_path / "fw.bin").write_bytes(img)
    assert run_cli("-q", "flash", "--dfu", "0483:df11", "--dfu-pid", "df11", str(tmp_path / "fw.bin")) == 0
    assert "DETACH" in model.log and bytes(model.memory) == img


def test_check_command(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert run_cli("check", str(DATA / "scene_basic.json")) == 0
    assert "ok: 2 meshes (7 vertices, 5 triangles), 2 objects, 1 lights" in capsys.readouterr().out
    assert run_cli("check", str(DATA / "tetra.obj")) == 0
    assert "ok: 4 vertices, 4 triangles" in capsys.readouterr().out
    bad = tmp_path / "s.json"
    bad.write_text('{"meshes": {"m": {"file": "nope.obj"}}, "objects": []}')
    assert run_cli("check", str(bad)) == 2
    assert "meshes.m: mesh file nope.obj" in capsys.readouterr().err


def test_output_path_checked_before_the_work(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """convert and uf2 found an -o in a missing directory, and every command an -o naming a
    directory, only when writing: an OSError after the work, exit 4 (an I/O error on the link)
    instead of the usage error render gives for a missing directory."""
    (tmp_path / "fw.bin").write_bytes(bytes(1000))
    (tmp_path / "dir.h").mkdir()
    (tmp_path / "dir.png").mkdir()
    cases = [
        (["convert", str(DATA / "tetra.obj"), "-o", str(tmp_path / "no" / "m.h")], "does not exist"),
        (["convert", str(DATA / "tetra.obj"), "-o", str(tmp_path / "dir.h")], "is a directory"),
        (["uf2", str(tmp_path / "fw.bin"), "-o", str(tmp_path / "no" / "fw.uf2")], "does not exist"),
        (["uf2", str(tmp_path / "fw.bin"), "-o", str(tmp_path)], "is a directory"),
        # no device is opened: the usage error comes first
        (["capture", "-o", str(tmp_path / "dir.png"), "--port", "socket://127.0.0.1:9"],
         "is a directory"),
        (["capture", "-o", str(tmp_path / "x.png") + "/", "--port", "socket://127.0.0.1:9"],
         "is a directory"),
    ]
    for argv, message in cases:
        assert run_cli("-q", *argv) == 2, argv
        assert message in capsys.readouterr().err, argv
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dir.h", "dir.png", "fw.bin"]


def test_timeout_help_says_what_it_bounds(capsys: pytest.CaptureFixture) -> None:
    """--timeout was described as 'seconds to wait for each answer', but it bounds only the
    HELLO exchange of the connection (fixel.cli.device.connect: connect_timeout, at least 0.5);
    later answers are waited for by the link's retransmissions."""
    assert run_cli("info", "--help") == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "each answer" not in out
    assert "to answer HELLO when connecting (default 2, at least 0.5)" in out


def test_check_anim_takes_a_rig(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """`fixel check --anim` validates a rig as `stream --anim` does."""
    import json

    rig: Dict[str, Any] = {"mesh": {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "indices": [[0, 1, 2]]},
           "bones": [{"parent": -1, "bind_translate": [0, 0, 0], "translate": [0, 0, 0]}],
           "skin": {"joints": [[0, 0, 0, 0]] * 3, "weights": [[1, 0, 0, 0]] * 3},
           "animation": {"tracks": [{"bone": 0, "keys": [{"time": 0, "rotate": [0, 0, 1, 0]},
                                                         {"time": 1, "rotate": [0, 0, 1, 30]}]}]}}
    f = tmp_path / "arm.json"
    f.write_text(json.dumps(rig))
    assert run_cli("check", "--anim", str(f)) == 0
    assert "ok: 3 vertices, 1 bone, 1 s of animation" in capsys.readouterr().out
    rig["skin"]["weights"][1] = [0.5, 0, 0, 0]
    f.write_text(json.dumps(rig))
    assert run_cli("check", "--anim", str(f)) == 2
    assert "vertex 1: skin weights sum to 0.5" in capsys.readouterr().err


def test_check_anim_says_a_still_pose_is_one(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """A rig whose keys are all at time 0 (or without tracks) was summarized as "0 s of
    animation"."""
    import json

    from animrig import arm_json

    rig = arm_json(3)
    rig["animation"] = {"tracks": []}
    f = tmp_path / "still.json"
    f.write_text(json.dumps(rig))
    assert run_cli("check", "--anim", str(f)) == 0
    out = capsys.readouterr().out
    assert out.rstrip().endswith("ok: 26 vertices, 3 bones, a still pose")
    assert "0 s of animation" not in out

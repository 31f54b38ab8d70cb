"""Outputs written whole or not at all (fixel.outfile): fixel convert's header and fixel uf2's
file replace an older one only once they are complete."""
from __future__ import annotations

import errno
import os
from pathlib import Path
from typing import List

import pytest

from fixel import outfile
from fixel.cli import main

DATA = Path(__file__).parent / "data"


def _full_disk(monkeypatch: pytest.MonkeyPatch) -> None:
    def fsync(fd: int) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", fsync)  # the os module fixel.outfile calls


def test_replace_with(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "a.bin"
    outfile.replace_with(out, b"new")
    assert out.read_bytes() == b"new"
    real = tmp_path / "real.bin"
    real.write_bytes(b"old")
    (tmp_path / "link.bin").symlink_to(real)
    outfile.replace_with(tmp_path / "link.bin", b"through")
    assert real.read_bytes() == b"through" and os.path.islink(tmp_path / "link.bin")
    _full_disk(monkeypatch)
    with pytest.raises(OSError, match="No space"):
        outfile.replace_with(out, b"lost")
    assert out.read_bytes() == b"new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.bin", "link.bin", "real.bin"]


@pytest.mark.parametrize("command", ["convert", "uf2"])
def test_failed_write_keeps_the_old_output(command: str, tmp_path: Path,
                                           monkeypatch: pytest.MonkeyPatch,
                                           capsys: pytest.CaptureFixture) -> None:
    """fixel convert (header.write) and fixel uf2 (uf2.convert_file) wrote over -o in place:
    a write failing part way left it cut short and the older file lost."""
    if command == "convert":
        src, out = str(DATA / "tetra.obj"), tmp_path / "tetra.h"
    else:
        (tmp_path / "fw.bin").write_bytes(bytes(range(256)) * 3)
        src, out = str(tmp_path / "fw.bin"), tmp_path / "fw.uf2"
    out.write_bytes(b"an older file")
    _full_disk(monkeypatch)
    assert main(["-q", command, src, "-o", str(out)]) == 4
    assert "No space left on device" in capsys.readouterr().err
    assert out.read_bytes() == b"an older file"
    assert sorted(p.name for p in tmp_path.iterdir() if p.suffix != ".bin") == [out.name]
    monkeypatch.undo()
    assert main(["-q", command, src, "-o", str(out)]) == 0
    assert out.read_bytes() != b"an older file"


def test_device_files_are_written_in_place(tmp_path: Path) -> None:
    """A target that is not a regular file (a FIFO here; /dev/null or /dev/stdout alike) was
    replaced by a rename: the temporary file, made beside it, took the node's place (in /dev,
    as root, the device node itself), and no reader of the FIFO saw the bytes."""
    fifo = tmp_path / "out.fifo"
    os.mkfifo(fifo)
    got: List[bytes] = []
    import threading

    def reader() -> None:
        with open(fifo, "rb") as fh:
            got.append(fh.read())

    t = threading.Thread(target=reader)
    t.start()
    outfile.replace_with(fifo, b"through the pipe")
    t.join(10)
    assert got == [b"through the pipe"]
    assert fifo.is_fifo() and sorted(p.name for p in tmp_path.iterdir()) == ["out.fifo"]
    outfile.replace_with(os.devnull, b"gone")
    assert Path(os.devnull).is_char_device()


def test_replacing_discard_keeps_the_target(tmp_path: Path) -> None:
    out = tmp_path / "rec.bin"
    out.write_bytes(b"older")
    r = outfile.Replacing(out)
    r.write(b"partial")
    r.discard()
    assert out.read_bytes() == b"older" and sorted(p.name for p in tmp_path.iterdir()) == ["rec.bin"]
    r = outfile.Replacing(out)
    r.write(b"whole")
    r.commit()
    assert out.read_bytes() == b"whole" and sorted(p.name for p in tmp_path.iterdir()) == ["rec.bin"]


def test_replaced_file_keeps_its_mode(tmp_path: Path) -> None:
    """The rename put a new file with the default mode (0666 less the umask) in place of the
    old one: a 0600 private file became world-readable, a 0755 script lost its x bits."""
    for mode in (0o600, 0o755, 0o640):
        out = tmp_path / f"f{mode:o}"
        out.write_bytes(b"old")
        os.chmod(out, mode)
        outfile.replace_with(out, b"new")
        assert out.read_bytes() == b"new" and (out.stat().st_mode & 0o7777) == mode
    os.chmod(out, 0o2755)  # set-id bits are not carried over
    outfile.replace_with(out, b"newer")
    assert (out.stat().st_mode & 0o7777) == 0o755


def test_dangling_symlink_is_written_through(tmp_path: Path) -> None:
    """A symlink to a file not there yet: its target is created and the link kept, as
    open(path, 'wb') would do, and as fixel-sim's outputs (sim/outfile.c) do."""
    link = tmp_path / "link.bin"
    link.symlink_to("sub/real.bin")
    (tmp_path / "sub").mkdir()
    outfile.replace_with(link, b"through")
    assert os.path.islink(link) and (tmp_path / "sub" / "real.bin").read_bytes() == b"through"
    assert sorted(p.name for p in (tmp_path / "sub").iterdir()) == ["real.bin"]
    loop = tmp_path / "loop.bin"
    loop.symlink_to("loop.bin")  # refused, as by open() and fixel-sim
    with pytest.raises(OSError, match=f"cannot write {loop}: Too many levels of symbolic links"):
        outfile.replace_with(loop, b"lost")
    assert os.path.islink(loop)


def test_cut_symlink_target_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A symlink target of 4096 bytes or more comes back from os.readlink cut at 4096 (CPython
    reads into a PATH_MAX buffer; Linux keeps no such target, other file systems may): refused
    as fixel-sim refuses it (tests/unit/test_sim_outfile.c), never written as the cut path.
    Here the cut path leads on through l2xy to abc.bin, which was written."""
    real_readlink = os.readlink
    long_target = "./" * 2046 + "l2xy" + "-not-this.bin"

    def readlink(p: "os.PathLike[str] | str") -> str:
        t = real_readlink(p)
        return long_target[:4096] if t == "marker" else t

    monkeypatch.setattr(os, "readlink", readlink)
    monkeypatch.chdir(tmp_path)
    Path("long.bin").symlink_to("marker")
    Path("l2xy").symlink_to(tmp_path / "abc.bin")
    with pytest.raises(OSError, match="cannot write long.bin: File name too long"):
        outfile.replace_with("long.bin", b"lost")
    assert not (tmp_path / "abc.bin").exists() and os.path.islink("long.bin")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["l2xy", "long.bin"]
    long_target = "./" * 1990 + "l2xy"  # long, but read whole: followed
    outfile.replace_with("long.bin", b"kept")
    assert (tmp_path / "abc.bin").read_bytes() == b"kept"


def test_cut_directory_symlink_target_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A directory symlink part way along the path with a target of 4096 bytes or more: only
    the links of the last name were checked, and Path.resolve() followed the cut target of
    sub/ to another directory (odir/), where the file was written. Refused as the kernel
    refuses such a link for open() and fixel-sim's outputs; a long target read whole, and a
    chain of directory links, are followed."""
    real_readlink = os.readlink
    long_target = "./" * 2046 + "odir" + "-not-this"

    def readlink(p: "os.PathLike[str] | str") -> str:
        t = real_readlink(p)
        return long_target[:4096] if t == "marker" else t

    monkeypatch.setattr(os, "readlink", readlink)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "odir").mkdir()
    Path("sub").symlink_to("marker")
    for path in ("sub/x.bin", str(tmp_path / "sub" / "x.bin"), "odir/../sub/x.bin"):
        with pytest.raises(OSError, match=f"cannot write {path}: File name too long"):
            outfile.replace_with(path, b"lost")
        assert sorted(p.name for p in (tmp_path / "odir").iterdir()) == []
    Path("hop").symlink_to("sub")  # reached through another directory link: refused too
    with pytest.raises(OSError, match="File name too long"):
        outfile.replace_with("hop/x.bin", b"lost")
    os.remove("sub")
    Path("sub").symlink_to("./" * 1990 + "odir")  # long, but read whole: followed
    (tmp_path / "d").mkdir()
    Path("d/up").symlink_to("../hop")
    outfile.replace_with("d/up/x.bin", b"kept")
    assert (tmp_path / "odir" / "x.bin").read_bytes() == b"kept"
    assert sorted(p.name for p in (tmp_path / "odir").iterdir()) == ["x.bin"]


@pytest.mark.parametrize("name", ["/dev/stdout", "/dev/fd/1", "/proc/self/fd/1"])
def test_descriptor_path_to_a_file_is_written_in_place(name: str, tmp_path: Path) -> None:
    """`fixel render ... --record /dev/stdout >> log`: /dev/stdout led to the regular file log,
    so a new file was renamed over it and the log's earlier lines were lost. A path to an open
    descriptor is now written through the descriptor: the bytes are appended."""
    import subprocess
    import sys

    log = tmp_path / "log"
    log.write_bytes(b"earlier\n")
    code = f"from fixel import outfile; outfile.replace_with({name!r}, b'recorded\\n')"
    with open(log, "ab") as out:
        subprocess.run([sys.executable, "-c", code], stdout=out, check=True, timeout=60)
    assert log.read_bytes() == b"earlier\nrecorded\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["log"]

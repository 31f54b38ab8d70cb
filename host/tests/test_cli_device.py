"""Device commands against the simulator: render, info, capture, stats, stream, and limits."""
from __future__ import annotations

import json
import struct
import time
from pathlib import Path
from typing import Callable, Dict, Iterator, List

import numpy as np
import pytest

from fixel import protocol as P
from fixel import scene as fs
from fixel import transport
from fixel.api import Device, read_ppm
from fixel.cli import main
from animrig import arm_json, write_json
from fakedevice import Answer, FakeDevice, hello_info
from meshgen import grid, write_obj
from simserver import SimServer

DATA = Path(__file__).parent / "data"
SCENE = DATA / "scene_basic.json"


@pytest.fixture
def sim() -> Iterator[SimServer]:
    with SimServer(["--width", "128", "--height", "64"]) as s:
        yield s


def _png(path: Path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB"))


def test_render_png_and_ppm_agree_with_the_library(tmp_path: Path, sim: SimServer) -> None:
    assert main(["-q", "render", str(SCENE), "-o", str(tmp_path / "a.png"), "--port", sim.url]) == 0
    assert main(["-q", "render", str(SCENE), "-o", str(tmp_path / "a.ppm"), "--port", sim.url]) == 0
    png, ppm = _png(tmp_path / "a.png"), read_ppm(str(tmp_path / "a.ppm"))
    assert png.shape == (64, 128, 3) and np.array_equal(png, ppm)
    # the same scene sent through the library gives the same frame
    sc = fs.load(SCENE)
    with Device.connect(sim.url) as dev:
        fs.send(sc, dev)
        dev.draw()
        lib = dev.capture()
    assert np.array_equal(lib, png)
    # not a blank frame: the clear colour (0x102030 in RGB565) in the corner, geometry inside
    corner: np.ndarray = png[0, 0].astype(int)
    assert abs(corner[0] - 0x10) <= 8 and abs(corner[1] - 0x20) <= 4 and abs(corner[2] - 0x30) <= 8
    assert (np.abs(png.astype(int) - corner).sum(axis=2) > 30).sum() > 100


def test_render_sim_flag(tmp_path: Path) -> None:
    from fixel.transport.sim import sim_binary
    from conftest import require

    require(sim_binary().exists(), "simulator not built")
    assert main(["-q", "render", str(SCENE), "--sim", "-o", str(tmp_path / "s.png")]) == 0
    assert _png(tmp_path / "s.png").shape == (64, 128, 3)  # display size taken from the scene


def test_capture_and_stats_after_render(tmp_path: Path, sim: SimServer,
                                        capsys: pytest.CaptureFixture) -> None:
    assert main(["-q", "render", str(SCENE), "-o", str(tmp_path / "r.png"), "--port", sim.url]) == 0
    assert main(["-q", "capture", "-o", str(tmp_path / "c.png"), "--port", sim.url]) == 0
    assert np.array_equal(_png(tmp_path / "c.png"), _png(tmp_path / "r.png"))
    assert main(["-q", "capture", "--rect", "10,5,20,7", "-o", str(tmp_path / "part.ppm"),
                 "--port", sim.url]) == 0
    assert np.array_equal(read_ppm(str(tmp_path / "part.ppm")), _png(tmp_path / "r.png")[5:12, 10:30])
    assert main(["-q", "capture", "--rect", "100,0,50,5", "-o", str(tmp_path / "x.png"),
                 "--port", sim.url]) == 2
    capsys.readouterr()
    assert main(["stats", "--json", "--port", sim.url]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert stats["frames"] >= 1 and stats["tris_in"] >= 5 and stats["clock_hz"] > 0
    assert main(["stats", "--port", sim.url]) == 0
    out = capsys.readouterr().out
    assert "t_raster" in out and "ms" in out


def test_info(sim: SimServer, capsys: pytest.CaptureFixture) -> None:
    assert main(["info", "--port", sim.url]) == 0
    assert "display      128x64 RGB565_LE" in capsys.readouterr().out
    assert main(["info", "--json", "--port", sim.url]) == 0
    info = json.loads(capsys.readouterr().out)
    assert (info["width"], info["height"]) == (128, 64)


def test_port_from_environment(sim: SimServer, monkeypatch: pytest.MonkeyPatch,
                               capsys: pytest.CaptureFixture) -> None:
    monkeypatch.setenv("FIXEL_PORT", sim.url)
    assert main(["info"]) == 0
    assert "128x64" in capsys.readouterr().out


def test_stream_spin(sim: SimServer, capsys: pytest.CaptureFixture) -> None:
    assert main(["stream", str(DATA / "tetra.obj"), "--spin", "--frames", "40", "--rate", "200",
                 "--port", sim.url]) == 0
    err = capsys.readouterr().err
    assert "fps" in err and "matrices/s" in err and "KiB/s" in err
    assert "streamed 40 frames, 40 matrices" in err
    assert main(["stats", "--json", "--port", sim.url]) == 0
    assert json.loads(capsys.readouterr().out)["frames"] == 40


def test_scene_too_large_for_device(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    with SimServer(["--mesh-bytes", "100"]) as small:
        with Device.connect(small.url) as dev:
            free = dev.info.mesh_free
        assert main(["render", str(SCENE), "-o", str(tmp_path / "o.png"), "--port", small.url]) == 2
        assert "too large for this device" in capsys.readouterr().err
        with Device.connect(small.url) as dev:
            stats = dev.stats()
            # nothing of the scene reached it: no mesh stored, nothing drawn, no error sent
            assert dev.info.mesh_free == free
            assert stats["frames"] == 0 and stats["errors_sent"] == 0


def test_device_gone_exit_3(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    with SimServer() as s:
        url = s.url
    assert main(["info", "--port", url, "--timeout", "0.5"]) == 3  # nothing listens any more
    assert "cannot open" in capsys.readouterr().err


def test_progress_bar_on_upload(tmp_path: Path, sim: SimServer, monkeypatch: pytest.MonkeyPatch,
                                capsys: pytest.CaptureFixture) -> None:
    monkeypatch.setenv("FIXEL_PROGRESS", "1")  # show it although stderr is not a terminal
    assert main(["render", str(SCENE), "-o", str(tmp_path / "p.png"), "--port", sim.url]) == 0
    err = capsys.readouterr().err
    total = sum(fs.blob_sizes(fs.load(SCENE)))
    assert "meshes: 100%" in err and f"/{total}" in err.replace(".00", "")


def test_recorded_stream_plays_back_to_the_same_frame(tmp_path: Path, sim: SimServer) -> None:
    """The scene sent to a board and the scene as a file are the same bytes: `fixel-sim play`
    of what `render --record` wrote gives the frame the board returned."""
    import subprocess

    from fixel.transport.sim import sim_binary

    rec = tmp_path / "scene.fxs"
    assert main(["-q", "render", str(SCENE), "--record", str(rec), "-o", str(tmp_path / "live.ppm"),
                 "--port", sim.url]) == 0
    assert rec.stat().st_size > 500
    subprocess.run([str(sim_binary()), "play", str(rec), "-o", str(tmp_path / "play.ppm"),
                    "--width", "128", "--height", "64"], check=True, timeout=60,
                   capture_output=True)
    assert np.array_equal(read_ppm(str(tmp_path / "live.ppm")), read_ppm(str(tmp_path / "play.ppm")))


def test_record_to_stdout_pipes_into_play(tmp_path: Path, sim: SimServer) -> None:
    """`fixel render ... --record - | fixel-sim play -`: --record - wrote a file named "-" in
    the current directory, and play, reading an empty standard input, drew a blank frame.
    "-" is now standard output, and the frame played is the frame captured."""
    import subprocess
    import sys

    from fixel.transport.sim import sim_binary

    render = subprocess.Popen([sys.executable, "-m", "fixel", "render", str(SCENE), "--record", "-",
                               "-o", str(tmp_path / "live.ppm"), "--port", sim.url],
                              cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert render.stdout is not None
    play = subprocess.run([str(sim_binary()), "play", "-", "-o", str(tmp_path / "play.ppm"),
                           "--width", "128", "--height", "64"], stdin=render.stdout,
                          timeout=60, capture_output=True, text=True)
    render.stdout.close()
    _, err = render.communicate(timeout=60)
    assert render.returncode == 0, err
    assert play.returncode == 0 and "failed" not in play.stderr, play.stderr
    assert b"wrote" in err  # render's notes stay on stderr, out of the stream
    assert sorted(p.name for p in tmp_path.iterdir()) == ["live.ppm", "play.ppm"]
    assert np.array_equal(read_ppm(str(tmp_path / "live.ppm")), read_ppm(str(tmp_path / "play.ppm")))


def test_record_to_a_terminal_refused(tmp_path: Path, sim: SimServer) -> None:
    """`--record -` with standard output a terminal wrote the binary frames to the screen.
    It is a usage error (exit 2), said on stderr before the device is opened: nothing
    reaches the terminal and no image is written."""
    import os
    import pty
    import select
    import subprocess
    import sys

    master, slave = pty.openpty()
    try:
        try:
            render = subprocess.run([sys.executable, "-m", "fixel", "render", str(SCENE), "--record",
                                     "-", "-o", str(tmp_path / "live.ppm"), "--port", sim.url],
                                    cwd=tmp_path, stdout=slave, stderr=subprocess.PIPE, text=True,
                                    timeout=60)
        finally:
            os.close(slave)
        shown = b""
        while select.select([master], [], [], 0.2)[0]:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # EIO: the terminal's other side is closed and nothing is left
                break
            if not chunk:
                break
            shown += chunk
    finally:
        os.close(master)
    assert render.returncode == 2, render.stderr
    assert "--record -: standard output is a terminal" in render.stderr
    assert shown == b""
    assert list(tmp_path.iterdir()) == []


def test_recording_across_a_device_reset_plays_back_to_the_same_frame(tmp_path: Path) -> None:
    """The simulator resets after 8 frames, in the middle of the scene: the host sends it
    again in the new session, numbered from 0. `fixel-sim play` took those requests for
    duplicates of the session before and rendered another frame ("3 request(s) of the stream
    failed"); it now replays the reset as the device had it."""
    import subprocess

    from fixel.transport.sim import sim_binary

    rec = tmp_path / "scene.fxs"
    assert main(["-q", "render", str(SCENE), "--record", str(rec), "-o", str(tmp_path / "live.ppm"),
                 "--port", "sim://?width=128&height=64&reset-after=8"]) == 0
    run = subprocess.run([str(sim_binary()), "play", str(rec), "-o", str(tmp_path / "play.ppm"),
                          "--width", "128", "--height", "64"], check=True, timeout=60,
                         capture_output=True, text=True)
    assert "failed" not in run.stderr
    assert np.array_equal(read_ppm(str(tmp_path / "live.ppm")), read_ppm(str(tmp_path / "play.ppm")))


@pytest.mark.parametrize("opts", [["--speed", "nan", "--spin"], ["--speed", "inf", "--spin"],
                                  ["--anim-speed", "nan"], ["--rate", "nan"],
                                  ["--seconds", "nan"]])
def test_stream_refuses_nan(opts: List[str], capsys: pytest.CaptureFixture) -> None:
    """float() takes 'nan': --speed nan made every model matrix NaN (ValueError, exit 4),
    --rate nan streamed unthrottled and --seconds nan never stopped."""
    code = main(["stream", str(DATA / "tetra.obj"), *opts, "--frames", "1",
                 "--port", "socket://127.0.0.1:9"])
    assert code == 2
    assert f"argument {opts[0]}: {opts[1]}: give a finite number" in capsys.readouterr().err


@pytest.mark.parametrize("opts", [["--frames", "-3"], ["--seconds", "-1"]])
def test_stream_refuses_negative_limits(opts: List[str], capsys: pytest.CaptureFixture) -> None:
    """--frames -3 and --seconds -1 streamed nothing and reported success ('streamed 0
    frames', exit 0)."""
    code = main(["stream", str(DATA / "tetra.obj"), *opts, "--port", "socket://127.0.0.1:9"])
    assert code == 2
    assert f"argument {opts[0]}: {opts[1]}: must be >= 0" in capsys.readouterr().err


def test_failed_render_keeps_the_old_recording(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """--record FILE was opened (truncated) before the device: a render that failed, here
    because the scene does not fit the device, left FILE holding only the HELLO."""
    rec = tmp_path / "scene.fxs"
    rec.write_bytes(b"an older recording")
    with SimServer(["--mesh-bytes", "100"]) as small:
        assert main(["render", str(SCENE), "-o", str(tmp_path / "o.png"), "--record", str(rec),
                     "--port", small.url]) == 2
    assert "too large for this device" in capsys.readouterr().err
    assert rec.read_bytes() == b"an older recording"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.fxs"]  # no temporary left


@pytest.mark.parametrize("suffix", [".ppm", ".png"])
def test_failed_image_write_keeps_the_old_image(tmp_path: Path, sim: SimServer, suffix: str,
                                                monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture) -> None:
    """capture and render wrote the image over OUTPUT in place: a write that failed part way
    (here a full disk once the bytes are written) left OUTPUT truncated and the older image
    lost."""
    import errno
    import os

    def full_disk(fd: int) -> None:  # the bytes written, then not flushed to the disk
        raise OSError(errno.ENOSPC, "No space left on device")

    out = tmp_path / f"frame{suffix}"
    out.write_bytes(b"an older image")
    monkeypatch.setattr(os, "fsync", full_disk)  # the os module fixel.outfile calls
    assert main(["-q", "capture", "-o", str(out), "--port", sim.url]) == 4
    assert "No space left on device" in capsys.readouterr().err
    assert out.read_bytes() == b"an older image"
    assert sorted(p.name for p in tmp_path.iterdir()) == [out.name]


def test_write_errors_name_the_file(tmp_path: Path, sim: SimServer,
                                    capsys: pytest.CaptureFixture) -> None:
    """An image or recording that could not be written said only '[Errno 28] No space left
    on device' (exit 4), not which file."""
    full = tmp_path / "full.png"
    full.symlink_to("/dev/full")  # -o wants a .png or .ppm name
    assert main(["-q", "capture", "-o", str(full), "--port", sim.url]) == 4
    assert f"fixel: error: cannot write {full}: No space left on device" in capsys.readouterr().err
    assert main(["-q", "render", str(SCENE), "-o", str(full), "--port", sim.url]) == 4
    assert f"fixel: error: cannot write {full}: No space left on device" in capsys.readouterr().err
    assert main(["-q", "render", str(SCENE), "-o", str(tmp_path / "o.png"), "--record", "/dev/full",
                 "--port", sim.url]) == 4
    assert "fixel: error: cannot write /dev/full: No space left on device" in capsys.readouterr().err


@pytest.mark.parametrize("value, message", [("nan", "give a finite number"),
                                            ("inf", "give a finite number"),
                                            ("-1", "must be >= 0")])
def test_timeout_refuses_what_is_not_a_duration(value: str, message: str,
                                                capsys: pytest.CaptureFixture) -> None:
    """--timeout nan, inf or -1 became the 0.5 s floor (or waited forever) without a word."""
    code = main(["info", "--timeout", value, "--port", "socket://127.0.0.1:9"])
    assert code == 2
    assert f"argument --timeout: {value}: {message}" in capsys.readouterr().err


@pytest.mark.parametrize("reset_after", [8, 30])
def test_stream_upload_progress_after_a_device_reset_never_goes_back(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, reset_after: int) -> None:
    """The simulator resets once, after reset_after frames: in the middle of the mesh's
    writes. The upload starts over from offset 0, and stream's bar was updated by minus what
    had been sent (the bar went back). Now every update adds bytes not counted before, and
    they add up to the mesh's blob size."""
    from meshgen import write_obj
    from fixel.cli import progress as cli_progress
    from fixel.mesh import load, prepare

    n = 40
    verts = [(x / n - 0.5, y / n - 0.5, 0.0) for y in range(n) for x in range(n)]
    faces = [(y * n + x, y * n + x + 1, (y + 1) * n + x + 1)
             for y in range(n - 1) for x in range(n - 1)]
    mesh = write_obj(tmp_path / "grid.obj", verts, faces)
    updates: List[int] = []
    monkeypatch.setattr(cli_progress.Progress, "update", lambda self, k: updates.append(k))
    url = f"sim://?width=64&height=48&reset-after={reset_after}"
    assert main(["-q", "stream", str(mesh), "--frames", "2", "--port", url]) == 0
    assert all(k > 0 for k in updates), updates
    parts = prepare(load(str(mesh)))
    assert sum(updates) == sum(fs.blob_size(q) for q in parts)


@pytest.mark.parametrize("rate", ["0.2", "1e-300"])
@pytest.mark.parametrize("anim", [False, True])
def test_stream_slow_rate_stops_at_seconds(rate: str, anim: bool, tmp_path: Path, sim: SimServer,
                                           capsys: pytest.CaptureFixture) -> None:
    """The wait for the next frame ignored --seconds: --rate 0.2 --seconds 1 streamed for 5 s,
    and --rate 1e-300 failed with 'OverflowError: timestamp out of range' (exit 4)."""
    what = (["--anim", str(write_json(tmp_path / "arm.json", arm_json(3)))] if anim
            else [str(DATA / "tetra.obj")])
    t = time.monotonic()
    code = main(["-q", "stream", *what, "--rate", rate, "--seconds", "1", "--port", sim.url])
    took = time.monotonic() - t
    assert code == 0, capsys.readouterr().err
    assert took < 3.5


def test_stream_spin_at_the_largest_speed(sim: SimServer, capsys: pytest.CaptureFixture) -> None:
    """--speed 1.7e308 is finite, but the angle speed * t overflowed to inf after 1 s of the
    run and the rotation failed with 'ValueError: math domain error' (exit 4)."""
    code = main(["-q", "stream", str(DATA / "tetra.obj"), "--spin", "--speed", "1.7e308",
                 "--rate", "50", "--seconds", "1.4", "--port", sim.url])
    assert code == 0, capsys.readouterr().err


def test_spin_angle_is_taken_modulo_360() -> None:
    from fixel.cli.device import spin_angle

    assert spin_angle(90.0, 1.5) == 135.0
    assert spin_angle(-90.0, 1.0) == 270.0
    assert 0.0 <= spin_angle(1.7e308, 1e6) < 360.0


@pytest.fixture
def fake_board(monkeypatch: pytest.MonkeyPatch) -> Callable[[Dict[int, Answer]], None]:
    """fake://: `--port fake://` opens a FakeDevice with the answers given."""
    def use(answers: Dict[int, Answer]) -> None:
        monkeypatch.setitem(transport._REGISTRY, "fake", lambda url: FakeDevice(answers=answers))
    return use


def test_stats_of_a_device_with_no_counters(fake_board: Callable[[Dict[int, Answer]], None],
                                            capsys: pytest.CaptureFixture) -> None:
    """A STATS reply of 0 counters failed as 'ValueError: max() arg is an empty sequence'
    (exit 4)."""
    fake_board({P.STATS: struct.pack("<HH", 0, 0)})
    assert main(["stats", "--port", "fake://"]) == 0
    out = capsys.readouterr()
    assert out.out == "" and "the device reports no counters" in out.err
    assert main(["stats", "--json", "--port", "fake://"]) == 0
    assert json.loads(capsys.readouterr().out) == {"clock_hz": 0, "bits": {}}


def test_pick_on_a_device_without_pick(fake_board: Callable[[Dict[int, Answer]], None],
                                       capsys: pytest.CaptureFixture) -> None:
    """Firmware without PICK answers it E_TYPE: that was 'device rejected 0x54 (seq 1):
    unknown type' (exit 4, an I/O error); it is a usage error, as fault without the record."""
    fake_board({0x54: lambda f: (P.ERROR, P.ErrorReply(P.E_TYPE, f.type, "unknown type").pack())})
    assert main(["pick", "1", "1", "--port", "fake://"]) == 2
    assert "this device does not know PICK" in capsys.readouterr().err


def test_pick_other_refusals_stay_device_errors(fake_board: Callable[[Dict[int, Answer]], None],
                                                capsys: pytest.CaptureFixture) -> None:
    fake_board({0x54: lambda f: (P.ERROR, P.ErrorReply(P.E_LENGTH, f.type, "bad length").pack())})
    assert main(["pick", "1", "1", "--port", "fake://"]) == 4
    assert "bad length" in capsys.readouterr().err


@pytest.mark.parametrize("anim", [False, True])
def test_stream_too_large_leaves_the_scene_alone(anim: bool, tmp_path: Path,
                                                 capsys: pytest.CaptureFixture) -> None:
    """A mesh (or a rig's mesh) over the device's mesh memory was refused only after the
    RESET: the scene the device showed was cleared by a stream that then sent nothing."""
    big = (["--anim", str(write_json(tmp_path / "arm.json", arm_json(3)))] if anim
           else [str(write_obj(tmp_path / "g.obj", *grid(12)))])
    with SimServer(["--width", "64", "--height", "32", "--mesh-bytes", "600"]) as s:
        assert main(["-q", "render", str(SCENE), "-o", str(tmp_path / "before.ppm"),
                     "--port", s.url]) == 0
        assert main(["-q", "stream", *big, "--frames", "1", "--port", s.url]) == 2
        assert "mesh memory" in capsys.readouterr().err
        assert main(["-q", "capture", "-o", str(tmp_path / "after.ppm"), "--port", s.url]) == 0
    assert np.array_equal(read_ppm(str(tmp_path / "after.ppm")), read_ppm(str(tmp_path / "before.ppm")))


def test_stats_times_past_2_32_ticks(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """A clock of 2^28 ticks a read (--clock-step) passes 2^32 ticks of stage time in a few
    frames, as a 72 MHz board does in 60 s: `fixel stats` showed the totals modulo 2^32, and
    its ms columns with them; the device's high words now make them whole."""
    stages = ("t_transform", "t_setup", "t_raster", "t_flush")
    with SimServer(["--width", "128", "--height", "64", "--clock-step", str(1 << 28)]) as s:
        assert main(["-q", "render", str(SCENE), "-o", str(tmp_path / "r.png"), "--port", s.url]) == 0
        with Device.connect(s.url) as dev:
            prev = dev.stats()
            want = {k: prev[k] for k in stages}  # the render's frame: below 2^32 each
            for _ in range(24):
                dev.set_state(full_redraw=True)
                dev.draw()
                now = dev.stats()
                for k in stages:  # a frame's time is below 2^32: its low word's difference
                    want[k] += (now[k] - prev[k]) % (1 << 32)
                prev = now
        capsys.readouterr()
        assert main(["stats", "--json", "--port", s.url]) == 0
        got = json.loads(capsys.readouterr().out)
        assert all(want[k] >= 1 << 32 for k in stages), want
        assert {k: got[k] for k in stages} == want
        assert main(["stats", "--port", s.url]) == 0
        out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if ln.startswith("t_transform "))
    assert str(want["t_transform"]) in line and f"{want['t_transform'] / 1000:.3f} ms" in line
    assert "modulo" not in out


def test_stats_of_a_device_without_high_words(monkeypatch: pytest.MonkeyPatch,
                                              capsys: pytest.CaptureFixture) -> None:
    """A device of 26 counters sends its stage times as u32 totals: `fixel stats` says they are
    modulo 2^32 ticks (at 72 MHz, 59.652 s) instead of showing them as the whole time."""
    words = [0] * 26
    words[0], words[P.STAT_NAMES.index("t_raster")] = 2, 7200000
    monkeypatch.setitem(transport._REGISTRY, "fake", lambda url: FakeDevice(
        info=hello_info(clock_hz=72000000), answers={P.STATS: struct.pack("<HH26I", 26, 0, *words)}))
    assert main(["stats", "--port", "fake://"]) == 0
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if ln.startswith("t_raster "))
    assert "(100.000 ms, 50.000 ms/frame; modulo 2^32 ticks = 59.652 s)" in line


@pytest.mark.parametrize("panel_errors", [0, 3])
def test_info_shows_panel_errors_when_not_0(monkeypatch: pytest.MonkeyPatch,
                                            capsys: pytest.CaptureFixture, panel_errors: int) -> None:
    """STATS' panel_errors (flushes the panel's driver could not complete) was only in `fixel
    stats`, while `fixel info` showed a panel that failed at start (FAULT_RECORD)."""
    words = [0] * 27
    words[P.STAT_NAMES.index("panel_errors")] = panel_errors
    monkeypatch.setitem(transport._REGISTRY, "fake", lambda url: FakeDevice(
        answers={P.STATS: struct.pack("<HH27I", 27, 0, *words)}))
    assert main(["info", "--port", "fake://"]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("panel errors")]
    assert lines == ([f"panel errors {panel_errors} flushes the panel's driver could not complete "
                      f"(fixel stats: panel_errors)"] if panel_errors else [])
    assert main(["info", "--json", "--port", "fake://"]) == 0
    assert json.loads(capsys.readouterr().out).get("panel_errors") == (panel_errors or None)


def test_info_without_stats_still_answers(monkeypatch: pytest.MonkeyPatch,
                                          capsys: pytest.CaptureFixture) -> None:
    """A STATS that fails (here an ACK in its place) leaves panel errors out of `fixel info`."""
    monkeypatch.setitem(transport._REGISTRY, "fake", lambda url: FakeDevice())
    assert main(["info", "--port", "fake://"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("display      32x16") and "panel errors" not in out


@pytest.mark.parametrize("count", [26, 31])
def test_stats_json_says_which_counters_are_64_bit(monkeypatch: pytest.MonkeyPatch,
                                                   capsys: pytest.CaptureFixture, count: int) -> None:
    """--json gave the totals but not their widths (Stats.bits): a script could not tell a
    stage time that wraps at 2^32 from one with its high word. "bits" now says, and every
    other key but clock_hz is still a counter with a number."""
    words = list(range(1, count + 1))
    monkeypatch.setitem(transport._REGISTRY, "fake", lambda url: FakeDevice(
        answers={P.STATS: struct.pack(f"<HH{count}I", count, 0, *words)}))
    assert main(["stats", "--json", "--port", "fake://"]) == 0
    got = json.loads(capsys.readouterr().out)
    bits = got.pop("bits")
    counters = {k: v for k, v in got.items() if k != "clock_hz"}
    assert all(isinstance(v, int) for v in counters.values()) and set(bits) == set(counters)
    wide = {"t_transform", "t_setup", "t_raster", "t_flush"} if count == 31 else set()
    assert {k for k, b in bits.items() if b == 64} == wide
    assert all(b == 32 for k, b in bits.items() if k not in wide)
    if wide:
        i = P.STAT_NAMES.index("t_raster")
        assert counters["t_raster"] == words[i] | words[P.STAT_NAMES.index("t_raster_hi")] << 32


def test_second_host_is_refused_while_one_is_served(tmp_path: Path, sim: SimServer,
                                                    capsys: pytest.CaptureFixture) -> None:
    """fixel-sim serve --tcp serves one host at a time: a second one was left unanswered, and
    `fixel capture` failed after 2 s with "no HELLO answer: is a Fixel device on this port?".
    The simulator now closes it, the first host is served on, and a host after it is served."""
    with Device.connect(sim.url) as dev:
        capsys.readouterr()
        t0 = time.monotonic()
        assert main(["capture", "-o", str(tmp_path / "c.png"), "--port", sim.url]) != 0
        took = time.monotonic() - t0
        err = capsys.readouterr().err
        assert "no HELLO answer" not in err and took < 1.5, (took, err)
        assert dev.stats()["errors_sent"] == 0  # the first host's link goes on
    assert main(["-q", "capture", "-o", str(tmp_path / "c.png"), "--port", sim.url]) == 0

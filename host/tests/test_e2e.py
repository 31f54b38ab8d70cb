"""End to end: the real simulator (fixel-sim serve) over a pty and over TCP, driven through
fixel.api: upload, draw, capture. The captured frame must be bit-identical to `fixel-sim play`
of the byte stream the simulator recorded, so a scene sent to a board and a scene file are the
same bytes."""
from __future__ import annotations

import socket
import subprocess
from pathlib import Path
from typing import Iterator

import numpy as np
import pytest

from conftest import require
from fixel import matrix as Mx
from fixel import protocol as P
from fixel.api import Device, read_ppm
from fixel.transport.sim import SimProcess, sim_binary


def cube_blob() -> bytes:
    pos = [[P.q16(x), P.q16(y), P.q16(z)] for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    idx = [t for a, b, c, d in faces for t in ((a, b, c), (a, c, d))]
    cols = [0xFF0000, 0x00FF00, 0x0000FF, 0xFFFF00, 0xFF00FF, 0x00FFFF, 0xFFFFFF, 0x808080]
    return P.mesh_blob(pos, idx, cols)


def build_scene(dev: Device, angle: float = 30.0) -> None:
    dev.upload_mesh(0, cube_blob())
    dev.set_object(0, 0, shade=1, cull=1)
    dev.set_object(1, 0, color=0x40C040)
    dev.set_camera(Mx.look_at((3, 2, 5), (0, 0, 0), (0, 1, 0)), Mx.perspective(60, 160 / 120, 0.5, 20))
    dev.set_matrix(0, Mx.rotate(angle, (0, 1, 0)))
    dev.set_matrix(1, Mx.translate(1.5, -1, -2) @ Mx.scale(0.5, 0.5, 0.5))
    dev.set_state(clear_color=0x102030, ambient=0x202020)
    dev.draw()


@pytest.fixture
def sim_exe() -> Path:
    exe = sim_binary()
    require(exe.exists(), f"simulator not built: {exe}")
    return exe


@pytest.fixture
def pty_sim(sim_exe: Path, tmp_path: Path) -> Iterator[SimProcess]:
    sim = SimProcess({"width": "160", "height": "120", "record": str(tmp_path / "stream.fxs")})
    yield sim
    sim.stop()


def play(sim_exe: Path, stream: Path, out: Path) -> np.ndarray:
    r = subprocess.run([str(sim_exe), "render", str(stream), "-o", str(out), "--width", "160", "--height", "120"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return read_ppm(str(out))


def test_pty_upload_draw_capture_matches_play(pty_sim: SimProcess, sim_exe: Path, tmp_path: Path) -> None:
    with Device.connect(pty_sim.path) as dev:
        assert (dev.info.width, dev.info.height) == (160, 120)
        build_scene(dev)
        image = dev.capture()
        stats = dev.stats()
        status = dev.mesh_status(0)
        retransmits = dev.link.stats.retransmits
    assert image.shape == (120, 160, 3)
    # the scene is really there: clear colour around, the cube's colours in the middle
    assert np.abs(image[0, 0].astype(int) - (0x10, 0x20, 0x30)).max() <= 8  # RGB565 rounding
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 50
    assert stats["frames"] == 1 and stats["vertices_transformed"] == 16 and stats["pixels_written"] > 1000
    assert stats["errors_sent"] == 0
    # a resent window can overrun the buffer (a stall of the machine, not a fault of the link)
    assert stats["rx_bad_frames"] == 0 or retransmits > 0
    assert status.state == P.MESH_READY and status.crc == P.crc32(cube_blob())
    pty_sim.stop()  # flushes and closes the recording
    played = play(sim_exe, tmp_path / "stream.fxs", tmp_path / "played.ppm")
    assert np.array_equal(played, image), "capture differs from fixel-sim render of the same stream"


def test_capture_png_and_rectangles(pty_sim: SimProcess, tmp_path: Path) -> None:
    with Device.connect(pty_sim.path) as dev:
        build_scene(dev, angle=75)
        full = dev.capture()
        part = dev.readback(17, 23, 61, 41)
        dev.capture_png(str(tmp_path / "f.png"))
    assert np.array_equal(part, full[23:64, 17:78])
    from PIL import Image
    assert np.array_equal(np.asarray(Image.open(tmp_path / "f.png").convert("RGB")), full)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_tcp_same_frame_as_pty(sim_exe: Path, pty_sim: SimProcess) -> None:
    port = free_port()
    proc = subprocess.Popen([str(sim_exe), "serve", "--tcp", f"127.0.0.1:{port}", "--width", "160",
                             "--height", "120"], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().strip() == f"socket://127.0.0.1:{port}"
        with Device.connect(f"socket://127.0.0.1:{port}") as dev:
            build_scene(dev)
            over_tcp = dev.capture()
        with Device.connect(pty_sim.path) as dev:
            build_scene(dev)
            over_pty = dev.capture()
        assert np.array_equal(over_tcp, over_pty)
    finally:
        proc.terminate()
        proc.wait(timeout=5)
        if proc.stdout:
            proc.stdout.close()


def test_sim_url_starts_and_stops_the_simulator(sim_exe: Path) -> None:
    with Device.connect("sim://?width=64&height=48&format=gray8") as dev:
        assert (dev.info.width, dev.info.height, dev.info.pixel_format) == (64, 48, 3)
        sim = dev.transport.sim  # type: ignore[attr-defined]
        assert sim.alive()
    assert not sim.alive()


@pytest.mark.parametrize("fmt", ["rgb565be", "rgb888", "gray8", "gray4", "mono1"])
def test_every_panel_format_host_recording(fmt: str, sim_exe: Path, tmp_path: Path) -> None:
    """The stream recorded on the host side (the bytes fixel.api sent, retransmissions and all)
    renders to the frame the device returned, for every pixel format (sub-byte ones included)."""
    sent = bytearray()
    with Device.connect(f"sim://?width=160&height=120&format={fmt}&band-rows=16", on_send=sent.extend) as dev:
        build_scene(dev)
        image = dev.capture()
    stream = tmp_path / f"{fmt}.fxs"
    stream.write_bytes(bytes(sent))
    r = subprocess.run([str(sim_exe), "render", str(stream), "-o", str(tmp_path / "o.ppm"), "--width", "160",
                        "--height", "120", "--format", fmt, "--band-rows", "16"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert np.array_equal(read_ppm(str(tmp_path / "o.ppm")), image)
    assert len(np.unique(image.reshape(-1, 3), axis=0)) >= 2


def test_textured_quad(sim_exe: Path, tmp_path: Path) -> None:
    """A texture uploaded over the link is sampled with the mesh's uvs: the four texels of a 2x2
    texture land in the four quadrants of a full-screen quad (v = 0 is the top row)."""
    q = P.q16
    quad = P.mesh_blob([[q(-1), q(-1), 0], [q(1), q(-1), 0], [q(1), q(1), 0], [q(-1), q(1), 0]],
                       [(0, 1, 2), (0, 2, 3)], uvs=[[0, q(1)], [q(1), q(1)], [q(1), 0], [0, 0]])
    tex = np.array([[[255, 0, 0], [0, 255, 0]], [[0, 0, 255], [255, 255, 255]]], dtype=np.uint8)
    with Device.connect(f"sim://?width=64&height=48&record={tmp_path / 's.fxs'}") as dev:
        dev.upload_mesh(0, quad)
        dev.upload_texture(1, tex)
        assert dev.mesh_status(1).kind == P.MESH_KIND_TEXTURE
        with pytest.raises(Exception, match="no committed triangle mesh"):
            dev.set_object(0, 1)
            dev.sync()
        with pytest.raises(Exception, match="no committed texture"):
            dev.set_object(0, 0, texture=0)
            dev.sync()
        with pytest.raises(Exception, match="powers of two"):
            bad = bytearray(P.texture_blob(4, 2, P.TEX_RGB565, bytes(16)))
            bad[0] = 3  # width 3
            dev.upload_mesh(2, bytes(bad[:-2]), kind=P.MESH_KIND_TEXTURE)
        dev.set_object(0, 0, texture=1, cull=0, depth_test=False, depth_write=False)
        dev.draw()
        img = dev.capture()
        sim = dev.transport.sim  # type: ignore[attr-defined]
    assert tuple(img[5, 5]) == (255, 0, 0) and tuple(img[5, 58]) == (0, 255, 0)
    assert tuple(img[42, 5]) == (0, 0, 255) and tuple(img[42, 58]) == (255, 255, 255)
    assert not sim.alive()
    r = subprocess.run([str(sim_exe), "render", str(tmp_path / "s.fxs"), "-o", str(tmp_path / "t.ppm"),
                        "--width", "64", "--height", "48"], capture_output=True, text=True, timeout=60)
    assert np.array_equal(read_ppm(str(tmp_path / "t.ppm")), img), r.stderr

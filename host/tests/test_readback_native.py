"""READBACK in the panel's own pixel format (Device.readback(native=True)) against the real
simulator, in every panel format: the packed size, the same colours as the RGB888 READBACK, the
same frame as the simulator's virtual panel (`fixel-sim play` of the recorded stream), and
sub-rectangles that line up with the full frame's bytes."""
from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

from conftest import require
from fixel import matrix as Mx
from fixel import protocol as P
from fixel.api import (FMT_GRAY4, FMT_MONO1, PIXEL_FORMATS, Device, NativeImage, native_bytes,
                       read_ppm)
from fixel.transport.sim import sim_binary
from test_e2e import cube_blob

W, H = 150, 37  # RGB565 rows over one 256-byte payload: column tiles; H not a whole number of pages

FORMATS = {"rgb565": 0, "rgb565be": 1, "rgb888": 2, "gray8": 3, "gray4": 4, "mono1": 5}


def scene(dev: Device) -> None:
    dev.upload_mesh(0, cube_blob())
    dev.set_object(0, 0, shade=1, cull=1)
    dev.set_camera(Mx.look_at((3, 2, 5), (0, 0, 0), (0, 1, 0)), Mx.perspective(45, W / H, 0.5, 20))
    dev.set_matrix(0, Mx.rotate(25, (0, 1, 0)))
    dev.set_state(clear_color=0x183060, ambient=0x202020)
    dev.draw()


def packed_slice(img: NativeImage, x: int, y: int, w: int, h: int) -> bytes:
    """The bytes a w x h rectangle at (x, y) packs to, cut from a full-panel native image. The
    rectangle must lie on the packing units (GRAY4: x and w even; MONO1: y a multiple of 8 and
    the rectangle reaching the bottom edge), or its padding would differ from the panel's."""
    b = np.frombuffer(img.data, dtype=np.uint8)
    if img.format == FMT_MONO1:
        grid = b.reshape(-1, img.width)
        return grid[y // 8:(y + h + 7) // 8, x:x + w].tobytes()  # h reaches the panel's last page
    if img.format == FMT_GRAY4:
        grid = b.reshape(img.height, -1)
        return grid[y:y + h, x // 2:(x + w + 1) // 2].tobytes()
    bpp = native_bytes(img.format, 1, 1)
    return b.reshape(img.height, img.width * bpp)[y:y + h, x * bpp:(x + w) * bpp].tobytes()


@pytest.mark.parametrize("name", list(FORMATS))
def test_native_readback(name: str, tmp_path: Path) -> None:
    exe = sim_binary()
    require(exe.exists(), f"simulator not built: {exe}")
    rec = tmp_path / "s.fxs"
    url = f"sim://?width={W}&height={H}&format={name}&band_rows=8&record={rec}"
    with Device.connect(url, max_payload=256) as dev:
        assert dev.info.pixel_format == FORMATS[name]
        scene(dev)
        native = dev.readback(native=True)
        rgb = dev.capture()
        # a corner on the packing units, the rectangle reaching the bottom edge
        x0, y0 = 6, 16
        sub = dev.readback(x0, y0, 50, H - y0, native=True)
        odd = dev.readback(3, 5, 11, 13, native=True)
        stats = dev.stats()
    assert stats["errors_sent"] == 0
    assert isinstance(native, NativeImage) and native.format_name == PIXEL_FORMATS[FORMATS[name]]
    assert (native.width, native.height) == (W, H)
    assert len(native.data) == native_bytes(native.format, W, H)
    expect = {"rgb565": 2 * W * H, "rgb565be": 2 * W * H, "rgb888": 3 * W * H, "gray8": W * H,
              "gray4": (W + 1) // 2 * H, "mono1": W * ((H + 7) // 8)}[name]
    assert len(native.data) == expect
    decoded = native.to_rgb()
    assert np.array_equal(decoded, rgb), "native pixels and RGB888 READBACK disagree"
    assert len(np.unique(rgb.reshape(-1, 3), axis=0)) >= 2, "a blank frame proves nothing"
    assert sub.data == packed_slice(native, x0, y0, 50, H - y0)
    assert np.array_equal(odd.to_rgb(), decoded[5:18, 3:14])
    # the simulator's virtual panel (DRAW_FRAME's flushes) shows the same frame
    out = tmp_path / "play.ppm"
    r = subprocess.run([str(exe), "play", str(rec), "-o", str(out), "--width", str(W), "--height", str(H),
                        "--format", name, "--band-rows", "8"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert np.array_equal(read_ppm(str(out)), decoded)


def test_rgb565_native_bytes_are_the_panel_byte_order(tmp_path: Path) -> None:
    """The same frame on LE and BE panels: the native bytes are each other's byte swap."""
    exe = sim_binary()
    require(exe.exists(), f"simulator not built: {exe}")
    got = {}
    for name in ("rgb565", "rgb565be"):
        with Device.connect(f"sim://?width={W}&height={H}&format={name}") as dev:
            scene(dev)
            got[name] = dev.readback(native=True).data
    le = np.frombuffer(got["rgb565"], dtype="<u2")
    be = np.frombuffer(got["rgb565be"], dtype=">u2")
    assert np.array_equal(le, be) and got["rgb565"] != got["rgb565be"]


def test_native_request_on_the_wire() -> None:
    assert P.Readback(3, 5, 11, 13, P.PIX_NATIVE).pack() == bytes([3, 0, 5, 0, 11, 0, 13, 0, 0, 0, 0, 0])

"""`fixel-sim serve --rate B` paces what the device sends as well as what it receives: reading a
320x240 frame back cannot take less than its bytes need at B bytes/s. (A lower bound only: how
much longer it takes depends on the machine.)"""
from __future__ import annotations

import time

import numpy as np

from conftest import require
from fixel.api import Device, native_bytes
from fixel.transport.sim import sim_binary
from test_e2e import build_scene

W, H = 320, 240
RATE = 1_000_000  # bytes/s: the frame needs 0.23 s of wire; unthrottled it takes about 0.02 s


def test_readback_takes_the_wire_time_of_its_bytes() -> None:
    exe = sim_binary()
    require(exe.exists(), f"simulator not built: {exe}")
    with Device.connect(f"sim://?width={W}&height={H}&max_payload=4096&rate={RATE}") as dev:
        build_scene(dev)
        dev.sync()
        t0 = time.monotonic()
        rgb = dev.capture()
        t_rgb = time.monotonic() - t0
        t0 = time.monotonic()
        raw = dev.readback(native=True)
        t_native = time.monotonic() - t0
    assert rgb.shape == (H, W, 3) and len(np.unique(rgb.reshape(-1, 3), axis=0)) > 10
    # only the pixel bytes are counted: headers, CRCs, COBS and ACKs come on top
    need_rgb = W * H * 3 / RATE
    need_native = native_bytes(raw.format, W, H) / RATE
    assert t_rgb >= need_rgb, f"{W * H * 3} bytes came back in {t_rgb:.3f} s, faster than {RATE} B/s allows"
    assert t_native >= need_native, f"native frame in {t_native:.3f} s < {need_native:.3f} s"
    assert np.array_equal(raw.to_rgb(), rgb)

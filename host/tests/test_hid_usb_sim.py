"""The HID and USB bulk transports carry the real protocol: fake USB devices bridged to the
simulator's TCP server run hello, upload, draw and capture, and the frames equal the ones the
serial transport gets."""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Iterator

import numpy as np
import pytest

from fakeusb import FakeBackend
from fixel import protocol as P
from fixel import scene as fs
from fixel.api import Device
from fixel.transport import Transport, open_transport
from fixel.transport.hid import HidTransport
from fixel.transport.usb import UsbTransport
from simserver import SimServer
from usbbridge import BulkBridge, FakeHid

SCENE = Path(__file__).parent / "data" / "scene_basic.json"


@pytest.fixture
def sim() -> Iterator[SimServer]:
    with SimServer(["--width", "128", "--height", "64", "--rate", "0"]) as s:
        yield s


def _hid(sim: SimServer) -> Transport:
    return HidTransport("hid://1209:0001", device_factory=lambda: FakeHid(sim.addr))


def _usb(sim: SimServer) -> Transport:
    return UsbTransport("usb://1209:0001", backend=FakeBackend([BulkBridge(sim.addr)]))


def _serial(sim: SimServer) -> Transport:
    return open_transport(sim.url)


MAKERS = {"hid": _hid, "usb": _usb}


@pytest.mark.parametrize("kind", sorted(MAKERS))
def test_hello(sim: SimServer, kind: str) -> None:
    t = MAKERS[kind](sim)
    try:
        t.write(b"\x00" + P.Frame(P.HELLO, P.Hello(0, 1024).pack()).encode())
        reader = P.FrameReader()
        frames = []
        for _ in range(50):
            frames += reader.feed(t.read(4096, 0.1))
            if frames:
                break
        assert frames and frames[0].type == P.HELLO_INFO
        info = P.HelloInfo.unpack(frames[0].payload)
        assert (info.width, info.height) == (128, 64)
    finally:
        t.close()


def _scene_frame(make: Callable[[SimServer], Transport], sim: SimServer) -> np.ndarray:
    dev = Device(make(sim))
    try:
        sc = fs.load(SCENE)
        dev.reset()
        up = dev.upload_mesh(0, sc.meshes["tetra"].parts[0])
        assert dev.mesh_status(0).state == P.MESH_READY and dev.mesh_status(0).crc == up.crc
        fs.send(sc, dev)
        dev.draw()
        return dev.capture()
    finally:
        dev.close()


@pytest.mark.parametrize("kind", sorted(MAKERS))
def test_upload_draw_capture_same_as_serial(sim: SimServer, kind: str) -> None:
    via_usb = _scene_frame(MAKERS[kind], sim)
    via_tcp = _scene_frame(_serial, sim)
    assert via_usb.shape == (64, 128, 3)
    assert np.array_equal(via_usb, via_tcp)
    assert len(np.unique(via_usb.reshape(-1, 3), axis=0)) > 3  # a drawn frame, not a blank one


def test_hid_large_upload_in_reports(sim: SimServer) -> None:
    """A mesh larger than many reports arrives intact (the device checks its CRC on COMMIT)."""
    from fixel import mesh as fm
    from meshgen import grid

    verts, faces = grid(30)
    (q,) = fm.prepare(fm.from_arrays(verts, [i for f in faces for i in f]))
    fake = FakeHid(sim.addr)
    dev = Device(HidTransport("hid://1209:0001", device_factory=lambda: fake))
    try:
        up = dev.upload_mesh(3, q)
        st = dev.mesh_status(3)
        assert st.state == P.MESH_READY and st.committed_size == up.size > 20000
        assert fake.writes > up.size // 63
    finally:
        dev.close()

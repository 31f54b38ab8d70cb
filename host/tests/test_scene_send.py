"""fixel.scene.send: what reaches the device (a scripted one, host/tests/fakedevice.py)."""
from __future__ import annotations

import json
import struct
from pathlib import Path

import pytest

from fakedevice import FakeDevice, hello_info
from fixel import protocol as P
from fixel import scene as fs
from fixel.api import Device
from fixel.errors import UsageError

DATA = Path(__file__).parent / "data"


def test_scene_too_large_sends_nothing() -> None:
    """scene_basic.json (two meshes, two objects) to a device holding one mesh: send() reset the
    device's scene and uploaded the first mesh before the second was refused, leaving a
    half-sent scene; only the CLI checked the limits first."""
    sc = fs.parse(json.loads((DATA / "scene_basic.json").read_text()), base=DATA, file="s.json")
    def status(f: P.Frame) -> object:
        (mesh_id,) = struct.unpack("<H", f.payload)
        if mesh_id >= 1:  # as the device: ids are 0..max_meshes - 1
            return (P.ERROR, P.ErrorReply(P.E_RANGE, f.type, "mesh id out of range").pack())
        return P.MeshStatus(mesh_id).pack()
    fake = FakeDevice(hello_info(max_meshes=1), answers={P.MESH_STATUS: status})
    dev = Device(fake)
    with pytest.raises(UsageError, match="2 meshes, the device holds 1"):
        fs.send(sc, dev)
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]

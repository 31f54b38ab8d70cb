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


def _basic(change: object = None) -> fs.Scene:
    doc = json.loads((DATA / "scene_basic.json").read_text())
    if callable(change):
        change(doc)
    return fs.parse(doc, base=DATA, file="s.json")


@pytest.mark.parametrize("change, info, match", [
    (lambda d: d["objects"][1].update(scale=300), {},
     r"s\.json: objects\[1\] \(object1\): model matrix: entry \[0\]\[0\] = 259\.808 is out of "
     r"range: the device takes the 3x3 part below 256"),
    (lambda d: d["objects"][0].update(translate=[0, 0, -20000]), {},
     r"objects\[0\] \(back\): model matrix: entry \[2\]\[3\] = -20000 .*translation below 16384"),
    (None, {"features": P.FEAT_LIGHTING | P.FEAT_TEXTURE},
     r"object\(s\) 0, 1 use the depth buffer, the device has none"),
])
def test_scene_the_device_would_refuse_sends_nothing(change: object, info: dict, match: str) -> None:
    """A model matrix outside the device's ranges, or depth on a device without a depth
    buffer, was refused by set_matrix / set_object (or by the device) after send() had reset
    the device's scene and uploaded the meshes: half a scene was left on it."""
    fake = FakeDevice(hello_info(**info))
    dev = Device(fake)
    with pytest.raises(UsageError, match=match):
        fs.send(_basic(change), dev)
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]

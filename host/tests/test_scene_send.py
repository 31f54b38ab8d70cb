"""fixel.scene.send: what reaches the device (a scripted one, host/tests/fakedevice.py, or the
simulator)."""
from __future__ import annotations

import dataclasses
import json
import struct
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np
import pytest

from conftest import require
from fakedevice import FakeDevice, Reply, hello_info
from fixel import matrix as mx
from fixel import protocol as P
from fixel import scene as fs
from fixel.api import Device, blob_from_mesh
from fixel.errors import InputError, UsageError
from fixel.link import DeviceError
from fixel.transport.sim import sim_binary

DATA = Path(__file__).parent / "data"


def test_scene_too_large_sends_nothing() -> None:
    """scene_basic.json (two meshes, two objects) to a device holding one mesh: send() reset the
    device's scene and uploaded the first mesh before the second was refused, leaving a
    half-sent scene; only the CLI checked the limits first."""
    sc = fs.parse(json.loads((DATA / "scene_basic.json").read_text()), base=DATA, file="s.json")
    def status(f: P.Frame) -> Optional[Reply]:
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
    (lambda d: d["objects"][0].update(translate=[0, 0, -16383]), {},
     r"outside the renderer's range .*objects\[0\] \(back, mesh 'tri'\): its origin is "
     r"16386\.0000 from the camera along a view axis"),
    (None, {"features": P.FEAT_LIGHTING | P.FEAT_TEXTURE},
     r"objects\[0\] \(back\), objects\[1\] \(object1\) use the depth buffer, the device has none"),
])
def test_scene_the_device_would_refuse_sends_nothing(change: object, info: Dict[str, int],
                                                     match: str) -> None:
    """A model matrix outside the device's ranges, or depth on a device without a depth
    buffer, was refused by set_matrix / set_object (or by the device) after send() had reset
    the device's scene and uploaded the meshes: half a scene was left on it."""
    fake = FakeDevice(hello_info(**info))
    dev = Device(fake)
    with pytest.raises(UsageError, match=match):
        fs.send(_basic(change), dev)
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]


def test_matrix_error_names_the_scene_object_behind_split_meshes() -> None:
    """Split meshes give several device objects per scene object, and a model matrix out of
    the device's range was labelled by device-object index: with "tri" in two parts, the
    second object of the scene was called objects[2]. It is the scene's objects[1] now."""
    sc = _basic(lambda d: d["objects"][1].update(scale=300))
    tri = sc.meshes["tri"]
    sc = dataclasses.replace(sc, meshes={**sc.meshes, "tri": dataclasses.replace(tri, parts=tri.parts * 2)})
    assert len(sc.device_objects()) == 3
    with pytest.raises(InputError, match=r"s\.json: objects\[1\] \(object1\): model matrix: "):
        fs.check_limits(sc, hello_info(), "s.json")


def test_camera_past_the_device_range_names_its_eye_and_target() -> None:
    """An eye 20000 from the target fits Q16.16 and loads, but the device takes a view
    translation below 16384 only: the refusal said "camera: view matrix: entry [2][3]", a
    matrix the scene file does not have. It names the eye and target now, as the load check
    does; a scene whose view was given as a matrix (or replaced since) still names the matrix."""
    sc = _basic(lambda d: d.update(camera={"eye": [0, 0, 20000], "target": [0, 0, 0]}))
    with pytest.raises(InputError, match=r"^s\.json: camera: eye \[0, 0, 20000\], target "
                                         r"\[0, 0, 0\]: the view matrix: entry \[2\]\[3\] = "
                                         r"-20000 is out of range: .*translation below 16384$"):
        fs.check_limits(sc, hello_info(), "s.json")
    moved = dataclasses.replace(sc, view=mx.translate(0, 0, -17000))
    with pytest.raises(InputError, match=r"^s\.json: camera: view matrix: entry \[2\]\[3\] = -17000 "):
        fs.check_limits(moved, hello_info(), "s.json")


def test_depth_error_names_the_scene_objects_behind_split_meshes() -> None:
    """The depth-buffer refusal listed device-object indices ("object(s) 0, 1, 2"): with "tri"
    in two parts, the scene's second object was called 2. It names objects[i] (name) now."""
    sc = _basic()
    tri = sc.meshes["tri"]
    sc = dataclasses.replace(sc, meshes={**sc.meshes, "tri": dataclasses.replace(tri, parts=tri.parts * 2)})
    assert len(sc.device_objects()) == 3
    with pytest.raises(UsageError, match=r"s\.json: too large for this device: objects\[0\] \(back\), "
                                         r"objects\[1\] \(object1\) use the depth buffer"):
        fs.check_limits(sc, hello_info(features=P.FEAT_LIGHTING), "s.json")


def _grid(n: int, z: float) -> Dict[str, Any]:
    pos = [[x / n - 0.5, y / n - 0.5, z] for y in range(n) for x in range(n)]
    return {"positions": pos, "indices": [[y * n + x, y * n + x + 1, (y + 1) * n + x + 1]
                                          for y in range(n - 1) for x in range(n - 1)]}


@pytest.mark.parametrize("reset_after", [8, 30, 55])
def test_progress_after_a_device_reset_never_goes_back(reset_after: int) -> None:
    """The simulator resets once, at its first poll after reset_after frames: in the middle
    of the first mesh's writes (8, of about 18 frames to its commit), of the second one's
    (30), or near their end (55, of about 68). The interrupted upload started over from
    offset 0, and progress was called with minus what that mesh had sent. Now every call
    adds bytes not counted before, and they add up to the scene's blob sizes."""
    require(sim_binary().exists(), f"simulator not built: {sim_binary()}")
    sc = fs.parse({"meshes": {"a": _grid(20, 0.0), "b": _grid(40, 0.1)},
                   "objects": [{"mesh": "a"}, {"mesh": "b"}]})
    calls: List[int] = []
    with Device.connect(f"sim://?width=64&height=48&reset-after={reset_after}") as dev:
        fs.send(sc, dev, progress=calls.append)
        assert dev.resets_seen == 1
        for mesh_id, (_, _, q) in enumerate(sc.device_meshes()):
            assert dev.mesh_status(mesh_id).crc == P.crc32(blob_from_mesh(q))
    assert all(n > 0 for n in calls), calls
    assert sum(calls) == sum(fs.blob_sizes(sc))


def _far_scene(sign: int, visible: bool = True) -> fs.Scene:
    """A tilted triangle of radius about 60 and a camera 9000 away on the other side along x,
    looking down -z with a tilt: moved along x by the translation, the object reaches the
    renderer's limit of 16384 in view space near a translation of 8600 * sign."""
    return fs.parse({"meshes": {"m": {"positions": [[-1, -1, 0], [1, -1, 0.5], [0, 1, -0.3]],
                                      "indices": [[0, 1, 2]]}},
                     "objects": [{"name": "far", "mesh": "m", "scale": 40, "rotate": [20, 35, 10],
                                  "visible": visible}],
                     "camera": {"eye": [-9000 * sign, -3000, 2000],
                                "target": [-9000 * sign + 0.3 * sign, -2999.8, 1999]}})


def _moved(sc: fs.Scene, t: int) -> fs.Scene:
    """sc with its object's x translation t / 65536 (exact in Q16.16)."""
    o = sc.objects[0]
    m = o.model.copy()
    m[0, 3] = t / 65536
    return dataclasses.replace(sc, objects=[dataclasses.replace(o, model=m)])


def _host_takes(sc: fs.Scene, info: P.HelloInfo) -> bool:
    try:
        fs.check_limits(sc, info)
        return True
    except UsageError as e:
        assert "objects[0] (far, mesh 'm'): " in str(e) and "renderer's range" in str(e)
        return False


def _device_draws(dev: Device, sc: fs.Scene) -> bool:
    dev.set_matrix(0, sc.objects[0].model)
    try:
        dev.draw()
        return True
    except DeviceError as e:
        assert e.code == P.E_ARG and e.req_type == P.DRAW_FRAME
        return False


@pytest.mark.parametrize("sign", [1, -1])
def test_objects_outside_the_renderer_range_refused_as_the_device_does(sign: int) -> None:
    """check_limits left out the view-space range DRAW_FRAME checks (app_scene.c
    object_in_range: each object's bounding sphere after view * model below 16384): such a
    scene was sent in full, and its draw answered E_ARG with no word of which object. Now
    check_limits refuses it naming the object, by the device's own integer arithmetic: at
    the edge, found to the Q16.16 unit, the simulator draws what the host takes and refuses
    what it refuses, on either side of the camera (the product of view and model and the
    sphere's centre are rounded to nearest, its radius up, as the device computes them)."""
    require(sim_binary().exists(), f"simulator not built: {sim_binary()}")
    sc = _far_scene(sign)
    with Device.connect("sim://?width=64&height=48") as dev:
        fs.send(sc, dev)
        lo, hi = 0, 16383 << 16  # |translation| the host takes, and one it refuses
        assert _host_takes(_moved(sc, 0), dev.info) and not _host_takes(_moved(sc, sign * hi), dev.info)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (mid, hi) if _host_takes(_moved(sc, sign * mid), dev.info) else (lo, mid)
        assert 8500 < lo / 65536 < 8700
        for t in range(lo - 3, lo + 4):
            moved = _moved(sc, sign * t)
            assert _host_takes(moved, dev.info) == _device_draws(dev, moved) == (t <= lo), t
        # left out of the frame only when visible: the device does not look at the others
        hidden = _moved(_far_scene(sign, visible=False), sign * hi)
        fs.check_limits(hidden, dev.info)
        dev.set_object(0, 0, visible=False)
        assert _device_draws(dev, hidden)


def _scaled_scene(view_scale: int) -> fs.Scene:
    """A triangle of radius about 1.1 at the view origin under a view of scale
    view_scale / 65536 (not a whole number: each product of view and model has a fraction)."""
    v = view_scale / 65536
    return fs.parse({"meshes": {"m": {"positions": [[-1, -1, 0], [1, -1, 0], [0, 1, 0]],
                                      "indices": [[0, 1, 2]]}},
                     "objects": [{"name": "far", "mesh": "m"}],
                     "camera": {"view": [[v, 0, 0, 0], [0, v, 0, 0], [0, 0, v, 0], [0, 0, 0, 1]]}})


def _model(sc: fs.Scene, scale: int, t: int = 0) -> fs.Scene:
    """sc with its object scaled by scale / 65536 and moved along x by t / 65536."""
    o = sc.objects[0]
    m = np.diag([scale / 65536] * 3 + [1.0])
    m[0, 3] = t / 65536
    return dataclasses.replace(sc, objects=[dataclasses.replace(o, model=m)])


def test_view_times_model_rounded_as_the_renderer_at_the_limits() -> None:
    """DRAW_FRAME's range check (app_scene.c object_in_range) truncated view * model while the
    renderer rounds it (q16_mat4_mul): a 3x3 entry of 255.99999 went through as 255.99998 and
    reached the renderer as 256.0. Both now round, the host as the device: at 256.0 the entry
    one unit past the edge is refused by both, and at 16384.0, found to the Q16.16 unit, the
    simulator draws what the host takes and refuses what it refuses."""
    require(sim_binary().exists(), f"simulator not built: {sim_binary()}")
    sc = _scaled_scene(131073)
    with Device.connect("sim://?width=64&height=48") as dev:
        fs.send(sc, dev)
        # 131073 * 8388544 / 65536 = 16777215.999: rounded 256.0, truncated a unit below
        for scale in (8388542, 8388543, 8388544, 8388545):
            moved = _model(sc, scale)
            assert _host_takes(moved, dev.info) == _device_draws(dev, moved) == (scale < 8388544), scale
        sc = _scaled_scene(65537)
        fs.send(sc, dev)
        lo, hi = 0, 16383 << 16
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (mid, hi) if _host_takes(_model(sc, 65536, mid), dev.info) else (lo, mid)
        assert 16380 < lo / 65536 < 16384
        for t in range(lo - 3, lo + 4):
            moved = _model(sc, 65536, t)
            assert _host_takes(moved, dev.info) == _device_draws(dev, moved) == (t <= lo), t


def _renderer_view_x(scale: int, t: int, x: int) -> int:
    """The view x of object point (x, 0, 0) under model diag(scale / 65536) moved by t / 65536
    along x (view the identity), as the renderer transforms a vertex (pipeline.c fxl__row:
    each product floored to Q30, the sum rounded to nearest)."""
    return (((scale * x) >> 2) + t * 16384 + 8192) >> 14


def test_sphere_centre_and_radius_rounded_what_passes_is_drawn_in_range() -> None:
    """DRAW_FRAME's range check (app_scene.c object_in_range) and the host's (view_reach)
    truncated the sphere's centre and scaled radius toward zero while the renderer rounds
    each vertex: a sphere checked at 16384.0 less a unit had a vertex drawn at 16384.0 and
    one more unit. Both now take the centre as the renderer takes a vertex and round the
    radius up: at the edge, found to the Q16.16 unit, the simulator draws what the host
    takes and refuses what it refuses, and every vertex of what they draw lands below
    16384.0."""
    require(sim_binary().exists(), f"simulator not built: {sim_binary()}")
    a, d, scale = -509161, 808571, 24601  # points a, a + d, a + 2d along x: radius d + 1
    xs = (a, a + 2 * d, a + d)
    sc = fs.parse({"meshes": {"m": {"positions": [[x / 65536, 0, 0] for x in xs], "indices": [[0, 1, 2]]}},
                   "objects": [{"name": "far", "mesh": "m"}],
                   "camera": {"view": np.eye(4).tolist()}})
    edge = 1073325907  # the farthest translation drawn
    with Device.connect("sim://?width=64&height=48") as dev:
        fs.send(sc, dev)
        for t in range(edge - 2, edge + 3):
            far = max(abs(_renderer_view_x(scale, t, x)) for x in xs)
            assert far == (1 << 30) + t - edge - 1, t  # from 16384.0 less a unit to plus one
            moved = _model(sc, scale, t)
            assert _host_takes(moved, dev.info) == _device_draws(dev, moved) == (t <= edge) == (far < 1 << 30), t


def test_view_times_model_outside_the_range_refused() -> None:
    """A view matrix that scales by 2 and a model scale of 200: each is inside the device's
    matrix ranges, their product's 3x3 part (400) is not, and DRAW_FRAME leaves the object
    out (E_ARG); check_limits says so first."""
    require(sim_binary().exists(), f"simulator not built: {sim_binary()}")
    doc = {"meshes": {"m": {"positions": [[-1, -1, 0], [1, -1, 0], [0, 1, 0]], "indices": [[0, 1, 2]]}},
           "objects": [{"name": "big", "mesh": "m", "scale": 200}],
           "camera": {"view": [[2, 0, 0, 0], [0, 2, 0, 0], [0, 0, 2, -5], [0, 0, 0, 1]]}}
    sc = fs.parse(doc)
    with Device.connect("sim://?width=64&height=48") as dev:
        with pytest.raises(UsageError, match=r"objects\[0\] \(big, mesh 'm'\): view \* model has a 3x3 "
                                             r"entry of 400, the renderer takes them below 256"):
            fs.check_limits(sc, dev.info)
        fs.send(dataclasses.replace(sc, objects=[dataclasses.replace(sc.objects[0], model=np.eye(4))]), dev)
        assert not _device_draws(dev, sc)

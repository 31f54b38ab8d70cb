"""Scene files: parsing, defaults, and strict errors that name the JSON path."""
from __future__ import annotations

import copy
import json
import re
import struct
import zlib
from pathlib import Path
from typing import Any, Dict

import numpy as np
import pytest

from fixel import matrix as mx
from fixel import mesh as fmesh
from fixel import scene as fs
from fixel.errors import InputError

DATA = Path(__file__).parent / "data"


def _basic() -> Dict[str, Any]:
    return json.loads((DATA / "scene_basic.json").read_text())


def _parse(doc: Any) -> fs.Scene:
    return fs.parse(doc, base=DATA, file="s.json")


def test_basic_scene() -> None:
    sc = fs.load(DATA / "scene_basic.json")
    assert list(sc.meshes) == ["tri", "tetra"]
    assert sc.width == 128 and sc.height == 64
    tri = sc.meshes["tri"].parts[0]
    assert tri.fit == fmesh.IDENTITY_FIT  # inline meshes keep their units
    assert tri.positions[0].tolist() == [mx.q16(-0.8), mx.q16(-0.6), 0]
    assert tri.colors is not None and tri.colors[:, :3].tolist() == [[255, 0, 0], [0, 255, 0], [0, 0, 255]]
    tetra = sc.meshes["tetra"].parts[0]
    assert tetra.fit.scale == pytest.approx(2.0)  # files are fitted to [-1, 1] by default
    o0, o1 = sc.objects
    assert o0.name == "back" and o0.state.cull == fs.CULL["none"]
    assert o1.name == "object1" and o1.state.shade == fs.SHADE["lit"] and o1.color == 0xC08040
    assert np.allclose(o0.model, mx.translate(0, 0, -1))
    expect = mx.translate(0.5, 0.2, 0) @ mx.rotate_xyz(20, 30, 0) @ mx.scale(0.5, 0.5, 0.5)
    assert np.allclose(o1.model, expect)
    assert np.allclose(sc.view, mx.look_at((0, 0, 3), (0, 0, 0), (0, 1, 0)))
    assert np.allclose(sc.proj_matrix(128, 64), mx.perspective(50, 2.0, 0.5, 20))
    assert sc.clear == 0x102030 and sc.ambient == 0x282828
    assert sc.lights[0].color == 0xFFFFF0
    assert np.isclose(np.linalg.norm(sc.lights[0].direction), 1.0)
    assert [m for _, m in sc.device_objects()] == [0, 1]


def test_defaults() -> None:
    sc = _parse({"meshes": {"m": {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "indices": [0, 1, 2]}},
                 "objects": [{"mesh": "m"}]})
    assert np.allclose(sc.view, mx.look_at((0, 0, 3), (0, 0, 0), (0, 1, 0)))
    assert np.allclose(sc.proj_matrix(320, 240), mx.perspective(60, 320 / 240, 0.1, 100))
    assert sc.objects[0].state == fs.State() and sc.lights == []


def test_matrix_forms_agree() -> None:
    m = mx.translate(1, 2, 3) @ mx.rotate(30, (0, 1, 0))
    col_major = m.T.reshape(16).tolist()
    rows = m.tolist()
    base = {"meshes": {"m": {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "indices": [0, 1, 2]}}}
    a = _parse({**base, "objects": [{"mesh": "m", "matrix": col_major}]})
    b = _parse({**base, "objects": [{"mesh": "m", "matrix": rows}]})
    assert np.allclose(a.objects[0].model, m) and np.allclose(b.objects[0].model, m)


def test_orthographic_and_view_matrix() -> None:
    doc = _basic()
    doc["projection"] = {"type": "orthographic", "left": -2, "right": 2, "bottom": -1, "top": 1,
                         "near": -5, "far": 5}
    doc["camera"] = {"view": np.eye(4).reshape(16).tolist()}
    sc = _parse(doc)
    assert np.allclose(sc.proj_matrix(1, 1), mx.ortho(-2, 2, -1, 1, -5, 5))
    assert np.allclose(sc.view, np.eye(4))


def test_axis_rotation_and_texture(tmp_path: Path) -> None:
    from PIL import Image

    Image.new("RGB", (8, 4), (10, 20, 30)).save(tmp_path / "t.png")
    doc = _basic()
    doc["meshes"]["tetra"]["file"] = str(DATA / "tetra.obj")
    doc["textures"] = {"chk": {"file": "t.png", "filter": "bilinear", "wrap": "clamp"}}
    doc["objects"][1]["rotate"] = {"axis": [0, 0, 1], "angle": 90}
    doc["objects"][1]["texture"] = "chk"
    sc = fs.parse(doc, base=tmp_path, file="s.json")
    t = sc.textures["chk"]
    assert (t.width, t.height, t.filter, t.wrap) == (8, 4, 1, 1)
    assert t.rgb[0, 0].tolist() == [10, 20, 30]
    assert np.allclose(sc.objects[1].model[:3, :3],
                       (mx.rotate(90, (0, 0, 1)) @ mx.scale(0.5, 0.5, 0.5))[:3, :3])


def _err(doc: Any, match: str) -> None:
    with pytest.raises(InputError, match=match):
        _parse(doc)


def _mod(path: str, value: Any) -> Dict[str, Any]:
    """A copy of the basic scene with the entry at a dotted path (list indices as numbers) set."""
    doc = copy.deepcopy(_basic())
    keys = path.split(".")
    node: Any = doc
    for k in keys[:-1]:
        node = node[int(k)] if isinstance(node, list) else node[k]
    last = keys[-1]
    if isinstance(node, list):
        node[int(last)] = value
    elif value is _DELETE:
        del node[last]
    else:
        node[last] = value
    return doc


_DELETE = object()


@pytest.mark.parametrize("path,value,match", [
    ("objects.1.rotate", [1, 2], r"s\.json: objects\[1\]\.rotate: expected 3 numbers, got 2"),
    ("objects.0.mesh", "nope", r"objects\[0\]\.mesh: no mesh named 'nope'"),
    ("objects.0.colour", "#fff", r"objects\[0\]: unknown key 'colour'"),
    ("objects.1.color", "#12345", r"objects\[1\]\.color: expected a colour"),
    ("objects.1.color", [1, 2, 300], r"objects\[1\]\.color\[2\]: must be <= 255"),
    ("objects.1.state", {"shade": "phong"}, r"objects\[1\]\.state\.shade: expected one of flat, gouraud, lit"),
    ("objects.1.scale", 0, r"objects\[1\]\.scale: scale must not be zero"),
    ("objects.1", {"mesh": "tri", "matrix": [1] * 15}, r"objects\[1\]\.matrix: expected a 4x4 matrix"),
    ("objects.1.matrix", [1] * 16, r"objects\[1\]\.translate: give either \"matrix\" or translate"),
    ("objects.0.translate", [0, "1", 0], r"objects\[0\]\.translate\[1\]: expected a number, got a string"),
    ("meshes.tri.indices", [[0, 1, 3]], r"meshes\.tri\.indices\[0\]\[2\]: vertex index 3 out of range: the mesh has 3"),
    ("meshes.tri.indices", [0, 1], r"meshes\.tri\.indices: 2 indices is not a whole number of triangles"),
    ("meshes.tri.positions", [[0, 0, 0], [1, 0], [0, 1, 0]], r"meshes\.tri\.positions\[1\]: expected 3 numbers"),
    ("meshes.tri.colors", ["#ff0000"], r"meshes\.tri\.colors: expected one colour per vertex \(3\), got 1"),
    ("meshes.tetra.file", "missing.obj", r"meshes\.tetra: mesh file missing\.obj: .*cannot read"),
    ("camera", {"eye": [0, 0, 3], "target": [0, 0, 3]}, r"camera: camera eye and target are the same point"),
    ("camera", {"eye": [0, 0, 3], "view": [1] * 16}, r"camera\.eye: give either \"view\" or eye"),
    ("projection", {"type": "perspective", "fovy": 0}, r"projection\.fovy: must be > 0"),
    ("projection", {"type": "perspective", "near": 5, "far": 1}, r"projection\.far: far \(1\) must be greater than near \(5\)"),
    ("projection", {"type": "fisheye"}, r"projection\.type: expected perspective, orthographic or matrix"),
    ("projection", {"type": "orthographic", "left": 1, "right": 1}, r"projection: left and right are equal"),
    ("lights", [{"direction": [0, 0, 0]}], r"lights\[0\]\.direction: direction must not be zero"),
    ("lights", [{"color": "#ffffff"}], r"lights\[0\]: a light needs \"direction\""),
    ("clear", "red", r"clear: expected a colour"),
    ("version", 2, r"version: this tool reads scene version 1"),
    ("objects.0.translate", [1e9, 0, 0], r"objects\[0\]: model matrix: .*Q16\.16 range"),
    ("meshes.tri.positions", [[0, 0, 0], [float("nan"), 0, 0], [0, 1, 0]], r"meshes\.tri\.positions\[1\]\[0\]: expected a finite number"),
    ("objects", {}, r"objects: expected a list, got an object"),
    ("clear", "#-00001", r"clear: expected a colour"),
    ("ambient", "#12_345", r"ambient: expected a colour"),
    ("objects.0.translate", [10**400, 0, 0], r"objects\[0\]\.translate\[0\]: expected a finite number"),
    ("projection", {"type": "orthographic", "left": 0, "right": 1e-6}, r"s\.json: projection: .*Q16\.16 range"),
    ("projection", {"type": "perspective", "fovy": 0.001}, r"s\.json: projection: .*Q16\.16 range"),
])
def test_errors_name_the_json_path(path: str, value: Any, match: str) -> None:
    _err(_mod(path, value), match)


def test_missing_sections() -> None:
    _err({"objects": []}, r"s\.json: \(top level\): a scene needs \"meshes\"")
    _err({"meshes": {"m": {"file": "tetra.obj"}}}, r"a scene needs \"objects\"")
    _err({"meshes": {"m": {"positions": [[0, 0, 0]]}}, "objects": []}, r"meshes\.m: an inline mesh needs")
    _err({"meshes": {}, "objects": [], "extra": 1}, r"unknown key 'extra'")


def test_bad_texture(tmp_path: Path) -> None:
    from PIL import Image

    Image.new("RGB", (6, 4)).save(tmp_path / "npot.png")
    (tmp_path / "junk.png").write_bytes(b"not a png")
    # a header naming 20000 x 20000 pixels over a few bytes of data: Pillow's
    # DecompressionBombError, which escaped as a traceback
    ihdr = b"IHDR" + struct.pack(">IIBBBBB", 20000, 20000, 8, 2, 0, 0, 0)
    idat = b"IDAT" + zlib.compress(bytes(60001))
    (tmp_path / "bomb.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"".join(
        struct.pack(">I", len(c) - 4) + c + struct.pack(">I", zlib.crc32(c))
        for c in (ihdr, idat, b"IEND")))
    Image.new("RGB", (1, 4096)).save(tmp_path / "tall.png")
    for name, match in (("npot.png", r"textures\.t\.file: npot\.png: texture width 6 must be a power of two"),
                        ("junk.png", r"textures\.t\.file: cannot read PNG junk\.png"),
                        ("bomb.png", r"textures\.t\.file: bomb\.png: .*decompression bomb"),
                        ("tall.png", r"tall\.png: texture height 4096 must be a power of two, 1\.\.1024")):
        doc = _basic()
        doc["meshes"]["tetra"]["file"] = str(DATA / "tetra.obj")
        doc["textures"] = {"t": {"file": name}}
        with pytest.raises(InputError, match=match):
            fs.parse(doc, base=tmp_path, file="s.json")


def test_bad_json_file(tmp_path: Path) -> None:
    p = tmp_path / "bad.json"
    p.write_text('{"meshes": {,}}')
    with pytest.raises(InputError, match=r"bad\.json: invalid JSON at line 1 column 13"):
        fs.load(p)


@pytest.mark.parametrize("text, match", [
    ('"objects": [{"mesh": "tri", "translate": [1, 0, 0], "translate": [0, 0, 0]}]',
     r"objects\[0\]: key 'translate' is given twice"),
    ('"objects": [{"mesh": "tri", "rotate": {"axis": [0, 1, 0], "angle": 90, "angle": 0}}]',
     r"objects\[0\]\.rotate: key 'angle' is given twice"),
    ('"objects": [{"mesh": "tri"}], "meshes": {"tri": {"file": "tetra.obj"}}',
     r"\(top level\): key 'meshes' is given twice"),
])
def test_repeated_json_key_refused(tmp_path: Path, text: str, match: str) -> None:
    """json.loads kept the last value of a repeated key without a word: the object was drawn
    untranslated, unrotated, or with another mesh."""
    (tmp_path / "tetra.obj").write_bytes((DATA / "tetra.obj").read_bytes())
    p = tmp_path / "twice.json"
    p.write_text('{"meshes": {"tri": {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], '
                 '"indices": [0, 1, 2]}}, ' + text + "}")
    with pytest.raises(InputError, match=r"twice\.json: " + match):
        fs.load(p)


def test_repeated_mesh_name_refused(tmp_path: Path) -> None:
    p = tmp_path / "twice.json"
    p.write_text('{"meshes": {"m": {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "indices": '
                 '[0, 1, 2]}, "m": {"file": "%s"}}, "objects": [{"mesh": "m"}]}'
                 % (DATA / "tetra.obj").as_posix())
    with pytest.raises(InputError, match=r"twice\.json: meshes: key 'm' is given twice"):
        fs.load(p)
    assert fs.load(DATA / "scene_basic.json").objects[0].name == "back"


def test_split_mesh_gives_one_object_per_part(tmp_path: Path) -> None:
    from meshgen import write_big_obj

    write_big_obj(tmp_path / "big.obj", 70_000)
    doc: Dict[str, Any] = {"meshes": {"big": {"file": "big.obj"}, "t": {"file": str(DATA / "tetra.obj")}},
           "objects": [{"mesh": "t"}, {"mesh": "big"}]}
    with pytest.raises(InputError, match=r"meshes\.big: .*--split"):
        fs.parse(doc, base=tmp_path, file="s.json")
    doc["meshes"]["big"]["split"] = True
    sc = fs.parse(doc, base=tmp_path, file="s.json")
    parts = len(sc.meshes["big"].parts)
    assert parts >= 2
    objs = sc.device_objects()
    assert objs[0][1] == parts  # "t" is the last mesh uploaded
    assert [m for _, m in objs[1:]] == list(range(parts))


def test_huge_direction_and_axis_are_normalized() -> None:
    """The norm of (1e200, 1e200, 0) overflows: the light's direction became (0, 0, 0) and the
    rotation axis a bare ValueError."""
    doc = _mod("lights", [{"direction": [1e200, 1e200, 0]}])
    doc["objects"][0]["rotate"] = {"axis": [0, 1e200, 0], "angle": 90}
    sc = _parse(doc)
    assert sc.lights[0].direction == pytest.approx((2 ** -0.5, 2 ** -0.5, 0.0))
    assert np.allclose(sc.objects[0].model, mx.translate(0, 0, -1) @ mx.rotate(90, (0, 1, 0)))


@pytest.mark.parametrize("text, match", [
    ('{"version": 1' + "0" * 5000 + "}", r"invalid JSON: Exceeds the limit"),
    ("[" * 100_000 + "]" * 100_000, r"invalid JSON: nested too deeply"),
])
def test_json_beyond_the_parser(tmp_path: Path, text: str, match: str) -> None:
    """json.loads raised ValueError and RecursionError, not JSONDecodeError, for these."""
    p = tmp_path / "big.json"
    p.write_text(text)
    with pytest.raises(InputError, match=r"big\.json: " + match):
        fs.load(p)


def test_display_size_limit_is_the_renderers() -> None:
    """display.width/height went up to 4096: `fixel check` said ok, and `fixel render --sim`
    then failed (exit 3) in the simulator, built with FXL_MAX_DIM 2048."""
    doc = _basic()
    doc["display"] = {"width": 2049, "height": 64}
    _err(doc, r"s\.json: display\.width: must be <= 2048")
    doc["display"] = {"width": 2048, "height": 2048}
    assert (_parse(doc).width, _parse(doc).height) == (2048, 2048)
    cfg = (Path(__file__).resolve().parents[2] / "firmware/include/fixel/fixel_config.h").read_text()
    m = re.search(r"^#define FXL_MAX_DIM (\d+)$", cfg, re.M)
    assert m and int(m.group(1)) == fs.MAX_DIM


def test_projection_checked_for_the_device_display() -> None:
    """Perspective without an aspect takes the device's: fovy 1 fits Q16.16 at 1:1 but not on a
    8x4096 display. It failed in set_camera, after the meshes were uploaded."""
    from types import SimpleNamespace

    doc = _mod("projection", {"type": "perspective", "fovy": 1})
    del doc["display"]
    sc = _parse(doc)
    fs.check_limits(sc, SimpleNamespace(width=128, height=64), "s.json")
    with pytest.raises(InputError, match=r"s\.json: projection for the device's 8x4096 display"):
        fs.check_limits(sc, SimpleNamespace(width=8, height=4096), "s.json")


_TRI = {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "indices": [[0, 1, 2]]}
_SMALL = r"becomes 0 \(magnitudes below 7\.6e-06 round to 0\)"


@pytest.mark.parametrize("doc, match", [
    ({"objects": [{"mesh": "t", "scale": 1e-30}]},
     r"objects\[0\]\.scale: the model matrix rounds to a singular one in Q16\.16: entry \[0\]\[0\] "
     r"= 1e-30 " + _SMALL + r": the object would be drawn flat or not at all"),
    ({"objects": [{"mesh": "t"}, {"mesh": "t", "translate": [1, 0, 0], "scale": [1, 1e-6, 1]}]},
     r"objects\[1\]\.scale: the model matrix rounds to a singular one in Q16\.16: entry \[1\]\[1\] "
     r"= 1e-06 "),
    ({"objects": [{"mesh": "t", "matrix": [1e-9, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}]},
     r"objects\[0\]\.matrix: the model matrix rounds to a singular one in Q16\.16: entry \[0\]\[0\] "
     r"= 1e-09 "),
    ({"objects": [{"mesh": "t"}], "camera": {"view": [1e-7, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0,
                                                      0, 0, -3, 1]}},
     r"camera\.view: the view matrix rounds to a singular one in Q16\.16: entry \[0\]\[0\] = 1e-07 "),
    ({"objects": [{"mesh": "t"}], "projection": {"type": "orthographic", "left": -1e30,
                                                 "right": 1e30}},
     r"projection: the projection matrix rounds to a singular one in Q16\.16: entry \[0\]\[0\] = "
     r"1e-30 \(from left, right\) " + _SMALL + r": the frame would be drawn flat or not at all"),
    ({"objects": [{"mesh": "t"}], "projection": {"type": "orthographic", "near": -1e30, "far": 1e30}},
     r"projection: .* entry \[2\]\[2\] = -1e-30 \(from near, far\) becomes 0"),
    ({"objects": [{"mesh": "t"}], "projection": {"fovy": 179.99999}},
     r"projection: .* entry \[0\]\[0\] = 8\.72665e-08 \(from fovy, aspect\) becomes 0"),
    ({"objects": [{"mesh": "t"}], "projection": {"near": 1e-30, "far": 1}},
     r"projection: .* entry \[2\]\[3\] = -2e-30 \(from near, far\) becomes 0"),
], ids=["scale", "scale-axis", "matrix", "view", "ortho-left-right",
        "ortho-near-far", "fovy", "near"])
def test_matrix_singular_in_q16_refused(doc: Dict[str, Any], match: str) -> None:
    """A tiny but valid value quantized to a Q16.16 matrix of zeros (or a singular one): the
    object, or the whole frame, was not drawn, and nothing said why."""
    with pytest.raises(InputError, match=r"^s\.json: " + match):
        _parse({"meshes": {"t": _TRI}, **doc})


def test_matrix_small_but_not_singular_in_q16_loads() -> None:
    """Entries that keep at least one Q16.16 step still load: a scale of 1e-5 is 1/65536."""
    sc = _parse({"meshes": {"t": _TRI}, "objects": [{"mesh": "t", "scale": 1e-5},
                                                   {"mesh": "t", "scale": [1, 0.001, 1]}],
                 "projection": {"type": "orthographic", "left": -1e4, "right": 1e4}})
    assert mx.to_q16(sc.objects[0].model)[0] == 1


def test_matrix_singular_as_given_loads() -> None:
    """A matrix singular as written (no entry lost to rounding) is meant: a planar shadow, an
    object flattened on purpose. It loads and is sent as given."""
    flat = [1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]  # y squashed to 0
    sc = _parse({"meshes": {"t": _TRI}, "objects": [{"mesh": "t", "matrix": flat}]})
    assert mx.to_q16(sc.objects[0].model)[5] == 0


def test_projection_singular_for_the_device_display() -> None:
    """Perspective without an aspect takes the device's: fovy 179.99 keeps its x scale at 1:1
    but rounds it to 0 on a 2048x1 display."""
    from types import SimpleNamespace

    sc = _parse({"meshes": {"t": _TRI}, "objects": [{"mesh": "t"}],
                 "projection": {"fovy": 179.99}})
    fs.check_limits(sc, SimpleNamespace(width=128, height=64), "s.json")
    with pytest.raises(InputError, match=r"s\.json: projection for the device's 2048x1 display: "
                                         r"the projection matrix rounds to a singular one in "
                                         r"Q16\.16: entry \[0\]\[0\] = "):
        fs.check_limits(sc, SimpleNamespace(width=2048, height=1), "s.json")


@pytest.mark.parametrize("doc, match", [
    ({"objects": [{"mesh": "t", "rotate": [20, 30, 0], "scale": 2e-5}]},
     r"objects\[0\]\.scale: the model matrix loses its shape in Q16\.16: entry \[0\]\[2\] = "
     r"9\.39693e-06 becomes 1\.52588e-05, .*: the object would be drawn distorted"),
    ({"objects": [{"mesh": "t", "matrix": [3e-5, 1e-5, 0, 0, -1e-5, 3e-5, 0, 0, 0, 0, 1e-4, 0,
                                           0, 0, 0, 1]}]},
     r"objects\[0\]\.matrix: the model matrix loses its shape in Q16\.16: entry \[\d\]\[\d\]"),
    ({"objects": [{"mesh": "t"}], "camera": {"view": [3e-5, 1e-5, 0, 0, -1e-5, 3e-5, 0, 0,
                                                      0, 0, 1e-4, 0, 0, 0, -3, 1]}},
     r"camera\.view: the view matrix loses its shape in Q16\.16: .*: the scene would be drawn "
     r"distorted"),
], ids=["rotated-scale", "matrix", "view"])
def test_matrix_distorted_in_q16_refused(doc: Dict[str, Any], match: str) -> None:
    """A 3x3 part a few Q16.16 steps wide kept a non-zero determinant but lost its shape: a
    rotated cube scaled by 2e-5 (1.3 steps) was drawn as a squashed box turned the wrong way,
    and nothing said why."""
    with pytest.raises(InputError, match=r"^s\.json: " + match):
        _parse({"meshes": {"t": _TRI}, **doc})


def test_matrix_small_with_its_shape_loads() -> None:
    """What keeps its shape within 1/64 loads: a uniform or axis scale (only the size
    rounds), a rotated scale of 1e-3, a rotation whose cosine is 6e-17."""
    sc = _parse({"meshes": {"t": _TRI}, "objects": [
        {"mesh": "t", "scale": 1e-5}, {"mesh": "t", "scale": [2e-5, 1, 3e-5]},
        {"mesh": "t", "rotate": [20, 30, 0], "scale": 1e-3}, {"mesh": "t", "rotate": [90, 0, 0]}]})
    assert len(sc.objects) == 4


@pytest.mark.parametrize("model, match", [
    ({"rotate": [20, 30, 0], "scale": 0.01}, r"loses its shape in Q16\.16: entry"),
    ({"scale": [0.004, 0.004, 1]}, r"is singular"),
], ids=["distorted", "singular"])
def test_view_times_model_lost_in_q16_refused(model: Dict[str, Any], match: str) -> None:
    """A view scaled by 1e-3 and a model by 1e-2 each keep their shape, but the device forms
    view * model in Q16.16 for lighting and culling, 6.5 steps wide: the lit object came out
    shaded as another shape, and nothing said why."""
    view = [1e-3, 0, 0, 0, 0, 1e-3, 0, 0, 0, 0, 1e-3, 0, 0, 0, -3e-3, 1]
    obj: Dict[str, Any] = {"mesh": "t", "name": "tiny", **model}
    doc = {"meshes": {"t": _TRI}, "objects": [obj], "camera": {"view": view}}
    with pytest.raises(InputError, match=r"^s\.json: objects\[0\] \(tiny\): view \* model, as "
                                         r"the device rounds it to Q16\.16, " + match):
        _parse(doc)
    obj["visible"] = False  # the device does not draw it
    _parse(doc)


_NO_Q16 = r"is outside the Q16\.16 range \(about \+-32768\)"


@pytest.mark.parametrize("doc, match", [
    ({"projection": {"fovy": 1e-310}},
     r"projection: fovy 1e-310, aspect 1 \(the display's\): the projection matrix: entry \[0\]\[0\] = "
     r"inf is not finite"),
    ({"projection": {"aspect": 1e-300}},
     r"projection: fovy 60, aspect 1e-300: the projection matrix: entry \[0\]\[0\] = 1\.73205e\+300 "
     + _NO_Q16),
    ({"projection": {"fovy": 1e-300}},
     r"projection: fovy 1e-300, aspect 1 \(the display's\): the projection matrix: entry \[0\]\[0\]"),
    ({"projection": {"near": 1e-300, "far": 1e-299}},
     r"projection: near 1e-300, far 1e-299: the projection matrix: entry \[2\]\[3\] comes out 0 "
     r"\(the numbers overflow or underflow a double\)"),
    ({"projection": {"type": "orthographic", "left": -1e-300, "right": 1e-300}},
     r"projection: left -1e-300, right 1e-300: the projection matrix: entry \[0\]\[0\] = 1e\+300 "),
    ({"projection": {"type": "orthographic", "bottom": 0, "top": 1e-10}},
     r"projection: bottom 0, top 1e-10: the projection matrix: entry \[1\]\[1\] = 2e\+10 "),
    ({"projection": {"type": "orthographic", "near": -1e308, "far": 1e308}},
     r"projection: near -1e\+308, far 1e\+308: the projection matrix: entry \[2\]\[2\] comes out 0"),
    ({"projection": {"matrix": [1e300] + [0] * 15}},
     r"projection: matrix: entry \[0\]\[0\] = 1e\+300 " + _NO_Q16),
    ({"camera": {"eye": [40000, 0, 3]}},
     r"camera: eye \[40000, 0, 3\], target \[0, 0, 0\]: the view matrix: entry \[2\]\[3\] = -40000 "
     + _NO_Q16),
    ({"camera": {"eye": [1e300, 0, 0]}},
     r"camera: eye \[1e\+300, 0, 0\], target \[0, 0, 0\]: the view matrix: entry \[2\]\[3\] = "
     r"-1e\+300 "),
    ({"camera": {"eye": [1e308, 0, 0], "target": [-1e308, 0, 0]}},
     r"camera: camera eye and target are too far apart"),
    ({"camera": {"view": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5e4, 0, 0, 1]}},
     r"camera: view matrix: entry \[0\]\[3\] = 50000 " + _NO_Q16),
], ids=["fovy-tiny", "aspect", "fovy", "near-underflow", "ortho-left-right", "ortho-bottom-top",
        "ortho-near-far", "matrix", "eye", "eye-huge", "eye-target-apart", "view"])
def test_projection_and_camera_outside_q16_name_their_fields(doc: Dict[str, Any], match: str) -> None:
    """far 1e308 said "projection: cannot quantize non-finite values" and aspect 1e-300 "values
    outside the Q16.16 range", naming no field; an eye at 1e300 was called "up vector parallel
    to the view direction", and an orthographic near, far of -1e308, 1e308 (a depth row of
    zeros, as a double overflowed) loaded."""
    with pytest.raises(InputError, match=r"^s\.json: " + match):
        _parse({"meshes": {"t": _TRI}, "objects": [{"mesh": "t"}], **doc})


def test_perspective_far_near_the_double_range_loads() -> None:
    """far 1e308 was refused: "entry [2][3] = -inf is not finite", as its 2 far near
    overflowed, though the entry is about -2 near (-0.2)."""
    sc = _parse({"meshes": {"t": _TRI}, "objects": [{"mesh": "t"}], "projection": {"far": 1e308}})
    assert mx.to_q16(sc.proj_matrix(128, 64))[14] == mx.q16(-0.2)


def test_projection_outside_q16_for_the_device_display_names_the_aspect() -> None:
    from types import SimpleNamespace

    sc = _parse({"meshes": {"t": _TRI}, "objects": [{"mesh": "t"}], "projection": {"fovy": 0.01}})
    with pytest.raises(InputError, match=r"s\.json: projection for the device's 1x2048 display: "
                                         r"fovy 0\.01, aspect 0\.000488281 \(the display's\): the "
                                         r"projection matrix: entry \[0\]\[0\] = 2\.34684e\+07 "
                                         + _NO_Q16):
        fs.check_limits(sc, SimpleNamespace(width=1, height=2048), "s.json")


_NOTHING = r" row is all zeros in Q16\.16: nothing would be drawn$"


@pytest.mark.parametrize("matrix, match", [
    ([0] * 16, r"the projection matrix's x" + _NOTHING),
    ([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 0]], r"the projection matrix's w, the last" + _NOTHING),
    ([[1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], r"the projection matrix's y" + _NOTHING),
    ([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1e-6, 0]],
     r"the projection matrix rounds to a singular one in Q16\.16: entry \[3\]\[2\] = 1e-06 "),
], ids=["zeros", "last-row", "y-row", "last-row-rounded"])
def test_projection_that_draws_nothing_refused(matrix: Any, match: str) -> None:
    """An all-zero "matrix" projection loaded as singular as given (meant) and drew nothing:
    with a zero x, y or last row, every clip x, y or w is 0."""
    with pytest.raises(InputError, match=r"^s\.json: projection: " + match):
        _parse({"meshes": {"t": _TRI}, "objects": [{"mesh": "t"}],
                "projection": {"type": "matrix", "matrix": matrix}})


def test_projection_with_a_zero_depth_row_loads() -> None:
    """A zero z row still draws (every depth the same): singular as given, meant."""
    flat = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1]]
    sc = _parse({"meshes": {"t": _TRI}, "objects": [{"mesh": "t"}],
                 "projection": {"type": "matrix", "matrix": flat}})
    assert sc.projection.m is not None and not sc.projection.m[2].any()

"""fixel.anim.load_gltf on malformed and unusual glTF files: every problem is an AnimError
naming the file and the glTF object at fault, never a bare Python exception or wrong data.
The files are write_gltf's arm (host/tests/animrig.py) with one thing changed."""
from __future__ import annotations

import base64
import math
import re
import urllib.parse
import warnings
from pathlib import Path
from typing import Any, Callable, Dict, List, Tuple

import numpy as np
import pytest

from animrig import (BONE_LEN, add_accessor, add_view, arm_arrays, arm_json, buffer_bytes, gltf_doc,
                     write_doc, write_glb, write_gltf, write_json)
from fixel import anim as fa
from fixel import mesh as fmesh

Doc = Dict[str, Any]


def _load(tmp_path: Path, change: Callable[[Doc], Any]) -> fa.Rig:
    doc = gltf_doc(tmp_path / "arm.gltf")
    change(doc)
    return fa.load(write_doc(tmp_path / "bad.gltf", doc))


def _prim(d: Doc) -> Doc:
    return d["meshes"][0]["primitives"][0]


@pytest.mark.parametrize("change, match", [
    (lambda d: _prim(d)["attributes"].update(POSITION=99),
     r"mesh 0 primitive 0 POSITION: no accessor 99 \(the file has 7\)"),
    (lambda d: _prim(d)["attributes"].update(POSITION=-1), r"mesh 0 primitive 0 POSITION: no accessor -1"),
    (lambda d: _prim(d)["attributes"].pop("POSITION"), r"mesh 0 primitive 0 has no POSITION"),
    (lambda d: d["skins"][0].update(inverseBindMatrices=7), r"skin 0 inverseBindMatrices: no accessor 7"),
    (lambda d: d["accessors"][0].update(bufferView=9), r"accessor 0: no bufferView 9"),
    (lambda d: d["bufferViews"][0].update(buffer=1), r"bufferView 0: no buffer 1 \(the file has 1\)"),
    (lambda d: d["nodes"][0].update(skin=1), r"node 0: no skin 1"),
    (lambda d: d["nodes"][0].update(mesh=1), r"node 0: no mesh 1"),
    (lambda d: d["meshes"][0].update(primitives=[]), r"mesh 0: no primitive 0 \(the mesh has 0\)"),
    (lambda d: d["skins"][0].update(joints=[1, 2, 9]), r"skin 0 joints: no node 9 \(the file has 4\)"),
    (lambda d: d["nodes"][1].update(children=[2, 9]), r"node 1 children: no node 9"),
    (lambda d: d["animations"][0]["channels"][0]["target"].update(node=42),
     r"animation 0 channel 0 target: no node 42"),
    (lambda d: d["animations"][0]["channels"][1].update(sampler=1),
     r"animation 0 channel 1: no sampler 1 \(the animation has 1\)"),
    (lambda d: d["animations"][0]["samplers"][0].update(input=30),
     r"animation 0 sampler 0 input: no accessor 30"),
], ids=["accessor", "accessor-negative", "no-position", "inverse-bind", "bufferView", "buffer",
        "skin", "mesh", "no-primitive", "joint", "child", "channel-node", "sampler", "sampler-input"])
def test_gltf_reference_out_of_range(tmp_path: Path, change: Callable[[Doc], Any], match: str) -> None:
    """An index to an object the file does not have escaped as an IndexError or a TypeError
    (a missing POSITION), a negative one took an object from the end of the list, and a
    child or channel node out of range was ignored."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: " + match):
        _load(tmp_path, change)



@pytest.mark.parametrize("change, match", [
    (lambda d: _prim(d)["attributes"].update(POSITION=10**400),
     r"mesh 0 primitive 0 POSITION: no accessor 1e\+400 \(the file has 7\)$"),
    (lambda d: d["accessors"][3].update(byteOffset=-10**400),
     r"accessor 3 byteOffset is -1e\+400; it must be an integer >= 0$"),
    (lambda d: d["bufferViews"][0].update(byteLength=10**400),
     r"bufferView 0 \(bytes 0\.\.1e\+400\) runs past the end of buffer 0 \(1208 bytes\)$"),
    (lambda d: d["accessors"][0].update(count=10**400),
     r"accessor 0 needs 1\.2e\+401 bytes of bufferView 0, which has 312$"),
    (lambda d: d["bufferViews"][0].update(byteStride=10**30),
     r"accessor 0 needs 2\.5e\+31 bytes of bufferView 0, which has 312$"),
    (lambda d: d["accessors"][0].update(sparse={"count": 10**400, "values": {"bufferView": 0},
                                                "indices": {"bufferView": 1, "componentType": 5123}}),
     r"accessor 0 sparse count 1e\+400 is more than the accessor's 26$"),
], ids=["accessor", "byte-offset", "view-length", "count", "stride", "sparse-count"])
def test_gltf_long_numbers_shortened_in_messages(tmp_path: Path, change: Callable[[Doc], Any],
                                                 match: str) -> None:
    """An index, offset, length, count or stride of 10**400 or 10**30 (JSON allows them) was
    printed with all its digits, or the bytes it needed were."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: " + match):
        _load(tmp_path, change)


def _reencode(d: Doc, encode: Callable[[bytes], str]) -> None:
    d["buffers"][0]["uri"] = encode(buffer_bytes(d))


@pytest.mark.parametrize("encode, match", [
    (lambda b: "data:application/octet-stream;base64," + base64.urlsafe_b64encode(b).decode(),
     r"buffer 0: the data: URI is not valid base64"),
    (lambda b: "data:;base64," + base64.b64encode(b).decode()[:-3],
     r"buffer 0: the data: URI is not valid base64"),
    (lambda b: "data:application/octet-stream;base64" + base64.b64encode(b).decode(),
     r"buffer 0: a data: URI needs a ','"),
], ids=["urlsafe-alphabet", "cut-short", "no-comma"])
def test_gltf_data_uri_not_base64(tmp_path: Path, encode: Callable[[bytes], str], match: str) -> None:
    """b64decode without validation dropped the characters outside the alphabet ('-' and '_'
    of the URL-safe one) and decoded the rest shifted; a cut-short string escaped as
    binascii.Error and a URI without its ',' as an IndexError."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: " + match):
        _load(tmp_path, lambda d: _reencode(d, encode))


def test_gltf_buffer_uris_percent_encoded(tmp_path: Path) -> None:
    """A data: URI without ';base64' holds percent-encoded bytes (RFC 2397) and a buffer file
    is a URI reference ('arm%20data.bin' names 'arm data.bin'): the first was taken for base64
    (binascii.Error or wrong bytes), the second was a missing file."""
    want = fa.load(write_gltf(tmp_path / "arm.gltf"))
    rig = _load(tmp_path, lambda d: _reencode(
        d, lambda b: "data:application/octet-stream," + urllib.parse.quote_from_bytes(b)))
    np.testing.assert_array_equal(rig.mesh.positions, want.mesh.positions)
    np.testing.assert_array_equal(rig.skin.weights, want.skin.weights)

    def external(d: Doc) -> None:
        (tmp_path / "arm data.bin").write_bytes(buffer_bytes(d))
        d["buffers"][0]["uri"] = "arm%20data.bin"

    rig = _load(tmp_path, external)
    np.testing.assert_array_equal(rig.skeleton.inverse_bind, want.skeleton.inverse_bind)


def _glb_doc(tmp_path: Path) -> Doc:
    """write_gltf's arm with its buffer 0 moved into the GLB's BIN chunk (no uri)."""
    doc = gltf_doc(tmp_path / "arm.gltf")
    doc["buffers"][0].pop("uri")
    return doc


def test_glb_only_buffer_0_takes_the_bin_chunk(tmp_path: Path) -> None:
    """Only the first buffer may refer to the GLB's BIN chunk (glTF 2.0, GLB-stored buffer):
    a second buffer without a uri was given the BIN chunk too, and its bufferViews read the
    bytes of buffer 0. It is an AnimError naming the buffer now."""
    want = fa.load(write_gltf(tmp_path / "arm.gltf"))
    doc = _glb_doc(tmp_path)
    data = buffer_bytes(gltf_doc(tmp_path / "arm.gltf"))
    rig = fa.load(write_glb(tmp_path / "arm.glb", doc, data))
    np.testing.assert_array_equal(rig.mesh.positions, want.mesh.positions)
    doc["buffers"].append({"byteLength": len(data)})
    doc["bufferViews"][0]["buffer"] = 1
    with pytest.raises(fa.AnimError, match=r"bad\.glb: buffer 1 has no uri: only buffer 0 may "
                                           r"refer to the GLB's binary chunk"):
        fa.load(write_glb(tmp_path / "bad.glb", doc, data))


@pytest.mark.parametrize("change, match", [
    (lambda d: d["accessors"][1].update(count=-3), r"accessor 1 count is -3; it must be an integer >= 1"),
    (lambda d: d["accessors"][2].update(count=0), r"accessor 2 count is 0"),
    (lambda d: d["accessors"][3].update(byteOffset=-16), r"accessor 3 byteOffset is -16"),
    (lambda d: d["bufferViews"][3].update(byteOffset=-16), r"bufferView 3 byteOffset is -16"),
    (lambda d: d["bufferViews"][0].update(byteStride=-4), r"bufferView 0 byteStride is -4"),
    (lambda d: d["bufferViews"][0].update(byteStride=4),
     r"accessor 0: bufferView 0 byteStride 4 is less than its 12-byte elements"),
    (lambda d: d["bufferViews"][3].update(byteLength=100),
     r"accessor 3 needs 416 bytes of bufferView 3, which has 100"),
    (lambda d: d["bufferViews"][6].update(byteLength=4000),
     r"bufferView 6 \(bytes 1176..5176\) runs past the end of buffer 0 \(1208 bytes\)"),
], ids=["count-negative", "count-zero", "offset-negative", "view-offset-negative",
        "stride-negative", "stride-overlaps", "past-its-view", "view-past-buffer"])
def test_gltf_accessor_layout(tmp_path: Path, change: Callable[[Doc], Any], match: str) -> None:
    """A negative count or stride escaped as ValueError, a negative byteOffset read the bytes
    before the view (or, with struct, counted from the buffer's end), a stride smaller than the
    element read overlapping elements, and an accessor was only checked against its buffer, so
    one longer than its bufferView read the next view's bytes: all without a word or with an
    unrelated error."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: " + match):
        _load(tmp_path, change)


def _sampler(d: Doc) -> Doc:
    return d["animations"][0]["samplers"][0]


def _times(d: Doc, times: List[float]) -> None:
    _sampler(d)["input"] = add_accessor(d, np.array(times), 5126, "SCALAR", "<f4",
                                        min=[min(times)], max=[max(times)])


@pytest.mark.parametrize("change, match", [
    (lambda d: d["accessors"][6].update(type="VEC3", count=2),
     r"animation 0 sampler 0 output \(accessor 6\) is VEC3 of float32; it must be VEC4 of float32 "
     r"or snorm8"),
    (lambda d: d["animations"][0]["channels"][0]["target"].update(path="translation"),
     r"animation 0 sampler 0 output \(accessor 6\) is VEC4 of float32; it must be VEC3 of float32"),
    (lambda d: d["accessors"][0].update(type="VEC4", count=19),
     r"mesh 0 primitive 0 POSITION \(accessor 0\) is VEC4 of float32; it must be VEC3"),
    (lambda d: d["accessors"][4].update(type="VEC4", count=12),
     r"skin 0 inverseBindMatrices \(accessor 4\) is VEC4 of float32; it must be MAT4 of float32"),
    (lambda d: _times(d, [0.0, 1.0, 2.0]),
     r"animation 0 sampler 0: 3 key times but 2 rotation values \(one per key\)"),
    (lambda d: _times(d, [2.0, 0.0]),
     r"animation 0 sampler 0 input: key times must be finite and increase strictly"),
    (lambda d: _times(d, [-0.5, 2.0]),
     r"animation 0 sampler 0 input: key time -0\.5 is negative; glTF key times are >= 0"),
], ids=["rotation-vec3", "translation-vec4", "position-vec4", "inverse-bind-vec4",
        "times-more-than-values", "times-decreasing", "times-negative"])
def test_gltf_accessor_kinds(tmp_path: Path, change: Callable[[Doc], Any], match: str) -> None:
    """Accessors were read whatever their type: rotations as VEC3 escaped as IndexError, a
    translation channel took VEC4 values, POSITION as VEC4 ended in 'cannot reshape', twelve
    VEC4 were taken for three inverse bind matrices, a sampler with more times than values
    escaped as IndexError, decreasing times were sorted away from their values, and negative
    times (the spec asks for >= 0) loaded."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: " + match):
        _load(tmp_path, change)


def test_gltf_zero_rotation_key_named_by_its_sampler(tmp_path: Path) -> None:
    """A rotation key (0, 0, 0, 0) was refused as "bone 1: a rotation key is zero or not
    finite": neither the sampler nor the key was named."""
    def zero(d: Doc) -> None:
        q = np.array([[0, 0, 0, 1], [0, 0, 0, 0]])
        _sampler(d)["output"] = add_accessor(d, q, 5126, "VEC4", "<f4")

    with pytest.raises(fa.AnimError, match=r"bad\.gltf: animation 0 sampler 0 output: rotation "
                                           r"value 1 \(x y z w 0 0 0 0\) is zero"):
        _load(tmp_path, zero)


def test_gltf_keys_at_0_only_are_a_still_pose(tmp_path: Path) -> None:
    """One key at time 0 per channel: a still pose of duration 0, as in a JSON rig."""
    def one_key(d: Doc) -> None:
        _times(d, [0.0])
        q = [[0, 0, math.sin(math.pi / 8), math.cos(math.pi / 8)]]
        _sampler(d)["output"] = add_accessor(d, np.array(q), 5126, "VEC4", "<f4")

    rig = _load(tmp_path, one_key)
    assert rig.animation is not None and rig.animation.duration == 0
    np.testing.assert_allclose(rig.animation.sample(1.3)[1][:4],
                               [math.cos(math.pi / 8), 0, 0, math.sin(math.pi / 8)], atol=1e-6)


@pytest.mark.parametrize("accessor, count", [(0, 10**10), (5, 10**12), (4, 2**20 + 1)],
                         ids=["positions", "times", "matrices"])
def test_gltf_huge_count_without_a_buffer_view_refused(tmp_path: Path, accessor: int,
                                                       count: int) -> None:
    """An accessor without a bufferView is all zeros (or sparse), so its count is bounded by
    no buffer: a count of 10**10 raised a bare MemoryError from numpy (224 GiB of zeros)."""
    def huge(d: Doc) -> None:
        d["accessors"][accessor].pop("bufferView")
        d["accessors"][accessor]["count"] = count

    with pytest.raises(fa.AnimError, match=r"bad\.gltf: .*\(accessor %d\): count %s without a "
                       r"bufferView \(elements of zeros, or sparse\); this loader takes up to "
                       r"1048576 such elements$" % (accessor, re.escape(fa._show(count)))):
        _load(tmp_path, huge)


def test_gltf_count_without_a_buffer_view_at_the_limit_reads_zeros(tmp_path: Path) -> None:
    def zeros(d: Doc) -> None:
        _sampler(d)["input"] = add_accessor(d, np.array([0.0, 1.0]), 5126, "SCALAR", "<f4")
        ib = np.tile(np.eye(4), (2**20, 1, 1))
        d["accessors"][4] = {"componentType": 5126, "count": 2**20, "type": "MAT4",
                             "sparse": {"count": 3, "indices": {"bufferView": add_view(
                                 d, np.arange(3, dtype="<u1").tobytes()), "componentType": 5121},
                                 "values": {"bufferView": add_view(
                                     d, ib[:3].transpose(0, 2, 1).astype("<f4").tobytes())}}}

    rig = _load(tmp_path, zeros)
    np.testing.assert_allclose(rig.skeleton.inverse_bind, np.tile(np.eye(4), (3, 1, 1)))


def test_gltf_more_inverse_bind_matrices_than_joints(tmp_path: Path) -> None:
    """The spec allows an inverseBindMatrices accessor with more elements than the skin has
    joints (the first ones are the joints'); such a file was refused ('4 inverse bind matrices
    for 3 bones')."""
    def extra(d: Doc) -> None:
        ib = np.tile(np.eye(4), (4, 1, 1))
        ib[:, 3, :3] = [[0, 0, 0], [-1, 0, 0], [-2, 0, 0], [7, 7, 7]]  # column-major rows
        d["skins"][0]["inverseBindMatrices"] = add_accessor(d, ib.reshape(4, 16), 5126, "MAT4", "<f4")

    rig = _load(tmp_path, extra)
    assert rig.skeleton.inverse_bind.shape == (3, 4, 4)
    np.testing.assert_allclose(rig.skeleton.inverse_bind[2][:3, 3], [-2, 0, 0])


@pytest.mark.parametrize("change, match", [
    (lambda d: _prim(d).update(mode=5), r"mesh 0 primitive 0 has mode 5; only triangle lists \(4\)"),
    (lambda d: _prim(d).update(mode=1), r"mesh 0 primitive 0 has mode 1"),
    (lambda d: d["accessors"][1].update(count=71),
     r"mesh 0 primitive 0: 71 indices is not a whole number of triangles"),
    (lambda d: _prim(d).pop("indices"), r"mesh 0 primitive 0: 26 vertices is not a whole number"),
], ids=["strip", "lines", "indices", "no-indices"])
def test_gltf_primitive_not_triangle_list(tmp_path: Path, change: Callable[[Doc], Any], match: str) -> None:
    """Triangle strips and lines were drawn as a triangle list (wrong triangles, no word); an
    index or vertex count not a multiple of 3 escaped as ValueError ('cannot reshape')."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: " + match):
        _load(tmp_path, change)


def test_gltf_normalized_signed_rotations(tmp_path: Path) -> None:
    """Rotations stored as snorm16 (normalized SHORT, as quantizing exporters write them) were
    read as raw integers: quaternions of length 32767, which slerp took for nearly equal ones
    and blended linearly, so a key of the translation track between two rotation keys got
    10.8 degrees of bone 1's half-turn instead of 11.25."""
    def snorm(d: Doc) -> None:
        q = np.array([[0, 0, 0, 1], [0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4)]])
        _sampler(d)["output"] = add_accessor(d, np.round(q * 32767), 5122, "VEC4", "<i2",
                                             normalized=True)
        t = add_accessor(d, np.array([0.0, 0.5, 2.0]), 5126, "SCALAR", "<f4", min=[0.0], max=[2.0])
        v = add_accessor(d, np.tile([BONE_LEN, 0, 0], (3, 1)), 5126, "VEC3", "<f4")
        d["animations"][0]["samplers"].append({"input": t, "output": v, "interpolation": "LINEAR"})
        d["animations"][0]["channels"].append({"sampler": 1, "target": {"node": 2, "path": "translation"}})

    rig = _load(tmp_path, snorm)
    h = math.radians(22.5) / 2
    assert rig.animation is not None
    np.testing.assert_allclose(rig.animation.sample(0.5)[1][:4], [math.cos(h), 0, 0, math.sin(h)],
                               atol=1e-4)
    np.testing.assert_allclose(rig.animation.sample(2.0, loop=False)[2][:4],
                               [math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)], atol=1e-4)


def test_gltf_step_sampler_holds_its_keys(tmp_path: Path) -> None:
    """A STEP sampler was accepted and then interpolated like a LINEAR one: halfway between
    its keys bone 1 was turned 45 degrees, where STEP holds the first key (no turn) until the
    second."""
    rig = _load(tmp_path, lambda d: _sampler(d).update(interpolation="STEP"))
    assert rig.animation is not None
    np.testing.assert_allclose(rig.animation.sample(1.0)[1][:4], [1, 0, 0, 0], atol=1e-9)
    np.testing.assert_allclose(rig.animation.sample(1.999)[2][:4], [1, 0, 0, 0], atol=1e-9)
    q90 = [math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)]
    np.testing.assert_allclose(rig.animation.sample(2.0, loop=False)[1][:4], q90, atol=1e-6)


def test_gltf_cubic_spline_refused_naming_the_sampler(tmp_path: Path) -> None:
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: animation 0 sampler 0: interpolation "
                                           r"CUBICSPLINE is not supported \(LINEAR or STEP\)"):
        _load(tmp_path, lambda d: _sampler(d).update(interpolation="CUBICSPLINE"))


def _sparse_positions(d: Doc, indices: List[int], values: np.ndarray) -> None:
    i = add_view(d, np.asarray(indices, dtype="<u2").tobytes())
    v = add_view(d, np.asarray(values, dtype="<f4").tobytes())
    d["accessors"][0]["sparse"] = {"count": len(indices),
                                   "indices": {"bufferView": i, "componentType": 5123},
                                   "values": {"bufferView": v}}


def test_gltf_sparse_accessor(tmp_path: Path) -> None:
    """accessor.sparse was ignored: the vertices it moves kept the positions of the dense
    data, without a word. Its values now replace them, and indices that do not increase
    strictly are an AnimError."""
    moved = np.array([[0.5, 0.3, 0.0], [2.5, -0.4, 0.1]])
    rig = _load(tmp_path, lambda d: _sparse_positions(d, [3, 20], moved))
    want = fa.load(write_gltf(tmp_path / "arm.gltf")).mesh.positions.copy()
    want[[3, 20]] = moved
    np.testing.assert_allclose(rig.mesh.positions, want, atol=1e-7)
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: accessor 0 sparse indices must increase "
                                           r"strictly and be below 26"):
        _load(tmp_path, lambda d: _sparse_positions(d, [20, 3], moved))


def test_gltf_joint_listed_twice(tmp_path: Path) -> None:
    """A skin listing a node twice (the spec wants them unique) loaded as two bones, the second
    given the first's parent and never animated (channels went to the first)."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: skin 0 joints: node 2 is listed twice"):
        _load(tmp_path, lambda d: d["skins"][0].update(joints=[1, 2, 2]))


def _add_primitive(d: Doc, shift: Tuple[float, float, float] = (0.0, 0.0, 1.0), skin: bool = True,
                   normals: bool = False) -> Doc:
    """A second primitive in the skinned mesh: the arm again, moved by shift, with its own
    accessors (its indices count from its own first vertex, as glTF has them)."""
    pos, tris, joints, weights = arm_arrays()
    attrs = {"POSITION": add_accessor(d, pos + shift, 5126, "VEC3", "<f4",
                                      min=(pos + shift).min(axis=0).tolist(),
                                      max=(pos + shift).max(axis=0).tolist())}
    if skin:
        attrs["JOINTS_0"] = add_accessor(d, joints, 5121, "VEC4", "u1")
        attrs["WEIGHTS_0"] = add_accessor(d, weights, 5126, "VEC4", "<f4")
    if normals:
        attrs["NORMAL"] = add_accessor(d, np.tile([0.0, 0.0, 1.0], (len(pos), 1)), 5126, "VEC3", "<f4")
    prim = {"attributes": attrs, "indices": add_accessor(d, tris.reshape(-1), 5123, "SCALAR", "<u2")}
    d["meshes"][0]["primitives"].append(prim)
    return prim


def test_gltf_all_primitives_of_the_mesh_load(tmp_path: Path) -> None:
    """Only the mesh's first primitive was read: a second one (another part of the model, often
    with its own material) was dropped without a word. The primitives now load as one mesh,
    the second's vertices after the first's and its indices offset by them, and skin alike."""
    one = fa.load(write_gltf(tmp_path / "arm.gltf"))
    rig = _load(tmp_path, _add_primitive)
    v, t = one.mesh.vertex_count, one.mesh.triangle_count
    assert (rig.mesh.vertex_count, rig.mesh.triangle_count) == (2 * v, 2 * t)
    np.testing.assert_allclose(rig.mesh.positions[v:], one.mesh.positions + [0, 0, 1], atol=1e-6)
    np.testing.assert_array_equal(rig.mesh.indices[t:], one.mesh.indices + v)
    np.testing.assert_array_equal(rig.skin.joints[v:], one.skin.joints)
    assert rig.animation is not None
    poses = rig.animation.sample(1.3)
    got = fa.skin_positions(rig, fa.compose(rig.skeleton, poses))
    want = fa.skin_positions(one, fa.compose(one.skeleton, poses))
    np.testing.assert_allclose(got[:v], want, atol=1e-6)
    np.testing.assert_allclose(got[v:] - got[:v], np.tile([0, 0, 1.0], (v, 1)), atol=1e-6)


def test_gltf_primitive_normals_where_another_has_none(tmp_path: Path) -> None:
    """A primitive without NORMAL beside one with them gets its own computed normals (those it
    would get alone), the other keeps the file's."""
    rig = _load(tmp_path, lambda d: _add_primitive(d, normals=True))
    v = rig.mesh.vertex_count // 2
    assert rig.mesh.normals is not None
    np.testing.assert_allclose(rig.mesh.normals[v:], np.tile([0, 0, 1.0], (v, 1)))
    alone = fmesh.compute_normals(rig.mesh.positions[:v], rig.mesh.indices[:rig.mesh.triangle_count // 2])
    np.testing.assert_allclose(rig.mesh.normals[:v], alone)


@pytest.mark.parametrize("change, match", [
    (lambda d: _add_primitive(d, skin=False),
     r"mesh 0 primitive 1 of the skinned mesh has no JOINTS_0 / WEIGHTS_0"),
    (lambda d: _add_primitive(d).update(mode=0), r"mesh 0 primitive 1 has mode 0"),
    (lambda d: d["accessors"][_add_primitive(d)["attributes"]["JOINTS_0"]].update(count=20),
     r"mesh 0 primitive 1 JOINTS_0 \(accessor 8\) has 20 elements, POSITION has 26"),
], ids=["no-skin", "points", "short-joints"])
def test_gltf_primitive_that_cannot_be_merged(tmp_path: Path, change: Callable[[Doc], Any],
                                              match: str) -> None:
    """A second primitive without bones, not a triangle list, or with fewer joints than
    vertices cannot join the first one faithfully: refused, naming it (it was dropped)."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: " + match):
        _load(tmp_path, change)


def test_gltf_two_channels_on_one_target(tmp_path: Path) -> None:
    """Two channels of an animation on the same node and path (the spec forbids it): the last
    one silently replaced the first. Refused, naming both channels, the node and the path;
    the same node's rotation and translation on two channels still load."""
    def second(d: Doc, target_path: str) -> None:
        t = add_accessor(d, np.array([0.0, 1.0]), 5126, "SCALAR", "<f4", min=[0.0], max=[1.0])
        v = (add_accessor(d, np.array([[0, 0, 0, 1.0], [0, 0, 1, 0]]), 5126, "VEC4", "<f4")
             if target_path == "rotation" else
             add_accessor(d, np.tile([BONE_LEN, 0, 0], (2, 1)), 5126, "VEC3", "<f4"))
        d["animations"][0]["samplers"].append({"input": t, "output": v})
        d["animations"][0]["channels"].append({"sampler": 1, "target": {"node": 2, "path": target_path}})

    with pytest.raises(fa.AnimError, match=r"bad\.gltf: animation 0 channels 0 and 2 both animate "
                                           r"the rotation of node 2"):
        _load(tmp_path, lambda d: second(d, "rotation"))
    rig = _load(tmp_path, lambda d: second(d, "translation"))
    assert rig.skeleton.bone_count == 3


def _positions(d: Doc, k: int, change: Callable[[np.ndarray], Any]) -> None:
    """Primitive k's POSITION replaced by the arm's, changed."""
    pos: np.ndarray = arm_arrays()[0].astype(np.float64)
    change(pos)
    d["meshes"][0]["primitives"][k]["attributes"]["POSITION"] = add_accessor(d, pos, 5126, "VEC3", "<f4")


def _indices(d: Doc, k: int, idx: List[int]) -> None:
    d["meshes"][0]["primitives"][k]["indices"] = add_accessor(d, np.array(idx), 5123, "SCALAR", "<u2")


def _with_primitive(d: Doc) -> Doc:
    """d with a second primitive added."""
    _add_primitive(d)
    return d


def _normals(d: Doc, k: int, n: np.ndarray) -> None:
    d["meshes"][0]["primitives"][k]["attributes"]["NORMAL"] = add_accessor(d, n, 5126, "VEC3", "<f4")


@pytest.mark.parametrize("change, match", [
    (lambda d: _positions(d, 0, lambda p: p.__setitem__((3, 0), np.nan)),
     r"mesh 0 primitive 0 POSITION \(accessor 7\): vertex 3 is \(nan, 0\.1, 0\), not finite"),
    (lambda d: _positions(_with_primitive(d), 1, lambda p: p.__setitem__((5, 2), np.inf)),
     r"mesh 0 primitive 1 POSITION \(accessor 11\): vertex 5 is \(.*, inf\), not finite"),
    (lambda d: _positions(d, 0, lambda p: p.__setitem__((4, 1), 20000.0)),
     r"mesh 0 primitive 0 POSITION \(accessor 7\): vertex 4 is \(0\.5, 20000, 0\), beyond the "
     r"\+-16384 a device mesh holds"),
    (lambda d: _indices(d, 0, [0, 1, 2, 3, 40, 2]),
     r"mesh 0 primitive 0 indices \(accessor 7\): element 4 is vertex 40, but POSITION has 26"),
    (lambda d: _indices(_with_primitive(d), 1, [0, 1, 26]),
     r"mesh 0 primitive 1 indices \(accessor 11\): element 2 is vertex 26, but POSITION has 26"),
    (lambda d: _normals(d, 0, np.tile([0, 0, 1.0], (5, 1))),
     r"mesh 0 primitive 0 NORMAL \(accessor 7\) has 5 elements, POSITION has 26"),
    (lambda d: _normals(d, 0, np.tile([0, np.nan, 1.0], (26, 1))),
     r"mesh 0 primitive 0 NORMAL \(accessor 7\): vertex 0 is \(0, nan, 1\), not finite"),
], ids=["position-nan", "position-inf-second-primitive", "position-too-far", "index-out",
        "index-out-second-primitive", "normal-count", "normal-nan"])
def test_gltf_mesh_errors_name_the_primitive(tmp_path: Path, change: Callable[[Doc], Any],
                                             match: str) -> None:
    """The mesh's own checks (fixel.mesh) raised an InputError that named only the file
    ('bad.gltf: vertex 3 has a non-finite coordinate'), not the mesh, primitive or accessor,
    and a position beyond what the device holds passed the loader, to be refused later with
    advice for plain meshes ('drop --no-fit'). Each is now an AnimError naming the glTF object
    (the same exit code 2 in the CLI)."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: " + match):
        _load(tmp_path, change)


def test_json_rig_mesh_error_is_an_anim_error(tmp_path: Path) -> None:
    """In an animation JSON file too, a bad mesh was an InputError rather than an AnimError."""
    data = arm_json()
    data["mesh"]["indices"][2] = [0, 1, 99]
    with pytest.raises(fa.AnimError, match=r"arm\.json: triangle 2 refers to vertex 99"):
        fa.load(write_json(tmp_path / "arm.json", data))


def test_cli_gltf_mesh_error_exit_code(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """The CLI still exits with 2 (an input file that fails validation) before any device is
    opened, now with the primitive and accessor in its message."""
    from fixel.cli import main

    doc = gltf_doc(tmp_path / "arm.gltf")
    _indices(doc, 0, [0, 1, 40])
    bad = write_doc(tmp_path / "bad.gltf", doc)
    code = main(["stream", "--anim", str(bad), "--port", "socket://127.0.0.1:9", "--frames", "1"])
    assert code == 2
    assert "bad.gltf: mesh 0 primitive 0 indices (accessor 7): element 2 is vertex 40" in capsys.readouterr().err


def test_gltf_required_extension_refused(tmp_path: Path) -> None:
    """A file listing extensionsRequired (here Draco compression: the accessors have no
    bufferView, their data is in the primitive's extension) loaded as if it had none, every
    position read as zero (the spec's value for an accessor without a bufferView). A client
    that does not read a required extension must not load the file; one only used loads."""
    def draco(d: Doc) -> None:
        d["extensionsUsed"] = d["extensionsRequired"] = ["KHR_draco_mesh_compression"]
        d["accessors"][0].pop("bufferView")
        _prim(d)["extensions"] = {"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}}

    with pytest.raises(fa.AnimError, match=r"bad\.gltf: the file requires the glTF extension "
                                           r"KHR_draco_mesh_compression, which this loader does not read"):
        _load(tmp_path, draco)
    rig = _load(tmp_path, lambda d: d.update(extensionsUsed=["KHR_materials_unlit"]))
    assert rig.mesh.vertex_count == 26


def _inverse_bind(d: Doc, change: Callable[[np.ndarray], Any]) -> None:
    ib = np.tile(np.eye(4), (3, 1, 1))
    for i in range(3):
        ib[i][:3, 3] = [-i * BONE_LEN, 0, 0]
    change(ib)
    d["skins"][0]["inverseBindMatrices"] = add_accessor(d, ib.transpose(0, 2, 1).reshape(3, 16),
                                                        5126, "MAT4", "<f4")


def _translation_keys(d: Doc, values: List[List[float]]) -> None:
    t = add_accessor(d, np.array([0.0, 1.0]), 5126, "SCALAR", "<f4", min=[0.0], max=[1.0])
    v = add_accessor(d, np.array(values), 5126, "VEC3", "<f4")
    d["animations"][0]["samplers"].append({"input": t, "output": v})
    d["animations"][0]["channels"].append({"sampler": 1, "target": {"node": 2, "path": "translation"}})


@pytest.mark.parametrize("change, match", [
    (lambda d: _inverse_bind(d, lambda ib: ib.__setitem__((1, 0, 0), np.nan)),
     r"skin 0 inverseBindMatrices \(accessor 7\): matrix 1 is not finite"),
    (lambda d: _inverse_bind(d, lambda ib: ib.__setitem__((2, 1, 3), 40000.0)),
     r"bone 2: the inverse bind matrix reaches 40000, beyond the \+-32768 that Q16\.16 holds"),
    (lambda d: _translation_keys(d, [[1, 0, 0], [np.nan, 0, 0]]),
     r"animation 0 sampler 1 output: translation value 1 is not finite"),
    (lambda d: _translation_keys(d, [[1, 0, 0], [50000, 0, 0]]),
     r"bone 1: a translation key reaches 50000, beyond the \+-32768"),
    (lambda d: d["nodes"][3].update(translation=[1.0, float("nan"), 0.0]),
     r"node 3: its rotation, translation or scale is not finite"),
], ids=["inverse-bind-nan", "inverse-bind-too-far", "key-nan", "key-too-far", "node-nan"])
def test_gltf_numbers_the_device_cannot_take(tmp_path: Path, change: Callable[[Doc], Any],
                                             match: str) -> None:
    """A non-finite inverse bind matrix, key or joint translation, or one beyond Q16.16, loaded
    without a word and failed only on the wire, in upload or send_pose once the device was
    opened ('cannot quantize non-finite values', exit code 4). Refused at load, named."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: " + match):
        _load(tmp_path, change)


@pytest.mark.parametrize("change, match", [
    (lambda d: d["nodes"][2].update(rotation=[0, 0, 0, 0]),
     r"node 2: its rotation \(x y z w 0 0 0 0\) is zero; a rotation is a quaternion of length 1"),
    (lambda d: d["nodes"][2].update(rotation=[0, 0, 0, 0]) or d["animations"][0]["channels"].pop(0),
     r"node 2: its rotation \(x y z w 0 0 0 0\) is zero; a rotation is a quaternion of length 1"),
    (lambda d: d["nodes"][3].update(matrix=[math.nan] * 16), r"node 3: its matrix is not finite"),
], ids=["animated-joint", "joint-at-rest", "matrix-nan"])
def test_gltf_node_rotation_zero_or_matrix_nan_refused(tmp_path: Path, change: Callable[[Doc], Any],
                                                       match: str) -> None:
    """A joint's rotation (0, 0, 0, 0) was normalized with numpy's RuntimeWarning into a NaN
    rest pose: with the joint animated the file loaded, its Skeleton.rest NaN; at rest it was
    refused as "bone 1: rotation key 0 ... is zero", a key the file does not have. A NaN
    matrix warned in numpy's determinant before it was refused."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(fa.AnimError, match=r"bad\.gltf: " + match + "$"):
            _load(tmp_path, change)


def test_gltf_node_with_two_parents_refused(tmp_path: Path) -> None:
    """A node listed among the children of two nodes took the last one as its parent: the
    arm's last bone, also a child of a node after the bones, loaded as a root (parents
    [-1, 0, -1]) without a word."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: node 3 is a child of nodes 2 and 4; a node "
                                           r"has one parent \(glTF's nodes form trees\)$"):
        _load(tmp_path, lambda d: d["nodes"].append({"children": [3]}))


def _chain(d: Doc, count: int) -> None:
    """count more joints, each a child of the one before, below the arm's last bone (node 3),
    listed in the skin leaf first."""
    first = len(d["nodes"])
    d["nodes"][3]["children"] = [first]
    d["nodes"] += [{"translation": [0.01, 0, 0], "children": [first + k + 1]} for k in range(count - 1)]
    d["nodes"].append({"translation": [0.01, 0, 0]})
    d["skins"][0]["joints"] += list(range(first + count - 1, first - 1, -1))


@pytest.mark.parametrize("change, match", [
    (lambda d: d["nodes"][3].update(children=[1]),
     r"the node hierarchy has a cycle above joint node 1$"),
    (lambda d: d["nodes"][3].update(children=[4]) or d["nodes"].append({"children": [1]}),
     r"the node hierarchy has a cycle above joint node 1$"),
    (lambda d: _chain(d, 1200), r"skin 0: 1203 joints, but a device skeleton holds at most 32 bones$"),
], ids=["joints", "through-a-node", "chain"])
def test_gltf_joint_cycle_or_long_chain_refused(tmp_path: Path, change: Callable[[Doc], Any],
                                                match: str) -> None:
    """A cycle of the node tree through the joints (node 3, the last bone, a parent of the
    first), and a chain of 1200 joints listed leaf first, raised a bare RecursionError from the
    walk that takes the nodes between joints into the bones."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: " + match):
        _load(tmp_path, change)


def test_cli_json_rig_translation_beyond_q16(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """An animation JSON key translation of 1e6: the CLI connected first and failed when it
    sent the pose; now it exits with 2 before opening any device."""
    from fixel.cli import main

    data = arm_json()
    data["animation"]["tracks"][0]["keys"][1]["translate"] = [1e6, 0, 0]
    rig = write_json(tmp_path / "arm.json", data)
    code = main(["stream", "--anim", str(rig), "--port", "socket://127.0.0.1:9", "--frames", "1"])
    assert code == 2
    assert "arm.json: bone 1: a translation key reaches 1e+06" in capsys.readouterr().err


def test_inverse_bind_matrix_not_affine(tmp_path: Path) -> None:
    """An inverse bind matrix whose last row is not (0, 0, 0, 1) (a projective one) loaded and
    lost that row on the wire (SET_BIND carries the upper 3x4), so the rig skinned with another
    matrix than the file's, without a word; in glTF and in animation JSON."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: bone 1: the inverse bind matrix's last "
                                           r"row is \(0\.5, 0, 0, 1\), not \(0, 0, 0, 1\)"):
        _load(tmp_path, lambda d: _inverse_bind(d, lambda ib: ib.__setitem__((1, 3, 0), 0.5)))
    data = arm_json()
    del data["bones"][2]["bind_translate"]  # a bone takes bind or bind_translate
    data["bones"][2]["bind"] = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -2, 0, 0, 2]  # column-major
    with pytest.raises(fa.AnimError, match=r"arm\.json: bone 2: the inverse bind matrix's last "
                                           r"row is \(0, 0, 0, 2\)"):
        fa.load(write_json(tmp_path / "arm.json", data))


def test_gltf_more_than_four_bones_per_vertex(tmp_path: Path) -> None:
    """JOINTS_1 / WEIGHTS_1 (bones five to eight of a vertex) were not read: with small weights
    there the first four still summed to one within the tolerance and were renormalized, and
    the vertices skinned without those bones, without a word. Refused naming the accessor;
    a WEIGHTS_1 of zeros only (exporters write them) still loads."""
    def second_set(d: Doc, w1: float) -> None:
        w = np.zeros((26, 4))
        w[7, 0] = w1
        _prim(d)["attributes"].update(JOINTS_1=add_accessor(d, np.full((26, 4), 2), 5121, "VEC4", "u1"),
                                      WEIGHTS_1=add_accessor(d, w, 5126, "VEC4", "<f4"))

    with pytest.raises(fa.AnimError, match=r"bad\.gltf: mesh 0 primitive 0 WEIGHTS_1 \(accessor 8\): "
                                           r"vertex 7 has more than four bones"):
        _load(tmp_path, lambda d: second_set(d, 0.001))
    assert _load(tmp_path, lambda d: second_set(d, 0.0)).mesh.vertex_count == 26


def _morph_target(d: Doc) -> None:
    _prim(d)["targets"] = [{"POSITION": add_accessor(d, np.tile([0, 0.5, 0], (26, 1)), 5126, "VEC3", "<f4")}]


def test_gltf_morph_targets_in_use_refused(tmp_path: Path) -> None:
    """Morph targets were not read, so a mesh whose default target weights are not zero, or
    whose weights the animation moves, loaded in its base shape: every vertex 0.5 away from
    where glTF draws it, without a word. Refused; targets whose weights stay zero still load."""
    def weighted(d: Doc) -> None:
        _morph_target(d)
        d["meshes"][0]["weights"] = [1.0]

    def animated(d: Doc) -> None:
        _morph_target(d)
        t = add_accessor(d, np.array([0.0, 1.0]), 5126, "SCALAR", "<f4", min=[0.0], max=[1.0])
        v = add_accessor(d, np.array([[0.0], [1.0]]), 5126, "SCALAR", "<f4")
        d["animations"][0]["samplers"].append({"input": t, "output": v})
        d["animations"][0]["channels"].append({"sampler": 1, "target": {"node": 0, "path": "weights"}})

    with pytest.raises(fa.AnimError, match=r"bad\.gltf: mesh 0 has morph targets with weights "
                                           r"\[1\.0\]; morph targets are not read"):
        _load(tmp_path, weighted)
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: animation 0 channel 2 animates the morph "
                                           r"target weights of node 0"):
        _load(tmp_path, animated)
    assert _load(tmp_path, _morph_target).mesh.vertex_count == 26


@pytest.mark.parametrize("asset, match", [
    ({"version": "3.0"}, r"bad\.gltf: the file is glTF 3\.0 \(asset\.version\); this loader reads glTF 2\.x"),
    ({"version": "1.0"}, r"bad\.gltf: the file is glTF 1\.0 \(asset\.version\); this loader reads glTF 2\.x"),
    ({"version": "3.1", "minVersion": "3.0"},
     r"bad\.gltf: the file requires glTF 3\.0 \(asset\.minVersion\); this loader reads glTF 2\.0"),
    ({"version": "2.1", "minVersion": "2.1"},
     r"bad\.gltf: the file requires glTF 2\.1 \(asset\.minVersion\); this loader reads glTF 2\.0"),
    ({"version": "two"}, r"bad\.gltf: asset\.version 'two' is not MAJOR\.MINOR"),
    ({"version": 2}, r"bad\.gltf: asset\.version '?2'? is not MAJOR\.MINOR"),
    ({"version": "2.0", "minVersion": "2"}, r"bad\.gltf: asset\.minVersion '2' is not MAJOR\.MINOR"),
], ids=["major-3", "major-1", "min-3.0", "min-2.1", "version-word", "version-number", "min-no-minor"])
def test_gltf_version_not_read_refused(tmp_path: Path, asset: Doc, match: str) -> None:
    """asset.version and asset.minVersion were not looked at: a file of another major version
    (or requiring a newer 2.x) was read as glTF 2.0, its data taken as if laid out the same."""
    with pytest.raises(fa.AnimError, match=match):
        _load(tmp_path, lambda d: d.update(asset=asset))


@pytest.mark.parametrize("asset", [{"version": "2.0"}, {"version": "2.1"}, {"version": "2.7", "minVersion": "2.0"}])
def test_gltf_later_2x_versions_load(tmp_path: Path, asset: Doc) -> None:
    """A later 2.x is meant to be read by a 2.0 loader, unless its minVersion asks for more."""
    assert _load(tmp_path, lambda d: d.update(asset=asset)).mesh.vertex_count == 26


@pytest.mark.parametrize("prop, value", [
    ("translation", [1.0, 2.0]), ("rotation", [0.0, 0.0, 1.0]), ("matrix", [1.0, 0.0]),
    ("scale", [1.0, 1.0]), ("translation", [1.0, 2.0, 3.0, 4.0]),
])
def test_gltf_node_transform_of_the_wrong_length(tmp_path: Path, prop: str, value: List[float]) -> None:
    """A joint node's translation, rotation, matrix or scale of the wrong length escaped as a
    bare ValueError or IndexError (`fixel stream --anim`: exit 4, an I/O error), or was cut
    to the numbers it needed."""
    with pytest.raises(fa.AnimError, match=rf"bad\.gltf: node 2 {prop} is .*; it must be "
                                           rf"{ {'matrix': 16, 'rotation': 4}.get(prop, 3)} numbers"):
        _load(tmp_path, lambda d: d["nodes"][2].update({prop: value}))


@pytest.mark.parametrize("change, match", [
    (lambda d: d["animations"][0]["channels"][0].pop("target"), r"animation 0 channel 0 has no target"),
    (lambda d: d["accessors"][0].update(sparse={"count": 1, "values": {"bufferView": 0}}),
     r"accessor 0 sparse has no indices"),
    (lambda d: d["accessors"][0].update(sparse={"count": 1, "indices": {"bufferView": 0, "componentType": 5123}}),
     r"accessor 0 sparse has no values"),
    (lambda d: d["skins"][0].update(joints=[]), r"skin 0 has no joints"),
    (lambda d: d["skins"][0].pop("joints"), r"skin 0 has no joints"),
    (lambda d: d["animations"][0]["channels"][1]["target"].pop("path"),
     r"animation 0 channel 1 target: no path; it must be \"rotation\", \"translation\", "
     r"\"scale\" or \"weights\""),
], ids=["channel-target", "sparse-indices", "sparse-values", "joints-empty", "joints-missing",
        "channel-path"])
def test_gltf_required_property_missing(tmp_path: Path, change: Callable[[Doc], Any], match: str) -> None:
    """A property the spec requires, missing: a channel without its target and a sparse
    accessor without indices or values escaped as an AttributeError of None, a skin without
    joints as a ValueError of max() (`fixel stream --anim`: exit 4, as an I/O error)."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: " + match):
        _load(tmp_path, change)


@pytest.mark.parametrize("change, match", [
    (lambda d: d["nodes"][2].update(translation=[10**400, 0, 0]),
     r"nodes\[2\]\.translation\[0\]: a number is too large \(beyond the double range\): 1e\+400"),
    (lambda d: d["skins"][0].update(joints="abc"),
     r"skins\[0\]\.joints: expected a list, got a string \('abc'\)"),
    (lambda d: d["skins"][0].update(joints=[1, "2", 3]),
     r"skins\[0\]\.joints\[1\]: expected an integer, got a string \('2'\)"),
    (lambda d: d["accessors"][0].update(count=1.5), r"accessors\[0\]\.count: expected an integer, got 1\.5"),
    (lambda d: d["animations"][0]["channels"][0]["target"].update(node=[2]),
     r"animations\[0\]\.channels\[0\]\.target\.node: expected an integer, got a list"),
    (lambda d: d["nodes"][2].update(rotation=[0, 0, "1", 0]),
     r"nodes\[2\]\.rotation\[2\]: expected a number, got a string \('1'\)"),
    (lambda d: d["nodes"].__setitem__(1, 5), r"nodes\[1\]: expected an object, got a number"),
], ids=["translation-beyond-double", "joints-string", "joint-string", "count-fraction",
        "channel-node-list", "rotation-string", "node-number"])
def test_gltf_value_of_the_wrong_type_named(tmp_path: Path, change: Callable[[Doc], Any],
                                            match: str) -> None:
    """A value pygltflib could not convert failed naming no field ("cannot read glTF: int too
    large to convert to float", "invalid literal for int() with base 10: 'abc'"), and an
    accessor count of 1.5 was read as 1 (then refused as "JOINTS_0 ... has 26 elements,
    POSITION has 1")."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: " + match + r"$"):
        _load(tmp_path, change)


def test_glb_value_of_the_wrong_type_named(tmp_path: Path) -> None:
    """The same check reads the JSON chunk of a GLB file."""
    doc = _glb_doc(tmp_path)
    data = buffer_bytes(gltf_doc(tmp_path / "arm.gltf"))
    doc["nodes"][2]["translation"] = [0, 10**400, 0]
    with pytest.raises(fa.AnimError, match=r"bad\.glb: nodes\[2\]\.translation\[1\]: a number is "
                                           r"too large \(beyond the double range\): 1e\+400$"):
        fa.load(write_glb(tmp_path / "bad.glb", doc, data))


@pytest.mark.parametrize("change, match", [
    (lambda d: d["animations"][0].update(channels=[]), r"animation 0 has no channels"),
    (lambda d: d["animations"][0].pop("channels"), r"animation 0 has no channels"),
    (lambda d: d["animations"][0].update(channels=[], name="Walk"), r"animation 0 \('Walk'\) has no channels"),
], ids=["empty", "missing", "named"])
def test_gltf_animation_without_channels_refused(tmp_path: Path, change: Callable[[Doc], Any],
                                                 match: str) -> None:
    """An animation with no channels (the spec requires one at least) loaded as a still pose
    at rest, as if the animation had been read."""
    with pytest.raises(fa.AnimError, match=r"bad\.gltf: " + match + r"; a glTF animation "
                                           r"animates one target or more"):
        _load(tmp_path, change)


def test_gltf_without_animations_loads_at_rest(tmp_path: Path) -> None:
    rig = _load(tmp_path, lambda d: d.pop("animations"))
    assert rig.animation is None

"""glTF joints under nodes that are not joints (an armature node above the root joint, a node
between two joints): glTF skins with the joints' global transforms, those nodes included, so
the loaded rig must skin exactly as the full node tree does. The reference below composes the
tree with 4x4 matrices, scales included, independently of fixel.anim."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Dict, List

import numpy as np
import pytest

from animrig import add_accessor, gltf_doc, write_doc
from fixel import anim as fa

Doc = Dict[str, Any]
ARMATURE, BETWEEN = 4, 5   # the nodes added to write_gltf's arm (nodes 1..3 are its bones)


def _trs(node: Dict[str, Any], spin_z: float = 0.0) -> np.ndarray:
    """A node's local matrix T R S, with an extra rotation about z (the arm's animation)."""
    m = np.eye(4)
    if "matrix" in node:
        return np.asarray(node["matrix"], dtype=np.float64).reshape(4, 4).T
    x, y, z, w = node.get("rotation", [0, 0, 0, 1])
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    c, s = math.cos(spin_z), math.sin(spin_z)
    r = r @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    m[:3, :3] = r * np.asarray(node.get("scale", [1, 1, 1]))
    m[:3, 3] = node.get("translation", [0, 0, 0])
    return m


def _globals(doc: Doc, spin: Dict[int, float]) -> List[np.ndarray]:
    nodes = doc["nodes"]
    parent = {c: i for i, n in enumerate(nodes) for c in n.get("children", [])}
    out: List[np.ndarray] = []
    for i in range(len(nodes)):
        m, k = _trs(nodes[i], spin.get(i, 0.0)), parent.get(i)
        while k is not None:
            m = _trs(nodes[k], spin.get(k, 0.0)) @ m
            k = parent.get(k)
        out.append(m)
    return out


def _doc(tmp_path: Path, armature: Dict[str, Any], between: Dict[str, Any]) -> Doc:
    """write_gltf's arm with ARMATURE above bone 0 and BETWEEN between bones 0 and 1, and
    inverse bind matrices that undo the full rest transforms (so the rest pose is the mesh)."""
    d = gltf_doc(tmp_path / "arm.gltf")
    d["nodes"].append({"name": "Armature", "children": [1], **armature})
    d["nodes"].append({"name": "between", "children": [2], **between})
    d["nodes"][1]["children"] = [BETWEEN]
    d["scenes"][0]["nodes"] = [0, ARMATURE]
    g = _globals(d, {})
    ib = np.stack([np.linalg.inv(g[j]) for j in d["skins"][0]["joints"]])
    d["skins"][0]["inverseBindMatrices"] = add_accessor(
        d, ib.transpose(0, 2, 1).reshape(len(ib), 16), 5126, "MAT4", "<f4")
    return d


def _reference(doc: Doc, t: float) -> np.ndarray:
    """Skinned positions at time t: the arm's animation turns bones 1 and 2 about z from 0 to
    90 degrees over 2 s (linear keys on one axis: the angle is linear in time)."""
    joints = doc["skins"][0]["joints"]
    g = _globals(doc, {j: math.radians(45.0 * t) for j in joints[1:]})
    rest = _globals(doc, {})
    ib = [np.linalg.inv(rest[j]) for j in joints]
    return np.stack([g[j] @ ib[b] for b, j in enumerate(joints)])


@pytest.mark.parametrize("armature, between", [
    # Blender-like: the armature turned to +z up and moved
    ({"rotation": [math.sin(math.pi / 4), 0, 0, math.cos(math.pi / 4)], "translation": [0, 0, 2]},
     {"rotation": [0, 0, math.sin(0.2), math.cos(0.2)], "translation": [0.1, 0, 0]}),
    # Mixamo-like: the armature scaled by 0.01 (the mesh in centimetres), a matrix between
    ({"scale": [0.01, 0.01, 0.01], "translation": [0, 1, 0]},
     {"matrix": [0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0.2, 0, 0, 1]}),
    # scales at both levels
    ({"scale": [2, 2, 2]}, {"scale": [0.5, 0.5, 0.5], "translation": [0, 0.3, 0]}),
], ids=["rotated", "centimetres", "two-scales"])
def test_nodes_that_are_not_joints_are_taken_into_the_bones(tmp_path: Path, armature: Dict[str, Any],
                                                            between: Dict[str, Any]) -> None:
    """The loader skipped the nodes that are not joints: the armature's transform was lost
    and bone 1 became a second root, so the rig was bent and moved at rest already."""
    doc = _doc(tmp_path, armature, between)
    rig = fa.load(write_doc(tmp_path / "rig.gltf", doc))
    assert rig.skeleton.parents == [-1, 0, 1]
    assert rig.animation is not None
    for t in (0.0, 0.5, 1.0, 2.0):
        want = fa.skin_positions(rig, _reference(doc, t))
        got = fa.skin_positions(rig, fa.compose(rig.skeleton, rig.animation.sample(t, loop=False)))
        assert np.allclose(got, want, atol=1e-5), (t, np.abs(got - want).max())
    # at rest the skin is the mesh
    assert rig.skeleton.rest is not None
    rest = fa.skin_positions(rig, fa.compose(rig.skeleton, rig.skeleton.rest))
    assert np.allclose(rest, rig.mesh.positions, atol=1e-5)


@pytest.mark.parametrize("armature, between, match", [
    ({"scale": [1, 2, 1]}, {}, r"node 4 is scaled \[1\.0, 2\.0, 1\.0\]; only a uniform scale"),
    ({}, {"matrix": [1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]},
     r"node 5: its matrix is not a rotation, a translation and a uniform scale"),
    ({"scale": [-1, -1, -1]}, {}, r"node 4 is scaled"),
])
def test_node_above_a_joint_that_cannot_be_taken(tmp_path: Path, armature: Dict[str, Any],
                                                 between: Dict[str, Any], match: str) -> None:
    doc = _doc(tmp_path, armature, between)
    with pytest.raises(fa.AnimError, match=match):
        fa.load(write_doc(tmp_path / "rig.gltf", doc))


def test_animated_node_above_a_joint_refused(tmp_path: Path) -> None:
    """An animation moving the armature was ignored: the rig stood still."""
    doc = _doc(tmp_path, {}, {})
    doc["animations"][0]["channels"].append({"sampler": 0, "target": {"node": ARMATURE,
                                                                       "path": "rotation"}})
    with pytest.raises(fa.AnimError, match=r"channel 2 moves node 4, which is not a joint but "
                                           r"lies above joint node 1"):
        fa.load(write_doc(tmp_path / "rig.gltf", doc))

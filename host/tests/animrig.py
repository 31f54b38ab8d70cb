"""Rigs for the animation tests: a bent strip ("arm") of bones along +x, as a glTF file
(written with pygltflib) or as animation JSON."""
from __future__ import annotations

import base64
import json
import math
import struct
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

BONE_LEN = 1.0


def arm_arrays(bones: int = 3,
               segs_per_bone: int = 4) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Positions (x from 0 to bones, y +-0.1), triangles, joints and weights (a blend of the two
    nearest bones around each joint)."""
    n = bones * segs_per_bone
    pos, joints, weights = [], [], []
    for i in range(n + 1):
        x = i * bones * BONE_LEN / n
        b = min(int(x / BONE_LEN), bones - 1)
        f = x / BONE_LEN - b
        for y in (-0.1, 0.1):
            pos.append([x, y, 0.0])
            if f < 0.25 and b > 0:
                w = 0.5 + 2 * f
                joints.append([b, b - 1, 0, 0])
                weights.append([w, 1 - w, 0, 0])
            else:
                joints.append([b, 0, 0, 0])
                weights.append([1.0, 0, 0, 0])
    tris = []
    for i in range(n):
        a = 2 * i
        tris += [[a, a + 2, a + 3], [a, a + 3, a + 1]]
    return (np.asarray(pos), np.asarray(tris), np.asarray(joints), np.asarray(weights))


def arm_json(bones: int = 3, parents: Optional[List[int]] = None,
             weights: Optional[np.ndarray] = None, joints: Optional[np.ndarray] = None) -> Dict[str, Any]:
    pos, tris, j, w = arm_arrays(bones)
    if weights is not None:
        w = weights
    if joints is not None:
        j = joints
    par = parents if parents is not None else [-1] + list(range(bones - 1))
    return {
        "mesh": {"positions": pos.tolist(), "indices": tris.tolist()},
        "bones": [{"parent": par[i], "bind_translate": [i * BONE_LEN, 0, 0],
                   "translate": [BONE_LEN if i else 0, 0, 0]} for i in range(bones)],
        "skin": {"joints": j.tolist(), "weights": w.tolist()},
        "animation": {"duration": 2.0, "tracks": [
            {"bone": i, "keys": [{"time": 0, "rotate": [0, 0, 1, 0]},
                                 {"time": 1, "rotate": [0, 0, 1, 30]},
                                 {"time": 2, "rotate": [0, 0, 1, 0]}]}
            for i in range(1, bones)]},
    }


def write_gltf(path: Path, bones: int = 3, weights: Optional[np.ndarray] = None) -> Path:
    """A glTF 2.0 file with one skinned mesh, its joints as a node chain and one animation
    rotating every joint but the root about z from 0 to 90 degrees over 2 s."""
    import pygltflib as g

    pos, tris, joints, w = arm_arrays(bones)
    if weights is not None:
        w = weights
    blobs: List[bytes] = []
    views, accs = [], []

    def add(data: np.ndarray, ctype: int, typ: str, fmt: str, minmax: bool = False) -> int:
        raw = data.astype(fmt).tobytes()
        off = sum(len(b) for b in blobs)
        blobs.append(raw + b"\0" * (-len(raw) % 4))
        views.append(g.BufferView(buffer=0, byteOffset=off, byteLength=len(raw)))
        a = g.Accessor(bufferView=len(views) - 1, componentType=ctype, count=len(data), type=typ)
        if minmax:
            a.min = np.atleast_1d(data.min(axis=0)).tolist()
            a.max = np.atleast_1d(data.max(axis=0)).tolist()
        accs.append(a)
        return len(accs) - 1

    a_pos = add(pos, g.FLOAT, g.VEC3, "<f4", True)
    a_idx = add(tris.reshape(-1), g.UNSIGNED_SHORT, g.SCALAR, "<u2")
    a_j = add(joints, g.UNSIGNED_BYTE, g.VEC4, "u1")
    a_w = add(w, g.FLOAT, g.VEC4, "<f4")
    ib = np.stack([np.eye(4) for _ in range(bones)])
    for i in range(bones):
        ib[i][:3, 3] = [-i * BONE_LEN, 0, 0]
    a_ib = add(ib.transpose(0, 2, 1).reshape(bones, 16), g.FLOAT, g.MAT4, "<f4")
    times = np.array([0.0, 2.0])
    a_t = add(times, g.FLOAT, g.SCALAR, "<f4", True)
    q90 = [0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4)]          # x y z w
    a_r = add(np.array([[0, 0, 0, 1], q90]), g.FLOAT, g.VEC4, "<f4")
    nodes = [g.Node(mesh=0, skin=0)]
    for i in range(bones):
        nodes.append(g.Node(name=f"bone{i}", translation=[BONE_LEN if i else 0.0, 0.0, 0.0],
                            children=[len(nodes) + 1] if i + 1 < bones else []))
    joint_nodes = list(range(1, bones + 1))
    anim = g.Animation(samplers=[g.AnimationSampler(input=a_t, output=a_r, interpolation="LINEAR")],
                       channels=[g.AnimationChannel(sampler=0, target=g.AnimationChannelTarget(node=n, path="rotation"))
                                 for n in joint_nodes[1:]])
    data = b"".join(blobs)
    gl = g.GLTF2(
        scene=0, scenes=[g.Scene(nodes=[0, 1])], nodes=nodes,
        meshes=[g.Mesh(primitives=[g.Primitive(attributes=g.Attributes(POSITION=a_pos, JOINTS_0=a_j, WEIGHTS_0=a_w),
                                               indices=a_idx)])],
        skins=[g.Skin(joints=joint_nodes, inverseBindMatrices=a_ib)],
        animations=[anim], accessors=accs, bufferViews=views,
        buffers=[g.Buffer(byteLength=len(data),
                          uri="data:application/octet-stream;base64," + base64.b64encode(data).decode())])
    gl.save(str(path))
    return path


def write_json(path: Path, data: Dict[str, Any]) -> Path:
    path.write_text(json.dumps(data))
    return path


# ------------------------------------------------------------------ glTF documents to break

def gltf_doc(path: Path, bones: int = 3) -> Dict[str, Any]:
    """The JSON of write_gltf's arm, to change before write_doc: accessors 0..6 are POSITION,
    indices, JOINTS_0, WEIGHTS_0, inverseBindMatrices, key times and rotations (x y z w)."""
    return json.loads(write_gltf(path, bones).read_text())


def buffer_bytes(doc: Dict[str, Any], i: int = 0) -> bytes:
    return base64.b64decode(doc["buffers"][i]["uri"].split(",", 1)[1])


def add_view(doc: Dict[str, Any], raw: bytes, **fields: Any) -> int:
    """Appends raw (4-byte aligned) to buffer 0 and a bufferView over it; returns its index."""
    data = buffer_bytes(doc)
    data += b"\0" * (-len(data) % 4)
    doc["bufferViews"].append({"buffer": 0, "byteOffset": len(data), "byteLength": len(raw), **fields})
    data += raw
    doc["buffers"][0].update(byteLength=len(data),
                             uri="data:application/octet-stream;base64," + base64.b64encode(data).decode())
    return len(doc["bufferViews"]) - 1


def add_accessor(doc: Dict[str, Any], data: np.ndarray, ctype: int, typ: str, fmt: str,
                 **fields: Any) -> int:
    """data (count, components) stored tightly as fmt (a numpy dtype) in a new bufferView."""
    arr = np.asarray(data)
    view = add_view(doc, arr.astype(fmt).tobytes())
    doc["accessors"].append({"bufferView": view, "componentType": ctype, "count": len(arr),
                             "type": typ, **fields})
    return len(doc["accessors"]) - 1


def write_doc(path: Path, doc: Dict[str, Any]) -> Path:
    path.write_text(json.dumps(doc))
    return path


def write_glb(path: Path, doc: Dict[str, Any], bin_chunk: bytes) -> Path:
    """doc as a binary glTF (GLB) file: its JSON chunk, then bin_chunk as the BIN chunk, each
    padded to 4 bytes (glTF 2.0, GLB file format specification)."""
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    bin_chunk += b"\0" * (-len(bin_chunk) % 4)
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(bin_chunk), 0x004E4942) + bin_chunk
    path.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)
    return path

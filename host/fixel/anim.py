"""Skeletal animation on the host: rigs from glTF (pygltflib) or an animation JSON file,
checked and normalized before anything is sent, sampled per frame and streamed to a device.

A rig is a mesh, a skeleton (a parent index per bone and the inverse bind matrices), the skin
(up to four (bone, weight) pairs per vertex) and keyframe tracks (time, rotation, translation
per bone). Conventions are the device's (firmware/include/fixel/skin.h): a bone's local pose
is T(translation) R(rotation) relative to its parent, the skin matrix of bone i is
world_i * inverse_bind_i, and a skinned vertex is sum_i w_i M_i p.

Validation raises AnimError (an InputError: exit code 2 in the CLI) naming the file and the
problem: weights that do not sum to one, a bone index out of range, a cycle in the hierarchy,
and the mesh's own checks (fixel.mesh), which in a glTF file name the primitive and accessor.
The device checks the same things again and answers with an ERROR frame.

The wire messages (0x50-0x54) are described in firmware/include/fixel/app_anim.h.
"""
from __future__ import annotations

import base64
import binascii
import dataclasses
import json
import math
import os
import re
import struct
import typing
import urllib.parse
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from fixel import jsonfile
from fixel import mesh as fmesh
from fixel.errors import InputError
from fixel.matrix import Q16_ONE, Vector, q16_array
from fixel.rigstate import SET_BIND, SET_BONES, SET_SKELETON, SET_WEIGHTS  # noqa: F401  (0x50-0x53)

PICK = 0x54
MAX_BONES = 32          # FXL_SKIN_MAX_BONES of the default firmware build
WEIGHT_TOLERANCE = 2e-3  # |sum - 1| accepted before normalization (glTF asks for 2e-7 * n)


class AnimError(InputError):
    """A rig that cannot be used: says which file and why."""


# --------------------------------------------------------------------------------- model

@dataclass
class Skeleton:
    parents: List[int]                 # -1 for a root
    inverse_bind: np.ndarray           # (n, 4, 4) float64
    names: List[str] = field(default_factory=list)
    rest: Optional[np.ndarray] = None  # (n, 7): w x y z tx ty tz local rest poses

    @property
    def bone_count(self) -> int:
        return len(self.parents)


@dataclass
class Skin:
    joints: np.ndarray   # (V, 4) int64 bone indices
    weights: np.ndarray  # (V, 4) float64, summing to one per vertex


@dataclass
class Track:
    times: np.ndarray         # (K,) seconds, strictly increasing
    rotations: np.ndarray     # (K, 4) unit quaternions w x y z
    translations: np.ndarray  # (K, 3)


@dataclass
class Animation:
    tracks: List[Track]       # one per bone
    duration: float           # the loop's length in seconds; 0: a still pose (every key at 0)

    def describe(self) -> str:
        """What the animation is, for a summary line: "2 s of animation" or "a still pose"."""
        return "a still pose" if self.duration == 0 else f"{self.duration:.3g} s of animation"

    def sample(self, t: float, loop: bool = True) -> np.ndarray:
        """Local poses (n, 7) at time t: slerp between keys, lerp of translations."""
        if loop and self.duration > 0:
            t = math.fmod(t, self.duration)
            if t < 0:
                t += self.duration
        return np.array([_sample_track(tr, t) for tr in self.tracks])


@dataclass
class Rig:
    mesh: fmesh.Mesh
    skeleton: Skeleton
    skin: Skin
    animation: Optional[Animation]
    source: str = ""


def _where(source: str) -> str:
    return f"{source}: " if source else ""


class _Text(str):
    """Text of _show's output, not a value of the file."""


SHOW_LIMIT = 60  # characters of a value from the file that a message shows


def _show(v: Any, limit: int = SHOW_LIMIT) -> str:
    """A value from the file for a message, as repr() writes it, but an integer of more than
    16 digits as 1e+400 (a parent of 10**400, which JSON allows, was printed with all its 401
    digits; beyond 4300 digits str() raises) and the whole cut to `limit` characters."""
    out: List[str] = []
    size = 0
    stack: List[Any] = [v]
    while stack and size <= limit:
        x = stack.pop()
        if isinstance(x, _Text):
            text = str(x)
        elif isinstance(x, (list, tuple, dict)):
            items = list(x.items()) if isinstance(x, dict) else x
            n = min(len(items), limit)  # each item takes a character at least
            stack.append(_Text("}" if isinstance(x, dict) else "]" if isinstance(x, list) else ")"))
            if n < len(items):
                stack.append(_Text(", ..."))
            for i in range(n - 1, -1, -1):
                stack.append(items[i][1] if isinstance(x, dict) else items[i])
                if isinstance(x, dict):
                    stack.append(_Text(f"{_show(items[i][0], limit)}: "))
                if i:
                    stack.append(_Text(", "))
            text = "{" if isinstance(x, dict) else "[" if isinstance(x, list) else "("
        elif isinstance(x, (int, np.integer)) and not isinstance(x, bool) and abs(int(x)) >= 10 ** 16:
            text = _big_int(int(x))
        elif isinstance(x, (int, float, np.integer, np.floating)):
            text = str(x)
        else:
            text = repr(x)
        out.append(text)
        size += len(text)
    shown = "".join(out)
    return shown if len(shown) <= limit and not stack else shown[:limit] + "..."


def _big_int(x: int) -> str:
    """A large integer as 1e+400, without str(x) (all its digits)."""
    e = int(math.log10(abs(x)))
    m = abs(x) / 10 ** e
    if m >= 10:
        e, m = e + 1, m / 10
    elif m < 1:
        e, m = e - 1, m * 10
    return f"{'-' if x < 0 else ''}{m:.6g}e+{e}"


# --------------------------------------------------------------------------------- checks

def check_hierarchy(parents: Sequence[int], source: str = "") -> None:
    """Parent indices in range (-1 or a bone) and no cycle; else AnimError naming the bones."""
    n = len(parents)
    w = _where(source)
    if n == 0:
        raise AnimError(f"{w}the skeleton has no bones")
    if n > MAX_BONES:
        raise AnimError(f"{w}{n} bones, but a device skeleton holds at most {MAX_BONES}")
    for i, p in enumerate(parents):
        if not isinstance(p, (int, np.integer)) or p < -1 or p >= n:
            raise AnimError(f"{w}bone {i}: parent index {_show(p)} out of range (-1 for a root, or 0..{n - 1})")
    for i in range(n):
        seen = [i]
        b = parents[i]
        while b >= 0:
            if b in seen:
                loop = seen[seen.index(b):] + [b]
                raise AnimError(f"{w}cycle in the bone hierarchy: {' -> '.join(str(x) for x in loop)}")
            seen.append(b)
            b = parents[b]


def check_skin(joints: np.ndarray, weights: np.ndarray, bone_count: int, source: str = "",
               tolerance: float = WEIGHT_TOLERANCE) -> None:
    """Weights finite, non-negative, summing to one within tolerance; bone indices with a
    nonzero weight below bone_count. AnimError names the first bad vertex."""
    w = _where(source)
    if joints.shape != weights.shape or joints.ndim != 2 or joints.shape[1] != 4:
        raise AnimError(f"{w}joints and weights must both be (vertices, 4), got "
                        f"{joints.shape} and {weights.shape}")
    bad = np.where(~np.isfinite(weights).all(axis=1) | (weights < 0).any(axis=1))[0]
    if len(bad):
        v = int(bad[0])
        raise AnimError(f"{w}vertex {v}: weights {weights[v].tolist()} must be finite and >= 0")
    used = weights > 0
    out = np.where((used & ((joints < 0) | (joints >= bone_count))).any(axis=1))[0]
    if len(out):
        v = int(out[0])
        j = int(joints[v][used[v] & ((joints[v] < 0) | (joints[v] >= bone_count))][0])
        raise AnimError(f"{w}vertex {v}: bone index {j} out of range (the skeleton has "
                        f"{bone_count} bones)")
    sums = weights.sum(axis=1)
    off = np.where(np.abs(sums - 1.0) > tolerance)[0]
    if len(off):
        v = int(off[0])
        raise AnimError(f"{w}vertex {v}: skin weights sum to {sums[v]:.6g}, not 1 "
                        f"(tolerance {tolerance:g}); {len(off)} vertices are off")


def quantize_weights(weights: np.ndarray, full: int = 255) -> np.ndarray:
    """Weights (V, 4) summing to one -> integers summing to exactly `full` per vertex
    (largest remainder), as the device's loader expects (255 for u8, 65535 for u16)."""
    w = np.asarray(weights, dtype=np.float64)
    w = w / w.sum(axis=1, keepdims=True)
    scaled = w * full
    q = np.floor(scaled).astype(np.int64)
    short = full - q.sum(axis=1)
    order = np.argsort(-(scaled - q), axis=1, kind="stable")
    for v in np.where(short > 0)[0]:
        q[v, order[v, :short[v]]] += 1
    return q


# --------------------------------------------------------------------------------- math

def quat_normalize(q: np.ndarray) -> np.ndarray:
    return q / np.linalg.norm(q)


def quat_slerp(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    d = float(np.dot(a, b))
    if d < 0:
        b, d = -b, -d
    if d > 0.9995:
        return quat_normalize(a + (b - a) * t)
    th = math.acos(min(1.0, d))
    s = math.sin(th)
    return (math.sin((1 - t) * th) * a + math.sin(t * th) * b) / s


def quat_matrix(q: Vector) -> np.ndarray:
    w, x, y, z = quat_normalize(np.asarray(q, dtype=np.float64))
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def quat_axis_angle(axis: Vector, degrees: float) -> np.ndarray:
    """The unit quaternion of a turn of `degrees` about `axis` (any length). ValueError for
    an axis of (0, 0, 0), which has no direction, or numbers that are not finite: numpy's
    division by the zero norm gave a NaN quaternion and a RuntimeWarning."""
    a = np.asarray(axis, dtype=np.float64)
    big = float(np.abs(a).max()) if a.size else 0.0
    if not (np.all(np.isfinite(a)) and math.isfinite(degrees)) or big == 0:
        raise ValueError(f"no rotation about the axis {tuple(a.tolist())} by {degrees} degrees")
    a = a / big  # the norm of (1e300, 1e300, 0) is inf, and the axis became (0, 0, 0)
    a = a / np.linalg.norm(a)
    h = math.radians(degrees) / 2
    return np.array([math.cos(h), *(a * math.sin(h))])


def pose_matrix(pose: Vector) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = quat_matrix(pose[:4])
    m[:3, 3] = pose[4:7]
    return m


def order(parents: Sequence[int]) -> List[int]:
    """Bones root to leaf (parents first)."""
    depth = []
    for i in range(len(parents)):
        d, b = 0, parents[i]
        while b >= 0:
            d, b = d + 1, parents[b]
        depth.append(d)
    return sorted(range(len(parents)), key=lambda i: (depth[i], i))


def compose(skeleton: Skeleton, poses: np.ndarray) -> np.ndarray:
    """Skin matrices (n, 4, 4): world_i = world_parent * local_i, then times inverse bind."""
    n = skeleton.bone_count
    world = np.zeros((n, 4, 4))
    for i in order(skeleton.parents):
        local = pose_matrix(poses[i])
        p = skeleton.parents[i]
        world[i] = local if p < 0 else world[p] @ local
    return world @ skeleton.inverse_bind


def skin_positions(rig: Rig, skin_matrices: np.ndarray) -> np.ndarray:
    """The double reference of the device's skinning: sum_i w_i M_i p."""
    p = np.concatenate([rig.mesh.positions, np.ones((rig.mesh.vertex_count, 1))], axis=1)
    out = np.zeros((rig.mesh.vertex_count, 3))
    for k in range(4):
        m = skin_matrices[rig.skin.joints[:, k].clip(0, rig.skeleton.bone_count - 1)]
        out += rig.skin.weights[:, k:k + 1] * np.einsum("vij,vj->vi", m, p)[:, :3]
    return out


def _sample_track(tr: Track, t: float) -> np.ndarray:
    k = tr.times
    if len(k) == 1 or t <= k[0]:
        return np.concatenate([tr.rotations[0], tr.translations[0]])
    if t >= k[-1]:
        return np.concatenate([tr.rotations[-1], tr.translations[-1]])
    i = int(np.searchsorted(k, t, side="right")) - 1
    f = (t - k[i]) / (k[i + 1] - k[i])
    q = quat_slerp(tr.rotations[i], tr.rotations[i + 1], f)
    p = tr.translations[i] + (tr.translations[i + 1] - tr.translations[i]) * f
    return np.concatenate([q, p])


# SET_BONES refuses a pose whose translation reaches +-4096 on an axis (firmware/app/anim.c).
POSE_TRANSLATION_LIMIT = 4096


def _check_wire(values: np.ndarray, what: str) -> None:
    """Numbers sent as Q16.16 (SET_BIND, SET_BONES): finite and within its range; q16_array
    refused them only in upload or send_pose, once the device was opened."""
    a = np.asarray(values, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        raise AnimError(f"{what} is not finite")
    try:
        q16_array(a)
    except ValueError:
        raise AnimError(f"{what} reaches {float(np.abs(a).max()):.6g}, beyond the +-32768 that "
                        f"Q16.16 holds") from None


# a rotation key of a length below this is taken for zero: its direction is noise
QUAT_LEAST = 1e-6


def _wxyz(q: np.ndarray) -> str:
    return "w x y z " + " ".join(f"{float(x):.6g}" for x in q)


def _check_tracks(anim: Animation, n: int, source: str) -> None:
    w = _where(source)
    if len(anim.tracks) != n:
        raise AnimError(f"{w}{len(anim.tracks)} tracks for {n} bones")
    for i, tr in enumerate(anim.tracks):
        if len(tr.times) == 0:
            raise AnimError(f"{w}bone {i}: a track without keys")
        if not np.all(np.isfinite(tr.times)):
            raise AnimError(f"{w}bone {i}: a key time is not finite")
        if len(tr.times) > 1 and not np.all(np.diff(tr.times) > 0):
            raise AnimError(f"{w}bone {i}: key times must increase strictly")
        if tr.times[0] < 0:  # as glTF asks of sampler inputs: an animation starts at 0
            raise AnimError(f"{w}bone {i}: key time {tr.times[0]:.6g} is negative; key times "
                            f"are seconds from the animation's start, >= 0")
        _check_wire(tr.translations, f"{w}bone {i}: a translation key")
        t = np.abs(q16_array(tr.translations))
        if t.size and t.max() >= POSE_TRANSLATION_LIMIT * 65536:  # the device's SET_BONES range
            raise AnimError(f"{w}bone {i}: a translation key reaches "
                            f"{float(np.abs(tr.translations).max()):.6g}; the device takes bone "
                            f"translations below {POSE_TRANSLATION_LIMIT} (SET_BONES)")
        norms = np.linalg.norm(tr.rotations, axis=1)
        bad = ~np.isfinite(norms) | (norms < QUAT_LEAST)
        if bad.any():
            k = int(np.argmax(bad))
            raise AnimError(f"{w}bone {i}: rotation key {k} ({_wxyz(tr.rotations[k])}) is zero or "
                            f"not finite; a rotation is a quaternion of length 1")
        tr.rotations = tr.rotations / norms[:, None]


def validate(rig: Rig) -> Rig:
    """All checks of a rig; returns it with weights normalized to sum to one."""
    src = rig.source
    check_hierarchy(rig.skeleton.parents, src)
    n = rig.skeleton.bone_count
    if rig.skeleton.inverse_bind.shape != (n, 4, 4):
        raise AnimError(f"{_where(src)}{rig.skeleton.inverse_bind.shape[0]} inverse bind "
                        f"matrices for {n} bones")
    for i, m in enumerate(rig.skeleton.inverse_bind):
        _check_wire(m[:3], f"{_where(src)}bone {i}: the inverse bind matrix")
        if not np.allclose(m[3], [0, 0, 0, 1], rtol=0, atol=1e-6):  # SET_BIND sends 3x4
            raise AnimError(f"{_where(src)}bone {i}: the inverse bind matrix's last row is "
                            f"({', '.join(f'{x:.6g}' for x in m[3])}), not (0, 0, 0, 1); the "
                            f"device takes affine matrices only")
    if rig.skin.joints.shape[0] != rig.mesh.vertex_count:
        raise AnimError(f"{_where(src)}skin weights for {rig.skin.joints.shape[0]} vertices, "
                        f"the mesh has {rig.mesh.vertex_count}")
    check_skin(rig.skin.joints, rig.skin.weights, n, src)
    rig.skin.weights = rig.skin.weights / rig.skin.weights.sum(axis=1, keepdims=True)
    if rig.animation is not None:
        _check_tracks(rig.animation, n, src)
    return rig


# --------------------------------------------------------------------------------- loading

def load(path: Union[str, os.PathLike[str]]) -> Rig:
    """A rig from a .gltf / .glb file or an animation JSON file (host/ANIM.md)."""
    p = Path(path)
    if not p.exists():
        raise AnimError(f"{p}: no such file")
    if p.suffix.lower() in (".gltf", ".glb"):
        return load_gltf(p)
    if p.suffix.lower() == ".json":
        try:
            data = jsonfile.loads(p.read_text(), str(p), AnimError)
        except (OSError, ValueError) as e:
            raise AnimError(f"{p}: {e}") from None
        # a key given twice (json.loads kept the last: a bone's second "translate" replaced
        # the first) is refused with its JSON path, as in fixel.scene.load
        jsonfile.refuse_repeated_keys(data, str(p), AnimError)
        return from_json(data, str(p))
    raise AnimError(f"{p}: not a rig file (.gltf, .glb or .json)")


_TOO_LARGE = "a number is too large (beyond the double range)"


def _index(v: Any, what: str) -> int:
    """An integer index from JSON; int() alone took 0.7 as bone 0, and NaN or Infinity (which
    Python's json reads) escaped as a ValueError or OverflowError of int()."""
    if (isinstance(v, bool) or not isinstance(v, (int, float))
            or (isinstance(v, float) and not math.isfinite(v)) or v != int(v)):
        raise AnimError(f"{what}: expected an integer, got {_show(v)}")
    return int(v)


def _double(v: Union[int, float], what: str) -> float:
    """A JSON number as a double: an integer beyond its range (10**400, which Python's json
    reads exactly) escaped as "malformed animation JSON: OverflowError"."""
    try:
        return float(v)
    except OverflowError:
        raise AnimError(f"{what}: {_TOO_LARGE}") from None


def _numbers(v: Any, n: int, what: str) -> np.ndarray:
    """n numbers from JSON. numpy alone broadcast a translation of one number to all three
    axes, and a pose translation of one failed later, in the player, as a bare ValueError."""
    if (not isinstance(v, list) or len(v) != n
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
        raise AnimError(f"{what}: expected {n} numbers, got {_show(v)}")
    return np.asarray([_double(x, what) for x in v], dtype=np.float64)


def _not_a_number(v: Any) -> Optional[Tuple[str, str]]:
    """(where, what) of the first entry of nested JSON lists that is not a number, as
    ("[0][1]", "a string ('0')"); None if all are. A loop, not recursion: a list nested a few
    hundred deep raised a bare RecursionError."""
    stack: List[Tuple[str, Any]] = [("", v)]
    while stack:
        at, x = stack.pop()
        if isinstance(x, list):
            stack.extend((f"{at}[{i}]", y) for i, y in reversed(list(enumerate(x))))
        elif isinstance(x, bool) or not isinstance(x, (int, float)):
            return at, _json_kind(x)
    return None


def _json_kind(v: Any) -> str:
    """What a JSON value is, for a message: "a string ('0')", "a list", "null"."""
    if isinstance(v, bool):
        return f"a boolean ({str(v).lower()})"
    if isinstance(v, (int, float)):
        return "a number"
    return ("null" if v is None else f"a string ({_show(v)})" if isinstance(v, str)
            else "an object" if isinstance(v, dict) else "a list" if isinstance(v, list)
            else type(v).__name__)


def _part(v: Any, at: str, w: str) -> Dict[str, Any]:
    """An object of the file at JSON path `at`; a list or a number there escaped as
    "malformed animation JSON: TypeError('list indices must be integers ...')"."""
    if not isinstance(v, dict):
        raise AnimError(f"{w}{at}: expected an object, got {_json_kind(v)}")
    return v


def _member(obj: Dict[str, Any], key: str, at: str, w: str) -> Any:
    """A key the format requires (host/ANIM.md); missing, it was "malformed animation JSON:
    KeyError('joints')", which named neither the object nor the file's word for it."""
    if key not in obj:
        raise AnimError(f"{w}{at}: missing key {key!r}")
    return obj[key]


def _entries(v: Any, at: str, w: str) -> List[Any]:
    """A JSON list at path `at`: a dict there was iterated over its keys (an empty one read as
    no tracks without a word), a number raised a bare TypeError."""
    if not isinstance(v, list):
        raise AnimError(f"{w}{at}: expected a list, got {_json_kind(v)}")
    return v


def _array(v: Any, what: str, expected: str) -> np.ndarray:
    """Nested JSON lists as float64; numpy alone took true as 1 (joint index 1, weight 1)
    and the string "0" as 0."""
    bad = _not_a_number(v)
    if bad is not None:
        raise AnimError(f"{what}: expected {expected}, got {bad[1]} at {bad[0] or 'the top'}")
    try:
        return np.asarray(v, dtype=np.float64)
    except OverflowError:
        raise AnimError(f"{what}: {_TOO_LARGE}") from None


def _skin_rows(v: Any, what: str, expected: str) -> np.ndarray:
    """A skin list (joints or weights) as (vertices, 4) float64: one row of four numbers per
    vertex (host/ANIM.md). reshape(-1, 4) alone merged rows of another width (two rows of
    two became one row of four, the vertices after it shifted) and read a flat list as rows."""
    a = _array(v, what, expected)
    if not isinstance(v, list):
        raise AnimError(f"{what}: expected a list of rows of 4 {expected}, one per vertex, "
                        f"got a number")
    for i, r in enumerate(v):
        if not isinstance(r, list):
            raise AnimError(f"{what}[{i}]: expected a row of 4 {expected} (one per vertex), "
                            f"got a number")
        if len(r) != 4 or any(isinstance(x, list) for x in r):
            got = f"{len(r)} entries" if len(r) != 4 else "a list among them"
            raise AnimError(f"{what}[{i}]: expected a row of 4 {expected} (one per vertex), "
                            f"got {got}")
    return a.reshape(-1, 4)


def _joint_indices(joints: np.ndarray, weights: np.ndarray, bone_count: int, w: str) -> np.ndarray:
    """Whole-number joints as int64. One beyond int64 (1e20) became -2**63 in the cast, and
    check_skin named that number, not the file's: here it is named as given, if its weight
    is not zero; with a zero weight it is unused, as any index is (pack_weights sends 0)."""
    huge = np.abs(joints) >= 2.0 ** 62
    if huge.any() and joints.shape == weights.shape:
        used = np.argwhere(huge & (weights != 0))
        if len(used):
            v, k = (int(x) for x in used[0])
            raise AnimError(f"{w}vertex {v}: bone index {float(joints[v, k]):g} out of range "
                            f"(the skeleton has {bone_count} bones)")
    return np.where(huge, 0, joints).astype(np.int64)


def _time(v: Any, what: str) -> float:
    """A key time from JSON; float() alone took true as 1 s and the string "1" as well."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise AnimError(f"{what}: expected a number of seconds, got {_show(v)}")
    return _double(v, what)


def _key_rotation(k: Dict[str, Any], key: str) -> np.ndarray:
    """A key's "quat" (w x y z) or "rotate" (axis and degrees, default none) as a quaternion.
    A zero or non-finite one was refused only in validate, as "bone N: a rotation key is zero
    or not finite", naming neither key nor field (an axis of (0, 0, 0) with a RuntimeWarning
    of numpy's division first)."""
    if "quat" in k:
        q = _numbers(k["quat"], 4, f"{key} quat")
        big = float(np.abs(q).max())
        if not math.isfinite(big) or not np.linalg.norm(q / (big or 1.0)) * big >= QUAT_LEAST:
            raise AnimError(f"{key} quat: ({_wxyz(q)}) is zero or not finite; a rotation is a "
                            f"quaternion w x y z of length 1")
        return quat_normalize(q / big)  # the norm of (1e300, 1e300, 0, 0) is inf
    r = _numbers(k.get("rotate", [0, 0, 1, 0]), 4, f"{key} rotate")
    if not np.all(np.isfinite(r)):
        raise AnimError(f"{key} rotate: ({', '.join(f'{x:.6g}' for x in r)}) is not finite")
    if not np.any(r[:3]):
        raise AnimError(f"{key} rotate: the axis (0, 0, 0) has no direction; \"rotate\" is an "
                        f"axis x y z of any length and the degrees about it")
    return quat_axis_angle(r[:3], float(r[3]))


def _duration(v: Any, what: str, still: bool) -> float:
    """An animation's length in seconds: finite and above 0, or 0 for a still pose (`still`:
    every key at time 0, which is also the duration such keys get by default). Animation.sample
    loops only over a duration above 0, so 0 with later keys, a negative one or NaN played the
    keys once and then held the last pose, and inf never looped: none of them is a loop length."""
    d = _double(v, what) if isinstance(v, (int, float)) and not isinstance(v, bool) else None
    if d == 0 and still:
        return 0.0
    if d is None or not math.isfinite(d) or d <= 0:
        raise AnimError(f"{what}: expected a number of seconds above 0 (the loop's length), "
                        f"got {_show(v)}{'; 0 is a still pose, for keys at time 0 only' if d == 0 else ''}")
    return d


def _keys_within(tracks: List[Track], seen: Dict[int, int], duration: float, w: str) -> None:
    """Animation.sample loops over [0, duration): a key after the duration was never played
    (the loop started again before it), so it is an AnimError naming the track and the key."""
    for bone, n_tr in sorted(seen.items(), key=lambda kv: kv[1]):
        late = np.nonzero(tracks[bone].times > duration)[0]
        if len(late):
            j = int(late[0])
            raise AnimError(f"{w}animation track {n_tr} (bone {bone}) key {j}: time "
                            f"{float(tracks[bone].times[j]):g} s is after the duration "
                            f"{duration:g} s, so the loop would never reach it; make the "
                            f"duration at least the last key time")


_JSON_KEYS = {"": ("mesh", "bones", "skin", "animation"), "mesh": ("positions", "indices", "normals"),
              "bone": ("parent", "bind", "bind_translate", "translate"), "skin": ("joints", "weights"),
              "animation": ("duration", "tracks"), "track": ("bone", "keys"),
              "key": ("time", "rotate", "quat", "translate")}


def _check_keys(data: Any, w: str) -> None:
    """Every object of an animation JSON file holds only the keys its part takes: a key
    misspelled (a bone's "tranlsate") or one the format does not have (a bone's "rotate") was
    ignored without a word. What is not an object is left to from_json, which names it."""
    def objects(v: Any, at: str, kind: str) -> List[Tuple[Dict[str, Any], str, str]]:
        return [(v, at, kind)] if isinstance(v, dict) else []

    todo = objects(data, "", "")
    top = data if isinstance(data, dict) else {}
    todo += objects(top.get("mesh"), "mesh", "mesh") + objects(top.get("skin"), "skin", "skin")
    todo += objects(top.get("animation"), "animation", "animation")
    bones = top.get("bones")
    for i, b in enumerate(bones if isinstance(bones, list) else []):
        todo += objects(b, f"bones[{i}]", "bone")
    anim = top.get("animation")
    tracks = anim.get("tracks") if isinstance(anim, dict) else None
    for n, tr in enumerate(tracks if isinstance(tracks, list) else []):
        todo += objects(tr, f"animation.tracks[{n}]", "track")
        keys = tr.get("keys") if isinstance(tr, dict) else None
        for j, k in enumerate(keys if isinstance(keys, list) else []):
            todo += objects(k, f"animation.tracks[{n}].keys[{j}]", "key")
    for obj, at, kind in todo:
        allowed = _JSON_KEYS[kind]
        unknown = [k for k in obj if k not in allowed]
        if unknown:
            raise AnimError(f"{w}{at or '(top level)'}: unknown key {unknown[0]!r} "
                            f"(allowed: {', '.join(allowed)})")


def _one_of(obj: Dict[str, Any], first: str, second: str, what: str, takes: str) -> None:
    """Two keys of which an object takes one (a bone's "bind" or "bind_translate", a key's
    "quat" or "rotate"): with both, one was used and the other ignored without a word."""
    if first in obj and second in obj:
        raise AnimError(f"{what}: both {first!r} and {second!r} are given; {takes}")


def from_json(data: Any, source: str = "anim.json") -> Rig:
    """The animation JSON format:
    {"mesh": {"positions": [[x,y,z],...], "indices": [[a,b,c],...]},
     "bones": [{"parent": -1, "bind": [16 numbers, column-major] | "bind_translate": [x,y,z]}],
     "skin": {"joints": [[j0..j3],...], "weights": [[w0..w3],...]},
     "animation": {"duration": s, "tracks": [{"bone": i, "keys": [{"time": t,
         "rotate": [ax, ay, az, degrees] | "quat": [w,x,y,z], "translate": [x,y,z]}]}]}}
    Key times are seconds from the animation's start: >= 0, increasing strictly per track;
    a bone has at most one track; a bone takes "bind" or "bind_translate", a key "quat" or
    "rotate", not both. duration (default: the last key time) is the loop's
    length: finite, above 0 and at least every key time, or 0 if every key is at time 0 (a
    still pose, as no tracks at all are)."""
    w = _where(source)
    _check_keys(data, w)
    try:
        top = _part(data, "(top level)", w)
        m = _part(_member(top, "mesh", "(top level)", w), "mesh", w)
        mesh = fmesh.from_arrays(_member(m, "positions", "mesh", w), _member(m, "indices", "mesh", w),
                                 normals=m.get("normals"), name=source)
        bones = [_part(b, f"bones[{i}]", w)
                 for i, b in enumerate(_entries(_member(top, "bones", "(top level)", w), "bones", w))]
        parents = [_index(b.get("parent", -1), f"{w}bones[{i}].parent")
                   for i, b in enumerate(bones)]
        ibind = []
        for i, b in enumerate(bones):
            _one_of(b, "bind", "bind_translate", f"{w}bones[{i}]",
                    "a bone takes one (the inverse bind matrix, or its translation)")
            if "bind" in b:
                ibind.append(_numbers(b["bind"], 16, f"{w}bones[{i}].bind").reshape(4, 4).T)
            else:
                mm = np.eye(4)
                mm[:3, 3] = -_numbers(b.get("bind_translate", [0, 0, 0]), 3, f"{w}bones[{i}].bind_translate")
                ibind.append(mm)
        sk = _part(_member(top, "skin", "(top level)", w), "skin", w)
        joints = _skin_rows(_member(sk, "joints", "skin", w), f"{w}skin joints", "integer bone indices")
        if not np.all(np.isfinite(joints)) or np.any(joints != np.floor(joints)):
            raise AnimError(f"{w}skin joints must be integer bone indices")
        weights = _skin_rows(_member(sk, "weights", "skin", w), f"{w}skin weights", "numbers")
        joints = _joint_indices(joints, weights, len(bones), w)
        anim = None
        if "animation" in top:
            a = _part(top["animation"], "animation", w)
            tracks = [Track(np.zeros(1), np.array([[1.0, 0, 0, 0]]), np.zeros((1, 3)))
                      for _ in bones]
            rest = [_numbers(b.get("translate", [0, 0, 0]), 3, f"{w}bones[{i}].translate")
                    for i, b in enumerate(bones)]
            for i in range(len(bones)):
                tracks[i].translations = np.asarray([rest[i]], dtype=np.float64)
            seen: Dict[int, int] = {}  # bone -> its track's position in "tracks"
            for n_tr, tr in enumerate(_entries(_member(a, "tracks", "animation", w),
                                               "animation.tracks", w)):
                at = f"animation.tracks[{n_tr}]"
                tr = _part(tr, at, w)
                i = _index(_member(tr, "bone", at, w), f"{w}animation track bone")
                if not 0 <= i < len(bones):
                    raise AnimError(f"{w}animation track for bone {_show(i)}: no such bone")
                if i in seen:  # the later one replaced the first, and nothing said so
                    raise AnimError(f"{w}animation tracks {seen[i]} and {n_tr} both animate "
                                    f"bone {i}; a bone takes one track")
                seen[i] = n_tr
                keys = _entries(_member(tr, "keys", at, w), f"{at}.keys", w)
                if not keys:  # the default duration (the last key time) raised IndexError
                    raise AnimError(f"{w}animation track {n_tr} (bone {i}) has no keys; a track "
                                    f"takes one key or more (a bone without a track keeps its "
                                    f"rest pose)")
                times, rots, poss = [], [], []
                for j, k in enumerate(keys):
                    key = f"{w}animation track for bone {i} key {j}"
                    k = _part(k, f"{at}.keys[{j}]", w)
                    times.append(_time(_member(k, "time", f"{at}.keys[{j}]", w), f"{key} time"))
                    _one_of(k, "quat", "rotate", key,
                            "a key takes one rotation (a quaternion, or axis and degrees)")
                    rots.append(_key_rotation(k, key))
                    poss.append(_numbers(k["translate"], 3, f"{key} translate") if "translate" in k
                                else rest[i])
                tracks[i] = Track(np.asarray(times), np.asarray(rots), np.asarray(poss))
            last = max(float(t.times[-1]) for t in tracks)
            if "duration" in a:
                dur = _duration(a["duration"], f"{w}animation duration", still=last == 0)
                _keys_within(tracks, seen, dur, w)
            else:
                dur = last
            anim = Animation(tracks, dur)
    except AnimError:
        raise
    except InputError as e:  # the mesh's checks (fixel.mesh): a rig's error all the same
        raise AnimError(str(e)) from None
    except (KeyError, TypeError, ValueError, IndexError, AttributeError, OverflowError) as e:
        raise AnimError(f"{w}malformed animation JSON: {e!r}") from None
    rig = Rig(mesh, Skeleton(parents, np.asarray(ibind)), Skin(joints, weights), anim, source)
    return validate(rig)


_GLTF_COMPONENTS = {5120: "i1", 5121: "u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
_GLTF_SIZES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
# (componentType, normalized) -> the spec's name for what the elements hold
_GLTF_EFFECTIVE = {(5120, False): "sint8", (5120, True): "snorm8", (5121, False): "uint8",
                   (5121, True): "unorm8", (5122, False): "sint16", (5122, True): "snorm16",
                   (5123, False): "uint16", (5123, True): "unorm16", (5125, False): "uint32",
                   (5126, False): "float32"}
# what each use of an accessor takes (glTF 2.0: 3.7.2.1, 3.7.2.2, 3.7.3, 3.11)
_GLTF_KINDS: Dict[str, Tuple[str, Tuple[str, ...]]] = {
    "POSITION": ("VEC3", ("float32",)),
    "NORMAL": ("VEC3", ("float32",)),
    "indices": ("SCALAR", ("uint8", "uint16", "uint32")),
    "JOINTS_0": ("VEC4", ("uint8", "uint16")),
    "WEIGHTS_0": ("VEC4", ("float32", "unorm8", "unorm16")),
    "inverseBindMatrices": ("MAT4", ("float32",)),
    "input": ("SCALAR", ("float32",)),
    "rotation": ("VEC4", ("float32", "snorm8", "unorm8", "snorm16", "unorm16")),
    "translation": ("VEC3", ("float32",)),
}


# elements of an accessor without a bufferView (zeros, or sparse), which take memory the file
# does not hold: 2**20 MAT4 are 128 MiB as float64, far more than a device takes of anything
GLTF_MAX_ZEROS = 1 << 20


def _ref(items: Optional[Sequence[Any]], i: Any, what: str, kind: str, path: Path,
         among: str = "the file") -> Any:
    """items[i] for an index the file gives; out of range is an AnimError naming who refers to
    it (a negative index took an item from the end, a missing one raised a TypeError)."""
    seq = items or []
    if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < len(seq):
        raise AnimError(f"{path}: {what}: no {kind} {_show(i)} ({among} has {len(seq)})")
    return seq[i]


def _data_uri(uri: str, what: str, path: Path) -> bytes:
    """The bytes of a data: URI (RFC 2397): base64 after ';base64,', else percent-encoded."""
    head, comma, body = uri[len("data:"):].partition(",")
    if not comma:
        raise AnimError(f"{path}: {what}: a data: URI needs a ',' before its data")
    if not head.lower().endswith(";base64"):
        return urllib.parse.unquote_to_bytes(body)
    try:  # validate: b64decode alone dropped what is not base64 and read the rest shifted
        return base64.b64decode(body, validate=True)
    except binascii.Error as e:
        raise AnimError(f"{path}: {what}: the data: URI is not valid base64 ({e})") from None


def _gltf_buffers(gltf: Any, path: Path) -> List[bytes]:
    out = []
    for i, b in enumerate(gltf.buffers):
        uri = b.uri
        if uri is None:
            if i > 0:  # glTF 2.0: the GLB-stored buffer is the first one, none other lacks a uri
                raise AnimError(f"{path}: buffer {i} has no uri: only buffer 0 may refer to the "
                                f"GLB's binary chunk")
            blob = gltf.binary_blob()
            if blob is None:
                raise AnimError(f"{path}: buffer {i} has no data")
            out.append(bytes(blob))
        elif uri.startswith("data:"):
            out.append(_data_uri(uri, f"buffer {i}", path))
        else:
            try:  # a relative URI reference: 'arm%20data.bin' is the file 'arm data.bin'
                out.append((path.parent / urllib.parse.unquote(uri)).read_bytes())
            except OSError as e:
                raise AnimError(f"{path}: buffer {i} ({uri}): {e}") from None
    return out


def _size(v: Any, what: str, path: Path, least: int = 0) -> int:
    """A byte offset, length or count from the file: an integer >= least."""
    if isinstance(v, bool) or not isinstance(v, int) or v < least:
        raise AnimError(f"{path}: {what} is {_show(v)}; it must be an integer >= {least}")
    return v


def _gltf_span(gltf: Any, buffers: List[bytes], src: Any, count: int, item: int, what: str,
               path: Path, packed: bool = False) -> Tuple[bytes, int, int]:
    """(buffer, offset of the first element, stride) of `count` elements of `item` bytes that
    `src` (an accessor, or a sparse accessor's indices or values: packed, without a stride)
    places in a bufferView, each within the view and the view within its buffer (3.6.2.4)."""
    v = src.bufferView
    view = _ref(gltf.bufferViews, v, what, "bufferView", path)
    data = _ref(buffers, view.buffer, f"bufferView {v}", "buffer", path)
    v_off = _size(view.byteOffset or 0, f"bufferView {v} byteOffset", path)
    v_len = _size(view.byteLength, f"bufferView {v} byteLength", path)
    if v_off + v_len > len(data):
        raise AnimError(f"{path}: bufferView {v} (bytes {_show(v_off)}..{_show(v_off + v_len)}) runs past the "
                        f"end of buffer {view.buffer} ({len(data)} bytes)")
    if packed and view.byteStride is not None:
        raise AnimError(f"{path}: {what}: bufferView {v} has a byteStride; these are packed")
    stride = (item if view.byteStride is None
              else _size(view.byteStride, f"bufferView {v} byteStride", path, least=1))
    if stride < item:
        raise AnimError(f"{path}: {what}: bufferView {v} byteStride {stride} is less "
                        f"than its {item}-byte elements (they would overlap)")
    a_off = _size(src.byteOffset or 0, f"{what} byteOffset", path)
    end = a_off + stride * (count - 1) + item
    if end > v_len:
        raise AnimError(f"{path}: {what} needs {_show(end)} bytes of bufferView {v}, which has {v_len}")
    return data, v_off + a_off, stride


def _gltf_read(gltf: Any, buffers: List[bytes], src: Any, count: int, dt: np.dtype, n: int,
               what: str, path: Path, packed: bool = False) -> np.ndarray:
    """(count, n) elements of n components of dt from where src places them, as float64."""
    data, start, stride = _gltf_span(gltf, buffers, src, count, dt.itemsize * n, what, path, packed)
    # a strided view of the buffer: one copy, no Python loop over the elements
    return np.ndarray((count, n), dtype=dt, buffer=data, offset=start,
                      strides=(stride, dt.itemsize)).astype(np.float64)


def _gltf_sparse(gltf: Any, buffers: List[bytes], sparse: Any, a: np.ndarray, dt: np.dtype,
                 what: str, path: Path) -> np.ndarray:
    """a with the elements a sparse accessor replaces (3.6.2.5): `count` strictly increasing
    indices below len(a), and as many packed values of a's component type."""
    k = _size(sparse.count, f"{what} count", path, least=1)
    if k > len(a):
        raise AnimError(f"{path}: {what} count {_show(k)} is more than the accessor's {len(a)}")
    fmt = {5121: "u1", 5123: "<u2", 5125: "<u4"}.get(sparse.indices.componentType)
    if fmt is None:
        raise AnimError(f"{path}: {what} indices: componentType {sparse.indices.componentType} "
                        f"(UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT)")
    idx: np.ndarray = _gltf_read(gltf, buffers, sparse.indices, k, np.dtype(fmt), 1, f"{what} indices",
                     path, packed=True)[:, 0].astype(np.int64)
    if np.any(np.diff(idx) <= 0) or idx[-1] >= len(a):
        raise AnimError(f"{path}: {what} indices must increase strictly and be below {len(a)}")
    out = a.copy()
    out[idx] = _gltf_read(gltf, buffers, sparse.values, k, dt, a.shape[1], f"{what} values",
                          path, packed=True)
    return out


def _gltf_accessor(gltf: Any, buffers: List[bytes], index: Any, path: Path,
                   what: str, kind: str) -> np.ndarray:
    """The elements (count, components) of accessor `index`, which `what` refers to as a
    `kind` of _GLTF_KINDS; another type or component type is an AnimError."""
    acc = _ref(gltf.accessors, index, what, "accessor", path)
    typ, allowed = _GLTF_KINDS[kind]
    eff = _GLTF_EFFECTIVE.get((acc.componentType, bool(acc.normalized)))
    if acc.type != typ or eff not in allowed:
        got = eff or f"componentType {acc.componentType}{' normalized' if acc.normalized else ''}"
        raise AnimError(f"{path}: {what} (accessor {index}) is {acc.type} of {got}; it must be "
                        f"{typ} of {' or '.join(allowed)}")
    fmt = _GLTF_COMPONENTS[acc.componentType]
    dt: np.dtype[Any] = np.dtype(fmt)
    n = _GLTF_SIZES[acc.type]
    count = _size(acc.count, f"accessor {index} count", path, least=1)
    if acc.bufferView is None and count > GLTF_MAX_ZEROS:  # np.zeros raised a bare MemoryError
        raise AnimError(f"{path}: {what} (accessor {index}): count {_show(count)} without a "
                        f"bufferView (elements of zeros, or sparse); this loader takes up to "
                        f"{GLTF_MAX_ZEROS} such elements")
    a = (np.zeros((count, n)) if acc.bufferView is None
         else _gltf_read(gltf, buffers, acc, count, dt, n, f"accessor {index}", path))
    if acc.sparse is not None:
        a = _gltf_sparse(gltf, buffers, acc.sparse, a, dt, f"accessor {index} sparse", path)
    if acc.normalized:  # c / 255, c / 65535; signed c / 127, c / 32767 with -128, -32768 as -1
        a = np.maximum(a / float(np.iinfo(dt).max), -1.0)
    return a


def _gltf_keys(acc: Any, sampler: Any, what: str, target: str,
               path: Path) -> Tuple[np.ndarray, np.ndarray]:
    """Key times (K,) and values (K, components) of a LINEAR or STEP sampler animating a
    rotation or translation: as many values as times, the times finite, >= 0 and increasing.
    STEP keys come back as LINEAR ones that hold each value until the next key."""
    interpolation = sampler.interpolation or "LINEAR"
    if interpolation not in ("LINEAR", "STEP"):
        raise AnimError(f"{path}: {what}: interpolation {interpolation} is not supported "
                        f"(LINEAR or STEP)")
    times = acc(sampler.input, f"{what} input", "input").reshape(-1)
    vals = acc(sampler.output, f"{what} output", target)
    if len(vals) != len(times):
        raise AnimError(f"{path}: {what}: {len(times)} key times but {len(vals)} {target} "
                        f"values (one per key)")
    if not np.all(np.isfinite(vals)):
        k = int(np.argmax(~np.isfinite(vals).all(axis=1)))
        raise AnimError(f"{path}: {what} output: {target} value {k} is not finite")
    zero = np.linalg.norm(vals, axis=1) < QUAT_LEAST if target == "rotation" else np.zeros(0)
    if zero.any():  # refused in validate as "a rotation key is zero", naming no sampler
        k = int(np.argmax(zero))
        raise AnimError(f"{path}: {what} output: rotation value {k} (x y z w "
                        f"{' '.join(f'{x:.6g}' for x in vals[k])}) is zero; a rotation is a "
                        f"quaternion of length 1")
    if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
        raise AnimError(f"{path}: {what} input: key times must be finite and increase strictly")
    if len(times) and times[0] < 0:  # glTF 2.0 3.11: sampler input times are >= 0
        raise AnimError(f"{path}: {what} input: key time {times[0]:.6g} is negative; glTF key "
                        f"times are >= 0")
    return _step_as_linear(times, vals) if interpolation == "STEP" else (times, vals)


def _step_as_linear(times: np.ndarray, vals: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Keys t0 v0, t1 v1, ... held (STEP) as linear keys: t0 v0, t1 - e v0, t1 v1, ... with e
    a millionth of the gap (at most 1 us), so the times still increase strictly."""
    if len(times) < 2:
        return times, vals
    t = np.empty(2 * len(times) - 1)
    t[0::2] = times
    t[1::2] = times[1:] - np.minimum(np.diff(times) * 1e-6, 1e-6)
    return t, np.repeat(vals, 2, axis=0)[:-1]


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a * b for quaternions w x y z (b applied first)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw])


def _quat_from_matrix(r: np.ndarray) -> np.ndarray:
    """The unit quaternion w x y z of a rotation matrix (the largest of the four first)."""
    t = np.trace(r)
    cands = [1 + t, 1 + r[0, 0] - r[1, 1] - r[2, 2], 1 - r[0, 0] + r[1, 1] - r[2, 2],
             1 - r[0, 0] - r[1, 1] + r[2, 2]]
    k = int(np.argmax(cands))
    h = math.sqrt(max(cands[k], 0.0)) * 2
    if k == 0:
        q = [h / 4, (r[2, 1] - r[1, 2]) / h, (r[0, 2] - r[2, 0]) / h, (r[1, 0] - r[0, 1]) / h]
    elif k == 1:
        q = [(r[2, 1] - r[1, 2]) / h, h / 4, (r[0, 1] + r[1, 0]) / h, (r[0, 2] + r[2, 0]) / h]
    elif k == 2:
        q = [(r[0, 2] - r[2, 0]) / h, (r[0, 1] + r[1, 0]) / h, h / 4, (r[1, 2] + r[2, 1]) / h]
    else:
        q = [(r[1, 0] - r[0, 1]) / h, (r[0, 2] + r[2, 0]) / h, (r[1, 2] + r[2, 1]) / h, h / 4]
    return quat_normalize(np.asarray(q))


def _node_transform(nd: Any, i: int, path: Path) -> Tuple[np.ndarray, float]:
    """Node i's local transform as a pose (w x y z tx ty tz) and a uniform scale s: a point v
    goes to R (s v) + t. A non-uniform scale, a shear or a mirror is an AnimError."""
    for name, n in (("matrix", 16), ("rotation", 4), ("translation", 3), ("scale", 3)):
        _node_numbers(getattr(nd, name), n, f"node {i} {name}", path)
    if nd.matrix is not None:
        m = np.asarray(nd.matrix, dtype=np.float64).reshape(4, 4).T   # column-major
        if not np.all(np.isfinite(m)):  # det of NaN raised numpy's RuntimeWarning
            raise AnimError(f"{path}: node {i}: its matrix is not finite")
        a, det = m[:3, :3], float(np.linalg.det(m[:3, :3]))
        sc = math.copysign(abs(det) ** (1 / 3), det) if det else 0.0
        if (not np.allclose(m[3], [0, 0, 0, 1]) or sc <= 0
                or not np.allclose((a / sc) @ (a / sc).T, np.eye(3), atol=1e-5)):
            raise AnimError(f"{path}: node {i}: its matrix is not a rotation, a translation and "
                            f"a uniform scale")
        return np.concatenate([_quat_from_matrix(a / sc), m[:3, 3]]), sc
    scale = np.asarray(nd.scale if nd.scale is not None else [1.0, 1.0, 1.0], dtype=np.float64)
    if not (scale[0] > 0 and np.allclose(scale, scale[0], rtol=1e-6, atol=0)):
        raise AnimError(f"{path}: node {i} is scaled {nd.scale}; only a uniform scale can be "
                        f"taken into the bones")
    r = nd.rotation or [0, 0, 0, 1]          # glTF: x y z w
    t = nd.translation or [0, 0, 0]
    if not (np.all(np.isfinite(np.asarray(r, dtype=np.float64)))
            and np.all(np.isfinite(np.asarray(t, dtype=np.float64))) and np.all(np.isfinite(scale))):
        raise AnimError(f"{path}: node {i}: its rotation, translation or scale is not finite")
    if not np.any(np.asarray(r, dtype=np.float64)):  # normalized, NaN and a RuntimeWarning
        raise AnimError(f"{path}: node {i}: its rotation (x y z w 0 0 0 0) is zero; a rotation "
                        f"is a quaternion of length 1")
    return np.array([*quat_normalize(np.array([r[3], r[0], r[1], r[2]], dtype=np.float64)), *t],
                    dtype=np.float64), float(scale[0])


def _node_numbers(v: Any, n: int, what: str, path: Path) -> None:
    """A node's matrix, rotation, translation or scale: absent, or n numbers. Another length
    escaped as a bare ValueError or IndexError (a rotation of 2 numbers: its w)."""
    if v is not None and (not isinstance(v, (list, tuple)) or len(v) != n
                          or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
        raise AnimError(f"{path}: {what} is {_show(v)}; it must be {n} numbers")


def _compose_similarity(a: Tuple[np.ndarray, float], b: Tuple[np.ndarray, float]
                        ) -> Tuple[np.ndarray, float]:
    """a * b of two (pose, uniform scale) transforms (b applied first)."""
    (pa, sa), (pb, sb) = a, b
    return (np.concatenate([_quat_mul(pa[:4], pb[:4]), quat_matrix(pa[:4]) @ (sa * pb[4:]) + pa[4:]]),
            sa * sb)


@dataclass
class _Fold:
    """What lies between a joint and its parent joint (or the scene's root) in the node tree:
    the nodes that are not joints, as one transform F, and the scales above. glTF gives each
    joint its global transform, parents included; with joint_scale s and parent_scale s_P
    (the uniform scales accumulated above the joint and above its parent joint) the joint is
    the rigid local pose (q_F q_L, R_F (s t_L) + s_P t_F) times s, and s goes into its inverse
    bind matrix. Left-multiplying keys keeps slerp and lerp between them exact."""
    parent: int
    transform: Tuple[np.ndarray, float]
    parent_scale: float
    joint_scale: float

    def pose(self, local: np.ndarray) -> np.ndarray:
        f, _ = self.transform
        return np.concatenate([_quat_mul(f[:4], local[:4]),
                               quat_matrix(f[:4]) @ (self.joint_scale * local[4:])
                               + self.parent_scale * f[4:]])


def _gltf_folds(gltf: Any, joints_nodes: List[int], parent_of: Dict[int, int],
                animated: Dict[int, int], path: Path) -> List[_Fold]:
    """For each joint, its nearest joint ancestor and the static nodes between (see _Fold).
    Such a node animated, or scaled other than uniformly, is an AnimError."""
    index = {j: b for b, j in enumerate(joints_nodes)}
    folds: List[Optional[_Fold]] = [None] * len(joints_nodes)

    def fold(b: int) -> _Fold:
        if folds[b] is not None:
            return folds[b]  # type: ignore[return-value]
        f: Tuple[np.ndarray, float] = (np.array([1.0, 0, 0, 0, 0, 0, 0]), 1.0)
        node, seen = parent_of.get(joints_nodes[b]), 0
        while node is not None and node not in index:
            seen += 1
            if seen > len(gltf.nodes):
                raise AnimError(f"{path}: the node hierarchy has a cycle above joint node "
                                f"{joints_nodes[b]}")
            if node in animated:
                raise AnimError(f"{path}: animation 0 channel {animated[node]} moves node {node}, "
                                f"which is not a joint but lies above joint node {joints_nodes[b]}; "
                                f"make it a joint of the skin")
            f = _compose_similarity(_node_transform(gltf.nodes[node], node, path), f)
            node = parent_of.get(node)
        parent = index[node] if node is not None else -1
        parent_scale = fold(parent).joint_scale if parent >= 0 else 1.0
        folds[b] = _Fold(parent, f, parent_scale, parent_scale * f[1])
        return folds[b]  # type: ignore[return-value]

    for b in range(len(joints_nodes)):
        fold(b)
    return folds  # type: ignore[return-value]


_Read = Callable[[Any, str, str], np.ndarray]  # (accessor index, who refers to it, its use)


@dataclass
class _Primitive:
    """What one triangle-list primitive of the skinned mesh gives, indices into its own vertices."""
    positions: np.ndarray
    triangles: np.ndarray
    normals: Optional[np.ndarray]
    joints: np.ndarray
    weights: np.ndarray


def _gltf_primitive(gltf: Any, acc: _Read, m: int, k: int, path: Path) -> _Primitive:
    """Primitive k of mesh m: a triangle list with POSITION, JOINTS_0 and WEIGHTS_0."""
    where = f"mesh {m} primitive {k}"
    prim = gltf.meshes[m].primitives[k]
    attrs = prim.attributes
    if attrs.POSITION is None:
        raise AnimError(f"{path}: {where} has no POSITION")
    if (4 if prim.mode is None else prim.mode) != 4:  # strips, fans, lines, points
        raise AnimError(f"{path}: {where} has mode {prim.mode}; only triangle lists (4) are supported")
    if attrs.JOINTS_0 is None or attrs.WEIGHTS_0 is None:
        raise AnimError(f"{path}: {where} of the skinned mesh has no JOINTS_0 / WEIGHTS_0; "
                        f"every vertex needs its bones")
    pos = acc(attrs.POSITION, f"{where} POSITION", "POSITION")
    _gltf_check_vertices(pos, f"{path}: {where} POSITION (accessor {attrs.POSITION})",
                         fmesh.MAX_COORD)
    read = {}
    for name in ("NORMAL", "JOINTS_0", "WEIGHTS_0"):
        if getattr(attrs, name) is None:
            continue
        a = read[name] = acc(getattr(attrs, name), f"{where} {name}", name)
        if len(a) != len(pos):  # merged, a shortfall here would shift the next primitive's
            raise AnimError(f"{path}: {where} {name} (accessor {getattr(attrs, name)}) has "
                            f"{len(a)} elements, POSITION has {len(pos)}; one per vertex")
    _gltf_no_more_influences(attrs, acc, where, path)
    nrm = read.get("NORMAL")
    if nrm is not None:
        _gltf_check_vertices(nrm, f"{path}: {where} NORMAL (accessor {attrs.NORMAL})")
    if prim.indices is None:
        idx = np.arange(len(pos))
    else:
        idx = acc(prim.indices, f"{where} indices", "indices").reshape(-1).astype(np.int64)
        out = np.where(idx >= len(pos))[0]
        if len(out):
            raise AnimError(f"{path}: {where} indices (accessor {prim.indices}): element "
                            f"{int(out[0])} is vertex {int(idx[out[0]])}, but POSITION has "
                            f"{len(pos)} ({len(out)} such indices)")
    if len(idx) % 3:
        what = "indices" if prim.indices is not None else "vertices"
        raise AnimError(f"{path}: {where}: {len(idx)} {what} is not a whole number of triangles")
    try:  # anything the mesh checks find beyond the above, named by the primitive
        part = fmesh.from_arrays(pos, idx.reshape(-1, 3), normals=nrm, name=f"{path}: {where}")
    except InputError as e:
        raise AnimError(str(e)) from None
    return _Primitive(part.positions, part.indices, part.normals,
                      read["JOINTS_0"].astype(np.int64), read["WEIGHTS_0"])


def _gltf_no_more_influences(attrs: Any, acc: _Read, where: str, path: Path) -> None:
    """WEIGHTS_1, WEIGHTS_2, ... (a fifth bone and more per vertex) with a nonzero weight is an
    AnimError: the device takes four, and dropping the rest moved those vertices silently when
    the first four still summed to one within WEIGHT_TOLERANCE."""
    k = 1
    while getattr(attrs, f"WEIGHTS_{k}", None) is not None:
        name = f"WEIGHTS_{k}"
        w = acc(getattr(attrs, name), f"{where} {name}", "WEIGHTS_0")
        used = np.where((w != 0).any(axis=1))[0]
        if len(used):
            raise AnimError(f"{path}: {where} {name} (accessor {getattr(attrs, name)}): vertex "
                            f"{int(used[0])} has more than four bones ({len(used)} such "
                            f"vertices); the device takes four per vertex")
        k += 1


def _gltf_no_morphing(gltf: Any, node_i: int, path: Path) -> None:
    """Morph targets are not read: the mesh loads in its base shape. That is the shape glTF
    draws only while every target's weight is zero, so a nonzero default weight (mesh.weights)
    or a channel of animation 0 animating the node's weights is an AnimError."""
    m = gltf.nodes[node_i].mesh
    if not any(p.targets for p in gltf.meshes[m].primitives):
        return
    w = [float(x) for x in gltf.meshes[m].weights or []]
    if any(x != 0 for x in w):
        raise AnimError(f"{path}: mesh {m} has morph targets with weights {w}; morph targets "
                        f"are not read, so it would be drawn without them")
    for c, ch in enumerate(gltf.animations[0].channels if gltf.animations else []):
        if ch.target.node == node_i and ch.target.path == "weights":
            raise AnimError(f"{path}: animation 0 channel {c} animates the morph target weights "
                            f"of node {node_i}; morph targets are not read")


def _gltf_check_vertices(a: np.ndarray, what: str, limit: Optional[float] = None) -> None:
    """Every element finite (and below limit in magnitude), else an AnimError naming the first."""
    def show(v: int) -> str:
        return "(" + ", ".join(f"{x:.6g}" for x in a[v]) + ")"

    bad = ~np.isfinite(a).all(axis=1)
    if bad.any():
        v = int(np.argmax(bad))
        raise AnimError(f"{what}: vertex {v} is {show(v)}, not finite ({int(bad.sum())} such vertices)")
    if limit is not None and len(a) and np.abs(a).max() >= limit:
        v = int(np.argmax(np.abs(a).max(axis=1)))
        raise AnimError(f"{what}: vertex {v} is {show(v)}, beyond the +-{limit:g} a device mesh "
                        f"holds (Q16.16 with headroom); the rig is sent unscaled, so scale the "
                        f"model in the file")


def _gltf_mesh(gltf: Any, acc: _Read, m: Any, node_i: int, path: Path
               ) -> Tuple[fmesh.Mesh, np.ndarray, np.ndarray]:
    """Mesh m as one mesh, joints and weights: the primitives' vertices one after the other,
    each primitive's indices offset by the vertices before it. A primitive without NORMAL,
    in a mesh where another has them, gets its own computed normals (what it gets alone)."""
    prims = _ref(gltf.meshes, m, f"node {node_i}", "mesh", path).primitives
    _ref(prims, 0, f"mesh {m}", "primitive", path, "the mesh")
    parts = [_gltf_primitive(gltf, acc, m, k, path) for k in range(len(prims))]
    starts = np.cumsum([0] + [len(p.positions) for p in parts])
    normals = None
    if any(p.normals is not None for p in parts):
        normals = np.concatenate([p.normals if p.normals is not None
                                  else fmesh.compute_normals(p.positions, p.triangles)
                                  for p in parts])
    mesh = fmesh.from_arrays(np.concatenate([p.positions for p in parts]),
                             np.concatenate([p.triangles + s for p, s in zip(parts, starts)]),
                             normals=normals, name=str(path))
    return (mesh, np.concatenate([p.joints for p in parts]),
            np.concatenate([p.weights for p in parts]))


def _gltf_version(v: Any, what: str, path: Path) -> Tuple[int, int]:
    """MAJOR.MINOR of an asset version (glTF 2.0 3.2: the pattern ^[0-9]+\\.[0-9]+$)."""
    if not isinstance(v, str) or not re.fullmatch(r"[0-9]+\.[0-9]+", v):
        raise AnimError(f"{path}: asset.{what} {_show(v)} is not MAJOR.MINOR (glTF 2.0 writes \"2.0\")")
    major, minor = v.split(".")
    return int(major), int(minor)


def _gltf_check_version(asset: Any, path: Path) -> None:
    """A file this loader can read: asset.minVersion (when given) at most 2.0, else an
    asset.version of major 2 (a later 2.x is meant to load in a 2.0 reader). Unchecked, a
    glTF 1.0 or 3.x file was read as 2.0."""
    version, least = getattr(asset, "version", None), getattr(asset, "minVersion", None)
    if _gltf_version(version, "version", path)[0] != 2 and least is None:
        raise AnimError(f"{path}: the file is glTF {version} (asset.version); this loader reads glTF 2.x")
    if least is not None and _gltf_version(least, "minVersion", path) > (2, 0):
        raise AnimError(f"{path}: the file requires glTF {least} (asset.minVersion); this loader "
                        f"reads glTF 2.0")


def _gltf_check_required(gltf: Any, path: Path) -> None:
    """The properties the spec requires of what is read, there: a channel's target and its
    path (of animation 0), a sparse accessor's indices and values. Without them they
    escaped as an AttributeError of None, or (a path) the channel was skipped unsaid. An
    animation without channels (the spec's minItems 1) loaded as a still pose at rest."""
    if gltf.animations and not gltf.animations[0].channels:
        name = gltf.animations[0].name
        raise AnimError(f"{path}: animation 0{f' ({_show(name)})' if name else ''} has no "
                        f"channels; a glTF animation animates one target or more (leave the "
                        f"animation out for a rig at rest)")
    for c, ch in enumerate(gltf.animations[0].channels or [] if gltf.animations else []):
        if ch.target is None:
            raise AnimError(f"{path}: animation 0 channel {c} has no target")
        if ch.target.path is None:  # the channel was skipped: its bone stood still
            raise AnimError(f"{path}: animation 0 channel {c} target: no path; it must be "
                            f"\"rotation\", \"translation\", \"scale\" or \"weights\"")
    for i, a in enumerate(gltf.accessors or []):
        for part in ("indices", "values"):
            if a.sparse is not None and getattr(a.sparse, part) is None:
                raise AnimError(f"{path}: accessor {i} sparse has no {part}")


def _gltf_check_acyclic(joints_nodes: List[int], parent_of: Dict[int, int], nodes: int,
                        path: Path) -> None:
    """No joint lies on or below a cycle of the node hierarchy (glTF's nodes form trees): a
    cycle through joints sent _gltf_folds into endless recursion (a bare RecursionError)."""
    for j in joints_nodes:
        node, steps = j, 0
        while node in parent_of:
            node, steps = parent_of[node], steps + 1
            if steps > nodes:
                raise AnimError(f"{path}: the node hierarchy has a cycle above joint node {j}")


def _gltf_json(path: Path) -> Any:
    """The JSON of a .gltf file or of a GLB's JSON chunk, or None where it cannot be read
    (pygltflib then says why)."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    if data[:4] == b"glTF":  # 12-byte header, then the JSON chunk: length, type, data
        if len(data) < 20 or data[16:20] != b"JSON":
            return None
        data = data[20:20 + struct.unpack_from("<I", data, 12)[0]]
    try:
        return json.loads(data)
    except (ValueError, RecursionError):
        return None


def _gltf_check_types(v: Any, hint: Any, at: str, path: Path) -> None:
    """The value at JSON path `at` against the type pygltflib reads it as (`hint`, from its
    dataclasses), before pygltflib converts it: a failed conversion named no field ("cannot
    read glTF: int too large to convert to float" for a translation of 10**400, "invalid
    literal for int()" for "joints": "abc"), and int() took a count of 1.5 as 1. Strings,
    booleans, extensions and extras are not looked at."""
    if typing.get_origin(hint) is Union:  # Optional[X]
        if v is None:
            return
        hint = next(a for a in typing.get_args(hint) if a is not type(None))
    where = at or "(top level)"
    if hint is int:
        if (isinstance(v, bool) or not isinstance(v, (int, float))
                or (isinstance(v, float) and not (math.isfinite(v) and v == int(v)))):
            got = _show(v) if isinstance(v, float) else _json_kind(v)
            raise AnimError(f"{path}: {where}: expected an integer, got {got}")
    elif hint is float:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise AnimError(f"{path}: {where}: expected a number, got {_json_kind(v)}")
        try:
            float(v)
        except OverflowError:  # an integer beyond the double range
            raise AnimError(f"{path}: {where}: {_TOO_LARGE}: {_show(v)}") from None
    elif typing.get_origin(hint) is list:
        if not isinstance(v, list):
            raise AnimError(f"{path}: {where}: expected a list, got {_json_kind(v)}")
        for i, x in enumerate(v):
            _gltf_check_types(x, typing.get_args(hint)[0], f"{at}[{i}]", path)
    elif dataclasses.is_dataclass(hint):
        if not isinstance(v, dict):
            raise AnimError(f"{path}: {where}: expected an object, got {_json_kind(v)}")
        fields = typing.get_type_hints(hint)
        for key, x in v.items():
            if key in fields and key not in ("extensions", "extras"):
                _gltf_check_types(x, fields[key], f"{at}.{key}" if at else key, path)


def load_gltf(path: Union[str, os.PathLike[str]]) -> Rig:
    """The first skinned mesh of a glTF file (all its primitives, as one mesh), its skin and its
    first animation (rotation and translation channels of the joints; LINEAR or STEP). Joint
    scales must be one."""
    try:
        import pygltflib
    except ImportError:  # pragma: no cover - in the test dependencies
        raise AnimError("pygltflib is needed to read glTF files (pip install pygltflib)") from None
    path = Path(path)
    doc = _gltf_json(path)
    if doc is not None:
        _gltf_check_types(doc, pygltflib.GLTF2, "", path)
    try:
        gltf = pygltflib.GLTF2().load(str(path))
    except Exception as e:  # pygltflib raises many kinds on a bad file
        raise AnimError(f"{path}: cannot read glTF: {e}") from None
    if gltf is None:
        raise AnimError(f"{path}: cannot read glTF")
    _gltf_check_version(gltf.asset, path)
    required = list(gltf.extensionsRequired or [])
    if required:  # compressed or quantized data, say: without the extension it reads as zeros
        raise AnimError(f"{path}: the file requires the glTF extension"
                        f"{'s' if len(required) > 1 else ''} {', '.join(map(str, required))}, "
                        f"which this loader does not read; export it without them")
    _gltf_check_required(gltf, path)
    buffers = _gltf_buffers(gltf, path)
    node_i = next((i for i, nd in enumerate(gltf.nodes) if nd.skin is not None and nd.mesh is not None), None)
    if node_i is None:
        raise AnimError(f"{path}: no skinned mesh (a node with both mesh and skin)")
    node = gltf.nodes[node_i]
    skin = _ref(gltf.skins, node.skin, f"node {node_i}", "skin", path)
    joints_nodes = list(skin.joints or [])
    if not joints_nodes:  # the spec's minItems 1; none escaped as a ValueError of max()
        raise AnimError(f"{path}: skin {node.skin} has no joints")
    for k, j in enumerate(joints_nodes):
        _ref(gltf.nodes, j, f"skin {node.skin} joints", "node", path)
        if j in joints_nodes[:k]:  # a second bone of the same node would never be animated
            raise AnimError(f"{path}: skin {node.skin} joints: node {j} is listed twice")

    def acc(i: Any, what: str, kind: str) -> np.ndarray:
        return _gltf_accessor(gltf, buffers, i, path, what, kind)

    mesh, joints, weights = _gltf_mesh(gltf, acc, node.mesh, node_i, path)
    _gltf_no_morphing(gltf, node_i, path)
    n = len(joints_nodes)
    if n > MAX_BONES:  # before _gltf_folds, whose recursion a chain of ~1000 joints overflowed
        raise AnimError(f"{path}: skin {node.skin}: {n} joints, but a device skeleton holds at "
                        f"most {MAX_BONES} bones")
    parent_of: Dict[int, int] = {}  # node -> the node that lists it among its children
    for i, nd in enumerate(gltf.nodes):
        for c in nd.children or []:
            _ref(gltf.nodes, c, f"node {i} children", "node", path)
            if parent_of.get(c, i) != i:  # the last one was taken: a joint lost its parent joint
                raise AnimError(f"{path}: node {c} is a child of nodes {parent_of[c]} and {i}; a "
                                f"node has one parent (glTF's nodes form trees)")
            parent_of[c] = i
    _gltf_check_acyclic(joints_nodes, parent_of, len(gltf.nodes), path)
    animated: Dict[int, int] = {}  # node -> the first channel of animation 0 that moves it
    targets: Dict[Tuple[int, str], int] = {}  # (node, path) -> its channel
    for c, ch in enumerate(gltf.animations[0].channels if gltf.animations else []):
        if ch.target.node is not None:  # without a node the channel is ignored (spec)
            _ref(gltf.nodes, ch.target.node, f"animation 0 channel {c} target", "node", path)
            animated.setdefault(ch.target.node, c)
            first = targets.setdefault((ch.target.node, ch.target.path), c)
            if first != c:  # the spec forbids it; the later channel silently replaced the first
                raise AnimError(f"{path}: animation 0 channels {first} and {c} both animate the "
                                f"{ch.target.path} of node {ch.target.node}; a target takes one "
                                f"channel")
    folds = _gltf_folds(gltf, joints_nodes, parent_of, animated, path)
    parents = [f.parent for f in folds]
    if skin.inverseBindMatrices is not None:
        what = f"skin {node.skin} inverseBindMatrices"
        ib = acc(skin.inverseBindMatrices, what, "inverseBindMatrices")
        if len(ib) < n:  # more is allowed: the first n are the joints'
            raise AnimError(f"{path}: {what}: {len(ib)} matrices for {n} joints")
        bad = np.where(~np.isfinite(ib[:n]).all(axis=1))[0]
        if len(bad):
            raise AnimError(f"{path}: {what} (accessor {skin.inverseBindMatrices}): matrix "
                            f"{int(bad[0])} is not finite")
        ib = ib[:n].reshape(-1, 4, 4).transpose(0, 2, 1)
    else:
        ib = np.tile(np.eye(4), (n, 1, 1))
    rest = []
    for j in joints_nodes:
        pose, sc = _node_transform(gltf.nodes[j], j, path)
        if abs(sc - 1.0) > 1e-6:
            raise AnimError(f"{path}: joint node {j} is scaled {sc:g}; bones take rotation "
                            f"and translation only")
        rest.append(pose)
    rest_a = np.asarray(rest, dtype=np.float64)
    anim = None
    if gltf.animations:
        a = gltf.animations[0]
        tracks = [Track(np.zeros(1), rest_a[i:i + 1, :4].copy(), rest_a[i:i + 1, 4:].copy())
                  for i in range(n)]
        rot_keys: Dict[int, Tuple[np.ndarray, np.ndarray]] = {}
        pos_keys: Dict[int, Tuple[np.ndarray, np.ndarray]] = {}
        for c, ch in enumerate(a.channels):
            if ch.target.node not in joints_nodes or ch.target.path not in ("rotation", "translation"):
                if ch.target.path == "scale" and ch.target.node in joints_nodes:
                    raise AnimError(f"{path}: animation scales joint node {ch.target.node}; "
                                    f"bones take rotation and translation only")
                continue
            s = _ref(a.samplers, ch.sampler, f"animation 0 channel {c}", "sampler", path,
                     "the animation")
            times, vals = _gltf_keys(acc, s, f"animation 0 sampler {ch.sampler}", ch.target.path, path)
            b = joints_nodes.index(ch.target.node)
            if ch.target.path == "rotation":
                rot_keys[b] = (times, vals[:, [3, 0, 1, 2]])
            else:
                pos_keys[b] = (times, vals)
        for b in range(n):
            key_times = sorted(set(rot_keys.get(b, (np.zeros(0),))[0].tolist())
                               | set(pos_keys.get(b, (np.zeros(0),))[0].tolist()))
            if not key_times:
                continue
            tr_r = Track(*rot_keys[b], np.zeros((len(rot_keys[b][0]), 3))) if b in rot_keys else None
            tr_p = Track(pos_keys[b][0], np.tile([1.0, 0, 0, 0], (len(pos_keys[b][0]), 1)), pos_keys[b][1]) if b in pos_keys else None
            rots, poss = [], []
            for t in key_times:
                rots.append(_sample_track(tr_r, t)[:4] if tr_r else rest_a[b, :4])
                poss.append(_sample_track(tr_p, t)[4:] if tr_p else rest_a[b, 4:])
            tracks[b] = Track(np.asarray(key_times), np.asarray(rots), np.asarray(poss))
        dur = max(float(t.times[-1]) for t in tracks)
        anim = Animation(tracks, dur)
    # the nodes between joints (an armature above the root, say) into the joints' poses
    for b, f in enumerate(folds):
        rest_a[b] = f.pose(rest_a[b])
        ib[b][:3] *= f.joint_scale
        if anim is not None:
            tr = anim.tracks[b]
            keys = np.array([f.pose(np.concatenate([q, t]))
                             for q, t in zip(tr.rotations, tr.translations)])
            anim.tracks[b] = Track(tr.times, keys[:, :4], keys[:, 4:])
    names = [gltf.nodes[j].name or f"joint{j}" for j in joints_nodes]
    rig = Rig(mesh, Skeleton(parents, ib, names, rest_a), Skin(joints, weights), anim, str(path))
    return validate(rig)


# --------------------------------------------------------------------------------- wire

def _affine12(m: np.ndarray) -> List[int]:
    """Upper 3x4 of a 4x4 in column-major order, as q16."""
    cols = [m[:3, c] for c in range(4)]
    return [int(v) for v in q16_array(np.concatenate(cols))]


def pack_skeleton(object_id: int, parents: Sequence[int]) -> bytes:
    return struct.pack("<HBB", object_id, len(parents), 0) + struct.pack(f"<{len(parents)}b", *parents)


def pack_bind(object_id: int, first: int, mats: np.ndarray) -> bytes:
    body = b"".join(struct.pack("<12i", *_affine12(m)) for m in mats)
    return struct.pack("<HBB", object_id, first, len(mats)) + body


def pack_weights(object_id: int, first: int, joints: np.ndarray, weights_q: np.ndarray,
                 fmt: int = 0) -> bytes:
    """weights_q: integers summing to 255 (fmt 0) or 65535 (fmt 1) per vertex."""
    rows = []
    for j, w in zip(joints, weights_q):
        jj = [int(x) if ww else 0 for x, ww in zip(j, w)]
        rows.append(struct.pack("<4B", *jj) + struct.pack("<4B" if fmt == 0 else "<4H", *[int(x) for x in w]))
    return struct.pack("<HBBHH", object_id, fmt, 0, first, len(rows)) + b"".join(rows)


def pack_poses(object_id: int, first: int, poses: np.ndarray) -> bytes:
    body = b""
    for p in poses:
        q = quat_normalize(np.asarray(p[:4], dtype=np.float64))
        body += struct.pack("<7i", *[int(v) for v in q16_array(np.concatenate([q, p[4:7]]))])
    return struct.pack("<HBBBBBB", object_id, first, len(poses), 0, 0, 0, 0) + body


def pack_matrices(object_id: int, first: int, mats: np.ndarray) -> bytes:
    body = b"".join(struct.pack("<12i", *_affine12(m)) for m in mats)
    return struct.pack("<HBBBBBB", object_id, first, len(mats), 1, 0, 0, 0) + body


def _chunks(count: int, per: int, head: int, max_payload: int) -> Iterator[Tuple[int, int]]:
    step = max(1, (max_payload - head) // per)
    for first in range(0, count, step):
        yield first, min(step, count - first)


def upload(dev: Any, object_id: int, rig: Rig, fmt: int = 0) -> None:
    """Sends the skeleton, the inverse bind matrices and the weights of object_id (which
    must already be bound to the rig's mesh). A device error raises fixel.link.DeviceError.
    A fixel.api.Device keeps them, and the last pose send_pose sent, and sends them again
    after a device reset, behind the mesh and the object (fixel.rigstate)."""
    mp = int(getattr(dev.info, "max_payload", 256))
    sk = rig.skeleton
    dev._command(SET_SKELETON, pack_skeleton(object_id, sk.parents), wait=True)
    for first, n in _chunks(sk.bone_count, 48, 4, mp):
        dev._command(SET_BIND, pack_bind(object_id, first, sk.inverse_bind[first:first + n]), wait=True)
    wq = quantize_weights(rig.skin.weights, 255 if fmt == 0 else 65535)
    per = 8 if fmt == 0 else 12
    for first, n in _chunks(rig.mesh.vertex_count, per, 8, mp):
        dev._command(SET_WEIGHTS, pack_weights(object_id, first, rig.skin.joints[first:first + n],
                                               wq[first:first + n], fmt), wait=True)


def send_pose(dev: Any, object_id: int, poses: np.ndarray, wait: bool = False) -> None:
    """Local poses (n, 7) of every bone; the device composes the hierarchy on the last one."""
    mp = int(getattr(dev.info, "max_payload", 256))
    chunks = list(_chunks(len(poses), 28, 8, mp))
    for k, (first, n) in enumerate(chunks):
        dev._command(SET_BONES, pack_poses(object_id, first, poses[first:first + n]),
                     wait=wait and k == len(chunks) - 1)

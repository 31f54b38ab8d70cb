"""Float matrix helpers in double precision, quantized to Q16.16 only for the wire.

Conventions as firmware/include/fixel/fixel.h: right-handed, column vectors (p' = M p),
camera looks down -z, OpenGL clip space. Matrices here are numpy (4, 4) arrays indexed
[row, col]; `to_q16` flattens them column-major (m[col * 4 + row]) as the firmware stores them.
"""
from __future__ import annotations

import math
from typing import Iterable, List, Sequence, Union

import numpy as np

Q16_ONE = 65536
Q16_MAX = 2**31 - 1
Q16_MIN = -(2**31)

#: A 3- or 4-vector as callers have it: a list or tuple of numbers, or a numpy array.
Vector = Union[Sequence[float], np.ndarray]


def q16(value: float) -> int:
    """Round a float to Q16.16 (half away from zero, as the firmware's Q16() macro)."""
    if not math.isfinite(value):
        raise ValueError(f"cannot quantize non-finite value {value!r}")
    scaled = value * Q16_ONE
    r = int(math.floor(scaled + 0.5)) if scaled >= 0 else -int(math.floor(-scaled + 0.5))
    if r > Q16_MAX or r < Q16_MIN:
        raise ValueError(f"value {value!r} is outside the Q16.16 range (about +-32768)")
    return r


def unit(v: Vector) -> np.ndarray:
    """v scaled to length 1 (zero stays zero); scaled down first, since the norm of
    (1e200, 1e200, 0) overflows and v / inf is zero, and that of (1e-320, 0, 0) is 0."""
    a = np.asarray(v, dtype=np.float64)
    big = float(np.abs(a).max())
    if big == 0:
        return a
    a = a / big
    return a / float(np.linalg.norm(a))


def q16_array(values: np.ndarray) -> np.ndarray:
    """Vectorised q16(): float array -> int32 array, rejecting non-finite or out-of-range values."""
    a = np.asarray(values, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError("cannot quantize non-finite values")
    scaled = a * Q16_ONE
    r = np.where(scaled >= 0, np.floor(scaled + 0.5), -np.floor(-scaled + 0.5))
    if r.size and (r.max() > Q16_MAX or r.min() < Q16_MIN):
        raise ValueError("values outside the Q16.16 range (about +-32768)")
    return r.astype(np.int32)


def from_q16(values: Iterable[int]) -> np.ndarray:
    return np.asarray(list(values), dtype=np.float64) / Q16_ONE


def to_q16(m: np.ndarray) -> List[int]:
    """A 4x4 matrix as 16 Q16.16 integers, column-major."""
    m = np.asarray(m, dtype=np.float64)
    if m.shape != (4, 4):
        raise ValueError(f"expected a 4x4 matrix, got shape {m.shape}")
    return [int(v) for v in q16_array(m.T.reshape(16))]


def from_column_major(values: Sequence[float]) -> np.ndarray:
    """16 numbers, column-major (as OpenGL and the firmware store them), to a 4x4 array."""
    if len(values) != 16:
        raise ValueError(f"a matrix needs 16 numbers, got {len(values)}")
    return np.asarray(values, dtype=np.float64).reshape(4, 4).T.copy()


def identity() -> np.ndarray:
    return np.eye(4)


def translate(x: float, y: float, z: float) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def scale(x: float, y: float, z: float) -> np.ndarray:
    return np.diag([x, y, z, 1.0])


def rotate(angle_deg: float, axis: Vector) -> np.ndarray:
    """Rotation by angle_deg degrees about axis, counter-clockwise looking down the axis (GL)."""
    a = np.asarray(axis, dtype=np.float64)
    n = float(np.linalg.norm(a))
    if n == 0.0 or not math.isfinite(n):
        raise ValueError("rotation axis must be a non-zero finite vector")
    x, y, z = a / n
    t = math.radians(angle_deg)
    c, s = math.cos(t), math.sin(t)
    k = 1.0 - c
    m = np.eye(4)
    m[:3, :3] = [
        [x * x * k + c, x * y * k - z * s, x * z * k + y * s],
        [y * x * k + z * s, y * y * k + c, y * z * k - x * s],
        [z * x * k - y * s, z * y * k + x * s, z * z * k + c],
    ]
    return m


def rotate_xyz(rx: float, ry: float, rz: float) -> np.ndarray:
    """Euler angles in degrees, applied to the object in the order x, then y, then z."""
    return rotate(rz, (0, 0, 1)) @ rotate(ry, (0, 1, 0)) @ rotate(rx, (1, 0, 0))


def trs(translation: Sequence[float] = (0, 0, 0), rotation: Sequence[float] = (0, 0, 0),
        scaling: Sequence[float] = (1, 1, 1)) -> np.ndarray:
    """Model matrix T * R * S: scale first, then rotate (Euler xyz, degrees), then translate."""
    return translate(*translation) @ rotate_xyz(*rotation) @ scale(*scaling)


def look_at(eye: Sequence[float], target: Sequence[float], up: Sequence[float]) -> np.ndarray:
    """View matrix as gluLookAt."""
    e = np.asarray(eye, dtype=np.float64)
    with np.errstate(over="ignore"):
        f = np.asarray(target, dtype=np.float64) - e
    if not np.all(np.isfinite(f)):
        raise ValueError("camera eye and target are too far apart (beyond the double range)")
    # unit(): scaled down first, so an eye at 1e300 is not taken for one on the target (the
    # norm overflowed and f / inf was 0, then called parallel to up)
    f = unit(f)
    if not f.any():
        raise ValueError("camera eye and target are the same point")
    # up normalized first: the test below is on the sine of its angle to f, so a short up
    # (0, 1e-13, 0) is not taken for a parallel one
    u = unit(up)
    if not u.any():
        raise ValueError("camera up vector is zero")
    s = np.cross(f, u)
    sn = float(np.linalg.norm(s))
    if sn < 1e-12:
        raise ValueError("camera up vector is parallel to the view direction")
    s /= sn
    u2 = np.cross(s, f)
    m = np.eye(4)
    m[0, :3] = s
    m[1, :3] = u2
    m[2, :3] = -f
    m[:3, 3] = (-s @ e, -u2 @ e, f @ e)
    return m


def perspective(fovy_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """Projection as gluPerspective."""
    if not (0.0 < fovy_deg < 180.0):
        raise ValueError("fovy must be between 0 and 180 degrees")
    if aspect <= 0.0:
        raise ValueError("aspect must be positive")
    if not (0.0 < near < far):
        raise ValueError("need 0 < near < far")
    f = 1.0 / math.tan(math.radians(fovy_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = _depth_offset(near, far)
    m[3, 2] = -1.0
    return m


def _depth_offset(near: float, far: float) -> float:
    """gluPerspective's 2 * far * near / (near - far). Its product overflows for a far near
    1e308 (-inf) although the value is about -2 * near: there it is 2 * near / (near / far - 1),
    which has no product to overflow. Only there: the two forms differ in the last bit, and a
    value on a Q16.16 half step (near 133 / 2^17, far 3 * near) rounds to another integer."""
    v = 2.0 * far * near / (near - far)
    return v if math.isfinite(v) else 2.0 * near / (near / far - 1.0)


def ortho(left: float, right: float, bottom: float, top: float, near: float, far: float) -> np.ndarray:
    """Projection as glOrtho."""
    if left == right or bottom == top or near == far:
        raise ValueError("orthographic volume has zero size")
    m = np.eye(4)
    m[0, 0] = 2.0 / (right - left)
    m[1, 1] = 2.0 / (top - bottom)
    m[2, 2] = -2.0 / (far - near)
    m[0, 3] = -(right + left) / (right - left)
    m[1, 3] = -(top + bottom) / (top - bottom)
    m[2, 3] = -(far + near) / (far - near)
    return m

"""Matrix helpers used by scenes: GL conventions checked on hand-computed values."""
from __future__ import annotations

from typing import Tuple

import numpy as np
import pytest

from fixel import matrix as mx


def _apply(m: np.ndarray, p: Tuple[float, float, float]) -> np.ndarray:
    v = m @ np.array([*p, 1.0])
    return v[:3] / v[3]


def test_perspective_by_hand() -> None:
    m = mx.perspective(90.0, 2.0, 1.0, 3.0)
    # f = 1/tan(45) = 1; [f/aspect, f, (f+n)/(n-f), 2fn/(n-f)] = [0.5, 1, -2, -3]
    assert np.allclose(m, [[0.5, 0, 0, 0], [0, 1, 0, 0], [0, 0, -2, -3], [0, 0, -1, 0]])
    assert np.allclose(_apply(m, (0, 0, -1))[2], -1.0)  # near plane -> NDC z -1
    assert np.allclose(_apply(m, (0, 0, -3))[2], 1.0)  # far plane -> +1


@pytest.mark.parametrize("near, far", [(0.1, 1e308), (1.0, 1e308), (1e-3, 1.7976931348623157e308)])
def test_perspective_with_a_far_near_the_double_range(near: float, far: float) -> None:
    """m[2][3] = 2 far near / (near - far) overflowed to -inf for a far near 1e308, although
    its value is about -2 near."""
    m = mx.perspective(60.0, 1.0, near, far)
    assert m[2, 3] == pytest.approx(-2.0 * near, rel=1e-12) and m[2, 2] == pytest.approx(-1.0)


def test_perspective_depth_offset_keeps_the_gl_formula_bits() -> None:
    """Wherever 2 far near / (near - far) is finite it is what the matrix holds, bit for bit:
    a stable form throughout moved values on a Q16.16 half step (near 133 / 2^17, far 3 near
    rounded to -199 steps instead of -200)."""
    rng = np.random.default_rng(7)
    pairs = [tuple(sorted(p)) for p in 10.0 ** rng.uniform(-3.0, 6.0, (20000, 2))]
    pairs += [(m / 131072, k * m / 131072) for m in range(131, 1200, 2) for k in (3, 5, 6, 7)]
    for near, far in pairs:
        if near < far:
            assert mx.perspective(50.0, 1.5, near, far)[2, 3] == 2.0 * far * near / (near - far)


def test_ortho_corners() -> None:
    m = mx.ortho(-4, 2, -1, 3, 1, 5)
    assert np.allclose(_apply(m, (-4, -1, -1)), (-1, -1, -1))
    assert np.allclose(_apply(m, (2, 3, -5)), (1, 1, 1))


def test_look_at() -> None:
    assert np.allclose(mx.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0)), mx.translate(0, 0, -5))
    v = mx.look_at((5, 0, 0), (0, 0, 0), (0, 1, 0))
    assert np.allclose(_apply(v, (5, 0, 0)), (0, 0, 0))  # the eye is the origin
    assert np.allclose(_apply(v, (0, 0, 0)), (0, 0, -5))  # the target is straight ahead (-z)
    assert np.allclose(_apply(v, (5, 1, 0)), (0, 1, 0))  # up stays up
    assert np.allclose(_apply(v, (5, 0, -1)), (1, 0, 0))  # looking down -x, -z world is right
    with pytest.raises(ValueError):
        mx.look_at((0, 0, 0), (0, 0, 0), (0, 1, 0))
    with pytest.raises(ValueError):
        mx.look_at((0, 0, 1), (0, 0, 0), (0, 0, 1))


def test_rotations_are_counter_clockwise() -> None:
    assert np.allclose(_apply(mx.rotate(90, (0, 0, 1)), (1, 0, 0)), (0, 1, 0))
    assert np.allclose(_apply(mx.rotate(90, (1, 0, 0)), (0, 1, 0)), (0, 0, 1))
    assert np.allclose(_apply(mx.rotate(90, (0, 1, 0)), (0, 0, 1)), (1, 0, 0))
    # Euler xyz: x first, then y: x-axis rotation leaves +x alone, then y turns it to -z
    assert np.allclose(_apply(mx.rotate_xyz(90, 90, 0), (1, 0, 0)), (0, 0, -1))
    t = mx.trs((1, 2, 3), (0, 0, 90), (2, 2, 2))
    assert np.allclose(_apply(t, (1, 0, 0)), (1, 4, 3))  # scale, rotate, then translate


def test_q16_quantization() -> None:
    assert mx.q16(1.0) == 65536 and mx.q16(-0.5 / 65536) == -1 and mx.q16(0.4 / 65536) == 0
    assert mx.to_q16(mx.translate(1, 2, -3))[12:15] == [65536, 131072, -196608]  # column-major
    assert mx.to_q16(np.eye(4))[0::5] == [65536] * 4
    with pytest.raises(ValueError, match="Q16.16 range"):
        mx.q16(40000.0)
    with pytest.raises(ValueError, match="non-finite"):
        mx.q16(float("nan"))
    assert np.allclose(mx.from_column_major(np.arange(16.0)), np.arange(16.0).reshape(4, 4).T)


def test_look_at_takes_a_short_up_and_names_a_zero_one() -> None:
    """A short up vector was refused as parallel to the view direction, and a zero one was
    called parallel too."""
    assert np.allclose(mx.look_at((5, 0, 0), (0, 0, 0), (0, 1e-13, 0)),
                       mx.look_at((5, 0, 0), (0, 0, 0), (0, 1, 0)))
    with pytest.raises(ValueError, match="camera up vector is zero"):
        mx.look_at((0, 0, 3), (0, 0, 0), (0, 0, 0))

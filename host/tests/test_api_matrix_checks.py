"""set_matrix / set_camera round each float matrix once and take shortcuts through the
rounding checks (fixel.scene: written-out determinants, no shape comparison for a matrix
wide enough that rounding cannot distort it). They must decide exactly as the full checks:
the reference below rounds again with fixel.matrix.to_q16, takes the determinant by
cofactors and always compares the shape. Random and adversarial matrices, old and new
decisions and messages compared."""
from __future__ import annotations

import math
from collections import Counter
from typing import Any, Callable, Iterator, List, Optional, Sequence, Tuple

import numpy as np
import pytest

import fixel.matrix as mx
from fixel import api, scene
from fixel.errors import UsageError

Decision = Tuple[str, Any]


# ------------------------------------------------------------------ the full checks, no shortcut
def _det_ref(a: List[List[int]]) -> int:
    if len(a) == 1:
        return a[0][0]
    return sum((-1) ** c * a[0][c] * _det_ref([row[:c] + row[c + 1:] for row in a[1:]])
               for c in range(len(a)) if a[0][c])


def _singular_ref(m: np.ndarray, n: int, what: str, fields: Sequence[str] = ()) -> Optional[str]:
    try:
        q = mx.to_q16(m)
    except ValueError:
        return None
    a = [[q[c * 4 + r] for c in range(n)] for r in range(n)]
    if _det_ref(a):
        return None
    lost = [(r, c) for r in range(n) for c in range(n) if a[r][c] == 0 and m[r, c] != 0]
    if not lost:
        return None
    r, c = lost[0]
    src = f" (from {fields[r]})" if r < len(fields) and fields[r] else ""
    return (f"{what} rounds to a singular one in Q16.16: entry [{r}][{c}] = {m[r, c]:g}{src} "
            f"becomes 0 (magnitudes below 7.6e-06 round to 0)")


def _shape_lost_ref(m: np.ndarray, what: str) -> Optional[str]:
    try:
        q = mx.to_q16(m)
    except ValueError:
        return None
    rounded = np.asarray(q, dtype=np.float64).reshape(4, 4).T[:3, :3] / mx.Q16_ONE
    return scene._distorted(np.asarray(m, dtype=np.float64)[:3, :3], rounded, what)


def _projection_lost_ref(m: np.ndarray, what: str, fields: Sequence[str] = ()) -> Optional[str]:
    singular = _singular_ref(m, 4, what, fields)
    if singular:
        return f"{singular}: the frame would be drawn flat or not at all"
    try:
        q = mx.to_q16(m)
    except ValueError:
        return None
    for r, name in scene._PROJECTION_ROWS:
        if not any(q[c * 4 + r] for c in range(4)):
            return f"{what}'s {name} row is all zeros in Q16.16: nothing would be drawn"
    return None


def _rounding_problem_ref(m: np.ndarray, what: str, kind: str) -> Optional[str]:
    m = np.asarray(m, dtype=np.float64)
    if kind == "projection":
        return _projection_lost_ref(m, what)
    singular = _singular_ref(m, 3, what)
    if singular:
        return f"{singular}: it would be drawn flat or not at all"
    lost = _shape_lost_ref(m, what)
    return f"{lost}: it would be drawn distorted" if lost else None


def _decide(fn: Callable[[], List[int]]) -> Decision:
    try:
        return "sent", fn()
    except UsageError as e:
        return "refused", str(e)


def _api_ref(m: Any, kind: str) -> Decision:
    """What set_matrix (affine) or set_camera (projection) did before: round, the full
    rounding checks on m rounded again, then the device's ranges."""
    what = "projection" if kind == "projection" else "model matrix"

    def run() -> List[int]:
        q = api._matrix_q16(m, False, what)
        problem = _rounding_problem_ref(np.asarray(m, dtype=np.float64), what, kind)
        if problem:
            raise UsageError(f"{problem}; to send it as it rounds, give fixel.matrix.to_q16(m) "
                             f"with q16=True")
        return api._check_projection(q) if kind == "projection" else api._check_affine(what, q)
    return _decide(run)


def _api_new(m: Any, kind: str) -> Decision:
    """What set_matrix (affine) and set_camera (projection) do now, in their order."""
    what = "projection" if kind == "projection" else "model matrix"

    def run() -> List[int]:
        q = api._as_rounded(what, m, api._matrix_q16(m, False, what), False, kind)
        return api._check_projection(q) if kind == "projection" else api._check_affine(what, q)
    return _decide(run)


# ------------------------------------------------------------------ matrices
def _rotation(rng: np.random.Generator) -> np.ndarray:
    return mx.rotate(float(rng.uniform(-180, 180)), rng.normal(size=3) + 1e-3)


def _log(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))) * rng.choice([-1.0, 1.0]))


def _affine(rng: np.random.Generator, lo: float, hi: float) -> np.ndarray:
    m = mx.translate(*(_log(rng, 1e-9, 2e4) for _ in range(3))) @ _rotation(rng)
    return m @ mx.scale(*(_log(rng, lo, hi) for _ in range(3))) @ _rotation(rng)


def _near_half_steps(rng: np.random.Generator) -> np.ndarray:
    """Entries on a Q16.16 half step or one double either side of it, small (a few steps)."""
    m = np.eye(4)
    for r in range(3):
        for c in range(4):
            v = (int(rng.integers(-40, 40)) + 0.5) / 65536
            m[r, c] = float(np.nextafter(v, rng.choice([-np.inf, np.inf]))) if rng.random() < 0.6 else v
            if rng.random() < 0.2:
                m[r, c] = 0.0
    return m


def _threshold(rng: np.random.Generator) -> np.ndarray:
    """The largest 3x3 entry near scene._SHAPE_KEPT steps, where the shape shortcut starts."""
    m = _affine(rng, 0.5, 1.0)
    big = float(np.abs(m[:3, :3]).max())
    want = (scene._SHAPE_KEPT + int(rng.integers(-3, 4)) + float(rng.choice([0.0, 0.5, 0.49999]))) / 65536
    m[:3, :3] *= want / big
    if rng.random() < 0.5:  # one axis squashed to a few steps: distorted or singular below
        m[:3, int(rng.integers(0, 3))] *= _log(rng, 1e-4, 1e-1)
    return m


def _shadow(rng: np.random.Generator) -> np.ndarray:
    """Singular as given: a planar projection, a zero row or column, some entries tiny."""
    m = _affine(rng, 1e-3, 10.0)
    kind = int(rng.integers(0, 3))
    if kind == 0:
        n = mx.unit(rng.normal(size=3))
        m[:3, :3] = (np.eye(3) - np.outer(n, n)) * _log(rng, 1e-5, 10)
    elif kind == 1:
        m[int(rng.integers(0, 3)), :3] = 0.0
    else:
        m[:3, int(rng.integers(0, 3))] = 0.0
    if rng.random() < 0.5:
        m[int(rng.integers(0, 3)), int(rng.integers(0, 3))] = _log(rng, 1e-8, 1e-4)
    return m


def _bad(rng: np.random.Generator) -> Any:
    """Refused before or after the rounding checks: not numbers, no Q16.16 value, outside the
    device's ranges, not affine."""
    m = _affine(rng, 1e-6, 10.0)
    pick = int(rng.integers(0, 9))
    r, c = int(rng.integers(0, 4)), int(rng.integers(0, 4))
    if pick == 0:
        m[r, c] = float(rng.choice([np.nan, np.inf, -np.inf]))
    elif pick == 1:
        m[r, c] = float(rng.choice([32768.0, -32768.0, 32767.999996, -32767.999996, 32767.99999, 1e300]))
    elif pick == 2:
        m[r % 3, c % 3] = float(rng.choice([256.0, -256.0, 255.99999, 300.0]))
    elif pick == 3:
        m[r % 3, 3] = float(rng.choice([16384.0, -16384.0, 16383.99999, 20000.0]))
    elif pick == 4:
        m[3, c] = float(rng.choice([1e-6, 1.0, 0.5, 1e-5]))
    elif pick == 5:
        m[:3, :3] *= 1e-7  # all 3x3 entries round to 0, the range also broken
        m[3, 3] = 2.0
    elif pick == 6:
        return m[:3]
    elif pick == 7:
        return [[1.0, 2.0], [3.0]]
    else:
        return [["a"] * 4] * 4
    return m


def _integers(rng: np.random.Generator) -> np.ndarray:
    m = np.eye(4)
    m[:3, :] = rng.integers(-3, 4, size=(3, 4))
    return m


def _affines(rng: np.random.Generator) -> Iterator[Tuple[str, Any]]:
    for _ in range(300):
        yield "wide", _affine(rng, 0.05, 50.0)
        yield "any scale", _affine(rng, 1e-8, 1e3)
        yield "few steps", _affine(rng, 1e-6, 1e-3)
        yield "half steps", _near_half_steps(rng)
        yield "threshold", _threshold(rng)
        yield "shadow", _shadow(rng)
        yield "bad", _bad(rng)
        yield "integers", _integers(rng)
    for _ in range(100):
        eye = rng.normal(size=3) * _log(rng, 1e-3, 1e4)
        try:
            yield "look at", mx.look_at(eye, rng.normal(size=3) * _log(rng, 1e-6, 10), (0, 1, 0))
        except ValueError:
            pass


def _projections(rng: np.random.Generator) -> Iterator[Tuple[str, Any]]:
    for _ in range(300):
        near = abs(_log(rng, 1e-6, 1e3))
        yield "perspective", mx.perspective(float(rng.uniform(1e-3, 179.9)), abs(_log(rng, 1e-4, 1e4)),
                                            near, near * abs(_log(rng, 1.0001, 1e8)))
        a, b, n = (abs(_log(rng, 1e-6, 1e8)) for _ in range(3))
        yield "ortho", mx.ortho(-a, a * float(rng.uniform(0.1, 2)), -b, b, n, n * 10 + 1)
        p = rng.normal(size=(4, 4)) * np.exp(rng.uniform(-14, 3, size=(4, 4)))
        p[rng.random(size=(4, 4)) < 0.3] = 0.0
        yield "random", p
        z = mx.perspective(60, 1.5, 0.1, 100)
        # a row of zeros (singular as given: refused for its x, y or w row), or of entries
        # that round to zeros (singular by rounding), or one of them on a half step
        z[int(rng.integers(0, 4)), :] = 0.0 if rng.random() < 0.3 else rng.choice([0.0, 1e-6, 1e-7], size=4)
        if rng.random() < 0.3:
            z[int(rng.integers(0, 4)), int(rng.integers(0, 4))] = float(rng.choice([0.5, 1.5, -0.5])) / 65536
        yield "rows", z
        yield "bad", _bad(rng)


def _check(gen: Iterator[Tuple[str, Any]], kind: str) -> Counter[str]:
    seen: Counter[str] = Counter()
    for label, m in gen:
        old, new = _api_ref(m, kind), _api_new(m, kind)
        assert new == old, (label, m)
        seen[f"{label}: {old[0]}"] += 1
        if old[0] == "refused":
            seen.update(reason for reason in _REASONS if reason in old[1])
    return seen


_REASONS = ("rounds to a singular one", "loses its shape", "x row is all zeros", "w, the last row is all zeros",
            "is out of range: the device takes the 3x3 part", "is out of range: the device takes the translation",
            "affine matrices only", "every entry below 256", "is not a finite number", "not a matrix of numbers",
            "expected a 4x4 matrix")


def test_set_matrix_decides_as_the_full_checks() -> None:
    seen = _check(_affines(np.random.default_rng(20261225)), "affine")
    # every way of refusing and accepting was met, near the shortcuts' edges too
    for label in ("wide: sent", "few steps: refused", "few steps: sent", "threshold: sent",
                  "threshold: refused", "half steps: sent", "half steps: refused", "shadow: sent",
                  "shadow: refused", "bad: refused", "look at: sent"):
        assert seen[label] > 0, (label, seen)
    for reason in _REASONS:
        if "row is all zeros" not in reason and "every entry" not in reason:
            assert seen[reason] > 0, (reason, seen)


def test_set_camera_projection_decides_as_the_full_checks() -> None:
    seen = _check(_projections(np.random.default_rng(1225)), "projection")
    for label in ("perspective: sent", "ortho: sent", "ortho: refused", "random: sent", "random: refused",
                  "rows: refused", "rows: sent", "bad: refused"):
        assert seen[label] > 0, (label, seen)
    for reason in ("rounds to a singular one", "x row is all zeros", "w, the last row is all zeros",
                   "every entry below 256", "is not a finite number", "not a matrix of numbers"):
        assert seen[reason] > 0, (reason, seen)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_written_out_determinants_are_the_cofactor_ones(n: int) -> None:
    rng = np.random.default_rng(n)
    for _ in range(300):
        scale = int(rng.choice([2, 100, 1 << 31]))
        a = [[int(v) for v in row] for row in rng.integers(-scale, scale, size=(n, n))]
        if rng.random() < 0.3:  # singular: one row a multiple of another
            a[-1] = [v * int(rng.integers(-3, 4)) for v in a[0]]
        assert scene._det(a) == _det_ref(a)


def test_loader_checks_decide_as_the_full_ones() -> None:
    """The scene loader calls the same checks without q: they round themselves."""
    rng = np.random.default_rng(7)
    for _, m in _affines(rng):
        if not isinstance(m, np.ndarray) or m.shape != (4, 4):
            continue
        assert scene._singular(m, 3, "the model matrix") == _singular_ref(m, 3, "the model matrix")
        assert scene._shape_lost(m, "the model matrix") == _shape_lost_ref(m, "the model matrix")
    for _, m in _projections(rng):
        if isinstance(m, np.ndarray) and m.shape == (4, 4):
            fields = ("left, right", "bottom, top", "near, far")
            assert scene._projection_lost(m, "p", fields) == _projection_lost_ref(m, "p", fields)


def test_one_rounding_is_to_q16s() -> None:
    """_as_rounded checks the integers _matrix_q16 rounded: those to_q16 would give."""
    rng = np.random.default_rng(3)
    for gen in (_affines(rng), _projections(rng)):
        for _, m in gen:
            try:
                q = api._matrix_q16(m)
            except UsageError:
                continue
            assert q == mx.to_q16(np.asarray(m, dtype=np.float64))

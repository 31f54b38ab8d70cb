"""The Cortex-M instruction counter (tests/emu/ucount.py) against code of known length."""
from __future__ import annotations

import sys
from typing import TYPE_CHECKING

import pytest

from conftest import BUILD, REPO, require

if TYPE_CHECKING:
    from ucount import CortexM

sys.path.insert(0, str(REPO / "tests" / "emu"))


def _emu(cpu: str, elf: str) -> CortexM:
    path = BUILD / elf
    require(path.exists(), f"{path} not built (make needs arm-none-eabi-gcc)")
    from ucount import CortexM
    return CortexM(str(path), cpu=cpu)


@pytest.mark.parametrize("cpu", ["m0", "m3"])
@pytest.mark.parametrize("n", [1, 2, 17, 1000])
def test_counts_known_loop_exactly(cpu: str, n: int) -> None:
    emu = _emu(cpu, "arm/probe/count_probe.elf")
    r0, count = emu.call("probe_loop", n)
    assert r0 == 2 * n
    assert count == 3 * n + 3
    # Through a caller with a 32-bit BL: three more instructions of its own.
    r0, count = emu.call("probe_call", n)
    assert (r0, count) == (2 * n, 3 * n + 6)
    # Measuring only the callee leaves the caller's instructions out.
    r0, count = emu.call("probe_call", n, measure="probe_loop")
    assert (r0, count) == (2 * n, 3 * n + 3)


def test_m0_build_needs_more_instructions_for_a_64bit_product() -> None:
    """The M0 has no SMULL: its q16_mul is several times longer than the M3's."""
    m0 = _emu("m0", "arm/m0-o2/bench/bench_math.elf")
    m3 = _emu("m3", "arm/m3-o2/bench/bench_math.elf")
    a, b = 3 << 16 | 0x1234, -(5 << 16 | 0x8765)
    r0, n0 = m0.call("q16_mul", a, b)
    r3, n3 = m3.call("q16_mul", a, b)
    assert r0 == r3
    assert n0 > 2 * n3 > 0

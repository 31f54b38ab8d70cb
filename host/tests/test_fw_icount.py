"""SysTick under QEMU -icount shift=0 counts instructions: one tick of the LM3S6965's
12.5 MHz clock is 80 of them. A loop of known length (tests/emu/count_probe.S), timed on the
emulated board with the firmware's own board_cycles(), must take its unicorn-counted
instruction count divided by 80, to within one tick plus the timer reads themselves. This
is what makes the stage times in STATS instruction counts under QEMU."""
from __future__ import annotations

import re
import sys

from conftest import BUILD, REPO, require, require_tool

sys.path.insert(0, str(REPO / "tests" / "emu"))

ELF = BUILD / "arm" / "m3-os" / "emu" / "icount_probe.elf"
INSTR_PER_TICK = 80          # 1e9 / 12.5 MHz


def test_systick_ticks_are_instructions_over_80() -> None:
    require_tool("qemu-system-arm")
    require(ELF.exists(), f"{ELF} not built (needs arm-none-eabi-gcc)")
    from qemu import run_semihosted
    from ucount import CortexM
    rc, out = run_semihosted(str(ELF), machine="lm3s6965evb", timeout=60, icount=True)
    assert rc == 0, out
    m = re.search(r"probe_loop (\d+) -> (\d+) ticks (\d+) empty (\d+)", out)
    assert m, out
    n, ticks, empty = int(m.group(1)), int(m.group(3)), int(m.group(4))
    _, count = CortexM(str(ELF), cpu="m3").call("probe_loop", n)
    assert count == 3 * n + 3
    assert empty <= 1
    # The timed interval also holds part of two board_cycles() calls: under 80 instructions.
    assert abs(ticks * INSTR_PER_TICK - count) <= 2 * INSTR_PER_TICK, (ticks, count)

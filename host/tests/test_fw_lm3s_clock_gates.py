"""The LM3S6965 board (firmware/boards/lm3s6965evb/board.c) waits after enabling a module's
clock in RCGC1 / RCGC2 before touching the module. The data sheet asks for a delay of 3
system clocks after a module clock is enabled before any of its registers are accessed
(GPIO, UART and SSI chapters); QEMU models no such delay, so it cannot show a port that
skips it.

The board's start-up (main, up to the first byte it sends to the OLED) runs here on the
Cortex-M3 and Cortex-M0 instruction sets (tests/emu/ucount.py) with its peripherals as
plain registers, and every peripheral access is logged in order. The bus carries at most
one transfer a clock, so a module's first access comes 3 clocks or more after the write that
enabled its clock when at least two other transfers lie between them. Only peripheral
accesses are counted (not stack accesses on the same bus): a lower bound."""
from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import pytest

from conftest import BUILD, REPO, require

if TYPE_CHECKING:
    from unicorn.unicorn_py3 import Uc

sys.path.insert(0, str(REPO / "tests" / "emu"))

ELFS = {
    "m3": BUILD / "arm" / "m3-os" / "boards" / "lm3s6965evb.elf",
    "m0": BUILD / "arm" / "m0-os" / "boards" / "lm3s6965evb.elf",
}
SYSCTL = 0x400FE000
RCGC1, RCGC2 = SYSCTL + 0x104, SYSCTL + 0x108
# module: (its clock gate register, bit, register block)
MODULES = {
    "UART0": (RCGC1, 0, 0x4000C000),
    "SSI0": (RCGC1, 4, 0x40008000),
    "GPIOA": (RCGC2, 0, 0x40004000),
    "GPIOC": (RCGC2, 2, 0x40006000),
}
BLOCK = 0x1000
SSI_DR, SSI_SR = 0x40008008, 0x4000800C
UART_FR = 0x4000C018
SYST_CVR = 0xE000E018
MIN_BETWEEN = 2


@dataclass(frozen=True)
class Access:
    addr: int
    write: bool
    value: int


class Peripherals:
    """Registers that read back what was written; SSI and UART status say ready / empty, and
    SysTick's counter runs (board_systick_start waits for its first reload)."""

    def __init__(self) -> None:
        self.regs: dict[int, int] = {}
        self.log: list[Access] = []
        self.stop = None

    def read(self, base: int) -> Callable[[Uc, int, int, object], int]:
        def hook(uc: Uc, offset: int, size: int, _user: object) -> int:
            addr = base + offset
            value = {SSI_SR: 0x6, UART_FR: 0x10, SYST_CVR: 0x00FFFF00}.get(
                addr, self.regs.get(addr, 0))
            self.log.append(Access(addr, False, value))
            return value
        return hook

    def write(self, base: int) -> Callable[[Uc, int, int, int, object], None]:
        def hook(uc: Uc, offset: int, size: int, value: int, _user: object) -> None:
            addr = base + offset
            self.regs[addr] = value
            self.log.append(Access(addr, True, value))
            if addr == SSI_DR:            # the OLED's first byte: start-up is done
                uc.emu_stop()
        return hook


def startup_accesses(elf: Path, cpu: str) -> list[Access]:
    from ucount import CortexM
    emu = CortexM(str(elf), cpu=cpu)
    per = Peripherals()
    for base in (0x40000000, 0x400FE000):
        size = 0x10000 if base == 0x40000000 else BLOCK
        emu.uc.mmio_map(base, size, per.read(base), None, per.write(base), None)
    try:
        emu.uc.mmio_map(0xE000E000, BLOCK, per.read(0xE000E000), None,
                        per.write(0xE000E000), None)
    except Exception:                     # a unicorn that models the SCS itself
        pass
    try:
        emu.call("main", limit=2_000_000)
    except RuntimeError:
        pass                              # stopped at the OLED's first byte, not a return
    assert any(a.addr == SSI_DR and a.write for a in per.log), "start-up did not reach the OLED"
    return per.log


def transfers_between_enable_and_first_access(log: list[Access], gate: int, bit: int,
                                              block: int) -> int:
    enable = next(i for i, a in enumerate(log)
                  if a.write and a.addr == gate and a.value & (1 << bit))
    first = next(i for i, a in enumerate(log) if block <= a.addr < block + BLOCK)
    assert first > enable, f"module at {block:#x} accessed before its clock was enabled"
    return first - enable - 1


@pytest.mark.parametrize("cpu", ["m3", "m0"])
def test_modules_wait_three_clocks_after_their_clock_gate(cpu: str) -> None:
    elf = ELFS[cpu]
    require(elf.exists(), f"{elf} not built (make -j2 fw-boards)")
    log = startup_accesses(elf, cpu)
    short = {}
    for name, (gate, bit, block) in MODULES.items():
        n = transfers_between_enable_and_first_access(log, gate, bit, block)
        if n < MIN_BETWEEN:
            short[name] = n
    assert not short, (f"{cpu}: modules accessed with fewer than {MIN_BETWEEN} bus transfers "
                       f"after their clock was enabled: {short}")

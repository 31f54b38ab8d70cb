"""The Blue Pill's clock set-up (firmware/boards/bluepill-st7789/board.c clock_init) on a board
whose crystal is missing or dead: main runs on the Cortex-M3 instruction set
(tests/emu/ucount.py) against a fake RCC until it sets USART1's baud rate register. The fake
RCC (RM0008, RCC_CR and RCC_CFGR) sets HSERDY after HSEON only when the crystal works, PLLRDY
after PLLON when the PLL locks, and SWS to the clock SW selects; FLASH_ACR and the other
registers read as written, SysTick counts down on each read. The board cannot run under QEMU.

Without a crystal the board falls back to HSI/2 x 16 = 64 MHz (board_clock_hsi set,
board_cpu_hz 64 MHz) and its USART1 divider is right for that clock; with the PLL dead too it
stays on HSI's 8 MHz."""
from __future__ import annotations

import struct
import sys
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import pytest

from conftest import BUILD, REPO, require

if TYPE_CHECKING:
    from ucount import CortexM
    from unicorn.unicorn_py3 import Uc

sys.path.insert(0, str(REPO / "tests" / "emu"))

ELF = BUILD / "arm" / "m3-os-typical" / "boards" / "bluepill-st7789.elf"
RCC, FLASH, USART1, SCS = 0x40021000, 0x40022000, 0x40013800, 0xE000E000
CR, CFGR = 0x00, 0x04
HSEON, HSERDY, PLLON, PLLRDY = 1 << 16, 1 << 17, 1 << 24, 1 << 25
BRR = 0x08
SYST_CVR = 0x018
BAUD = 115_200
# Instructions main may take to reach the baud rate: the bounded waits (at most 0.4 M polls
# for the crystal) and the GPIO and SPI set-up. The old code spins here for ever.
LIMIT = 6_000_000


@dataclass
class Rcc:
    hse_works: bool
    pll_works: bool
    cr: int = 0x83              # HSION, HSIRDY, trim at reset
    cfgr: int = 0
    writes: list[tuple[str, int]] = field(default_factory=list)

    def read(self, uc: Uc, offset: int, size: int, _user: object) -> int:
        if offset == CR:
            ready = 0
            if self.hse_works and self.cr & HSEON:
                ready |= HSERDY
            if self.pll_works and self.cr & PLLON:
                ready |= PLLRDY
            return (self.cr & ~(HSERDY | PLLRDY)) | ready
        if offset == CFGR:
            return (self.cfgr & ~0xC) | ((self.cfgr & 3) << 2)
        return 0

    def write(self, uc: Uc, offset: int, size: int, value: int, _user: object) -> None:
        if offset == CR:
            self.cr = value
            self.writes.append(("CR", value))
        elif offset == CFGR:
            self.cfgr = value & ~0xC
            self.writes.append(("CFGR", value))


@dataclass
class Run:
    rcc: Rcc
    emu: CortexM
    brr: int | None = None
    acr_at: int = -1            # index in rcc.writes when FLASH_ACR was written


def _run(hse_works: bool, pll_works: bool) -> Run:
    require(ELF.exists(), f"{ELF} not built (make fw-boards needs arm-none-eabi-gcc)")
    from ucount import STOP, CortexM
    from unicorn import UC_HOOK_MEM_WRITE
    from unicorn import arm_const as A
    emu = CortexM(str(ELF), cpu="m3", flash=(0x08000000, 0x10000), ram=(0x20000000, 0x10000))
    run = Run(Rcc(hse_works, pll_works), emu)
    emu.uc.mmio_map(RCC, 0x400, run.rcc.read, None, run.rcc.write, None)
    emu.uc.mem_map(FLASH, 0x1000)
    emu.uc.mem_map(0x40010000, 0x4000)          # AFIO, GPIO, SPI1, USART1: read as written
    cvr = [0x00FFFFFF]

    def scs_read(uc: Uc, offset: int, size: int, _user: object) -> int:
        if offset == SYST_CVR:
            cvr[0] = (cvr[0] - 7) & 0x00FFFFFF
            return cvr[0]
        return 0

    def scs_write(uc: Uc, offset: int, size: int, value: int, _user: object) -> None:
        pass

    emu.uc.mmio_map(SCS, 0x1000, scs_read, None, scs_write, None)

    def on_write(uc: Uc, access: int, address: int, size: int, value: int,
                 _user: object) -> None:
        if address == FLASH:
            run.acr_at = len(run.rcc.writes)
        elif address == USART1 + BRR:
            run.brr = value
            uc.emu_stop()

    emu.uc.hook_add(UC_HOOK_MEM_WRITE, on_write, begin=FLASH, end=FLASH + 3)
    emu.uc.hook_add(UC_HOOK_MEM_WRITE, on_write, begin=USART1 + BRR, end=USART1 + BRR + 3)
    emu.uc.reg_write(A.UC_ARM_REG_SP, emu.stack_top)
    emu.uc.reg_write(A.UC_ARM_REG_LR, STOP | 1)
    emu.uc.emu_start(emu.address("main") | 1, STOP, count=LIMIT)
    return run


def _u32(emu: CortexM, name: str) -> int:
    return struct.unpack("<I", bytes(emu.uc.mem_read(emu.address(name), 4)))[0]


def _clock(run: Run) -> tuple[int, int]:
    return _u32(run.emu, "board_cpu_hz"), run.emu.uc.mem_read(
        run.emu.address("board_clock_hsi"), 1)[0]


@pytest.mark.parametrize("hse_works, pll_works, hz", [
    (True, True, 72_000_000),
    (False, True, 64_000_000),
    (False, False, 8_000_000),
    (True, False, 8_000_000),
])
def test_the_board_starts_on_the_clock_it_has(hse_works: bool, pll_works: bool,
                                              hz: int) -> None:
    run = _run(hse_works, pll_works)
    assert run.brr is not None, (f"crystal {'works' if hse_works else 'dead'}, PLL "
                                 f"{'locks' if pll_works else 'dead'}: main never reached "
                                 f"the UART set-up within {LIMIT} instructions")
    assert _clock(run) == (hz, 0 if hz == 72_000_000 else 1)
    assert run.brr == round(hz / BAUD), f"USART1_BRR {run.brr} at {hz} Hz"
    rcc = run.rcc
    if hz == 8_000_000:
        assert rcc.cfgr & 3 == 0, "SYSCLK is not HSI"
        assert not rcc.cr & (PLLON | HSEON), "the PLL or the crystal is left on"
    else:
        assert rcc.cfgr & 3 == 2, "SYSCLK is not the PLL"
        pllsrc_hse = bool(rcc.cfgr & (1 << 16))
        assert pllsrc_hse == hse_works
        assert (rcc.cfgr >> 18) & 0xF == (7 if hse_works else 14)   # x9, x16
    if not hse_works:
        assert not rcc.cr & HSEON, "HSE left on without a crystal"


def test_flash_wait_states_are_set_before_the_clock_rises() -> None:
    run = _run(True, True)
    switch = next(i for i, (reg, v) in enumerate(run.rcc.writes) if reg == "CFGR" and v & 3 == 2)
    assert 0 <= run.acr_at <= switch
    assert run.emu.uc.mem_read(FLASH, 1)[0] & 0x7 == 2     # two wait states for 72 MHz

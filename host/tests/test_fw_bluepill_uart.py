"""The Blue Pill's USART1 receive interrupt (firmware/boards/bluepill-st7789/board.c), run on
the Cortex-M3 instruction set with tests/emu/ucount.py against a model of the STM32F1 USART's
receive flags (RM0008, USART status register): RXNE is cleared by reading DR; ORE (overrun:
a byte lost) is cleared by a read of SR followed by a read of DR, and it raises the interrupt
whenever RXNEIE is set, with RXNE set or not: ORE with RXNE clear happens when the lost byte
arrives while the last good one is being read. The board cannot run under QEMU."""
from __future__ import annotations

import struct
import sys
from typing import TYPE_CHECKING

import pytest

from conftest import BUILD, REPO, require

if TYPE_CHECKING:
    from ucount import CortexM
    from unicorn.unicorn_py3 import Uc

sys.path.insert(0, str(REPO / "tests" / "emu"))

ELF = BUILD / "arm" / "m3-os-typical" / "boards" / "bluepill-st7789.elf"
USART1 = 0x40013800
SR, DR, CR1 = 0x00, 0x04, 0x0C
ORE, RXNE = 1 << 3, 1 << 5
RXNEIE = 1 << 5
RING_BYTES = 1024


class Usart:
    """SR, DR and CR1 of USART1; the other registers read as written."""

    def __init__(self, sr: int, data: int) -> None:
        self.sr, self.data, self.cr1 = sr, data, RXNEIE
        self.sr_read = False

    def read(self, uc: Uc, offset: int, size: int, _user: object) -> int:
        if offset == SR:
            self.sr_read = True
            return self.sr | 0xC0          # TXE, TC
        if offset == DR:
            if self.sr_read:
                self.sr &= ~ORE
            self.sr &= ~RXNE
            self.sr_read = False
            return self.data
        if offset == CR1:
            return self.cr1
        return 0

    def write(self, uc: Uc, offset: int, size: int, value: int, _user: object) -> None:
        if offset == CR1:
            self.cr1 = value

    def interrupt(self) -> bool:
        return bool(self.cr1 & RXNEIE) and bool(self.sr & (RXNE | ORE))


def _emu(usart: Usart) -> CortexM:
    require(ELF.exists(), f"{ELF} not built (make fw needs arm-none-eabi-gcc)")
    from ucount import CortexM
    emu = CortexM(str(ELF), cpu="m3", flash=(0x08000000, 0x10000), ram=(0x20000000, 0x5000))
    emu.uc.mmio_map(USART1, 0x400, usart.read, None, usart.write, None)
    return emu


def _ring(emu: CortexM) -> tuple[int, int, int]:
    base = emu.address("uart_rx") + RING_BYTES
    head, tail, lost = struct.unpack("<3I", bytes(emu.uc.mem_read(base, 12)))
    return head, tail, lost


@pytest.mark.parametrize("sr", [ORE, RXNE | ORE, RXNE])
def test_receive_interrupt_clears_what_raised_it(sr: int) -> None:
    usart = Usart(sr, 0x5A)
    emu = _emu(usart)
    calls = 0
    while usart.interrupt() and calls < 8:
        emu.call("USART1_IRQHandler")
        calls += 1
    assert not usart.interrupt(), (f"SR {sr:#x}: the interrupt is still raised after {calls} "
                                   f"runs of its handler (SR now {usart.sr:#x})")
    assert calls == 1
    head, tail, lost = _ring(emu)
    assert (head, tail) == ((1, 0) if sr & RXNE else (0, 0))
    assert lost == (1 if sr & ORE else 0)
    if sr & RXNE:
        assert emu.uc.mem_read(emu.address("uart_rx"), 1)[0] == 0x5A

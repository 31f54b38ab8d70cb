"""The display buses of the bundled boards give up on a peripheral that never sets its status
bits, instead of hanging the device (firmware/boards/bluepill-st7789/board.c spi_send,
firmware/boards/lm3s6965evb/board.c ssi_send). The boards' bus_cmd and bus_data run on the
Cortex-M3 instruction set (tests/emu/ucount.py) against a fake register block of the SPI
peripheral whose status register reads what the test says: the Blue Pill cannot run under
QEMU, and QEMU's PL022 cannot be wedged in every way (TNF stuck clear, say).

A bus that gives up returns HAL_BUS_EIO (-2) within a bounded number of instructions, and
the board does not report the transfer complete, so hal_bus_data completes it (busy
cleared) and the driver counts the flush in its errors (tests/unit/test_drivers.c)."""
from __future__ import annotations

import struct
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

from conftest import BUILD, REPO, require

if TYPE_CHECKING:
    from ucount import CortexM
    from unicorn.unicorn_py3 import Uc

sys.path.insert(0, str(REPO / "tests" / "emu"))

HAL_BUS_OK, HAL_BUS_EIO = 0, -2
# A give-up costs one bounded wait (1024 polls of a few instructions), not one a byte; BSY
# is waited for once, after the bytes of a 1920-byte transfer went out.
MAX_INSTRUCTIONS = 60_000
# Instructions an unbounded loop is given before the test calls it a hang.
HANG_LIMIT = 400_000


@dataclass(frozen=True)
class BoardBus:
    elf: Path
    flash: tuple[int, int]
    ram: tuple[int, int]
    spi: int              # register block of the SPI peripheral
    sr: int               # status register offset
    dr: int               # data register offset
    gpio: int             # GPIO block for D/C# (and CS): plain registers
    ok_sr: int            # SR of a peripheral that is working
    bus: str              # the board's hal_bus_t
    ops: str              # its hal_bus_ops_t


BOARDS = {
    # TXE set, BSY clear
    "bluepill": BoardBus(BUILD / "arm" / "m3-os-typical" / "boards" / "bluepill-st7789.elf",
                         (0x08000000, 0x10000), (0x20000000, 0x10000), 0x40013000, 0x08, 0x0C,
                         0x40010800, 1 << 1, "lcd_bus", "spi_bus_ops"),
    # TNF and RNE set
    "lm3s": BoardBus(BUILD / "arm" / "m3-os" / "boards" / "lm3s6965evb.elf",
                     (0, 0x40000), (0x20000000, 0x10000), 0x40008000, 0x0C, 0x08,
                     0x40006000, (1 << 1) | (1 << 2), "oled_bus", "ssi_bus_ops"),
}
# SR bits that, held at a value, wedge each board's loop: (board, mask to clear, bits to set,
# whether it is waited for before each byte)
STUCK = {
    "bluepill TXE never set": ("bluepill", 1 << 1, 0, True),
    "bluepill BSY never clears": ("bluepill", 0, 1 << 7, False),
    "lm3s TNF never set": ("lm3s", 1 << 1, 0, True),
    "lm3s RNE never set": ("lm3s", 1 << 2, 0, True),
}


@dataclass
class Spi:
    sr: int
    sent: list[int] = field(default_factory=list)

    def read(self, uc: Uc, offset: int, size: int, board: BoardBus) -> int:
        return self.sr if offset == board.sr else 0

    def write(self, uc: Uc, offset: int, size: int, value: int, board: BoardBus) -> None:
        if offset == board.dr:
            self.sent.append(value & 0xFF)


def _emu(board: BoardBus, spi: Spi) -> CortexM:
    require(board.elf.exists(), f"{board.elf} not built (make fw-boards needs arm-none-eabi-gcc)")
    from ucount import CortexM
    emu = CortexM(str(board.elf), cpu="m3", flash=board.flash, ram=board.ram)
    emu.uc.mmio_map(board.spi, 0x1000, spi.read, board, spi.write, board)
    emu.uc.mem_map(board.gpio, 0x1000)
    # The bus object as the board's start-up leaves it.
    bus = emu.address(board.bus)
    emu.call("hal_bus_init", bus, emu.address(board.ops), bus)
    return emu


def _signed(v: int) -> int:
    return struct.unpack("<i", struct.pack("<I", v))[0]


def _busy(emu: CortexM, board: BoardBus) -> int:
    # hal_bus_t: ops, ctx (pointers), then busy u8
    return emu.uc.mem_read(emu.address(board.bus) + 8, 1)[0]


@pytest.mark.parametrize("name", sorted(BOARDS))
@pytest.mark.parametrize("op", ["bus_cmd", "bus_data"])
def test_a_working_bus_sends_every_byte(name: str, op: str) -> None:
    board = BOARDS[name]
    spi = Spi(board.ok_sr)
    emu = _emu(board, spi)
    payload = bytes(range(1, 41))
    rc, _ = emu.call(op, emu.address(board.bus), emu.alloc(payload), len(payload),
                     limit=HANG_LIMIT)
    assert _signed(rc) == HAL_BUS_OK
    assert bytes(spi.sent) == payload
    assert _busy(emu, board) == 0


@pytest.mark.parametrize("case", sorted(STUCK))
@pytest.mark.parametrize("op", ["bus_cmd", "bus_data"])
def test_a_stuck_peripheral_gives_up_with_eio(case: str, op: str) -> None:
    name, clear, set_, per_byte = STUCK[case]
    board = BOARDS[name]
    spi = Spi((board.ok_sr & ~clear) | set_)
    emu = _emu(board, spi)
    payload = bytes(i & 0xFF for i in range(1920))   # the Blue Pill's band: 240 x 4 RGB565
    try:
        rc, n = emu.call(op, emu.address(board.bus), emu.alloc(payload), len(payload),
                         limit=HANG_LIMIT)
    except RuntimeError as e:
        pytest.fail(f"{case}: {op} hangs ({e})")
    assert _signed(rc) == HAL_BUS_EIO, f"{case}: {op} returned {_signed(rc)}"
    assert n < MAX_INSTRUCTIONS, f"{case}: {op} took {n} instructions to give up"
    if per_byte:
        assert len(spi.sent) <= 1, f"{case}: {len(spi.sent)} bytes written after a wait failed"


@pytest.mark.parametrize("case", sorted(STUCK))
def test_a_stuck_flush_completes_through_hal_bus_data(case: str) -> None:
    """hal_bus_data with the board's ops: EIO comes back, the transfer is completed (busy
    cleared, no hal_bus_ready from the board), so the next flush is not blocked."""
    name, clear, set_, _ = STUCK[case]
    board = BOARDS[name]
    spi = Spi((board.ok_sr & ~clear) | set_)
    emu = _emu(board, spi)
    buf = emu.alloc(bytes(64))
    rc, _ = emu.call("hal_bus_data", emu.address(board.bus), buf, 64, 1, limit=HANG_LIMIT)
    assert _signed(rc) == HAL_BUS_EIO
    assert _busy(emu, board) == 0
    spi.sr = board.ok_sr                      # the peripheral recovers: the next one goes out
    spi.sent.clear()
    rc, _ = emu.call("hal_bus_data", emu.address(board.bus), buf, 64, 1, limit=HANG_LIMIT)
    assert _signed(rc) == HAL_BUS_OK
    assert len(spi.sent) == 64

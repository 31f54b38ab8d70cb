"""The UART links of the bundled boards give up on a UART that never takes a byte, instead of
hanging the device loop (firmware/boards/common/uart_tx.h, used by link_write in
firmware/boards/{bluepill-st7789,lm3s6965evb,mps2-an385}/board.c). Each board's link_write
runs on its Cortex-M instruction set (tests/emu/ucount.py) against a fake register block of
its UART whose status register reads what the test says: the Blue Pill cannot run under
QEMU, and QEMU's UARTs cannot be wedged at will.

A wait gives up after the time of the board's longest frame at its baud rate (polls of at
least one cycle), drops the rest of the frame and counts it in board_uart_tx.dropped; the
frames after it wait only four character times while the link stays stalled, and the first
byte that goes out again ends the stall."""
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

STALL_CHARS = 4
# Instructions a poll of the status register may take (load, test, branch, count, branch)
# with room to spare; a bounded wait of N polls ends within this many times N.
POLL_INSTRUCTIONS = 8


def wire_bytes(payload: int) -> int:
    """PROTO_WIRE_BYTES: a COBS-encoded frame with its header, CRC and delimiter."""
    raw = 10 + payload + 4
    return raw + raw // 254 + 2


@dataclass(frozen=True)
class BoardUart:
    elf: Path
    cpu: str
    flash: tuple[int, int]
    ram: tuple[int, int]
    base: int             # UART register block
    status: int           # status register offset
    data: int             # data register offset
    ok: int               # status of a UART with room for a byte
    stuck: int            # status of a UART that never takes one
    cpu_hz: int
    baud: int
    max_payload: int      # board_cfg.h BOARD_MAX_PAYLOAD

    def spin(self, chars: int) -> int:
        return chars * 10 * (self.cpu_hz // self.baud)

    @property
    def frame_spin(self) -> int:
        return self.spin(wire_bytes(self.max_payload))


ARM = BUILD / "arm"
BOARDS = {
    # USART1: SR bit 7 TXE set when DR takes a byte
    "bluepill": BoardUart(ARM / "m3-os-typical" / "boards" / "bluepill-st7789.elf", "m3",
                          (0x08000000, 0x10000), (0x20000000, 0x10000), 0x40013800, 0x00, 0x04,
                          1 << 7, 0, 72_000_000, 115_200, 256),
    # UART0 PL011: FR bit 5 TXFF set while the FIFO is full
    "lm3s": BoardUart(ARM / "m3-os" / "boards" / "lm3s6965evb.elf", "m3",
                      (0, 0x40000), (0x20000000, 0x10000), 0x4000C000, 0x18, 0x00,
                      0, 1 << 5, 12_500_000, 115_200, 1024),
    "lm3s-m0": BoardUart(ARM / "m0-os" / "boards" / "lm3s6965evb.elf", "m0",
                         (0, 0x40000), (0x20000000, 0x10000), 0x4000C000, 0x18, 0x00,
                         0, 1 << 5, 12_500_000, 115_200, 1024),
    # CMSDK UART0: STATE bit 0 TXFULL; BAUDDIV 16
    "mps2": BoardUart(ARM / "m3-o2" / "boards" / "mps2-an385.elf", "m3",
                      (0, 0x400000), (0x20000000, 0x400000), 0x40004000, 0x04, 0x00,
                      0, 1 << 0, 25_000_000, 25_000_000 // 16, 4096),
}


@dataclass
class Uart:
    """The status register is plain memory (read at full speed); writes of the data register
    are collected, and the status turns to `stuck` once `stick_after` bytes went out."""
    board: BoardUart
    emu: CortexM
    sent: list[int] = field(default_factory=list)
    stick_after: int = -1

    def set_status(self, value: int) -> None:
        self.emu.uc.mem_write(self.board.base + self.board.status, struct.pack("<I", value))

    def on_write(self, uc: Uc, access: int, address: int, size: int, value: int,
                 _user: object) -> None:
        self.sent.append(value & 0xFF)
        if len(self.sent) == self.stick_after:
            self.set_status(self.board.stuck)


def _uart(name: str, status: str = "ok") -> Uart:
    board = BOARDS[name]
    require(board.elf.exists(), f"{board.elf} not built (make fw-boards needs arm-none-eabi-gcc)")
    from ucount import CortexM
    from unicorn import UC_HOOK_MEM_WRITE
    emu = CortexM(str(board.elf), cpu=board.cpu, flash=board.flash, ram=board.ram)
    page = board.base & ~0xFFF
    emu.uc.mem_map(page, 0x1000)
    uart = Uart(board, emu)
    uart.set_status(board.ok if status == "ok" else board.stuck)
    data = board.base + board.data
    emu.uc.hook_add(UC_HOOK_MEM_WRITE, uart.on_write, begin=data, end=data + 3)
    return uart


def _tx(uart: Uart) -> tuple[int, int]:
    dropped, stalled = struct.unpack(
        "<2I", bytes(uart.emu.uc.mem_read(uart.emu.address("board_uart_tx"), 8)))
    return dropped, stalled


def _write(uart: Uart, payload: bytes, polls: int) -> tuple[int, int]:
    emu = uart.emu
    buf = emu.alloc(payload)
    limit = POLL_INSTRUCTIONS * polls + 50 * len(payload) + 1000
    try:
        n, count = emu.call("link_write", 0, buf, len(payload), limit=limit)
    except RuntimeError as e:
        pytest.fail(f"link_write hangs on a UART that never takes a byte ({e})")
    return n, count


PAYLOAD = bytes(range(1, 41))


@pytest.mark.parametrize("name", sorted(BOARDS))
def test_a_working_uart_sends_every_byte(name: str) -> None:
    uart = _uart(name)
    n, _ = _write(uart, PAYLOAD, 0)
    assert n == len(PAYLOAD)
    assert bytes(uart.sent) == PAYLOAD
    assert _tx(uart) == (0, 0)


@pytest.mark.parametrize("name", sorted(BOARDS))
def test_a_stuck_uart_drops_frames_and_recovers(name: str) -> None:
    uart = _uart(name, "stuck")
    board = uart.board
    n, count = _write(uart, PAYLOAD, board.frame_spin)
    assert n == 0 and uart.sent == []
    assert count >= board.frame_spin, f"gave up after {count} instructions: before a frame time"
    assert _tx(uart) == (1, 1)
    # Stalled: the next frame waits four character times, not a frame time.
    stall = board.spin(STALL_CHARS)
    n, count = _write(uart, PAYLOAD, stall)
    assert n == 0
    assert stall <= count <= POLL_INSTRUCTIONS * stall + 1000
    assert _tx(uart) == (2, 1)
    # The UART takes bytes again: the whole frame goes out and the stall ends.
    uart.set_status(board.ok)
    n, _ = _write(uart, PAYLOAD, 0)
    assert n == len(PAYLOAD) and bytes(uart.sent) == PAYLOAD
    assert _tx(uart) == (2, 0)


@pytest.mark.parametrize("name", sorted(BOARDS))
def test_a_uart_stuck_mid_frame_cuts_it_short(name: str) -> None:
    uart = _uart(name)
    uart.stick_after = 5
    n, _ = _write(uart, PAYLOAD, uart.board.frame_spin)
    assert n == 5 and bytes(uart.sent) == PAYLOAD[:5]
    assert _tx(uart) == (1, 1)

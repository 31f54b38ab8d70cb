"""The serial transport on a pty: what it sets up on the tty, and how it fails."""
from __future__ import annotations

import os
import re
import termios
import tty
from pathlib import Path
from typing import Iterator, Tuple

import pytest

from fixel.transport.serial import SerialTransport

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def pty_pair() -> Iterator[Tuple[int, str]]:
    """A raw pty: the master's descriptor and the slave's path (nobody reads the master)."""
    master, slave = os.openpty()
    tty.setraw(slave)
    path = os.ttyname(slave)
    os.close(slave)
    yield master, path
    os.close(master)


def _board_baud(board: str) -> int:
    text = (REPO / "firmware" / "boards" / board / "board.c").read_text(encoding="utf-8")
    m = re.search(r"_BRR\s*=\s*CPU_HZ\s*/\s*(\d+)u", text)
    assert m, f"no USART baud rate found in {board}/board.c"
    return int(m.group(1))


def test_tty_opens_at_the_boards_uart_rate(pty_pair: Tuple[int, str]) -> None:
    """The Blue Pill's link is USART1 at 115200 behind a USB-serial bridge; a tty opened at
    921600 read nothing but garbage from it. USB CDC ports and ptys ignore the rate."""
    _, path = pty_pair
    t = SerialTransport(path, exclusive=False)
    try:
        baud = _board_baud("bluepill-st7789")
        assert baud == 115200
        speed = getattr(termios, f"B{baud}")
        attrs = termios.tcgetattr(t._port_or_raise().fileno())
        assert (attrs[4], attrs[5]) == (speed, speed)
    finally:
        t.close()

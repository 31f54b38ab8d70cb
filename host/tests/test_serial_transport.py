"""The serial transport on a pty: what it sets up on the tty, and how it fails."""
from __future__ import annotations

import errno
import os
import re
import socket
import termios
import threading
import time
import tty
from pathlib import Path
from typing import List, Tuple

import pytest
import serial

from fixel.errors import LinkIOError, NoDeviceError, UsageError
from fixel.transport import open_transport, schemes
from fixel.transport.serial import SerialTransport

REPO = Path(__file__).resolve().parents[2]


def _board_baud(board: str) -> int:
    text = (REPO / "firmware" / "boards" / board / "board.c").read_text(encoding="utf-8")
    m = re.search(r"#define UART_BAUD\s+(\d+)u", text)
    assert m, f"no USART baud rate found in {board}/board.c"
    assert re.search(r"_BRR\s*=.*/\s*UART_BAUD;", text), f"{board}/board.c: the BRR is not set from UART_BAUD"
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


def test_tty_rate_is_chosen_in_the_url(pty_pair: Tuple[int, str]) -> None:
    """Ttys always opened at 115200: a bridge or board running at another rate could not be
    used at all. /dev/ttyUSB0?baud=921600 now chooses the rate."""
    _, path = pty_pair
    t = open_transport(f"{path}?baud=921600")
    try:
        attrs = termios.tcgetattr(t._port_or_raise().fileno())  # type: ignore[attr-defined]
        assert (attrs[4], attrs[5]) == (termios.B921600, termios.B921600)
    finally:
        t.close()


@pytest.mark.parametrize("query,words", [
    ("baud=fast", "baud must be a positive whole number"),
    ("baud=0", "baud must be a positive whole number"),
    ("baud=-9600", "baud must be a positive whole number"),
    ("baud=", "baud must be a positive whole number"),
    ("speed=9600", "unknown option 'speed'"),
])
def test_bad_rate_in_the_url_is_a_usage_error(pty_pair: Tuple[int, str], query: str,
                                              words: str) -> None:
    _, path = pty_pair
    with pytest.raises(UsageError, match=words) as ei:
        SerialTransport(f"{path}?{query}", exclusive=False)
    assert path in str(ei.value) and ei.value.exit_code == 2


def test_write_to_a_device_that_takes_nothing_times_out(pty_pair: Tuple[int, str]) -> None:
    """A device that stops reading (hung firmware, a stopped simulator) left write() blocked
    for ever once the tty's buffer was full: pyserial's write has no timeout by default."""
    _, path = pty_pair
    t = SerialTransport(path, exclusive=False)
    errors: List[BaseException] = []

    def write() -> None:
        try:
            t.write(bytes(1 << 20))
        except BaseException as e:  # noqa: B036 - handed to the test thread
            errors.append(e)

    th = threading.Thread(target=write, daemon=True)
    start = time.monotonic()
    th.start()
    th.join(15.0)  # the transport gives up after 5 s without progress
    try:
        assert not th.is_alive(), "write() still blocked"
        assert len(errors) == 1 and isinstance(errors[0], LinkIOError), errors
        assert path in str(errors[0]) and "took no more data" in str(errors[0])
        assert time.monotonic() - start < 15.0
    finally:
        t.close()


def test_busy_and_forbidden_ports_say_what_to_do(pty_pair: Tuple[int, str],
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    """A port another program holds said "[Errno 11] Could not exclusively lock port ...:
    Resource temporarily unavailable", and one the user may not open said only "Permission
    denied": neither said what to do."""
    _, path = pty_pair
    first = SerialTransport(path)
    try:
        with pytest.raises(NoDeviceError) as ei:
            SerialTransport(path)
        assert str(ei.value).startswith(f"cannot open {path}: ")
        assert "another program has the port open" in str(ei.value)
    finally:
        first.close()
    SerialTransport(path).close()  # free again once the first one closed

    def forbidden(url: str, **kw: object) -> None:
        raise serial.SerialException(errno.EACCES, f"could not open port {url}: [Errno 13] "
                                                   f"Permission denied: {url!r}")

    monkeypatch.setattr(serial, "serial_for_url", forbidden)
    with pytest.raises(NoDeviceError, match="dialout group") as ei:
        SerialTransport("/dev/ttyUSB0")
    assert "/dev/ttyUSB0" in str(ei.value) and ei.value.exit_code == 3


def test_open_errors_name_the_port_and_the_errno_once(tmp_path: Path) -> None:
    """A missing tty said "cannot open /dev/x: [Errno 2] could not open port /dev/x: [Errno 2]
    No such file or directory: '/dev/x'", and a socket:// nobody listens on "cannot open
    socket://...: Could not open port socket://...: [Errno 111] Connection refused"."""
    missing = str(tmp_path / "ttyUSB9")
    with pytest.raises(NoDeviceError) as ei:
        SerialTransport(missing)
    assert str(ei.value) == f"cannot open {missing}: [Errno 2] No such file or directory: " \
                            f"{missing!r}"
    assert ei.value.exit_code == 3
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    url = "socket://127.0.0.1:%d" % s.getsockname()[1]
    s.close()  # bound, not listening: nobody takes the connection
    with pytest.raises(NoDeviceError) as ei:
        SerialTransport(url)
    assert str(ei.value) == f"cannot open {url}: [Errno {errno.ECONNREFUSED}] Connection refused"
    assert ei.value.exit_code == 3


def test_a_tty_whose_device_went_away_says_so() -> None:
    """A write to a tty whose device was unplugged (here: whose pty master closed) said only
    "write failed: [Errno 5] Input/output error"."""
    master, slave = os.openpty()
    tty.setraw(slave)
    path = os.ttyname(slave)
    os.close(slave)
    t = SerialTransport(path)
    os.close(master)
    try:
        with pytest.raises(LinkIOError) as ei:
            t.write(b"\x00hello")
        text = str(ei.value)
        assert text.startswith(f"{path}: write failed: ") and text.count("failed") == 1, text
        assert "the device went away (unplugged or reset?)" in text and ei.value.exit_code == 4
        with pytest.raises(LinkIOError) as ei:
            for _ in range(20):
                t.read(64, 0.05)
        text = str(ei.value)
        assert text.startswith(f"{path}: read failed: ") and text.count("failed") == 1, text
        assert "disconnected" in text or "went away" in text
    finally:
        t.close()


def test_registered_serial_schemes_open(pty_pair: Tuple[int, str], tmp_path: Path) -> None:
    """`serial` was registered as a scheme although pyserial refuses serial://... ("protocol
    'serial' not known"), and spy://loop:// failed as "No such file or directory: 'loop://'":
    what is registered now opens, and the rest says what to write instead."""
    master, path = pty_pair
    assert "serial" not in schemes()
    with pytest.raises(UsageError, match="named by its path alone") as ei:
        open_transport(f"serial://{path}")
    assert ei.value.exit_code == 2
    with pytest.raises(UsageError, match="spy:// wraps a serial port's path"):
        open_transport("spy://loop://")
    dump = tmp_path / "dump.txt"
    t = open_transport(f"spy://{path}?file={dump}")
    try:
        t.write(b"hi")
        assert os.read(master, 2) == b"hi"
    finally:
        t.close()
    assert "TX" in dump.read_text()
    t = open_transport("loop://")
    try:
        t.write(b"ok")
        assert t.read(2, 1.0) == b"ok"
    finally:
        t.close()

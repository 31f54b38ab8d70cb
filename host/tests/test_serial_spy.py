"""spy:// takes ?baud=N as a tty path does, and passes its own options on to pyserial."""
from __future__ import annotations

import os
import termios
from pathlib import Path
from typing import Tuple

import pytest

from fixel.errors import NoDeviceError, UsageError
from fixel.transport import open_transport
from fixel.transport.serial import SerialTransport, split_baud


def test_spy_takes_the_rate_and_keeps_its_dump(pty_pair: Tuple[int, str], tmp_path: Path) -> None:
    """spy:///dev/ttyUSB0?baud=921600 opened nothing: pyserial's spy:// refused the option
    ("unknown option: 'baud'", exit code 3), so the traffic of a port at another rate than
    115200 could not be dumped."""
    master, path = pty_pair
    dump = tmp_path / "dump.txt"
    t = open_transport(f"spy://{path}?baud=921600&file={dump}")
    try:
        attrs = termios.tcgetattr(t._port_or_raise().fileno())  # type: ignore[attr-defined]
        assert (attrs[4], attrs[5]) == (termios.B921600, termios.B921600)
        t.write(b"hi")
        assert os.read(master, 2) == b"hi"
    finally:
        t.close()
    assert "TX" in dump.read_text()


def test_spy_opens_its_tty_exclusively(pty_pair: Tuple[int, str]) -> None:
    """spy:// opened its tty without the flock the transport takes on a tty named by its path,
    so a second fixel (or one through spy:// beside a plain one) split the port's data."""
    _, path = pty_pair
    first = open_transport(f"spy://{path}")
    try:
        assert first._port_or_raise().exclusive  # type: ignore[attr-defined]
        for url in (f"spy://{path}", path):
            with pytest.raises(NoDeviceError, match="another program has the port open") as ei:
                open_transport(url).close()
            assert ei.value.exit_code == 3
    finally:
        first.close()
    open_transport(path).close()  # free again once the first one closed
    second = SerialTransport(f"spy://{path}", exclusive=False)
    try:
        assert not second._port_or_raise().exclusive
    finally:
        second.close()


def test_spy_options_pass_through_as_written() -> None:
    assert split_baud("spy:///dev/ttyUSB0?file=/tmp/a%20b.txt&baud=9600&raw") == \
        ("spy:///dev/ttyUSB0?file=/tmp/a%20b.txt&raw", 9600)
    assert split_baud("spy:///dev/ttyUSB0?baud=9600") == ("spy:///dev/ttyUSB0", 9600)
    assert split_baud("spy:///dev/ttyUSB0?file=d.txt") == ("spy:///dev/ttyUSB0?file=d.txt", None)
    assert split_baud("spy:///dev/ttyUSB0") == ("spy:///dev/ttyUSB0", None)


@pytest.mark.parametrize("query", ["baud=fast", "baud=0", "baud=", "baud=-1&file=d.txt"])
def test_spy_bad_rate_is_a_usage_error(query: str) -> None:
    with pytest.raises(UsageError, match="baud must be a positive whole number") as ei:
        open_transport(f"spy:///dev/ttyUSB0?{query}")
    assert ei.value.exit_code == 2

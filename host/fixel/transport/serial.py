"""Serial transport through pyserial's serial_for_url: ttys, ptys, socket://, rfc2217://, loop://,
spy://.

A tty is named by its path, with the rate as an option: /dev/ttyUSB0?baud=921600, COM3?baud=9600.
There is no serial:// (pyserial knows none). spy:// dumps the traffic of a tty named by its
path (spy:///dev/ttyUSB0?file=dump.txt), at the rate of ?baud=N as the path alone; it cannot
wrap another URL such as loop://.
"""
from __future__ import annotations

import errno
import re
import select
import time
from typing import Any, Optional, Tuple
from urllib.parse import parse_qs

from ..errors import LinkIOError, NoDeviceError, UsageError
from . import Transport, register

try:
    import serial as _pyserial
except ImportError:  # pragma: no cover - pyserial is a dependency
    _pyserial = None  # type: ignore[assignment]

#: The rate of the boards' UART links (the Blue Pill's USART1 behind a USB-serial bridge).
#: USB CDC ports, ptys and socket:// ignore it.
DEFAULT_BAUD = 115200


def split_baud(url: str) -> Tuple[str, Optional[int]]:
    """'/dev/ttyUSB0?baud=921600' -> ('/dev/ttyUSB0', 921600); a path without options -> (path,
    None). Only a tty path takes options (pyserial's URLs have their own), and spy://, which
    wraps one: its baud is taken out and the rest (file, color, raw, all) left for pyserial.
    UsageError for an unknown option or a rate that is not a positive whole number."""
    if url.startswith("spy://"):
        return _split_spy_baud(url)
    if "://" in url or "?" not in url:
        return url, None
    path, query = url.split("?", 1)
    q = parse_qs(query, keep_blank_values=True)
    unknown = set(q) - {"baud"}
    if unknown:
        raise UsageError(f"{url}: unknown option {sorted(unknown)[0]!r} (a serial port takes "
                         f"only ?baud=N)")
    return path, _baud(url, q.get("baud", [""])[-1])


def _baud(url: str, text: str) -> int:
    if not text.isdigit() or int(text) <= 0:
        raise UsageError(f"{url}: baud must be a positive whole number of bits per second, like "
                         f"?baud=921600, got {text!r}")
    return int(text)


def _split_spy_baud(url: str) -> Tuple[str, Optional[int]]:
    """spy:///dev/ttyUSB0?baud=921600&file=dump.txt -> ('spy:///dev/ttyUSB0?file=dump.txt',
    921600). pyserial's spy:// knows no baud: it opened nothing, "unknown option: 'baud'".
    The other options are passed on as they were written."""
    if "?" not in url:
        return url, None
    head, query = url.split("?", 1)
    parts = [p for p in query.split("&") if p]
    bauds = [p.partition("=")[2] for p in parts if p.partition("=")[0] == "baud"]
    if not bauds:
        return url, None
    rest = [p for p in parts if p.partition("=")[0] != "baud"]
    return head + ("?" + "&".join(rest) if rest else ""), _baud(url, bauds[-1])


def _check_scheme(url: str) -> None:
    """UsageError for the URLs pyserial refuses with words that do not say what to write."""
    if url.startswith("serial://"):
        raise UsageError(f"{url}: a serial port is named by its path alone, without serial:// "
                         f"(/dev/ttyUSB0, COM3, /dev/ttyUSB0?baud=921600)")
    if url.startswith("spy://") and "://" in url[len("spy://"):]:
        raise UsageError(f"{url}: spy:// wraps a serial port's path "
                         f"(spy:///dev/ttyUSB0?file=dump.txt), not another URL")


def _open_cause(exc: BaseException) -> str:
    """The error of opening without pyserial's "[Errno 2] could not open port /dev/x: " (or
    socket://'s "Could not open port ...: "), which named the port and the errno a second time
    before the OSError itself."""
    ctx = exc.__context__
    text = str(exc)
    if (isinstance(ctx, OSError) and text.endswith(": " + str(ctx))
            and re.match(r"(\[Errno -?\d+\] )?could not open port ", text, re.IGNORECASE)):
        return str(ctx)
    return text


def _open_hint(exc: BaseException) -> str:
    """What to do about the errors of opening a port that users meet most."""
    code = getattr(exc, "errno", None)
    if code in (errno.EAGAIN, errno.EWOULDBLOCK, errno.EBUSY):  # EAGAIN: the exclusive flock
        return ("; another program has the port open (a serial monitor, ModemManager, another "
                "fixel): close it")
    if code == errno.EACCES:
        return ("; permission denied: on Linux add your user to the dialout group (uucp on "
                "Arch) and log in again")
    return ""


#: A socket:// peer that reset or aborted the connection, or that a write found gone.
_PEER_GONE = (errno.ECONNRESET, errno.ECONNABORTED, errno.EPIPE)


def _cause(exc: BaseException) -> str:
    """The error without pyserial's own "read failed: " or "write failed: ": its socket and tty
    reads and writes wrap the OSError in those words, which ours would say a second time."""
    ctx = exc.__context__
    if isinstance(ctx, OSError) and str(exc).endswith(str(ctx)):
        return str(ctx)
    return re.sub(r"^(read|write) failed: ", "", str(exc))


def _peer_closed(exc: BaseException) -> bool:
    """The other end of a socket:// closed the connection (pyserial: "socket disconnected")
    or reset it."""
    if _cause(exc) == "socket disconnected":
        return True
    codes = {getattr(e, "errno", None) for e in (exc, exc.__context__)}
    return any(code in _PEER_GONE for code in codes)


#: A tty whose device is gone: a USB-serial bridge or CDC board unplugged or reset, the other
#: end of a pty closed.
_GONE = (errno.EIO, errno.ENODEV, errno.ENXIO)


def _device_gone(exc: BaseException) -> bool:
    codes = {getattr(e, "errno", None) for e in (exc, exc.__context__)}
    return any(code in _GONE for code in codes)


class SerialTransport(Transport):
    IS_AVAILABLE = _pyserial is not None
    UNAVAILABLE_REASON = "pyserial is not installed (pip install pyserial)"
    #: Seconds one write() may wait for the device to take its bytes. The link never has more
    #: in flight than the device's receive buffer (under 0.5 s of bytes at 115200 baud), so a
    #: write that waits this long is a device that stopped reading: without a bound, pyserial
    #: blocks for ever once the tty's buffer is full.
    WRITE_TIMEOUT = 5.0

    def __init__(self, url: str, baudrate: int = DEFAULT_BAUD, exclusive: bool = True) -> None:
        """url may carry the rate (/dev/ttyUSB0?baud=921600), which then wins over baudrate."""
        if _pyserial is None:
            raise NoDeviceError(self.UNAVAILABLE_REASON)
        self.url = url
        self._answered = False  # a byte came: the other end is a device that answers
        _check_scheme(url)
        path, baud = split_baud(url)
        kwargs: dict[str, Any] = {"baudrate": baud or baudrate, "timeout": 0,
                                  "write_timeout": self.WRITE_TIMEOUT}
        if "://" not in path or path.startswith("spy://"):  # a tty, or spy:// wrapping one
            kwargs["exclusive"] = exclusive
        try:
            self._port: Optional[Any] = _pyserial.serial_for_url(path, **kwargs)
        except (OSError, ValueError, _pyserial.SerialException) as exc:
            raise NoDeviceError(f"cannot open {url}: {_open_cause(exc)}{_open_hint(exc)}") from exc

    def _failed(self, what: str, exc: BaseException) -> LinkIOError:
        """LinkIOError for a read or write that failed, saying "read failed" once, and why a
        socket:// whose other end closed did so."""
        cause = _cause(exc)
        if not (self.url.startswith("socket://") and _peer_closed(exc)):
            gone = ": the device went away (unplugged or reset?)" if _device_gone(exc) else ""
            return LinkIOError(f"{self.url}: {what} failed: {cause}{gone}")
        why = "" if cause == "socket disconnected" else f" ({cause})"
        if self._answered:
            return LinkIOError(f"{self.url}: {what} failed: the other end closed the "
                               f"connection{why}")
        return LinkIOError(f"{self.url}: {what} failed: the other end closed the connection "
                           f"before answering{why}; a fixel-sim serves one host at a time: is "
                           f"another host connected?")

    def _port_or_raise(self) -> Any:
        if self._port is None:
            raise LinkIOError(f"{self.url}: port is closed")
        return self._port

    def read(self, n: int, timeout: float) -> bytes:
        # The port stays at timeout 0 (changing pyserial's timeout reconfigures the tty on
        # every call); waiting for the first byte is a select() on its descriptor.
        port = self._port_or_raise()
        deadline = time.monotonic() + max(0.0, timeout)
        try:
            while True:
                data = bytes(port.read(n))
                if data:
                    self._answered = True
                    return data
                left = deadline - time.monotonic()
                if left <= 0:
                    return b""
                try:
                    select.select([port.fileno()], [], [], left)
                except (AttributeError, NotImplementedError, ValueError):
                    time.sleep(min(left, 0.001))
        except (OSError, _pyserial.SerialException) as exc:
            raise self._failed("read", exc) from exc

    def write(self, data: bytes) -> None:
        port = self._port_or_raise()
        try:
            port.write(data)
        except _pyserial.SerialTimeoutException:
            raise LinkIOError(f"{self.url}: write timed out: the device took no more data within "
                              f"{self.WRITE_TIMEOUT:.0f} s (is it hung, or not reading its "
                              f"port?)") from None
        except (OSError, _pyserial.SerialException) as exc:
            raise self._failed("write", exc) from exc

    def close(self) -> None:
        if self._port is not None:
            try:
                self._port.close()
            finally:
                self._port = None


def _open(url: str) -> Transport:
    return SerialTransport(url)


register("", _open)  # a device path, and any scheme nobody registered
for _scheme in ("socket", "rfc2217", "loop", "spy"):
    register(_scheme, _open)

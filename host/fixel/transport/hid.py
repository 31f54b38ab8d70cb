r"""USB HID transport through hidapi: the byte stream in 64-byte reports.

Each report carries one length byte and up to 63 bytes of stream data:
    report id 0 | length n (1..63) | n data bytes | zero padding to 64
so a write is 65 bytes (hidapi takes the report id first) and a read returns the 64-byte
report without its id. Reads always pass a timeout: hidapi's timeout 0 would block forever.

URLs: hid://VID:PID (hex), hid://VID:PID?serial=SN, or hid:// and a hidapi path as
hid.enumerate() gives it: hid:///dev/hidraw3, hid://DevSrvsID:4294969121,
hid://\\?\HID#VID_1209&PID_0001#...
"""
from __future__ import annotations

import re
from typing import Any, Callable, Dict, List, Optional
from urllib.parse import parse_qs, urlsplit

from ..errors import LinkIOError, NoDeviceError, UsageError
from . import Transport, register
from .packet import PacketTransport

try:
    import hid as _hid
except ImportError as _e:  # pragma: no cover - depends on the environment
    _hid = None
    _WHY = f"hidapi is not installed ({_e}); pip install 'fixel[hid]'"
else:
    if callable(getattr(_hid, "device", None)):
        _WHY = ""
    else:
        # PyPI's "hid" package (ctypes, hid.Device) installs a module of the same name
        _WHY = (f"the module 'hid' found ({getattr(_hid, '__file__', None) or 'built in'}) is "
                f"not hidapi's: it has no hid.device; pip uninstall hid, then pip install "
                f"'fixel[hid]'")
        _hid = None

REPORT_BYTES = 64
DATA_BYTES = REPORT_BYTES - 1
REPORT_ID = 0


def encode_reports(data: bytes) -> List[bytes]:
    """Stream bytes as 65-byte hidapi writes (report id, length, data, padding)."""
    out = []
    for off in range(0, len(data), DATA_BYTES):
        chunk = data[off:off + DATA_BYTES]
        out.append(bytes([REPORT_ID, len(chunk)]) + chunk + bytes(DATA_BYTES - len(chunk)))
    return out


def decode_report(report: bytes) -> bytes:
    """The stream bytes of one received 64-byte report; raises ValueError on a bad length."""
    if not report:
        return b""
    n = report[0]
    if n > DATA_BYTES or n + 1 > len(report):
        raise ValueError(f"HID report length byte {n} does not fit a {len(report)}-byte report")
    return bytes(report[1:1 + n])


#: What a VID:PID looks like, bad digits included (refused with a message): one colon between
#: two short words. hidapi's paths are longer or have more colons, slashes or backslashes.
_VID_PID_LIKE = re.compile(r"[^:/\\?#]{1,4}:[^:/\\?#]{1,4}")


def parse_url(url: str) -> Dict[str, Any]:
    r"""hid://1209:0001?serial=X -> {"vid", "pid", "serial"}; anything else after hid:// is a
    hidapi path, taken as it is: hid:///dev/hidraw0 (Linux), hid://DevSrvsID:4294969121 (macOS),
    hid://\\?\HID#VID_1209&PID_0001#... (Windows, whose '?' and '#' are not URL syntax)."""
    scheme, sep, rest = url.partition("://")
    if scheme.lower() != "hid" or not sep:
        raise UsageError(f"not a hid:// URL: {url!r}")
    u = urlsplit(url)
    if _VID_PID_LIKE.fullmatch(u.netloc) and u.path in ("", "/"):
        from ..usbutil import parse_vid_pid

        q = {k: v[-1] for k, v in parse_qs(u.query).items()}
        vid, pid = parse_vid_pid(u.netloc)
        return {"vid": vid, "pid": pid, "serial": q.get("serial")}
    if rest:
        return {"path": rest}
    raise UsageError(f"hid URL needs VID:PID or a path: {url!r}")


def _reason(dev: Any, exc: Optional[BaseException] = None) -> str:
    """Why a read or write failed, in hidapi's words (hid_error, e.g. "hid_read_timeout:
    unexpected poll error (device disconnected)"): the binding's read raises only "read error"
    and its write returns -1, which say nothing of the cause."""
    try:
        text = dev.error()
    except (AttributeError, OSError, ValueError):
        text = None
    if isinstance(text, str) and text.strip() and text.strip().lower() != "success":
        return text.strip()
    if exc is not None and str(exc) not in ("", "read error", "write error"):
        return str(exc)
    return "hidapi gives no reason (device gone?)"


class HidTransport(PacketTransport):
    IS_AVAILABLE = _hid is not None
    UNAVAILABLE_REASON = _WHY

    def __init__(self, url: str, device_factory: Optional[Callable[[], Any]] = None) -> None:
        """device_factory makes an object with hidapi's device API (tests pass a fake)."""
        self.url = url
        where = parse_url(url)
        if device_factory is None:
            if _hid is None:
                raise NoDeviceError(f"{url}: {self.UNAVAILABLE_REASON}")
            device_factory = _hid.device
        self._buf = bytearray()
        self.bad_reports = 0
        self._dev: Optional[Any] = device_factory()
        try:
            if "path" in where:
                self._dev.open_path(where["path"].encode())
            else:
                self._dev.open(where["vid"], where["pid"], where["serial"])
        except (OSError, IOError, ValueError) as exc:
            self._dev = None
            raise NoDeviceError(f"cannot open HID device {url}: {exc} (is it plugged in, and "
                                f"does a udev rule give you access to /dev/hidraw*?)") from None

    def write(self, data: bytes) -> None:
        dev = self._device()
        for rep in encode_reports(bytes(data)):
            try:
                n = dev.write(rep)
            except (OSError, IOError, ValueError) as exc:
                raise LinkIOError(f"{self.url}: HID write failed: {_reason(dev, exc)}") from None
            if n is not None and n < 0:
                raise LinkIOError(f"{self.url}: HID write failed: {_reason(dev)}")
            if n == 0:
                # nothing of the report went out: its bytes would be missing from the stream
                raise LinkIOError(f"{self.url}: HID write made no progress: the device took 0 of "
                                  f"{len(rep)} bytes")

    def _fill(self, dev: Any, n: int, timeout: float) -> None:
        # Never 0: hidapi treats a zero timeout as "block forever".
        ms = max(1, int(round(timeout * 1000)))
        try:
            rep = dev.read(REPORT_BYTES, ms)
        except (OSError, IOError, ValueError) as exc:
            raise LinkIOError(f"{self.url}: HID read failed: {_reason(dev, exc)}") from None
        if rep:
            try:
                self._buf += decode_report(bytes(rep))
            except ValueError:
                self.bad_reports += 1  # framing above recovers; count it for diagnosis

    def _release(self, dev: Any) -> None:
        dev.close()


def _open(url: str) -> Transport:
    return HidTransport(url)


register("hid", _open)

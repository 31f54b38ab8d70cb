"""HID and USB bulk transports over fake devices bridged to a TCP echo peer."""
from __future__ import annotations

import random
import time
from typing import Any, Dict, Iterator, List, Optional, Tuple

import pytest
import usb.core

from fakeusb import FakeBackend
from fixel.errors import LinkIOError, NoDeviceError, UsageError
from fixel.transport import Transport
from fixel.transport import hid as thid
from fixel.transport import usb as tusb
from usbbridge import BulkBridge, EchoServer, FakeHid


@pytest.fixture
def echo() -> Iterator[EchoServer]:
    e = EchoServer()
    yield e
    e.close()


def _read_exactly(t: Transport, n: int, timeout: float = 5.0) -> bytes:
    out = bytearray()
    end = time.monotonic() + timeout
    while len(out) < n and time.monotonic() < end:
        out += t.read(n - len(out), 0.2)
    return bytes(out)


def test_report_codec() -> None:
    reps = thid.encode_reports(bytes(range(100)))
    assert [len(r) for r in reps] == [65, 65]
    assert reps[0][:2] == bytes([0, 63]) and reps[1][:2] == bytes([0, 37])
    assert b"".join(thid.decode_report(r[1:]) for r in reps) == bytes(range(100))
    with pytest.raises(ValueError):
        thid.decode_report(bytes([64]) + bytes(63))


@pytest.mark.parametrize("url,expect", [
    ("hid://1209:0001", {"vid": 0x1209, "pid": 1, "serial": None}),
    ("hid://1209:00a1?serial=X9", {"vid": 0x1209, "pid": 0xA1, "serial": "X9"}),
    ("hid:///dev/hidraw3", {"path": "/dev/hidraw3"}),
])
def test_hid_urls(url: str, expect: Dict[str, Any]) -> None:
    assert thid.parse_url(url) == expect


def test_bad_urls() -> None:
    with pytest.raises(UsageError):
        thid.parse_url("hid://zz:1")
    with pytest.raises(UsageError):
        tusb.parse_url("usb://1209:0001?speed=9")


def test_hid_loopback(echo: EchoServer) -> None:
    fake = FakeHid(echo.addr)
    t = thid.HidTransport("hid://1209:0001", device_factory=lambda: fake)
    rng = random.Random(4)
    for n in (1, 62, 63, 64, 127, 1000):
        data = rng.randbytes(n)
        t.write(data)
        assert _read_exactly(t, n) == data
    assert t.read(10, 0.0) == b""  # a zero timeout still waits a bounded time
    assert min(fake.reads) >= 1
    t.close()
    t.close()
    with pytest.raises(LinkIOError):
        t.write(b"x")


def test_hid_missing_device(echo: EchoServer) -> None:
    with pytest.raises(NoDeviceError, match="cannot open HID device"):
        thid.HidTransport("hid://1209:0002", device_factory=lambda: FakeHid(echo.addr))


def test_usb_loopback(echo: EchoServer) -> None:
    dev = BulkBridge(echo.addr)
    be = FakeBackend([dev])
    t = tusb.UsbTransport("usb://1209:0001", backend=be)
    assert (t.ep_in, t.ep_out, t.interface) == (0x81, 0x01, 0)
    assert be.claimed == [0]
    rng = random.Random(5)
    for n in (1, 63, 64, 65, 700, 5000):
        data = rng.randbytes(n)
        t.write(data)
        assert _read_exactly(t, n) == data
    assert t.read(5, 0.05) == b""  # timeout, not an error
    assert all(s % 64 == 0 for s in dev.read_sizes)
    t.close()
    dev.close()


def test_usb_no_device() -> None:
    with pytest.raises(NoDeviceError, match="no USB device 1209:0001"):
        tusb.UsbTransport("usb://1209:0001", backend=FakeBackend([]))


def test_usb_no_bulk_interface(echo: EchoServer) -> None:
    dev = BulkBridge(echo.addr)
    dev.endpoints = {0: dev.endpoints[0][:1]}
    dev.interfaces[0].bNumEndpoints = 1
    with pytest.raises(NoDeviceError, match="no interface with bulk IN and OUT"):
        tusb.UsbTransport("usb://1209:0001", backend=FakeBackend([dev]))


GUARD_SCRIPT = r"""
import sys
sys.modules[{mod!r}] = None  # the import fails as if the library were not installed
from fixel.errors import NoDeviceError
from fixel.transport import open_transport, hid, usb  # hid and usb are registered by the package itself
print("available", hid.HidTransport.IS_AVAILABLE, usb.UsbTransport.IS_AVAILABLE)
try:
    open_transport({url!r})
except NoDeviceError as e:
    print("refused:", e)
t = open_transport("loop://")
t.write(b"ok")
print("loop", t.read(2, 1.0))
"""


@pytest.mark.parametrize("mod,url,avail,why", [
    ("hid", "hid://1209:0001", "False True", "hidapi is not installed"),
    ("usb", "usb://1209:0001", "True False", "pyusb is not installed"),
])
def test_import_guard(mod: str, url: str, avail: str, why: str) -> None:
    """A missing library disables its transport with a clear message and nothing else."""
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-c", GUARD_SCRIPT.format(mod=mod, url=url)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == f"available {avail}"
    assert lines[1].startswith("refused:") and why in lines[1]
    assert lines[2] == "loop b'ok'"


@pytest.mark.parametrize("url,words", [("hid://1209:0fff", "cannot open HID device"),
                                       ("usb://1209:0fff", "no USB device 1209:0fff")])
def test_real_libraries_report_a_missing_board(url: str, words: str,
                                               capsys: pytest.CaptureFixture) -> None:
    """Through the real hidapi and libusb: no such board is exit code 3 with a clear message."""
    from fixel.cli import main

    assert main(["info", "--port", url]) == 3
    assert words in capsys.readouterr().err


def test_hid_bad_report_is_counted_and_skipped() -> None:
    reports = [list(bytes([3]) + b"abc" + bytes(60)), list(bytes([99]) + bytes(63)),
               list(bytes([2]) + b"de" + bytes(61))]

    class Dev:
        def open(self, *a: object) -> None:
            pass

        def read(self, n: int, timeout_ms: int) -> List[int]:
            assert timeout_ms > 0
            return reports.pop(0) if reports else []

        def close(self) -> None:
            pass

    t = thid.HidTransport("hid://1209:0001", device_factory=Dev)
    got = b"".join(t.read(64, 0.01) for _ in range(4))
    assert got == b"abcde" and t.bad_reports == 1


class StuckBulk(BulkBridge):
    """A bulk device whose OUT endpoint reports 0 bytes written: it takes nothing. After
    `limit` calls it fails, so a host that keeps asking ends instead of spinning for ever."""

    def __init__(self, addr: Tuple[str, int], limit: int = 1000) -> None:
        super().__init__(addr)
        self.writes, self.limit = 0, limit

    def bulk_write(self, ep: int, data: bytes, timeout: int) -> int:
        self.writes += 1
        if self.writes > self.limit:
            raise usb.core.USBError("asked again and again", error_code=-1, errno=5)
        return 0


def test_usb_write_without_progress_fails(echo: EchoServer) -> None:
    """A write the backend answers with 0 bytes written was asked again for ever
    (`view = view[n:]` with n = 0)."""
    dev = StuckBulk(echo.addr)
    t = tusb.UsbTransport("usb://1209:0001", backend=FakeBackend([dev]))
    with pytest.raises(LinkIOError, match="made no progress: the device took 0 of 100 bytes"):
        t.write(bytes(100))
    assert dev.writes == 1
    t.close()


class TimingOutBulk(BulkBridge):
    """A bulk device that takes one 64-byte packet and then stops reading its OUT endpoint."""

    took = False

    def bulk_write(self, ep: int, data: bytes, timeout: int) -> int:
        if self.took:
            raise usb.core.USBTimeoutError("Operation timed out", error_code=-7, errno=110)
        self.took = True
        return min(64, len(data))


def test_usb_write_timeout_says_how_long_and_how_much(echo: EchoServer) -> None:
    """A bulk write the device stopped taking said only "USB write timed out": not after how
    long, how much had gone, or what to look at."""
    t = tusb.UsbTransport("usb://1209:0001", backend=FakeBackend([TimingOutBulk(echo.addr)]),
                          timeout_ms=1500)
    try:
        with pytest.raises(LinkIOError) as ei:
            t.write(bytes(100))
    finally:
        t.close()
    assert str(ei.value) == ("usb://1209:0001: USB write timed out: the device took no more data "
                             "within 1.5 s (64 of 100 bytes sent; is it hung, or not reading its "
                             "endpoint?)")
    assert ei.value.exit_code == 4


def test_hid_write_without_progress_fails() -> None:
    """A report write answered with 0 bytes written was taken as sent: the report's stream
    bytes were missing and nothing said so."""

    class Dev:
        writes = 0

        def open(self, *a: object) -> None:
            pass

        def write(self, data: bytes) -> int:
            Dev.writes += 1
            return 0

        def close(self) -> None:
            pass

    t = thid.HidTransport("hid://1209:0001", device_factory=Dev)
    with pytest.raises(LinkIOError, match="HID write made no progress: the device took 0 of 65 bytes"):
        t.write(bytes(100))
    assert Dev.writes == 1
    t.close()


class UnpluggedHid:
    """hidapi's device after an unplug: read raises "read error", write returns -1, and only
    error() (hid_error) says why; `why` None is a binding without error()."""

    def __init__(self, why: Optional[str]) -> None:
        self.why = why

    def open(self, *a: object) -> None:
        pass

    def read(self, n: int, timeout_ms: int) -> List[int]:
        raise OSError("read error")

    def write(self, data: bytes) -> int:
        return -1

    def error(self) -> str:
        if self.why is None:
            raise AttributeError("error")
        return self.why

    def close(self) -> None:
        pass


@pytest.mark.parametrize("why,words", [
    ("hid_read_timeout: unexpected poll error (device disconnected)",
     "hid_read_timeout: unexpected poll error (device disconnected)"),
    (None, "hidapi gives no reason (device gone?)"),
    ("Success", "hidapi gives no reason (device gone?)"),
])
def test_hid_unplugged_mid_read_says_why(why: Optional[str], words: str) -> None:
    """A HID device unplugged mid-read failed as "HID read failed: read error", the binding's
    only words, and a write as "HID write failed (device gone?)": hidapi's own reason
    (hid_error) was never asked for."""
    t = thid.HidTransport("hid://1209:0001", device_factory=lambda: UnpluggedHid(why))
    with pytest.raises(LinkIOError) as ei:
        t.read(64, 0.01)
    assert str(ei.value) == f"hid://1209:0001: HID read failed: {words}"
    with pytest.raises(LinkIOError) as ei:
        t.write(b"x")
    assert str(ei.value) == f"hid://1209:0001: HID write failed: {words}"
    t.close()


OTHER_HID_SCRIPT = r"""
import sys, types
other = types.ModuleType("hid")  # PyPI "hid" (ctypes): hid.Device and hid.enumerate, no hid.device
other.Device = object
other.enumerate = lambda vid=0, pid=0: []
sys.modules["hid"] = other
from fixel.errors import NoDeviceError
from fixel.transport import open_transport, hid
print("available", hid.HidTransport.IS_AVAILABLE)
try:
    open_transport("hid://1209:0001")
except NoDeviceError as e:
    print("refused:", e)
"""


def test_other_hid_module_is_refused_clearly() -> None:
    """PyPI's "hid" package installs a module named hid too, without hidapi's hid.device: the
    transport took it for hidapi and opening a device raised a bare AttributeError."""
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-c", OTHER_HID_SCRIPT], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "available False"
    assert lines[1].startswith("refused: hid://1209:0001: ") and "not hidapi's" in lines[1]
    assert "pip install 'fixel[hid]'" in lines[1]


class KernelDriverBackend(FakeBackend):
    """A backend whose interface 0 is bound to a kernel driver, as cdc_acm or usbhid would be."""

    def __init__(self, devices: List[Any], attach_fails: bool = False) -> None:
        super().__init__(devices)
        self.bound = True
        self.attach_fails = attach_fails
        self.calls: List[str] = []

    def is_kernel_driver_active(self, dev_handle: Any, intf: int) -> bool:
        return self.bound

    def detach_kernel_driver(self, dev_handle: Any, intf: int) -> None:
        self.calls.append(f"detach {intf}")
        self.bound = False

    def attach_kernel_driver(self, dev_handle: Any, intf: int) -> None:
        self.calls.append(f"attach {intf}")
        if self.attach_fails:
            raise usb.core.USBError("No such device", error_code=-4, errno=19)
        self.bound = True

    def release_interface(self, dev_handle: Any, intf: int) -> None:
        self.calls.append(f"release {intf}")


def test_usb_close_gives_the_interface_back_to_its_kernel_driver(echo: EchoServer) -> None:
    """The kernel driver detached to claim the interface stayed detached after close: the
    device's tty or hidraw node was gone until it was plugged in again."""
    be = KernelDriverBackend([BulkBridge(echo.addr)])
    t = tusb.UsbTransport("usb://1209:0001", backend=be)
    assert be.calls == ["detach 0"] and not be.bound
    t.close()
    assert be.calls == ["detach 0", "release 0", "attach 0"] and be.bound
    t.close()
    assert be.calls == ["detach 0", "release 0", "attach 0"]
    # unplugged before close: the attach fails and close still ends quietly
    be = KernelDriverBackend([BulkBridge(echo.addr)], attach_fails=True)
    t = tusb.UsbTransport("usb://1209:0001", backend=be)
    t.close()
    assert be.calls == ["detach 0", "release 0", "attach 0"]


@pytest.mark.parametrize("path", [
    r"\\?\HID#VID_1209&PID_0001#7&2a3b4c5d&0&0000#{4d1e55b2-f16f-11cf-88cb-001111000030}",
    "DevSrvsID:4294969121",  # macOS
    "IOService:/AppleACPIPlatformExpert/PCI0@0/XHC1@14/Fixel@14100000",  # older macOS hidapi
    "0001:0005:00",  # hidapi's libusb backend
    "/dev/hidraw3",
])
def test_hid_paths_of_every_platform(path: str, echo: EchoServer) -> None:
    """Only Linux's /dev/hidrawN survived the URL: a Windows path was cut at its '?' and '#',
    and a macOS one was read as a bad VID:PID."""
    url = "hid://" + path  # hid:///dev/hidraw3 for the Linux one
    assert thid.parse_url(url) == {"path": path}
    opened: List[bytes] = []

    class PathHid(FakeHid):
        def open_path(self, p: bytes) -> None:
            opened.append(p)
            super().open_path(p)

    t = thid.HidTransport(url, device_factory=lambda: PathHid(echo.addr))
    t.close()
    assert opened == [path.encode()]


class NoWinUsbBackend(FakeBackend):
    """libusb on Windows for a device without the WinUSB driver: opening it is
    LIBUSB_ERROR_NOT_SUPPORTED, which pyusb raises as NotImplementedError."""

    def open_device(self, dev: Any) -> Any:
        raise NotImplementedError("Operation not supported or unimplemented on this platform")


def test_usb_device_libusb_cannot_open_is_named(echo: EchoServer) -> None:
    """pyusb raises NotImplementedError, not USBError, when libusb cannot open the device (no
    WinUSB driver on Windows): it escaped as a bare traceback."""
    with pytest.raises(NoDeviceError) as ei:
        tusb.UsbTransport("usb://1209:0001", backend=NoWinUsbBackend([BulkBridge(echo.addr)]))
    msg = str(ei.value)
    assert msg.startswith("cannot use USB device usb://1209:0001: ") and "WinUSB" in msg
    assert ei.value.exit_code == 3


class PacketBulk(BulkBridge):
    """Bulk IN as libusb delivers it: a transfer ends on a short packet or when its buffer is
    full, else it waits out its timeout and returns what came (pyusb hands back a partial
    transfer). The device sends no zero-length packet after a full one."""

    def __init__(self, addr: Tuple[str, int], packets: List[bytes]) -> None:
        super().__init__(addr)
        self.packets = packets

    def bulk_read(self, ep: int, size: int, timeout: int) -> bytes:
        got = bytearray()
        while len(got) < size:
            if not self.packets:
                time.sleep(timeout / 1000.0)
                if got:
                    return bytes(got)
                raise usb.core.USBTimeoutError("Operation timed out", error_code=-7, errno=110)
            pkt = self.packets.pop(0)
            got += pkt
            if len(pkt) < self.packet:
                break
        return bytes(got)


def test_usb_frame_ending_on_a_packet_boundary_is_read_at_once(echo: EchoServer) -> None:
    """Reads asked for as many packets as the link's 64 KiB read: a frame whose delimiter was
    the last byte of a full packet, without a zero-length packet after it, arrived only once
    the read's whole timeout had passed."""
    frame = bytes(range(1, 128)) + b"\x00"  # a COBS frame of exactly two 64-byte packets
    dev = PacketBulk(echo.addr, [frame[:64], frame[64:]])
    t = tusb.UsbTransport("usb://1209:0001", backend=FakeBackend([dev]))
    start = time.monotonic()
    got = b""
    while not got.endswith(b"\x00") and time.monotonic() - start < 10:
        got += t.read(65536, 2.0)
    took = time.monotonic() - start
    t.close()
    assert got == frame
    assert took < 1.0, f"the frame took {took:.2f} s"


class BusyBackend(FakeBackend):
    """claim_interface fails as when another program holds the interface; records handles
    opened and closed."""

    def __init__(self, devices: List[Any]) -> None:
        super().__init__(devices)
        self.opened = self.closed = 0

    def open_device(self, dev: Any) -> Any:
        self.opened += 1
        return dev

    def close_device(self, dev_handle: Any) -> None:
        self.closed += 1

    def claim_interface(self, dev_handle: Any, intf: int) -> None:
        raise usb.core.USBError("Resource busy", error_code=-6, errno=16)


def test_usb_setup_failure_closes_the_device_handle(echo: EchoServer) -> None:
    """When claiming the interface failed, the device handle opened for it stayed open (no
    usb.util.dispose_resources) until the garbage collector found the device."""
    be = BusyBackend([BulkBridge(echo.addr)])
    with pytest.raises(NoDeviceError, match="resource busy") as ei:
        tusb.UsbTransport("usb://1209:0001", backend=be)
    assert ei.value.exit_code == 3
    assert be.opened == 1 and be.closed == 1
    # an interface without bulk endpoints: the handle opened to read the configuration too
    dev = BulkBridge(echo.addr)
    dev.endpoints = {0: dev.endpoints[0][:1]}
    dev.interfaces[0].bNumEndpoints = 1
    be = BusyBackend([dev])
    with pytest.raises(NoDeviceError, match="no interface with bulk IN and OUT"):
        tusb.UsbTransport("usb://1209:0001", backend=be)
    assert be.opened == be.closed

"""USB bulk transport through pyusb: the byte stream over a pair of bulk endpoints.

URL: usb://VID:PID[?interface=N&in=0x81&out=0x01] (hex VID:PID). Without endpoints, the
first interface with a bulk IN and a bulk OUT endpoint is used (vendor class 0xFF first).
The system libusb is used when pyusb finds it, else the one libusb-package ships.
"""
from __future__ import annotations

from typing import Any, Dict, Optional
from urllib.parse import parse_qs, urlsplit

from ..errors import LinkIOError, NoDeviceError, UsageError
from ..usbutil import HAVE_PYUSB, explain, explain_unsupported, find_device, parse_vid_pid
from . import Transport, register
from .packet import PacketTransport

if HAVE_PYUSB:
    import usb.core
    import usb.util

BULK = 0x02


def parse_url(url: str) -> Dict[str, Any]:
    u = urlsplit(url)
    if u.scheme != "usb" or not u.netloc:
        raise UsageError(f"expected usb://VID:PID[?interface=N&in=0x81&out=0x01], got {url!r}")
    vid, pid = parse_vid_pid(u.netloc)
    q = {k: v[-1] for k, v in parse_qs(u.query).items()}
    unknown = set(q) - {"interface", "in", "out"}
    if unknown:
        raise UsageError(f"{url}: unknown option {sorted(unknown)[0]!r}")
    try:
        return {"vid": vid, "pid": pid,
                "interface": int(q["interface"], 0) if "interface" in q else None,
                "in": int(q["in"], 0) if "in" in q else None,
                "out": int(q["out"], 0) if "out" in q else None}
    except ValueError:
        raise UsageError(f"{url}: interface and endpoints are numbers") from None


class UsbTransport(PacketTransport):
    IS_AVAILABLE = HAVE_PYUSB
    UNAVAILABLE_REASON = "" if HAVE_PYUSB else "pyusb is not installed; pip install 'fixel[usb]'"

    def __init__(self, url: str, backend: Any = None, timeout_ms: int = 2000) -> None:
        if not HAVE_PYUSB:
            raise NoDeviceError(f"{url}: {self.UNAVAILABLE_REASON}")
        self.url = url
        self.timeout_ms = timeout_ms
        o = parse_url(url)
        self._dev: Optional[Any] = find_device(o["vid"], o["pid"], backend)
        self._buf = bytearray()
        self._detached = False  # a kernel driver was detached to claim the interface
        try:
            self._setup_or_dispose(o)
        except usb.core.USBError as exc:
            raise NoDeviceError(f"cannot use USB device {url}: {explain(exc)}") from None
        except NotImplementedError as exc:  # pyusb's LIBUSB_ERROR_NOT_SUPPORTED
            raise NoDeviceError(f"cannot use USB device {url}: "
                                f"{explain_unsupported(exc)}") from None

    def _setup_or_dispose(self, o: Dict[str, Any]) -> None:
        """_setup, or on any failure give the device back: a kernel driver detached is attached
        again and the open handle is closed, instead of staying open until the garbage
        collector finds it (the device stays busy for other programs until then)."""
        try:
            self._setup(o)
        except BaseException:
            dev, self._dev = self._dev, None
            try:
                self._release(dev)
            except (NotImplementedError, usb.core.USBError):
                pass  # the first error is the one to report
            raise

    def _setup(self, o: Dict[str, Any]) -> None:
        dev = self._device()
        try:
            cfg = dev.get_active_configuration()
        except usb.core.USBError:
            cfg = None
        if cfg is None:
            dev.set_configuration()
            cfg = dev.get_active_configuration()
        candidates = sorted(cfg, key=lambda i: i.bInterfaceClass != 0xFF)
        for intf in candidates:
            if o["interface"] is not None and intf.bInterfaceNumber != o["interface"]:
                continue
            eps = list(intf)
            ep_in = next((e for e in eps if (o["in"] is None or e.bEndpointAddress == o["in"])
                          and e.bEndpointAddress & 0x80 and e.bmAttributes & 3 == BULK), None)
            ep_out = next((e for e in eps if (o["out"] is None or e.bEndpointAddress == o["out"])
                           and not e.bEndpointAddress & 0x80 and e.bmAttributes & 3 == BULK), None)
            if ep_in is None or ep_out is None:
                continue
            self.interface = intf.bInterfaceNumber
            try:
                if dev.is_kernel_driver_active(self.interface):
                    dev.detach_kernel_driver(self.interface)
                    self._detached = True
            except (NotImplementedError, usb.core.USBError):
                pass
            usb.util.claim_interface(dev, self.interface)
            self.ep_in = ep_in.bEndpointAddress
            self.ep_out = ep_out.bEndpointAddress
            self.packet = max(8, ep_in.wMaxPacketSize)
            return
        raise NoDeviceError(f"{self.url}: no interface with bulk IN and OUT endpoints")

    def write(self, data: bytes) -> None:
        dev = self._device()
        view = bytes(data)
        while view:
            try:
                n = dev.write(self.ep_out, view, self.timeout_ms)
            except usb.core.USBTimeoutError:
                raise LinkIOError(f"{self.url}: USB write timed out: the device took no more data "
                                  f"within {self.timeout_ms / 1000:g} s ({len(data) - len(view)} "
                                  f"of {len(data)} bytes sent; is it hung, or not reading its "
                                  f"endpoint?)") from None
            except usb.core.USBError as exc:
                raise LinkIOError(f"{self.url}: USB write failed: {explain(exc)}") from None
            if n <= 0:
                # libusb raises on a failed transfer; a backend that reports nothing sent instead
                # would be asked again for ever
                raise LinkIOError(f"{self.url}: USB write made no progress: the device took 0 of "
                                  f"{len(view)} bytes ({len(data) - len(view)} of {len(data)} sent)")
            view = view[n:]

    def _fill(self, dev: Any, n: int, timeout: float) -> None:
        # One packet per transfer. A shorter read overflows on a full packet; a longer one ends
        # only on a short packet, so a frame whose last byte fills a packet, from a device that
        # sends no zero-length packet after it, waited out the whole timeout before the link saw
        # its delimiter. The cost is one transfer per wMaxPacketSize bytes read.
        try:
            got = dev.read(self.ep_in, self.packet, max(1, int(round(timeout * 1000))))
        except usb.core.USBTimeoutError:
            return
        except usb.core.USBError as exc:
            raise LinkIOError(f"{self.url}: USB read failed: {explain(exc)}") from None
        self._buf += bytes(got)

    def _release(self, dev: Any) -> None:
        try:
            if self._detached:
                # hand the interface back to the kernel driver detached at open (a CDC tty, a
                # hidraw node), which would otherwise stay gone until the board is replugged
                usb.util.release_interface(dev, self.interface)
                dev.attach_kernel_driver(self.interface)
        except (NotImplementedError, usb.core.USBError):
            pass  # unplugged, or the driver is gone: nothing to give back
        finally:
            usb.util.dispose_resources(dev)


def _open(url: str) -> Transport:
    return UsbTransport(url)


register("usb", _open)

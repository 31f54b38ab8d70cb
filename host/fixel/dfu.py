"""USB DFU 1.1 download (and upload for verification) through pyusb.

The host drives the device's state machine with class requests on endpoint 0:
DNLOAD each block, then poll GETSTATUS, sleeping the device's bwPollTimeout between polls
(never past the step's deadline, 10 s by default), until dfuDNLOAD-IDLE (next block) or
dfuERROR (CLRSTATUS and fail). A zero-length DNLOAD ends the download and starts manifestation.
"""
from __future__ import annotations

import struct
import time
from dataclasses import dataclass
from typing import Any, Callable, Optional, Tuple

from fixel.errors import LinkIOError, LinkTimeout, NoDeviceError, VerifyError
from fixel.usbutil import explain, explain_unsupported, find_device, require_pyusb

# Requests (DFU 1.1, table 3.2)
DETACH, DNLOAD, UPLOAD, GETSTATUS, CLRSTATUS, GETSTATE, ABORT = range(7)
REQ_OUT = 0x21  # class, interface, host to device
REQ_IN = 0xA1  # class, interface, device to host

# States (6.1.2)
APP_IDLE, APP_DETACH, DFU_IDLE, DNLOAD_SYNC, DNBUSY, DNLOAD_IDLE = 0, 1, 2, 3, 4, 5
MANIFEST_SYNC, MANIFEST, MANIFEST_WAIT_RESET, UPLOAD_IDLE, DFU_ERROR = 6, 7, 8, 9, 10
STATE_NAMES = ["appIDLE", "appDETACH", "dfuIDLE", "dfuDNLOAD-SYNC", "dfuDNBUSY", "dfuDNLOAD-IDLE",
               "dfuMANIFEST-SYNC", "dfuMANIFEST", "dfuMANIFEST-WAIT-RESET", "dfuUPLOAD-IDLE",
               "dfuERROR"]

# Status codes
STATUS_NAMES = ["OK", "errTARGET", "errFILE", "errWRITE", "errERASE", "errCHECK_ERASED",
                "errPROG", "errVERIFY", "errADDRESS", "errNOTDONE", "errFIRMWARE", "errVENDOR",
                "errUSBR", "errPOR", "errUNKNOWN", "errSTALLEDPKT"]
ERR_VERIFY, ERR_CHECK_ERASED = 7, 5

# Functional descriptor (4.1.3)
DFU_FUNCTIONAL = 0x21
ATTR_CAN_DNLOAD, ATTR_CAN_UPLOAD, ATTR_MANIFEST_TOLERANT, ATTR_WILL_DETACH = 1, 2, 4, 8
DFU_CLASS, DFU_SUBCLASS = 0xFE, 0x01


def state_name(s: int) -> str:
    return STATE_NAMES[s] if 0 <= s < len(STATE_NAMES) else f"state {s}"


def status_name(s: int) -> str:
    return STATUS_NAMES[s] if 0 <= s < len(STATUS_NAMES) else f"status {s}"


class DfuError(LinkIOError):
    """The device refused or failed a step; the message names its status and state."""


class DfuStatusError(DfuError):
    """The device answered GETSTATUS with dfuERROR: it is there and says the step failed."""


class DfuVerifyError(VerifyError):
    """The device reported a verify failure, or the image read back differs."""


@dataclass(frozen=True)
class Status:
    status: int
    poll_ms: int
    state: int
    istring: int

    def __str__(self) -> str:
        return f"{status_name(self.status)} in {state_name(self.state)}"


@dataclass(frozen=True)
class Functional:
    attributes: int = ATTR_CAN_DNLOAD | ATTR_MANIFEST_TOLERANT
    detach_timeout_ms: int = 1000
    transfer_size: int = 1024
    version: int = 0x0110


def parse_functional(extra: bytes) -> Optional[Functional]:
    """Find the DFU functional descriptor among an interface's extra descriptor bytes."""
    i = 0
    while i + 2 <= len(extra):
        ln, typ = extra[i], extra[i + 1]
        if ln < 2:
            break
        if typ == DFU_FUNCTIONAL and ln >= 7 and i + 7 <= len(extra):
            attrs, detach, tsize = struct.unpack_from("<BHH", extra, i + 2)
            ver = struct.unpack_from("<H", extra, i + 7)[0] if ln >= 9 and i + 9 <= len(extra) else 0x0100
            return Functional(attrs, detach, tsize, ver)
        i += ln
    return None


def _why(e: BaseException) -> str:
    """A failure to open, configure or claim in words: pyusb raises NotImplementedError
    (LIBUSB_ERROR_NOT_SUPPORTED) where libusb cannot use the device at all (Windows without
    WinUSB), USBError otherwise."""
    return explain_unsupported(e) if isinstance(e, NotImplementedError) else explain(e)


def _claim(dev: Any, interface: int, alt: int) -> None:
    """Claim the DFU interface (and select its alternate setting) now, so a device libusb cannot
    use fails here as NoDeviceError rather than at the first request as a DFU error."""
    import usb.util

    try:
        usb.util.claim_interface(dev, interface)
        if alt:
            dev.set_interface_altsetting(interface, alt)
    except Exception as e:
        usb.util.dispose_resources(dev)
        raise NoDeviceError(f"cannot use the USB device's DFU interface {interface}: "
                            f"{_why(e)}") from None


class DfuDevice:
    """One DFU interface of a pyusb device, with its requests as methods."""

    def __init__(self, dev: Any, interface: int = 0, functional: Optional[Functional] = None,
                 timeout_ms: int = 2000, runtime: bool = False) -> None:
        self.dev = dev
        self.interface = interface
        self.functional = functional or Functional()
        self.timeout_ms = timeout_ms
        self.runtime = runtime  # interface protocol 1: the application's DFU runtime interface

    @classmethod
    def open(cls, dev: Any, alt: Optional[int] = None) -> "DfuDevice":
        """Find the DFU interface (class 0xFE subclass 1) and its functional descriptor."""
        try:
            cfg = dev.get_active_configuration()
        except Exception:
            cfg = None
        if cfg is None:
            try:
                dev.set_configuration()
                cfg = dev.get_active_configuration()
            except Exception as e:
                raise NoDeviceError(f"cannot configure the USB device: {_why(e)}") from None
        for intf in cfg:
            if intf.bInterfaceClass == DFU_CLASS and intf.bInterfaceSubClass == DFU_SUBCLASS:
                if alt is not None and intf.bAlternateSetting != alt:
                    continue
                func = parse_functional(bytes(intf.extra_descriptors)) or Functional()
                d = cls(dev, intf.bInterfaceNumber, func, runtime=intf.bInterfaceProtocol == 1)
                _claim(dev, intf.bInterfaceNumber, intf.bAlternateSetting)
                return d
        raise NoDeviceError("the USB device has no DFU interface (class 0xFE, subclass 1)")

    # -- requests -------------------------------------------------------------------------
    _REQ_NAMES = ["DETACH", "DNLOAD", "UPLOAD", "GETSTATUS", "CLRSTATUS", "GETSTATE", "ABORT"]

    def _failed(self, req: int, e: BaseException) -> DfuError:
        """A request failed: a stall puts a DFU device into dfuERROR, so read the status
        to say why and clear it, leaving the device usable."""
        name = self._REQ_NAMES[req] if req < len(self._REQ_NAMES) else str(req)
        why = explain(e)
        try:
            r = bytes(self.dev.ctrl_transfer(REQ_IN, GETSTATUS, 0, self.interface, 6,
                                             self.timeout_ms))
            if len(r) >= 6:
                why = f"stalled; device reports {status_name(r[0])} in {state_name(r[4])}"
                if r[4] == DFU_ERROR:
                    self.dev.ctrl_transfer(REQ_OUT, CLRSTATUS, 0, self.interface, b"",
                                           self.timeout_ms)
                    why += ", cleared with CLRSTATUS"
        except Exception:
            pass
        return DfuError(f"DFU {name} failed: {why}")

    def _out(self, req: int, value: int, data: bytes = b"") -> None:
        try:
            self.dev.ctrl_transfer(REQ_OUT, req, value, self.interface, data, self.timeout_ms)
        except Exception as e:
            raise self._failed(req, e) from None

    def _in(self, req: int, value: int, length: int) -> bytes:
        try:
            return bytes(self.dev.ctrl_transfer(REQ_IN, req, value, self.interface, length,
                                                self.timeout_ms))
        except Exception as e:
            raise self._failed(req, e) from None

    def detach(self, timeout_ms: int = 1000) -> None:
        self._out(DETACH, timeout_ms)

    def dnload(self, block: int, data: bytes) -> None:
        self._out(DNLOAD, block & 0xFFFF, data)

    def upload(self, block: int, length: int) -> bytes:
        return self._in(UPLOAD, block & 0xFFFF, length)

    def get_status(self) -> Status:
        r = self._in(GETSTATUS, 0, 6)
        if len(r) < 6:
            raise DfuError(f"GETSTATUS answered {len(r)} bytes instead of 6")
        return Status(r[0], r[1] | (r[2] << 8) | (r[3] << 16), r[4], r[5])

    def clear_status(self) -> None:
        self._out(CLRSTATUS, 0)

    def get_state(self) -> int:
        r = self._in(GETSTATE, 0, 1)
        if len(r) != 1:
            raise DfuError("GETSTATE answered no byte")
        return r[0]

    def abort(self) -> None:
        self._out(ABORT, 0)

    # -- procedures -----------------------------------------------------------------------
    def to_idle(self) -> None:
        """Bring the device to dfuIDLE from an error or an unfinished transfer."""
        st = self.get_status()
        if st.state == DFU_ERROR:
            self.clear_status()
            st = self.get_status()
        if st.state in (DNLOAD_IDLE, UPLOAD_IDLE, DNLOAD_SYNC, MANIFEST_SYNC):
            self.abort()
            st = self.get_status()
        if st.state in (APP_IDLE, APP_DETACH):
            raise DfuError("the device is running its application (appIDLE), not its DFU "
                           "bootloader; put it into DFU mode first")
        if st.state != DFU_IDLE:
            raise DfuError(f"cannot bring the device to dfuIDLE: it reports {st}")

    def _fail(self, st: Status, what: str) -> None:
        """dfuERROR: clear it so the device is usable again, then raise."""
        try:
            self.clear_status()
        except DfuError:
            pass
        cls = DfuVerifyError if st.status in (ERR_VERIFY, ERR_CHECK_ERASED) else DfuStatusError
        raise cls(f"the device reported {status_name(st.status)} {what}; its error state was "
                  f"cleared (CLRSTATUS) and nothing further was sent")

    def wait(self, until: Tuple[int, ...], what: str, deadline_s: float,
             sleep: Callable[[float], None] = time.sleep) -> Status:
        """Poll GETSTATUS until a state in `until`, sleeping the device's bwPollTimeout between
        polls, but never past deadline_s: the field reaches 0xFFFFFF ms (4.6 hours), so a device
        asking for more than the time left is polled again at the deadline, and one still busy
        then fails. A slow erase that asks for several shorter waits within it goes on."""
        end = time.monotonic() + deadline_s
        while True:
            st = self.get_status()
            if st.state == DFU_ERROR:
                self._fail(st, what)
            if st.state in until:
                return st
            if st.state not in (DNLOAD_SYNC, DNBUSY, MANIFEST_SYNC, MANIFEST):
                raise DfuError(f"unexpected {st} {what}")
            left = end - time.monotonic()
            if left <= 0:
                raise LinkTimeout(f"the device stayed in {state_name(st.state)} {what} for "
                                  f"{deadline_s:g} s (it asked to wait {st.poll_ms} ms more)")
            sleep(min(st.poll_ms / 1000.0, left))

    def download(self, image: bytes, progress: Optional[Callable[[int], None]] = None,
                 block_timeout_s: float = 10.0, sleep: Callable[[float], None] = time.sleep) -> int:
        """Send the whole image, then the zero-length block; returns the number of blocks."""
        if not self.functional.attributes & ATTR_CAN_DNLOAD:
            raise DfuError("the device's DFU descriptor says it cannot download (bitCanDnload=0)")
        size = self.functional.transfer_size or 1024
        self.to_idle()
        block = 0
        for off in range(0, len(image), size):
            chunk = image[off:off + size]
            self.dnload(block, chunk)
            self.wait((DNLOAD_IDLE,), f"after block {block} (offset {off})", block_timeout_s, sleep)
            block += 1
            if progress:
                progress(len(chunk))
        self.dnload(block, b"")
        tolerant = bool(self.functional.attributes & ATTR_MANIFEST_TOLERANT)
        try:
            self.wait((DFU_IDLE, MANIFEST_WAIT_RESET), "during manifestation", block_timeout_s, sleep)
        except DfuStatusError:
            raise  # it answered: manifestation failed, whatever its attributes
        except DfuError:
            if tolerant:
                raise
            # A device that is not manifestation tolerant may reset and vanish here.
        return block

    def read_back(self, length: int) -> bytes:
        """UPLOAD up to `length` bytes from the start (ends early on a short block)."""
        size = self.functional.transfer_size or 1024
        self.to_idle()
        out = bytearray()
        block = 0
        while len(out) < length:
            r = self.upload(block, size)
            out += r
            block += 1
            if len(r) < size:
                break
        if len(out) >= length:
            self.abort()
        return bytes(out[:length])


def detach(vid: int, pid: int, d: DfuDevice, backend: Any = None, dfu_pid: Optional[int] = None,
           wait_s: float = 5.0, sleep: Callable[[float], None] = time.sleep) -> DfuDevice:
    """From the application's runtime interface into the DFU bootloader: DETACH, a USB reset
    unless the device detaches itself (bitWillDetach), then wait for it to enumerate again in
    DFU mode (as dfu_pid when the bootloader has its own product id)."""
    d.detach(min(d.functional.detach_timeout_ms or 1000, 0xFFFF))
    if not d.functional.attributes & ATTR_WILL_DETACH:
        try:
            d.dev.reset()
        except Exception:
            pass  # the device may already be gone: that is the point
    end = time.monotonic() + wait_s
    last: BaseException = NoDeviceError("not found")
    while time.monotonic() < end:
        try:
            nd = DfuDevice.open(find_device(vid, dfu_pid if dfu_pid is not None else pid, backend))
            if not nd.runtime:
                return nd
        except (NoDeviceError, DfuError) as e:
            last = e
        sleep(0.1)
    raise NoDeviceError(f"the device did not come back in DFU mode within {wait_s:g} s after "
                        f"DETACH ({last})")


def flash(vid: int, pid: int, image: bytes, *, backend: Any = None, verify: bool = True,
          progress: Optional[Callable[[int], None]] = None, dfu_pid: Optional[int] = None,
          sleep: Callable[[float], None] = time.sleep) -> int:
    """`fixel flash --dfu VID:PID`: download the image, read it back when the device can upload.
    A device still running its application is detached into DFU mode first. Returns the number
    of blocks sent."""
    require_pyusb()
    if not image:
        raise DfuError("the firmware image is empty")
    dev = find_device(vid, pid, backend)
    d = DfuDevice.open(dev)
    if d.runtime:
        d = detach(vid, pid, d, backend, dfu_pid, sleep=sleep)
    blocks = d.download(image, progress=progress, sleep=sleep)
    if verify and d.functional.attributes & ATTR_CAN_UPLOAD and \
            d.functional.attributes & ATTR_MANIFEST_TOLERANT:
        got = d.read_back(len(image))
        if got != image:
            first = next((i for i, (a, b) in enumerate(zip(got, image)) if a != b), len(got))
            raise DfuVerifyError(f"read back differs from the image at byte {first} "
                                 f"({len(got)} of {len(image)} bytes read)")
    return blocks

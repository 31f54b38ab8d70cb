"""A pyusb backend (usb.backend.IBackend) over fake devices, and a USB DFU 1.1 device model.

The backend is the seam below pyusb: usb.core.find(backend=FakeBackend([...])) returns real
usb.core.Device objects whose transfers land in the fake device's methods.
"""
from __future__ import annotations

import array
import errno
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Dict, Iterator, List, Optional

import usb.backend
import usb.core


class Desc:
    """A descriptor: attribute bag with the standard field names."""

    def __init__(self, **kw: Any) -> None:
        self.__dict__.update(kw)

    if TYPE_CHECKING:  # any field name: the type check does not know pyusb's descriptors
        def __getattr__(self, name: str) -> Any: ...
        def __setattr__(self, name: str, value: Any) -> None: ...


def stall() -> usb.core.USBError:
    return usb.core.USBError("Pipe error", error_code=-9, errno=errno.EPIPE)


class FakeDevice:
    """Base of fake devices: descriptors plus transfer handlers to override."""

    vid = 0x1209
    pid = 0x0001
    interfaces: List[Desc] = []
    endpoints: Dict[int, List[Desc]] = {}

    def device_descriptor(self) -> Desc:
        return Desc(bLength=18, bDescriptorType=1, bcdUSB=0x0200, bDeviceClass=0,
                    bDeviceSubClass=0, bDeviceProtocol=0, bMaxPacketSize0=64,
                    idVendor=self.vid, idProduct=self.pid, bcdDevice=0x0100, iManufacturer=0,
                    iProduct=0, iSerialNumber=0, bNumConfigurations=1, bus=1, address=5,
                    speed=2, port_number=1, port_numbers=(1,))

    def config_descriptor(self) -> Desc:
        return Desc(bLength=9, bDescriptorType=2, wTotalLength=64,
                    bNumInterfaces=len({i.bInterfaceNumber for i in self.interfaces}),
                    bConfigurationValue=1, iConfiguration=0, bmAttributes=0x80, bMaxPower=50,
                    extra_descriptors=[])

    def ctrl(self, bm: int, req: int, value: int, index: int, data: bytes, length: int) -> bytes:
        raise stall()

    def bulk_write(self, ep: int, data: bytes, timeout: int) -> int:
        raise stall()

    def bulk_read(self, ep: int, size: int, timeout: int) -> bytes:
        raise stall()


class FakeBackend(usb.backend.IBackend):  # type: ignore[misc]  # pyusb has no types
    def __init__(self, devices: List[FakeDevice]) -> None:
        self.devices = devices
        self.claimed: List[int] = []
        self.configured: Optional[int] = None

    def enumerate_devices(self) -> Iterator[FakeDevice]:
        return iter(self.devices)

    def get_device_descriptor(self, dev: FakeDevice) -> Desc:
        return dev.device_descriptor()

    def get_configuration_descriptor(self, dev: FakeDevice, config: int) -> Desc:
        if config != 0:
            raise IndexError("config")
        return dev.config_descriptor()

    def get_interface_descriptor(self, dev: FakeDevice, intf: int, alt: int, config: int) -> Desc:
        for d in dev.interfaces:
            if d.bInterfaceNumber == intf and d.bAlternateSetting == alt:
                return d
        raise IndexError("interface")

    def get_endpoint_descriptor(self, dev: FakeDevice, ep: int, intf: int, alt: int, config: int) -> Desc:
        eps = dev.endpoints.get(intf, [])
        if ep >= len(eps):
            raise IndexError("endpoint")
        return eps[ep]

    def open_device(self, dev: FakeDevice) -> FakeDevice:
        return dev

    def close_device(self, dev_handle: FakeDevice) -> None:
        close = getattr(dev_handle, "close", None)
        if close is not None:
            close()

    def set_configuration(self, dev_handle: FakeDevice, config_value: int) -> None:
        self.configured = config_value

    def get_configuration(self, dev_handle: FakeDevice) -> int:
        return 1

    def set_interface_altsetting(self, dev_handle: FakeDevice, intf: int, altsetting: int) -> None:
        pass

    def claim_interface(self, dev_handle: FakeDevice, intf: int) -> None:
        self.claimed.append(intf)

    def release_interface(self, dev_handle: FakeDevice, intf: int) -> None:
        pass

    def is_kernel_driver_active(self, dev_handle: FakeDevice, intf: int) -> bool:
        return False

    def ctrl_transfer(self, dev_handle: FakeDevice, bmRequestType: int, bRequest: int, wValue: int,
                      wIndex: int, data: array.array[int], timeout: int) -> int:
        if bmRequestType & 0x80:
            r = dev_handle.ctrl(bmRequestType, bRequest, wValue, wIndex, b"", len(data))
            r = bytes(r)[:len(data)]
            for i, b in enumerate(r):
                data[i] = b
            return len(r)
        dev_handle.ctrl(bmRequestType, bRequest, wValue, wIndex, bytes(data), len(data))
        return len(data)

    def bulk_write(self, dev_handle: FakeDevice, ep: int, intf: int, data: array.array[int],
                   timeout: int) -> int:
        return dev_handle.bulk_write(ep, bytes(data), timeout)

    def bulk_read(self, dev_handle: FakeDevice, ep: int, intf: int, buff: array.array[int],
                  timeout: int) -> int:
        r = dev_handle.bulk_read(ep, len(buff), timeout)
        for i, b in enumerate(r):
            buff[i] = b
        return len(r)

    def clear_halt(self, dev_handle: FakeDevice, ep: int) -> None:
        pass

    def reset_device(self, dev_handle: FakeDevice) -> None:
        reset = getattr(dev_handle, "usb_reset", None)
        if reset is not None:
            reset()


# ------------------------------------------------------------------------------------------
# USB DFU 1.1 device model

APP_IDLE, APP_DETACH, DFU_IDLE, DNLOAD_SYNC, DNBUSY, DNLOAD_IDLE = 0, 1, 2, 3, 4, 5
MANIFEST_SYNC, MANIFEST, MANIFEST_WAIT_RESET, UPLOAD_IDLE, DFU_ERROR = 6, 7, 8, 9, 10
OK, ERR_WRITE, ERR_VERIFY, ERR_NOTDONE, ERR_STALLEDPKT = 0, 3, 7, 9, 15


@dataclass
class DfuModel(FakeDevice):
    """A DFU-mode device: flash in `memory`, a state machine as DFU 1.1 section 6.1.2 describes.

    Every block goes DNLOAD-SYNC -> (GETSTATUS) DNBUSY for poll_ms -> DNLOAD-SYNC -> (GETSTATUS)
    DNLOAD-IDLE. A request while DNBUSY before poll_ms has passed stalls and lands in dfuERROR,
    as on real devices, so a host that does not sleep bwPollTimeout fails.
    """

    transfer_size: int = 64
    poll_ms: int = 5
    attributes: int = 0x07  # can download, can upload, manifestation tolerant
    fail_block: Optional[int] = None  # block whose programming fails with fail_status
    fail_status: int = ERR_WRITE
    corrupt_upload: bool = False
    manifest_fail_status: Optional[int] = None  # manifestation ends in dfuERROR with it
    state: int = DFU_IDLE
    status: int = OK
    memory: bytearray = field(default_factory=bytearray)
    next_block: int = 0
    pending: Optional[bytes] = None
    busy_until: float = 0.0
    manifested: int = 0
    log: List[str] = field(default_factory=list)
    early_polls: int = 0
    runtime: bool = False  # starts in the application, with a DFU runtime interface

    vid = 0x0483
    pid = 0xDF11

    def __post_init__(self) -> None:
        func = bytes([9, 0x21, self.attributes, 0xE8, 0x03, self.transfer_size & 0xFF,
                      self.transfer_size >> 8, 0x10, 0x01])
        self.interfaces = [Desc(bLength=9, bDescriptorType=4, bInterfaceNumber=0,
                                bAlternateSetting=0, bNumEndpoints=0, bInterfaceClass=0xFE,
                                bInterfaceSubClass=1, bInterfaceProtocol=1 if self.runtime else 2,
                                iInterface=0, extra_descriptors=list(func))]
        self.endpoints = {}
        if self.runtime:
            self.state = APP_IDLE

    def usb_reset(self) -> None:
        """A bus reset: after DETACH the device enumerates again as its DFU bootloader."""
        self.log.append("RESET")
        if self.state == APP_DETACH:
            self.state = DFU_IDLE
            self.interfaces[0].bInterfaceProtocol = 2

    def _error(self, status: int) -> usb.core.USBError:
        self.state, self.status = DFU_ERROR, status
        return stall()

    def ctrl(self, bm: int, req: int, value: int, index: int, data: bytes, length: int) -> bytes:
        names = ["DETACH", "DNLOAD", "UPLOAD", "GETSTATUS", "CLRSTATUS", "GETSTATE", "ABORT"]
        self.log.append(names[req] if req < len(names) else str(req))
        if self.state == DNBUSY:
            if time.monotonic() < self.busy_until:
                self.early_polls += 1
                raise self._error(ERR_STALLEDPKT)
            self.state = DNLOAD_SYNC
            self._program()
        if req == 0:  # DETACH
            if self.state != APP_IDLE:
                raise self._error(ERR_STALLEDPKT)
            self.state = APP_DETACH
            return b""
        if self.state in (APP_IDLE, APP_DETACH) and req not in (3, 5):
            raise stall()  # the runtime interface knows only DETACH, GETSTATUS, GETSTATE
        if req == 3:  # GETSTATUS
            return self._get_status()
        if req == 5:  # GETSTATE
            return bytes([self.state])
        if req == 4:  # CLRSTATUS
            if self.state != DFU_ERROR:
                raise self._error(ERR_STALLEDPKT)
            self.state, self.status = DFU_IDLE, OK
            return b""
        if req == 6:  # ABORT
            if self.state in (DFU_IDLE, DNLOAD_SYNC, DNLOAD_IDLE, MANIFEST_SYNC, UPLOAD_IDLE):
                self.state, self.next_block, self.pending = DFU_IDLE, 0, None
                return b""
            raise self._error(ERR_STALLEDPKT)
        if req == 1:  # DNLOAD
            if self.state not in (DFU_IDLE, DNLOAD_IDLE):
                raise self._error(ERR_STALLEDPKT)
            if len(data) == 0:
                if self.state == DFU_IDLE:
                    raise self._error(ERR_NOTDONE)
                self.state = MANIFEST_SYNC
                return b""
            if len(data) > self.transfer_size:
                raise self._error(ERR_STALLEDPKT)
            if self.state == DFU_IDLE:
                self.memory = bytearray()
                self.next_block = 0
            if value != self.next_block:
                raise self._error(ERR_STALLEDPKT)
            self.pending = data
            self.state = DNLOAD_SYNC
            return b""
        if req == 2:  # UPLOAD
            if self.state not in (DFU_IDLE, UPLOAD_IDLE):
                raise self._error(ERR_STALLEDPKT)
            off = value * length
            chunk = bytes(self.memory[off:off + length])
            if self.corrupt_upload and chunk:
                chunk = bytes([chunk[0] ^ 1]) + chunk[1:]
            self.state = UPLOAD_IDLE if len(chunk) == length else DFU_IDLE
            return chunk
        raise self._error(ERR_STALLEDPKT)

    def _get_status(self) -> bytes:
        poll = 0
        if self.state == DNLOAD_SYNC:
            if self.pending is not None:
                self.state = DNBUSY
                self.busy_until = time.monotonic() + self.poll_ms / 1000.0
                poll = self.poll_ms
            else:
                self.state = DNLOAD_IDLE
        elif self.state == MANIFEST_SYNC:
            if self.manifested == 0 or self._manifest_pending:
                self.state = MANIFEST
                poll = self.poll_ms
        elif self.state == MANIFEST:
            self.manifested += 1
            self.state = DFU_IDLE if self.attributes & 0x04 else MANIFEST_WAIT_RESET
            if self.manifest_fail_status is not None:
                self.state, self.status = DFU_ERROR, self.manifest_fail_status
        r = bytes([self.status, poll & 0xFF, (poll >> 8) & 0xFF, poll >> 16, self.state, 0])
        return r

    _manifest_pending = True

    def _program(self) -> None:
        assert self.pending is not None
        if self.fail_block is not None and self.next_block == self.fail_block:
            self.pending = None
            self.state, self.status = DFU_ERROR, self.fail_status
            return
        self.memory += self.pending
        self.pending = None
        self.next_block += 1


def dfu_backend(model: DfuModel) -> FakeBackend:
    return FakeBackend([model])


def as_array(data: bytes) -> array.array[int]:
    return array.array("B", data)

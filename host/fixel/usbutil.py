"""pyusb helpers shared by the DFU path and the bulk transport: backend choice and clear errors."""
from __future__ import annotations

import errno
from typing import Any, Optional, Tuple

from fixel.errors import NoDeviceError, UsageError

try:
    import usb.core
    import usb.util

    HAVE_PYUSB = True
    _IMPORT_ERROR = ""
except ImportError as e:  # pragma: no cover - depends on the environment
    HAVE_PYUSB = False
    _IMPORT_ERROR = str(e)


def require_pyusb() -> None:
    if not HAVE_PYUSB:
        raise NoDeviceError(f"USB needs pyusb, which is not installed ({_IMPORT_ERROR}); "
                            f"pip install 'fixel[usb]'")


def parse_vid_pid(text: str) -> Tuple[int, int]:
    """'1209:f1e1' (hex, as lsusb prints it) -> (0x1209, 0xf1e1)."""
    parts = text.strip().split(":")
    if len(parts) != 2:
        raise UsageError(f"expected VID:PID in hex, like 1209:f1e1, got {text!r}")
    try:
        vid, pid = (int(p, 16) for p in parts)
    except ValueError:
        raise UsageError(f"expected VID:PID in hex, like 1209:f1e1, got {text!r}") from None
    if not (0 <= vid <= 0xFFFF and 0 <= pid <= 0xFFFF):
        raise UsageError(f"VID and PID are 16-bit numbers: {text!r}")
    return vid, pid


def default_backend() -> Optional[Any]:
    """The system libusb through pyusb, else the one libusb-package ships, else None."""
    require_pyusb()
    import usb.backend.libusb1

    be = usb.backend.libusb1.get_backend()
    if be is not None:
        return be
    try:
        import libusb_package

        return libusb_package.get_libusb1_backend()
    except ImportError:
        return None


def find_device(vid: int, pid: int, backend: Optional[Any] = None) -> Any:
    """The first USB device with this VID:PID, or NoDeviceError that says why not."""
    require_pyusb()
    be = backend if backend is not None else default_backend()
    if be is None:
        raise NoDeviceError("no libusb backend found: install libusb-1.0 or "
                            "pip install libusb-package")
    try:
        dev = usb.core.find(idVendor=vid, idProduct=pid, backend=be)
    except usb.core.NoBackendError:
        raise NoDeviceError("no libusb backend found: install libusb-1.0 or "
                            "pip install libusb-package") from None
    if dev is None:
        raise NoDeviceError(f"no USB device {vid:04x}:{pid:04x} found")
    return dev


def explain(e: BaseException) -> str:
    """A USBError in words users can act on (permissions, busy interface, unplug)."""
    code = getattr(e, "errno", None)
    if code == errno.EACCES:
        return (f"{e}: permission denied; add a udev rule for the device "
                f"(see host/README.md) or run with access to /dev/bus/usb")
    if code == errno.EBUSY:
        return f"{e}: resource busy; another program or a kernel driver holds the interface"
    if code in (errno.ENODEV, errno.ENOENT):
        # libusb's own text for LIBUSB_ERROR_NO_DEVICE already guesses the cause; say it once
        said = str(e).replace(" (it may have been disconnected)", "")
        return f"{said}: the device went away (unplugged or reset)"
    if code == errno.ETIMEDOUT:
        return f"{e}: timed out"
    return str(e)


def explain_unsupported(e: NotImplementedError) -> str:
    """What pyusb's NotImplementedError (LIBUSB_ERROR_NOT_SUPPORTED) means when libusb opens a
    device: on Windows, a device without a libusb-capable driver."""
    return (f"libusb cannot open it on this system ({e}); on Windows, give the device the "
            f"WinUSB driver (for example with Zadig)")

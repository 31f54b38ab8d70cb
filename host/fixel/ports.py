"""Finding the board: serial ports with their USB ids, and the choice of a device URL.

Order of choice: an explicit --port, then the FIXEL_PORT environment variable, then the one
serial port whose USB VID:PID is a known Fixel board (or, failing that, the one port of a
common USB-serial bridge). Anything else is an error that lists what was found.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence, Tuple
from urllib.parse import quote

from fixel.errors import NoDeviceError, UsageError

#: USB ids of Fixel firmware's own CDC/HID/bulk interfaces (pid.codes test id until a PID is
#: allocated), and extra ones from FIXEL_USB_IDS="vvvv:pppp,vvvv:pppp".
FIXEL_IDS: Dict[Tuple[int, int], str] = {(0x1209, 0x0001): "Fixel"}
#: USB-serial bridges and MCU CDC ports that development boards carry.
BRIDGE_IDS: Dict[Tuple[int, int], str] = {
    (0x10C4, 0xEA60): "CP210x", (0x1A86, 0x7523): "CH340", (0x1A86, 0x55D4): "CH9102",
    (0x0403, 0x6001): "FT232R", (0x0403, 0x6015): "FT231X", (0x0483, 0x5740): "STM32 CDC",
    (0x2E8A, 0x000A): "RP2040 CDC", (0x239A, 0x8029): "Adafruit nRF52840",
    (0x0D28, 0x0204): "DAPLink",
}

ENV_PORT = "FIXEL_PORT"
ENV_IDS = "FIXEL_USB_IDS"


@dataclass(frozen=True)
class PortInfo:
    device: str
    vid: Optional[int]
    pid: Optional[int]
    description: str = ""
    serial_number: Optional[str] = None
    location: Optional[str] = None

    @property
    def vid_pid(self) -> str:
        return f"{self.vid:04x}:{self.pid:04x}" if self.vid is not None and self.pid is not None else "-"

    def kind(self, fixel_ids: Dict[Tuple[int, int], str]) -> str:
        if self.vid is None or self.pid is None:  # not a USB port: no id to look up
            return ""
        key = (self.vid, self.pid)
        if key in fixel_ids:
            return fixel_ids[key]
        return BRIDGE_IDS.get(key, "")


def fixel_ids(env: Optional[Mapping[str, str]] = None) -> Dict[Tuple[int, int], str]:
    from fixel.usbutil import parse_vid_pid

    ids = dict(FIXEL_IDS)
    extra = (env if env is not None else os.environ).get(ENV_IDS, "")
    for item in filter(None, (s.strip() for s in extra.split(","))):
        try:
            ids[parse_vid_pid(item)] = "Fixel (FIXEL_USB_IDS)"
        except UsageError as e:
            raise UsageError(f"{ENV_IDS}: {e}") from None
    return ids


def list_ports() -> List[PortInfo]:
    """Serial ports the OS lists (ptys never appear here)."""
    from serial.tools import list_ports

    out = []
    for p in list_ports.comports():
        out.append(PortInfo(p.device, p.vid, p.pid, p.description or "", p.serial_number,
                            p.location))
    return sorted(out, key=lambda p: p.device)


def choose(port: Optional[str] = None, env: Optional[Mapping[str, str]] = None,
           ports: Optional[Sequence[PortInfo]] = None) -> str:
    """The URL to connect to: --port, else $FIXEL_PORT, else auto-detection by VID:PID."""
    if port:
        return port
    e = env if env is not None else os.environ
    if e.get(ENV_PORT):
        return e[ENV_PORT]
    found = list(ports) if ports is not None else list_ports()
    ids = fixel_ids(e)
    fixel = [p for p in found if (p.vid, p.pid) in ids]
    if len(fixel) == 1:
        return fixel[0].device
    if len(fixel) > 1:
        names = ", ".join(f"{p.device} ({p.vid_pid})" for p in fixel)
        raise UsageError(f"several Fixel boards found: {names}; choose one with --port or "
                         f"{ENV_PORT}")
    bridges = [p for p in found if (p.vid, p.pid) in BRIDGE_IDS]
    if len(bridges) == 1:
        return bridges[0].device
    listing = "; ".join(f"{p.device} {p.vid_pid} {p.description}".strip() for p in found) or "none"
    if len(bridges) > 1:
        raise UsageError(f"no Fixel board id found and several serial bridges ({listing}); "
                         f"choose one with --port or {ENV_PORT}")
    raise NoDeviceError(f"no Fixel device found (serial ports: {listing}); connect a board, "
                        f"or give --port (a tty, socket://HOST:PORT, sim://) or {ENV_PORT}")


def list_hid(ids: Optional[Dict[Tuple[int, int], str]] = None) -> List[Tuple[str, str]]:
    """Fixel boards on USB HID as (URL, description); empty when hidapi is missing."""
    try:
        import hid
    except ImportError:
        return []
    out = []
    for (vid, pid), name in (ids if ids is not None else fixel_ids()).items():
        try:
            devs = hid.enumerate(vid, pid)
        except Exception:
            continue
        for d in devs:
            serial = d.get("serial_number") or ""
            # quoted: parse_qs reads '+' as a space and '&', '%', '#' as syntax
            url = f"hid://{vid:04x}:{pid:04x}" + (f"?serial={quote(serial, safe='')}"
                                                   if serial else "")
            out.append((url, f"{name} {d.get('product_string') or ''}".strip()))
    return out

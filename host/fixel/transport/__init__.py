"""Byte-stream transports behind one interface, chosen by URL scheme.

    t = open_transport("sim://?width=160&height=120")    # starts build/o2/fixel-sim serve
    t = open_transport("/dev/ttyACM0")                   # serial (pyserial serial_for_url)
    t = open_transport("socket://127.0.0.1:5555")        # raw TCP, also through pyserial

A transport moves bytes and nothing else: framing and reliability are fixel.protocol and
fixel.link. Transports whose library is missing say so (IS_AVAILABLE False, a clear
NoDeviceError on open) without disabling the others.
"""
from __future__ import annotations

import abc
from typing import Callable, Dict, Optional

from ..errors import NoDeviceError


class Transport(abc.ABC):
    """A bidirectional byte stream."""

    IS_AVAILABLE: bool = True
    #: Why the transport cannot be used when IS_AVAILABLE is False.
    UNAVAILABLE_REASON: str = ""

    @abc.abstractmethod
    def read(self, n: int, timeout: float) -> bytes:
        """Up to n bytes; waits at most timeout seconds for the first; b"" on timeout.
        Raises LinkIOError when the other end is gone."""

    @abc.abstractmethod
    def write(self, data: bytes) -> None:
        """Sends all of data (may block while the link drains). Raises LinkIOError."""

    @abc.abstractmethod
    def close(self) -> None:
        """Releases the port; safe to call twice."""

    def __enter__(self) -> "Transport":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


Opener = Callable[[str], Transport]
_REGISTRY: Dict[str, Opener] = {}


def register(scheme: str, opener: Opener) -> None:
    """Makes open_transport() hand URLs of this scheme ("sim", "hid") to opener; scheme ""
    takes a device path (no "://") and the URLs of schemes nobody registered."""
    _REGISTRY[scheme] = opener


def schemes() -> Dict[str, Opener]:
    return dict(_REGISTRY)


def open_transport(url: str) -> Transport:
    """Opens url: "<scheme>://..." picks a registered transport; anything else (a device
    path, socket://, rfc2217://, loop://) goes to the serial transport."""
    scheme = url.split("://", 1)[0] if "://" in url else ""
    opener: Optional[Opener] = _REGISTRY.get(scheme)
    if opener is None:
        opener = _REGISTRY.get("")
    if opener is None:  # pragma: no cover - serial registers itself below
        raise NoDeviceError(f"no transport for {url!r}")
    return opener(url)


def _register_builtin() -> None:
    from . import serial as _serial  # noqa: F401  (registers "", "socket", "loop", ...)
    from . import sim as _sim  # noqa: F401  (registers "sim")
    from . import hid as _hid  # noqa: F401  (registers "hid"; import-guarded inside)
    from . import usb as _usb  # noqa: F401  (registers "usb"; import-guarded inside)


_register_builtin()

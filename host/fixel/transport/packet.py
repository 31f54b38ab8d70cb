"""What the packet transports (hid, usb) share: a device handle that is None once closed, and
the bytes of the last packet read that have not been handed out yet."""
from __future__ import annotations

import abc
from typing import Any, Optional

from ..errors import LinkIOError
from . import Transport


class PacketTransport(Transport):
    """A transport that reads whole packets from a device into a buffer (self._buf) and hands
    them out n bytes at a time. Subclasses set url, _dev and _buf and provide _fill and
    _release."""

    url: str
    _dev: Optional[Any]
    _buf: bytearray

    def _device(self) -> Any:
        """The open device; LinkIOError once closed."""
        if self._dev is None:
            raise LinkIOError(f"{self.url}: closed")
        return self._dev

    @abc.abstractmethod
    def _fill(self, dev: Any, n: int, timeout: float) -> None:
        """Reads one packet, waiting at most timeout seconds, into self._buf (nothing on a
        timeout). Raises LinkIOError."""

    @abc.abstractmethod
    def _release(self, dev: Any) -> None:
        """Releases the device handle."""

    def read(self, n: int, timeout: float) -> bytes:
        dev = self._device()
        if not self._buf:
            self._fill(dev, n, timeout)
        out = bytes(self._buf[:n])
        del self._buf[:n]
        return out

    def close(self) -> None:
        if self._dev is not None:
            try:
                self._release(self._dev)
            finally:
                self._dev = None

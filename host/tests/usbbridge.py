"""Fake USB devices whose far side is a TCP socket: a hidapi device and a pyusb bulk device.

They stand where a board's USB stack would be, so the host transports can be driven against
any TCP peer: an echo server, or the simulator (`fixel-sim serve --tcp`) speaking the protocol.
"""
from __future__ import annotations

import select
import socket
import threading
from typing import List, Optional, Tuple

import usb.core

from fakeusb import Desc, FakeDevice

REPORT = 64


class _Sock:
    def __init__(self, addr: Tuple[str, int]) -> None:
        self.s = socket.create_connection(addr, timeout=5)
        self.s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)

    def recv(self, n: int, timeout_s: float) -> bytes:
        r, _, _ = select.select([self.s], [], [], timeout_s)
        if not r:
            return b""
        data = self.s.recv(n)
        if not data:
            raise OSError("peer closed the connection")
        return data

    def close(self) -> None:
        self.s.close()


class FakeHid:
    """hidapi's `hid.device` API, checking what a real device would insist on."""

    def __init__(self, addr: Tuple[str, int], vid: int = 0x1209, pid: int = 0x0001) -> None:
        self.addr, self.vid, self.pid = addr, vid, pid
        self.sock: Optional[_Sock] = None
        self.writes = 0
        self.reads: List[int] = []  # timeouts asked for

    def open(self, vid: int, pid: int, serial: Optional[str] = None) -> None:
        if (vid, pid) != (self.vid, self.pid):
            raise OSError("open failed")
        self.sock = _Sock(self.addr)

    def open_path(self, path: bytes) -> None:
        self.sock = _Sock(self.addr)

    def write(self, data: bytes) -> int:
        assert self.sock is not None
        data = bytes(data)
        assert len(data) == REPORT + 1, f"a report write is 65 bytes, got {len(data)}"
        assert data[0] == 0, "report id 0"
        n = data[1]
        assert 1 <= n <= REPORT - 1 and not any(data[2 + n:]), "length byte and zero padding"
        self.sock.s.sendall(data[2:2 + n])
        self.writes += 1
        return len(data)

    def read(self, max_length: int, timeout_ms: int = 0) -> List[int]:
        assert self.sock is not None
        assert timeout_ms > 0, "a read without a timeout blocks forever"
        assert max_length == REPORT
        self.reads.append(timeout_ms)
        data = self.sock.recv(REPORT - 1, timeout_ms / 1000.0)
        if not data:
            return []
        return list(bytes([len(data)]) + data + bytes(REPORT - 1 - len(data)))

    def close(self) -> None:
        if self.sock:
            self.sock.close()
            self.sock = None


class BulkBridge(FakeDevice):
    """A vendor-class device with bulk endpoints 0x01 OUT and 0x81 IN (64-byte packets)."""

    vid, pid = 0x1209, 0x0001

    def __init__(self, addr: Tuple[str, int], packet: int = 64) -> None:
        self.addr = addr
        self.packet = packet
        self.sock: Optional[_Sock] = None
        self.interfaces = [Desc(bLength=9, bDescriptorType=4, bInterfaceNumber=0,
                                bAlternateSetting=0, bNumEndpoints=2, bInterfaceClass=0xFF,
                                bInterfaceSubClass=0, bInterfaceProtocol=0, iInterface=0,
                                extra_descriptors=[])]

        def ep(a: int) -> Desc:
            return Desc(bLength=7, bDescriptorType=5, bEndpointAddress=a, bmAttributes=2,
                        wMaxPacketSize=packet, bInterval=0, bRefresh=0, bSynchAddress=0,
                        extra_descriptors=[])

        self.endpoints = {0: [ep(0x01), ep(0x81)]}
        self.read_sizes: List[int] = []

    def _s(self) -> _Sock:
        if self.sock is None:
            self.sock = _Sock(self.addr)
        return self.sock

    def bulk_write(self, ep: int, data: bytes, timeout: int) -> int:
        assert ep == 0x01
        self._s().s.sendall(data)
        return len(data)

    def bulk_read(self, ep: int, size: int, timeout: int) -> bytes:
        assert ep == 0x81
        assert size % self.packet == 0, "reads are whole packets"
        assert timeout > 0
        self.read_sizes.append(size)
        data = self._s().recv(size, timeout / 1000.0)
        if not data:
            raise usb.core.USBTimeoutError("Operation timed out", error_code=-7, errno=110)
        return data

    def close(self) -> None:
        if self.sock:
            self.sock.close()
            self.sock = None


class EchoServer:
    """A TCP peer that sends back whatever it receives (a loopback board)."""

    def __init__(self) -> None:
        self.srv = socket.socket()
        self.srv.bind(("127.0.0.1", 0))
        self.srv.listen(4)
        self.addr = self.srv.getsockname()
        self._stop = False
        self.t = threading.Thread(target=self._run, daemon=True)
        self.t.start()

    def _run(self) -> None:
        while not self._stop:
            try:
                c, _ = self.srv.accept()
            except OSError:
                return
            threading.Thread(target=self._echo, args=(c,), daemon=True).start()

    @staticmethod
    def _echo(c: socket.socket) -> None:
        with c:
            while True:
                try:
                    d = c.recv(4096)
                except OSError:
                    return
                if not d:
                    return
                c.sendall(d)

    def close(self) -> None:
        self._stop = True
        self.srv.close()

"""socket:// through the serial transport: what a host is told when the other end goes away."""
from __future__ import annotations

import socket
import threading
from pathlib import Path
from typing import Iterator

import pytest

from fixel.api import Device
from fixel.cli import main
from fixel.errors import LinkIOError
from fixel.transport.serial import SerialTransport
from simserver import SimServer

HINT = "a fixel-sim serves one host at a time: is another host connected?"


@pytest.fixture
def sim() -> Iterator[SimServer]:
    with SimServer(["--width", "128", "--height", "64"]) as s:
        yield s


def test_second_host_is_told_another_host_is_connected(tmp_path: Path, sim: SimServer,
                                                       capsys: pytest.CaptureFixture) -> None:
    """fixel-sim serve --tcp closes a second host's connection while it serves another, and
    `fixel capture` said "socket://...: read failed: read failed: [Errno 104] Connection reset
    by peer": the words twice, and nothing of why."""
    with Device.connect(sim.url):
        capsys.readouterr()
        assert main(["capture", "-o", str(tmp_path / "c.png"), "--port", sim.url]) == 4
        err = capsys.readouterr().err
    assert err.count("failed") == 1, err
    assert f"{sim.url}: " in err and "the other end closed the connection before answering" in err
    assert HINT in err


class _Peer:
    """A TCP server that takes one connection, reads what comes, sends `answer` and, once
    `go` is set, closes: with `reset`, with an RST; else with a FIN (all it got was read)."""

    def __init__(self, answer: bytes, reset: bool) -> None:
        self.server = socket.create_server(("127.0.0.1", 0))
        self.url = "socket://127.0.0.1:%d" % self.server.getsockname()[1]
        self.answer, self.reset = answer, reset
        self.go = threading.Event()
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self) -> None:
        conn, _ = self.server.accept()
        with conn:
            conn.recv(64)
            if self.answer:
                conn.sendall(self.answer)
            self.go.wait(5)
            if self.reset:
                conn.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\0\0\0\0\0\0\0")

    def close(self) -> None:
        self.go.set()
        self.thread.join(5)
        self.server.close()


def _read_until_closed(t: SerialTransport) -> LinkIOError:
    t.write(b"hello")
    with pytest.raises(LinkIOError) as ei:
        for _ in range(50):
            t.read(64, 0.1)
    return ei.value


@pytest.mark.parametrize("reset", [False, True], ids=["closed", "reset"])
def test_a_peer_that_closes_before_answering_is_named(reset: bool) -> None:
    peer = _Peer(b"", reset)
    peer.go.set()
    t = SerialTransport(peer.url)
    try:
        e = _read_until_closed(t)
    finally:
        t.close()
        peer.close()
    text = str(e)
    assert text.startswith(f"{peer.url}: read failed: the other end closed the connection "
                           f"before answering"), text
    assert HINT in text and text.count("failed") == 1 and e.exit_code == 4
    assert ("Connection reset by peer" in text) == reset
    assert "socket disconnected" not in text


@pytest.mark.parametrize("reset", [False, True], ids=["closed", "reset"])
def test_a_peer_that_answered_and_closed_is_not_taken_for_a_busy_simulator(reset: bool) -> None:
    peer = _Peer(b"\x00hi", reset)
    t = SerialTransport(peer.url)
    try:
        t.write(b"hello")
        assert t.read(64, 2.0) == b"\x00hi"
        peer.go.set()
        with pytest.raises(LinkIOError) as ei:
            for _ in range(50):
                t.read(64, 0.1)
    finally:
        t.close()
        peer.close()
    text = str(ei.value)
    assert text.startswith(f"{peer.url}: read failed: the other end closed the connection"), text
    assert HINT not in text and "before answering" not in text and text.count("failed") == 1

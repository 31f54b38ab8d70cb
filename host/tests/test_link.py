"""fixel.link: HELLO retried until answered, timeouts with a clear message, adaptive timeouts,
errors surfaced with their code."""
from __future__ import annotations

import time

import pytest

from conftest import require
from fixel import protocol as P
from fixel.errors import LinkTimeout
from fixel.link import DeviceError, Link
from fixel.transport import Transport
from fixel.transport.serial import SerialTransport
from fixel.transport.sim import SimProcess, sim_binary


class DropFirstWrites(Transport):
    """Loses the first n writes, like a port that was opened late or a board still booting."""

    def __init__(self, inner: Transport, n: int) -> None:
        self.inner, self.n, self.lost = inner, n, 0

    def read(self, n: int, timeout: float) -> bytes:
        return self.inner.read(n, timeout)

    def write(self, data: bytes) -> None:
        if self.lost < self.n:
            self.lost += 1
            return
        self.inner.write(data)

    def close(self) -> None:
        self.inner.close()


@pytest.fixture
def sim() -> SimProcess:
    require(sim_binary().exists(), f"simulator not built: {sim_binary()}")
    s = SimProcess({"width": "32", "height": "16"})
    yield s
    s.stop()


def test_hello_is_repeated_until_answered(sim: SimProcess) -> None:
    # bytes written before the host opens the port are lost (pyserial flushes on open)
    early = SerialTransport(sim.path, exclusive=False)
    early.write(b"\x00" + P.Frame(P.NOP, b"", 1, 0).encode()[:5])  # half a frame, then gone
    early.close()
    t = DropFirstWrites(SerialTransport(sim.path, exclusive=False), 3)
    link = Link(t, hello_interval=0.05)
    info = link.connect()
    assert link.stats.hellos == 4 and t.lost == 3
    assert (info.width, info.height) == (32, 16)
    assert link.session == info.session != 0
    assert link.window == info.rx_window > 0
    link.send(P.NOP)
    link.flush(timeout=5)
    t.close()


def test_no_device_gives_a_clear_timeout() -> None:
    # loop:// echoes our own frames back: nothing ever answers HELLO
    link = Link(SerialTransport("loop://"), connect_timeout=0.4, hello_interval=0.1)
    t0 = time.monotonic()
    with pytest.raises(LinkTimeout, match="no HELLO answer"):
        link.connect()
    assert time.monotonic() - t0 < 5


def test_round_trip_measured_and_errors_carry_codes(sim: SimProcess) -> None:
    t = SerialTransport(sim.path, exclusive=False)
    link = Link(t)
    link.connect()
    for _ in range(50):
        link.send(P.NOP)
    link.flush(timeout=5)
    assert link._srtt is not None and link._srtt < 1.0  # noqa: SLF001 - the estimator itself
    reply = link.send(P.MESH_STATUS, P.MeshId(0).pack(), reply=True, timeout=5)
    assert reply is not None and P.MeshStatus.unpack(reply.payload).state == P.MESH_NONE
    link.send(P.MESH_COMMIT, P.MeshId(0).pack())
    with pytest.raises(DeviceError) as err:
        link.flush(timeout=5)
    assert err.value.code == P.E_STATE and err.value.req_type == P.MESH_COMMIT
    assert "no upload open" in str(err.value)
    # the link goes on after an error
    link.send(P.NOP)
    link.flush(timeout=5)
    t.close()


def test_payload_limit_is_checked_before_sending(sim: SimProcess) -> None:
    t = SerialTransport(sim.path, exclusive=False)
    link = Link(t, max_payload=256)
    link.connect()
    assert link.max_payload == 256
    with pytest.raises(Exception, match="payload of 300 bytes"):
        link.send(P.MESH_WRITE, bytes(300))
    t.close()

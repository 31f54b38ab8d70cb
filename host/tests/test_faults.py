"""Fault tests: the link through fixel.transport.fault (garbage, truncation, bit flips,
drops, duplicates, reordering, lost ACKs, disconnects) and through the simulator's own
switches (bit flips on the wire, dropped device frames, a slow device, a reset mid-upload).
Each ends with the device state checked: the frame the device draws equals a fault-free
reference, meshes are committed with the right CRC, and STATS shows DRAW_FRAME applied exactly
as often as it was asked for (nothing applied twice, nothing lost)."""
from __future__ import annotations

import struct
import threading
import time
from pathlib import Path
from typing import Dict, Iterator, List, Optional

import numpy as np
import pytest

from conftest import require
from fixel import protocol as P
from fixel.api import Device
from fixel.errors import LinkIOError
from fixel.link import DeviceError, RequestsLost
from fixel.transport.fault import Faults, FaultTransport
from fixel.transport.serial import SerialTransport
from fixel.transport.sim import SimProcess, sim_binary
from test_e2e import build_scene, cube_blob


def grid_blob(n: int = 40) -> bytes:
    pos = [[P.q16(x / n - 0.5), P.q16(y / n - 0.5), P.q16(((x * 7 + y * 3) % 11) / 50)]
           for y in range(n) for x in range(n)]
    idx = []
    for y in range(n - 1):
        for x in range(n - 1):
            a = y * n + x
            idx += [(a, a + 1, a + n + 1), (a, a + n + 1, a + n)]
    return P.mesh_blob(pos, idx, [(i * 2654435761) & 0xFFFFFF for i in range(n * n)])


class Sim:
    def __init__(self, **opts: str) -> None:
        require(sim_binary().exists(), f"simulator not built: {sim_binary()}")
        base = {"width": "160", "height": "120"}
        base.update(opts)
        self.proc = SimProcess(base)
        self.path = self.proc.path

    def device(self, faults: Optional[Faults] = None, **kw: object) -> Device:
        t = SerialTransport(self.path, exclusive=False)
        if faults is not None:
            t = FaultTransport(t, faults)  # type: ignore[assignment]
        return Device(t, **kw)  # type: ignore[arg-type]

    def stop(self) -> None:
        self.proc.stop()


@pytest.fixture
def sim() -> Iterator[Sim]:
    s = Sim()
    yield s
    s.stop()


@pytest.fixture(scope="module")
def reference() -> np.ndarray:
    s = Sim()
    try:
        with s.device() as dev:
            build_scene(dev)
            return dev.capture()
    finally:
        s.stop()


def check_device(dev: Device, reference: np.ndarray, draws: int = 1) -> Dict[str, int]:
    """The device holds the right scene: same frame, mesh committed with the right CRC, and the
    scene was drawn exactly `draws` times. Checked over a fault-free path where possible."""
    if isinstance(dev.transport, FaultTransport):
        dev.transport.enabled = False
    assert np.array_equal(dev.capture(), reference)
    st = dev.mesh_status(0)
    assert st.state == P.MESH_READY and st.crc == P.crc32(cube_blob())
    stats = dev.stats()
    assert stats["frames"] == draws, stats
    return stats


FAULTS = {
    "garbage": Faults(garbage=0.3, seed=2),
    "truncated": Faults(truncate=0.15, seed=3),
    "flipped_bits": Faults(flip=0.15, seed=4),
    "dropped": Faults(drop=0.15, seed=5),
    "duplicated": Faults(duplicate=0.3, seed=6),
    "reordered": Faults(reorder=0.25, seed=7),
    "lost_acks": Faults(drop_rx=0.2, seed=8),
    "everything": Faults(garbage=0.05, truncate=0.05, flip=0.05, drop=0.05, duplicate=0.05,
                         reorder=0.05, drop_rx=0.05, seed=9),
}


@pytest.mark.parametrize("name", sorted(FAULTS))
def test_link_survives(name: str, sim: Sim, reference: np.ndarray) -> None:
    with sim.device(FAULTS[name]) as dev:
        build_scene(dev)
        assert np.array_equal(dev.capture(), reference)  # read back through the faults too
        counts = dev.transport.counts  # type: ignore[attr-defined]
        assert counts.frames_out > 0
        stats = check_device(dev, reference)
    if name in ("dropped", "truncated", "flipped_bits", "lost_acks"):
        assert dev.link.stats.retransmits > 0
    if name == "duplicated":
        assert stats["rx_duplicates"] > 0
    if name in ("truncated", "flipped_bits"):
        assert stats["rx_bad_frames"] > 0


def raw_frame(version: int, typ: int, session: int, seq: int, payload: bytes, length: Optional[int] = None) -> bytes:
    head = struct.pack("<BBHHHH", version, typ, session, seq, 0, len(payload) if length is None else length)
    raw = head + payload
    return b"\x00" + P.cobs_encode(raw + struct.pack("<I", P.crc32(raw))) + b"\x00"


def test_malformed_frames_are_refused(sim: Sim, reference: np.ndarray) -> None:
    with sim.device() as dev:
        build_scene(dev)
        far = (dev.link.next_seq + 30000) & 0xFFFF
        s = dev.link.session
        t = dev.transport
        t.write(raw_frame(1, P.MESH_WRITE, s, far, bytes(3000)))          # oversize
        t.write(b"\x00\x00\x00\x00")                                      # zero-length frames
        t.write(raw_frame(7, P.NOP, s, far, b""))                         # wrong version
        t.write(raw_frame(1, P.SET_MATRIX, s, far, bytes(68), length=60))  # length disagrees
        t.write(raw_frame(1, P.SET_MATRIX, s, far, bytes(68))[:-9] + b"\x00")  # truncated
        t.write(b"\x00" + bytes(range(1, 200)) + b"\x00")                 # garbage
        dev.sync()
        stats = check_device(dev, reference)
        assert stats["rx_oversize"] == 1
        assert stats["rx_bad_frames"] >= 2
        assert stats["errors_sent"] >= 3  # oversize, version, length: answered with a code
        assert stats["rx_out_of_order"] == 0  # none of them was taken for a request


def test_validation_errors_reach_the_caller(sim: Sim, reference: np.ndarray) -> None:
    with sim.device() as dev:
        build_scene(dev)
        with pytest.raises(DeviceError) as err:
            # past the device's 64 objects: sent as it is, since the API refuses it first
            dev.link.send(P.SET_MATRIX, P.SetMatrix(99, 0, [0] * 16).pack())
            dev.sync()
        assert err.value.code == P.E_RANGE and "object id" in str(err.value)
        with pytest.raises(DeviceError) as err:
            dev.set_matrix(5, np.eye(4))
            dev.sync()
        assert err.value.code == P.E_NO_OBJECT
        with pytest.raises(DeviceError) as err:
            dev.upload_mesh(1, b"\x01" * (dev.info.mesh_memory // 2 + 16))
            dev.upload_mesh(2, b"\x01" * (dev.info.mesh_memory // 2 + 16))
        assert err.value.code in (P.E_MESH, P.E_NO_MEMORY)
        with pytest.raises(DeviceError) as err:
            dev.link.send(P.SET_CAMERA, bytes(100))
            dev.sync()
        assert err.value.code == P.E_LENGTH
        check_device(dev, reference)


def test_sequence_wraparound(sim: Sim, reference: np.ndarray) -> None:
    with sim.device() as dev:
        build_scene(dev)
        start = dev.link.next_seq
        m = P.SetMatrix(0, 0, [P.q16(1) if i % 5 == 0 else 0 for i in range(16)]).pack()
        for _ in range(66000):
            dev.link.send(P.NOP)
        dev.sync()
        assert dev.link.next_seq == (start + 66000) & 0xFFFF
        dev.link.send(P.SET_MATRIX, m)
        build_scene(dev)
        stats = check_device(dev, reference, draws=2)
        # check_device showed nothing applied twice or lost; a clean link sees no duplicate and
        # no gap either, unless a stall of the machine made the host retransmit
        if dev.link.stats.retransmits == 0:
            assert stats["rx_duplicates"] == 0 and stats["rx_out_of_order"] == 0


def _slow_upload(blob: bytes) -> tuple[Sim, int, float, Dict[str, int], int]:
    """One upload to a fresh slow device: (its simulator, host retransmissions, seconds, STATS,
    the link's payload per frame)."""
    s = Sim(rxbuf="1024", rate="92160", **{"delay-us": "2000"})
    try:
        with s.device() as dev:
            assert dev.info.rx_window == 1024
            t0 = time.monotonic()
            dev.upload_mesh(3, blob)
            took = time.monotonic() - t0
            stats = dev.stats()
            assert dev.mesh_status(3).crc == P.crc32(blob)
            return s, dev.link.stats.retransmits, took, stats, dev.link.max_payload
    except BaseException:
        s.stop()
        raise


def test_credits_match_a_slow_device() -> None:
    blob = grid_blob(30)
    # A host that keeps to the credits never overruns the device's buffer. The one exception is
    # a retransmission: when the machine stalls the simulator for longer than the timeout, the
    # host cannot tell the stall from a loss and sends the window again while the first copy
    # still fills the buffer. Such a run proves nothing either way, so it is run again (on a
    # fresh device), up to three times; a run without retransmissions must show no overrun.
    for _ in range(3):
        s, retransmits, took, stats, payload = _slow_upload(blob)
        if retransmits == 0:
            break
        s.stop()
    else:
        pytest.fail("every upload to the slow device timed out and was retransmitted")
    try:
        frames = -(-len(blob) // (payload - 6))
        assert stats["rx_overruns"] == 0
        assert took >= frames * 0.002  # the device really was slow
        # a host that ignores the credits overruns the same device
        with s.device() as dev:
            dev.link.window = 16384
            for _ in range(120):
                dev.link.send(P.SET_MATRIX, bytes(68))
            time.sleep(1.0)
            dev.link.window = 1024
            try:
                dev.sync()
            except (DeviceError, LinkIOError):
                pass
            dev.link.connect()
            # the refused SET_MATRIX requests (there is no object 0) are reported, some late,
            # and those still unacknowledged at connect() fail: each report is raised once,
            # then STATS answers
            for _ in range(200):
                try:
                    overruns = dev.stats()["rx_overruns"]
                    break
                except RequestsLost as err:
                    assert all(typ == P.SET_MATRIX for _, typ in err.requests), err
                except DeviceError as err:
                    assert err.code == P.E_NO_OBJECT, err
            else:
                pytest.fail("STATS kept failing after the flood")
            assert overruns > 0
    finally:
        s.stop()


def test_host_disconnect_mid_upload_then_resume(sim: Sim) -> None:
    blob = grid_blob(40)
    with pytest.raises(LinkIOError):
        with sim.device(Faults(disconnect_after=len(blob) // 2)) as dev:
            dev.upload_mesh(2, blob)
    with sim.device() as dev:
        st = dev.mesh_status(2)
        assert st.state == P.MESH_UPLOADING and 0 < st.next_offset < len(blob)
        result = dev.upload_mesh(2, blob)
        assert result.resumed_from == st.next_offset
        st = dev.mesh_status(2)
        assert st.state == P.MESH_READY and st.crc == P.crc32(blob) and st.committed_size == len(blob)


def test_device_reset_mid_upload(reference: np.ndarray) -> None:
    s = Sim(**{"reset-after": "30"})
    try:
        blob = grid_blob(40)
        with s.device() as dev:
            build_scene(dev)
            first = dev.link.session
            dev.upload_mesh(2, blob)
            assert dev.resets_seen == 1 and dev.link.session != first
            st = dev.mesh_status(2)
            assert st.state == P.MESH_READY and st.crc == P.crc32(blob)
            # the scene set up before the reset was sent again
            assert np.array_equal(dev.capture(), reference)
            assert dev.mesh_status(0).crc == P.crc32(cube_blob())
    finally:
        s.stop()


def test_device_reset_while_connecting(reference: np.ndarray) -> None:
    """The simulator resets right after answering HELLO, before the NOP that opens the
    connection (a board that restarts as its port opens): Device() raised a bare DeviceReset.
    Now it says HELLO again and the device works."""
    s = Sim(**{"reset-after": "1"})
    try:
        with s.device() as dev:
            assert dev.resets_seen == 1
            build_scene(dev)
            assert np.array_equal(dev.capture(), reference)
    finally:
        s.stop()


def test_reset_after_n_frames_comes_after_exactly_n() -> None:
    """--reset-after 1 with more frames in: the simulator read on through what came in while it
    polled and reset after all of them, so the NOP a host sends as soon as HELLO_INFO arrives
    was often applied before the reset (test_device_reset_while_connecting saw no reset, under
    load). Three HELLOs in one write: only the first is answered from the first session."""
    s = Sim(**{"reset-after": "1"})
    try:
        t = SerialTransport(s.path, exclusive=False)
        hello = b"\x00" + P.Frame(P.HELLO, P.Hello(0, P.DEFAULT_PAYLOAD).pack()).encode()
        reader = P.FrameReader()
        t.write(hello * 3)
        sessions: List[int] = []
        end = time.monotonic() + 5.0
        asked = False
        while time.monotonic() < end and len(set(sessions)) < 2:
            sessions += [f.session for f in reader.feed(t.read(4096, 0.05)) if f.type == P.HELLO_INFO]
            if sessions and not asked:
                time.sleep(0.3)  # the reset is done by now: the next HELLO is answered after it
                t.write(hello)
                asked = True
        t.close()
        assert len(set(sessions)) == 2, sessions
        assert sessions.count(sessions[0]) == 1, sessions
    finally:
        s.stop()


def test_simulator_wire_faults(reference: np.ndarray) -> None:
    s = Sim(**{"flip-every": "700", "drop-every": "9"})
    try:
        with s.device() as dev:
            build_scene(dev)
            assert np.array_equal(dev.capture(), reference)
            stats = dev.stats()
            assert stats["rx_bad_frames"] > 0 and stats["frames"] == 1
            assert dev.link.stats.retransmits > 0
    finally:
        s.stop()


def test_device_gone_fails_clearly(sim: Sim) -> None:
    """The board unplugged (the simulator killed) mid-upload: a LinkIOError, not a hang."""
    blob = grid_blob(40)
    dev = sim.device()
    sent = [0]

    def kill_half_way(offset: int, total: int) -> None:
        sent[0] = offset
        if offset > total // 3 and sim.proc.alive():
            sim.proc.proc.kill()
            sim.proc.proc.wait()

    t0 = time.monotonic()
    with pytest.raises(LinkIOError):
        dev.upload_mesh(2, blob, progress=kill_half_way)
    assert time.monotonic() - t0 < 60
    assert 0 < sent[0] < len(blob)
    dev.close()


def test_tcp_host_reconnects_and_resumes() -> None:
    """Over TCP the simulator serves one host at a time and keeps its state for the next."""
    import subprocess

    from test_e2e import free_port

    require(sim_binary().exists(), f"simulator not built: {sim_binary()}")
    port = free_port()
    proc = subprocess.Popen([str(sim_binary()), "serve", "--tcp", f"127.0.0.1:{port}"],
                            stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline().startswith("socket://")
        url = f"socket://127.0.0.1:{port}"
        blob = grid_blob(40)
        with pytest.raises(LinkIOError):
            dev = Device(FaultTransport(SerialTransport(url), Faults(disconnect_after=len(blob) // 3)))
            try:
                dev.upload_mesh(5, blob)
            finally:
                dev.close()
        with Device.connect(url) as dev:
            result = dev.upload_mesh(5, blob)
            assert result.resumed_from > 0
            assert dev.mesh_status(5).crc == P.crc32(blob)
    finally:
        proc.terminate()
        proc.wait(timeout=5)
        if proc.stdout:
            proc.stdout.close()


class DropFirstError(SerialTransport):
    """Loses the first ERROR frame the device sends (and only that)."""

    dropped = 0
    _buf = b""

    def read(self, n: int, timeout: float) -> bytes:
        data = self._buf + super().read(n, timeout)
        out = b""
        while self.dropped == 0 and b"\x00" in data:
            frame, data = data.split(b"\x00", 1)
            try:
                if frame and P.decode_frame(frame).type == P.ERROR:
                    self.dropped = 1
                    continue
            except P.ProtocolError:
                pass
            out += frame + b"\x00"
        if self.dropped == 0:
            self._buf = data
            return out
        self._buf = b""
        return out + data


def test_lost_error_report_is_still_raised(sim: Sim) -> None:
    with Device(DropFirstError(sim.path, exclusive=False)) as dev:
        dev.upload_mesh(0, cube_blob())
        dev.set_matrix(7, np.eye(4))  # object 7 was never set up: E_NO_OBJECT, report lost
        dev.link.send(P.NOP)
        with pytest.raises(DeviceError) as err:
            dev.sync()
        assert err.value.code == P.E_NO_OBJECT and "lost" in str(err.value)
        assert dev.transport.dropped == 1  # type: ignore[attr-defined]
        dev.link.send(P.NOP)
        dev.sync()  # and nothing more is raised


def test_lost_error_report_replaced_by_a_frame_error(sim: Sim) -> None:
    """The device's last error can be about a frame that was not a request of this session (a
    wrong version, an old session): it is flagged, and LAST_ERROR then answers with that one."""
    with Device(DropFirstError(sim.path, exclusive=False)) as dev:
        dev.upload_mesh(0, cube_blob())
        dev.set_matrix(7, np.eye(4))  # E_NO_OBJECT, report lost
        # then, before the host reads anything, a frame the device answers with E_VERSION
        dev.transport.write(raw_frame(7, P.NOP, dev.link.session, 0, b""))
        dev.link.send(P.NOP)
        done: Dict[str, BaseException] = {}

        def sync() -> None:
            try:
                dev.sync()
            except BaseException as exc:  # noqa: BLE001 - handed to the test thread
                done["error"] = exc

        worker = threading.Thread(target=sync, daemon=True)
        worker.start()
        worker.join(20)
        assert not worker.is_alive(), "sync() never returned: the LAST_ERROR answer was dropped"
        err = done.get("error")
        assert isinstance(err, DeviceError), err
        assert err.code == P.E_VERSION and "lost" in str(err) and "frame as a whole" in str(err)
        dev.link.send(P.NOP)
        dev.sync()  # and nothing more is raised


def test_sequence_number_reused_after_wraparound(sim: Sim) -> None:
    """A reply that came twice (its request was sent again as the reply was on its way) and an
    ERROR already raised are about the previous use of their sequence number, not about the
    request that has it 65536 requests later."""
    with sim.device() as dev:
        dev.upload_mesh(1, cube_blob())
        link = dev.link
        first = link.next_seq
        assert dev.mesh_status(0).state == P.MESH_NONE
        # the same request again, as a retransmission that crossed the reply: answered again
        dev.transport.write(b"\x00" + P.Frame(P.MESH_STATUS, P.MeshId(0).pack(), link.session, first).encode())
        with pytest.raises(DeviceError):
            dev.set_matrix(9, np.eye(4))  # no object 9: E_NO_OBJECT at seq first + 1
            dev.sync()
        while link.next_seq != first:
            link.send(P.NOP)
        dev.sync()
        st = dev.mesh_status(1)  # at seq `first` again
        assert (st.mesh_id, st.state) == (1, P.MESH_READY)
        with pytest.raises(DeviceError) as err:
            dev.set_matrix(9, np.eye(4))  # at seq first + 1 again
            dev.sync()
        assert err.value.code == P.E_NO_OBJECT and err.value.seq == (first + 1) & 0xFFFF
        assert "lost" not in str(err.value)


def test_earlier_errors_are_not_a_new_connections(sim: Sim) -> None:
    """The device's error count covers the whole session: a request refused for an earlier
    host, or before HELLO was said again, is not an error report this connection lost."""
    with sim.device() as dev:
        dev.upload_mesh(0, cube_blob())
        with pytest.raises(DeviceError):
            dev.set_matrix(9, np.eye(4))  # no object 9
            dev.sync()
        dev.hello()
        dev.link.send(P.NOP)
        dev.sync()
    with sim.device() as dev:  # the next host on the same board
        dev.link.send(P.NOP)
        dev.sync()
        with pytest.raises(DeviceError) as err:  # and its own errors are still raised
            dev.set_matrix(9, np.eye(4))
            dev.sync()
        assert err.value.code == P.E_NO_OBJECT and "lost" not in str(err.value)

"""fixel.link end to end, randomized: seeded sequences of requests against the simulator's device
loop, over a line that drops, duplicates, reorders, corrupts and delays frames both ways (the
simulator's own --drop-every, --flip-every, --delay-us, --rxbuf and --reset-after, and
fixel.transport.fault on the host's side).

The mix: SET_MATRIX and SET_OBJECT (some refused on purpose: an object never set up, an id past
the device's limit), DRAW_FRAME, STATS, MESH_STATUS and READBACK, many pipelined (their
replies waited for later, out of order), flushes, and now and then a connect() with requests
still in flight. The property: every request ends in exactly one of

- answered or acknowledged, and then applied exactly once: at the end STATS counts exactly the
  DRAW_FRAMEs acknowledged since the last device reset (plus at most those whose fate
  connect() left open), and each reply answers its own request (MESH_STATUS names the mesh
  asked for, READBACK the rectangle, STATS is a STATS reply);
- refused: a DeviceError naming it (its seq and type), raised once; a refusal whose ERROR frame
  was lost is raised as a lost report, counted, and the reports add up to the refusals;
- lost: named once by DeviceReset.lost or RequestsLost.

No request that should pass is refused, no error is raised twice, and no run hangs (each is
bounded by a deadline).

`make test` runs a few seeds (a few seconds each). More: FIXEL_LINK_SEEDS=N (default 4) runs N
seeds from FIXEL_LINK_SEED0 (default 1), e.g.
    FIXEL_LINK_SEEDS=200 .venv/bin/python -m pytest -q host/tests/test_link_property.py
A failing seed is named in the test id and repeats (the simulator's faults are periodic, the
host's are drawn from the seed; only the machine's timing varies).
"""
from __future__ import annotations

import os
import random
import re
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Set, Tuple

import pytest

from conftest import require
from fakedevice import ResettingDevice
from fixel import protocol as P
from fixel.api import Device
from fixel.link import DeviceError, DeviceReset, Link, RequestsLost
from fixel.transport.fault import Faults, FaultTransport
from fixel.transport.serial import SerialTransport
from fixel.transport.sim import SimProcess, sim_binary
from test_e2e import cube_blob
from test_link import run_bounded

W, H = 32, 16
RUN_SECONDS = 60.0  # a run that takes longer hangs

Key = Tuple[int, int]  # (connection number, seq): seqs repeat after a reset or a reconnect


@dataclass
class Req:
    key: Key
    type: int
    bad: bool  # refused on purpose
    expect: Optional[Tuple[int, ...]] = None  # what its reply must say
    outcome: Optional[str] = None  # "refused", "lost"; None: answered or acknowledged
    after_reset: int = 0  # device resets seen before it was sent


@dataclass
class Run:
    rng: random.Random
    dev: Device
    link: Link
    epoch: int = 0
    resets: int = 0
    reqs: Dict[Key, Req] = field(default_factory=dict)
    waiting: List[Key] = field(default_factory=list)  # pipelined, reply not taken yet
    raised: Set[Key] = field(default_factory=set)
    lost_reports: Dict[int, int] = field(default_factory=dict)  # by resets seen: refusals
    # raised as lost ERROR frames
    events: List[str] = field(default_factory=list)
    written: List[P.Frame] = field(default_factory=list)  # by the link, in the current call

    def on_send(self, wire: bytes) -> None:
        self.written.extend(P.FrameReader().feed(wire))

    # ------------------------------------------------------------------ outcomes
    def find(self, seq: int, typ: int, before: bool = False) -> Req:
        """The request seq not ended yet of this connection or, failing that (before=True: at
        once), of the latest earlier one."""
        for epoch in range(self.epoch - (1 if before else 0), -1, -1):
            req = self.reqs.get((epoch, seq))
            if req is not None and req.outcome is None:
                assert req.type == typ, f"{P.type_name(typ)} (seq {seq}) named for {req}"
                return req
        raise AssertionError(f"{P.type_name(typ)} (seq {seq}) named, never sent or ended already "
                             f"({self.events[-5:]})")

    def settle(self, req: Req, outcome: str) -> None:
        assert req.outcome is None, f"{req} ended twice: {outcome} after {req.outcome}"
        req.outcome = outcome
        if req.key in self.waiting:
            self.waiting.remove(req.key)

    def on_error(self, exc: BaseException) -> None:
        self.events.append(f"{type(exc).__name__}: {exc}")
        if isinstance(exc, DeviceReset):
            for seq, typ in exc.lost:  # the caller's only: never the link's NOP or LAST_ERROR
                self.settle(self.find(seq, typ), "lost")
            for err in exc.refused:
                self.on_error(err)
            if exc.unreported:
                self.lost_reports[self.resets] = self.lost_reports.get(self.resets, 0) + exc.unreported
            self.resets += 1
            self.reconnect(reset=exc.new_session)
        elif isinstance(exc, RequestsLost):
            for seq, typ in exc.requests:
                self.settle(self.find(seq, typ, before=True), "lost")
        elif isinstance(exc, DeviceError):
            m = re.search(r"\((\d+) error report\(s\) lost on the way", str(exc))
            if m is None:
                m = re.search(r": (\d+) error report\(s\) lost on the way", str(exc))
            if m is not None:
                self.lost_reports[self.resets] = self.lost_reports.get(self.resets, 0) + int(m.group(1))
                return
            req = self.find(exc.seq, exc.req_type)
            assert req.bad, f"{req} refused: {exc}"
            assert req.key not in self.raised, f"{exc} raised twice"
            self.raised.add(req.key)
            self.settle(req, "refused")
        else:
            raise exc

    def reconnect(self, reset: Optional[int] = None) -> None:
        """connect(); after a device reset (raised, or met by this connect()), the scene again.
        reset: the session a DeviceReset named (counted by on_error): a connect() that finds
        another one met a second reset, counted here. The link keeps the session before the
        reset until connect(), so comparing with it would take that reset for a new one."""
        self.epoch += 1
        old = self.link.session if reset is None else reset
        try:
            self.link.connect()
        except (DeviceReset, RequestsLost, DeviceError) as exc:
            self.on_error(exc)
            return
        if reset is not None or self.link.session != old:
            self.resets += 1 if self.link.session != old else 0
            # the refusals of the session before that connect() kept (a reset it found itself,
            # or ERRORs that came after a DeviceReset): named here, as DeviceReset names them and
            # fixel.api does; not taken, the next call raised them, a LinkIOError when only the
            # error count showed them
            refused, unreported = self.link.take_reset_refusals()
            for err in refused:
                self.on_error(err)
            if unreported:
                era = self.resets - 1
                self.lost_reports[era] = self.lost_reports.get(era, 0) + unreported
            self.restore()
        # replies of the connection before: wait_reply() hands them out until a request of
        # this one takes their number, so they are taken now
        for key in [k for k in self.waiting if k[0] < self.epoch]:
            if key in self.waiting:
                self.wait(key)

    def restore(self) -> None:
        """The scene again after a reset (a mesh, object 0 bound to it), sent as the others."""
        blob = cube_blob()
        for _ in range(10):
            epoch, first = self.epoch, self.link.next_seq
            steps = [(P.MESH_CREATE, P.MeshCreate(0, P.MESH_KIND_TRIS, 0, len(blob), P.crc32(blob)).pack()),
                     (P.MESH_WRITE, P.MeshWrite(0, 0, blob).pack()), (P.MESH_COMMIT, P.MeshId(0).pack()),
                     (P.SET_OBJECT, P.SetObject(0, 0).pack())]
            # in order or not at all: a write after a create that did not go out is refused
            if all(epoch == self.epoch and self.send(typ, payload) for typ, payload in steps):
                self.call(self.link.flush)
            if epoch != self.epoch:
                return  # a reset or a reconnect on the way: restored there
            mine = [r for r in self.reqs.values() if r.key[0] == epoch and not P.seq_before(r.key[1], first)]
            if len(mine) == 4 and all(r.outcome is None for r in mine):
                return
        raise AssertionError(f"the scene could not be sent again: {self.events[-5:]}")

    def call(self, fn: Callable[[], object]) -> object:
        try:
            return fn()
        except (DeviceReset, RequestsLost, DeviceError) as exc:
            self.on_error(exc)
            return None

    # ------------------------------------------------------------------ requests
    def send(self, typ: int, payload: bytes, *, bad: bool = False, expect: Optional[Tuple[int, ...]] = None,
             reply: bool = False, work: float = 0.0) -> bool:
        """Sends one request, tracked; False if it did not go out."""
        before, epoch = self.link.next_seq, self.epoch
        self.written.clear()
        try:
            frame = self.link.send(typ, payload, reply=reply, work=work)
        except (DeviceReset, RequestsLost, DeviceError) as exc:
            # raised before it went out (a report of an earlier request, whose fetch may have
            # taken the number), or after, while its reply was awaited
            sent = False
            for f in self.written:
                if f.type == typ and (epoch, f.seq) not in self.reqs:
                    self._sent(epoch, f.seq, typ, bad, expect, reply)
                    sent = True
            self.on_error(exc)
            return sent
        req = self._sent(epoch, before, typ, bad, expect, reply)
        if frame is not None:
            self.check_reply(req, frame)
        return True

    def _sent(self, epoch: int, seq: int, typ: int, bad: bool, expect: Optional[Tuple[int, ...]],
              reply: bool) -> Req:
        req = Req((epoch, seq), typ, bad, expect, after_reset=self.resets)
        assert req.key not in self.reqs, f"seq {seq} given out twice on one connection"
        self.reqs[req.key] = req
        if reply:
            self.waiting.append(req.key)
        return req

    def check_reply(self, req: Req, frame: P.Frame) -> None:
        assert req.outcome is None and req.key in self.waiting, f"{req} answered after it ended"
        self.waiting.remove(req.key)
        assert frame.type == req.type | P.REPLY and frame.seq == req.key[1], (req, frame)
        if req.type == P.MESH_STATUS:
            assert req.expect is not None
            assert P.MeshStatus.unpack(frame.payload).mesh_id == req.expect[0], (req, frame)
        elif req.type == P.READBACK:
            head = P.Readback.unpack(frame.payload[:12])
            assert (head.x, head.y, head.w, head.h) == req.expect, (req, head)
        elif req.type == P.STATS:
            P.unpack_stats(frame.payload)

    def wait(self, key: Key) -> None:
        req = self.reqs[key]
        try:
            frame = self.link.wait_reply(key[1])
        except (DeviceReset, RequestsLost, DeviceError) as exc:
            self.on_error(exc)
            return
        self.check_reply(req, frame)

    def step(self) -> None:
        rng, pick = self.rng, self.rng.random()
        if pick < 0.25:
            self.send(P.SET_MATRIX, P.SetMatrix(0, 0, identity(rng.randrange(1, 4))).pack())
        elif pick < 0.33:
            obj = rng.choice([5, 9, 99])  # never set up, or past the device's 64 objects
            self.send(P.SET_MATRIX, P.SetMatrix(obj, 0, identity(1)).pack(), bad=True)
        elif pick < 0.38:
            self.send(P.SET_OBJECT, P.SetObject(200, 0).pack(), bad=True)
        elif pick < 0.43:
            self.send(P.SET_OBJECT, P.SetObject(0, 0, color=rng.randrange(1 << 24)).pack())
        elif pick < 0.58:
            self.send(P.DRAW_FRAME, P.U32(0).pack(), work=0.05)
        elif pick < 0.65:
            self.send(P.STATS, b"", reply=rng.random() < 0.5)
        elif pick < 0.75:
            mesh = rng.randrange(4)
            self.send(P.MESH_STATUS, P.MeshId(mesh).pack(), expect=(mesh,), reply=rng.random() < 0.3)
        elif pick < 0.82:
            x, y = rng.randrange(W - 4), rng.randrange(H - 4)
            self.send(P.READBACK, P.Readback(x, y, 4, 4, P.PIX_RGB888).pack(), expect=(x, y, 4, 4),
                      reply=rng.random() < 0.3, work=0.05)
        elif pick < 0.92 and self.waiting:
            self.wait(rng.choice(self.waiting))
        elif pick < 0.98:
            self.call(self.link.flush)
        else:
            self.reconnect()

    def drain(self) -> None:
        """Takes every reply and error still due."""
        for _ in range(200):
            if self.waiting:
                self.wait(self.waiting[0])
                continue
            try:
                self.link.flush()
                return
            except (DeviceReset, RequestsLost, DeviceError) as exc:
                self.on_error(exc)
        raise AssertionError("flush() kept failing")


def identity(scale: int) -> List[int]:
    return [P.q16(scale) if i in (0, 5, 10) else (P.q16(1) if i == 15 else 0) for i in range(16)]


def check(run: Run) -> None:
    """The end state: every request ended once, applied as often as it was asked for."""
    assert not run.waiting
    done = [r for r in run.reqs.values() if r.outcome is None]
    # a refusal not raised on its own was raised as a lost report: they add up, between two
    # device resets; a request named lost that the device refused may be counted there too.
    # A reset starts the device's error count and last error again: DeviceReset names the
    # refusals not raised by then (.refused, .unreported), but one whose ERROR and count were
    # still on the way when the device reset is not raised at all
    for era in range(run.resets + 1):
        bad = [r for r in run.reqs.values() if r.bad and r.after_reset == era]
        unreported = [r for r in bad if r.outcome is None]
        maybe = sum(1 for r in bad if r.outcome == "lost")
        reports = run.lost_reports.get(era, 0)
        least = len(unreported) if era == run.resets else 0
        assert least <= reports <= len(unreported) + maybe, (
            f"{len(unreported)} refused request(s) not reported on their own ({unreported[:4]}), "
            f"{reports} lost report(s) raised ({maybe} refused may be among those named lost); "
            f"{run.events[-6:]}")
    # lost requests after the last reset may have been applied; acknowledged ones were, once
    draws = [r for r in run.reqs.values() if r.type == P.DRAW_FRAME and r.after_reset == run.resets]
    sure = sum(1 for r in draws if r.outcome is None)
    maybe = sum(1 for r in draws if r.outcome == "lost")
    frames = run.dev.stats()["frames"]
    assert sure <= frames <= sure + maybe, (frames, sure, maybe, run.events[-6:])


SIM_FAULTS: List[Dict[str, str]] = [
    {"drop-every": "7"},
    {"flip-every": "900", "drop-every": "11"},
    {"delay-us": "300", "rxbuf": "1024", "drop-every": "13"},
    {"reset-after": "90", "flip-every": "1500"},
]


def host_faults(seed: int) -> Faults:
    rng = random.Random(seed * 7919)
    return Faults(drop=rng.uniform(0, 0.06), duplicate=rng.uniform(0, 0.06), reorder=rng.uniform(0, 0.06),
                  flip=rng.uniform(0, 0.04), truncate=rng.uniform(0, 0.03), garbage=rng.uniform(0, 0.03),
                  drop_rx=rng.uniform(0, 0.06), seed=seed)


def run_seed(seed: int, steps: int = 120) -> Run:
    options = {"width": str(W), "height": str(H), **SIM_FAULTS[seed % len(SIM_FAULTS)]}
    sim = SimProcess(options)
    transport = FaultTransport(SerialTransport(sim.path, exclusive=False), host_faults(seed))
    try:
        transport.enabled = False
        dev = Device(transport)
        link = dev.link
        link.min_rto, link.max_tries = 0.05, 40
        run = Run(random.Random(seed), dev, link)
        link.on_send = run.on_send
        dev.upload_mesh(0, cube_blob())
        dev.set_object(0, 0)
        dev.sync()
        run.resets = dev.resets_seen
        transport.enabled = True
        for _ in range(steps):
            run.step()
        run.drain()
        transport.enabled = False
        check(run)
        return run
    finally:
        transport.close()
        sim.stop()


def bounded(seed: int) -> Run:
    out = run_bounded(lambda: run_seed(seed), RUN_SECONDS)
    if isinstance(out, BaseException):
        raise out
    assert isinstance(out, Run)
    return out


SEED0 = int(os.environ.get("FIXEL_LINK_SEED0", "1"))
SEEDS = list(range(SEED0, SEED0 + int(os.environ.get("FIXEL_LINK_SEEDS", "4"))))


@pytest.mark.parametrize("seed", SEEDS)
def test_every_request_ends_once(seed: int) -> None:
    require(sim_binary().exists(), f"simulator not built: {sim_binary()}")
    run = bounded(seed)
    assert run.link.stats.retransmits > 0  # the faults did bite
    assert any(r.outcome == "refused" for r in run.reqs.values()) or run.lost_reports


def test_a_reset_reconnect_found_names_its_refusals() -> None:
    """A reset that connect() found itself (HELLO_INFO from a new session, no frame of it seen
    before) while a refusal was only counted (its ERROR lost): connect() keeps it for
    take_reset_refusals(), and Run.reconnect() did not take it, so the next send() raised it
    as a LinkIOError that escaped the run (seed 3, now and then, on a loaded machine)."""
    fake = ResettingDevice(lambda f, applied: False)

    def refuse(f: P.Frame) -> None:
        fake.error_count += 1  # counted in the ACK; no ERROR frame
        return None

    fake.answers[P.SET_MATRIX] = refuse
    dev = Device(fake)
    run = Run(random.Random(0), dev, dev.link)
    assert run.send(P.SET_MATRIX, P.SetMatrix(5, 0, identity(1)).pack(), bad=True)
    run.reconnect()  # the same session: its ACK, with the count, is taken in, nothing raised
    fake.restart()
    fake.error_count = 0
    run.reconnect()  # finds the reset: the refusal is one of the old session's
    assert run.resets == 1 and run.lost_reports == {0: 1}, run.events
    assert [r.outcome for r in run.reqs.values() if r.key[0] == run.epoch] == [None] * 4
    run.call(run.link.flush)
    assert run.lost_reports == {0: 1}, run.events


def test_a_reset_reconnect_found_after_a_device_reset_is_counted() -> None:
    """A DeviceReset, and the device reset again before the connect() that follows it said
    HELLO: connect() finds a second new session. Run.reconnect() after a DeviceReset counted
    nothing for it, so the refusals and DRAW_FRAMEs after it were booked to the reset before."""
    fake = ResettingDevice(lambda f, applied: False)
    dev = Device(fake)
    run = Run(random.Random(0), dev, dev.link)
    real_connect = dev.link.connect

    def connect_after_another_reset() -> P.HelloInfo:
        dev.link.connect = real_connect  # type: ignore[method-assign]
        fake.restart()  # the second reset, before HELLO is answered
        return real_connect()

    fake.restart()
    dev.link.connect = connect_after_another_reset  # type: ignore[method-assign]
    assert run.send(P.SET_MATRIX, P.SetMatrix(0, 0, identity(1)).pack())
    run.call(run.link.flush)  # E_SESSION from the new session: DeviceReset, then reconnect()
    assert dev.link.connect == real_connect, run.events  # the second reset was met
    assert run.events and run.events[0].startswith("DeviceReset"), run.events
    assert run.resets == 2, run.events
    assert run.link.session == fake.session
    assert [r.outcome for r in run.reqs.values() if r.key[0] == run.epoch] == [None] * 4

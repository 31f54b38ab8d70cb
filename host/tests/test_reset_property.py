"""fixel.api's promise about device resets (its module docstring), checked end to end against
the simulator: for seeded random scenes and edit sequences (meshes and textures uploaded,
replaced and deleted, objects, matrices, camera, lights, state, hello(), Device.reset(), a rig of
fixel.anim with poses, frames drawn, some pipelined with draw(wait=False)), a device reset
injected at a random point (`--reset-after N` frames the device handled, and every third run
SIGUSR1 between two calls as well) leaves the panel as the same sequence leaves it without a
reset (capture() at the end: READBACK renders the device's scene), or the run ends in a
LinkIOError the docstring promises, naming what the restoring could not send again, for a
call of the sequence that could lose it. No other exception; a run past RUN_SECONDS (a hang)
fails too.

`make test` runs 40 seeds, RESETS_PER_SEED runs each (about 3 s). A longer run:
FIXEL_RESET_SEEDS=300 (seeds 0..299, about 25 s; FIXEL_RESET_SEED0=1000 starts elsewhere):

    FIXEL_RESET_SEEDS=300 .venv/bin/python -m pytest -q host/tests/test_reset_property.py

A failure names the seed, the injection and the calls; FIXEL_RESET_SEEDS=1
FIXEL_RESET_SEED0=<seed> runs that seed alone.
"""
from __future__ import annotations

import os
import random
import re
import signal
from dataclasses import dataclass, field
from types import FrameType
from typing import Callable, Dict, Iterator, List, Optional, Set, Tuple

import numpy as np
import pytest

from animrig import arm_json
from conftest import require
from fixel import anim as fa
from fixel import matrix as mx
from fixel import mesh as fmesh
from fixel import protocol as P
from fixel.api import Device
from fixel.errors import LinkIOError
from fixel.transport.sim import sim_binary

W, H = 48, 36
MESH_IDS, OBJECT_IDS, LIGHTS = 4, 4, 2
RUN_SECONDS = 15.0
RESETS_PER_SEED = 3
SEEDS = int(os.environ.get("FIXEL_RESET_SEEDS", "0")) or 40
SEED0 = int(os.environ.get("FIXEL_RESET_SEED0", "0"))
URL = f"sim://?width={W}&height={H}&format=rgb888"

Op = Callable[[Device], None]
# What the docstring promises to name after a reset, when the restoring could not send something
# again: "after a device reset: " and parts joined by "; and ", each one of these, for what an
# earlier call of the sequence did (a request lost unacknowledged is named too, but these
# sequences send only requests the restored scene holds, and DRAW_FRAME: never named).
LOST_PARTS = [(re.compile(p, re.S), causes) for p, causes in (
    (r"the rig of object \d+ \(for mesh \d+\) was not sent again: .*", ("rig",)),
    (r"the weights of vertices \d+\.\.\d+ of the rig of object \d+ were not sent again: .*", ("rig",)),
    (r"object \d+ was not sent again: .*", ("delete_mesh", "upload_texture")),
    (r"the texture of object \d+ was not sent again: .*", ("delete_mesh", "upload_mesh", "rig")))]


def promised(message: str, labels: List[str]) -> bool:
    """message is a LinkIOError the docstring promises, for a sequence of these calls."""
    head = "after a device reset: "
    return message.startswith(head) and all(
        any(p.fullmatch(part) and any(lbl.startswith(causes) for lbl in labels) for p, causes in LOST_PARTS)
        for part in message[len(head):].split("; and "))


class RunTimeout(BaseException):
    """A run past RUN_SECONDS (a BaseException: no handler of the library takes it for its own)."""


@dataclass
class Model:
    """The host's view of the scene a sequence builds, so that each call is one the device takes
    (the property is about resets, not about arguments it refuses)."""
    kinds: Dict[int, int] = field(default_factory=dict)  # mesh id -> MESH_KIND_*
    objects: Set[int] = field(default_factory=set)
    bound: Dict[int, int] = field(default_factory=dict)   # object -> mesh id
    rigged: Dict[int, int] = field(default_factory=dict)  # object -> its rig's mesh id
    arm_meshes: Set[int] = field(default_factory=set)     # ids holding the rig's mesh

    def tris(self) -> List[int]:
        return sorted(i for i, k in self.kinds.items() if k == P.MESH_KIND_TRIS)

    def textures(self) -> List[int]:
        return sorted(i for i, k in self.kinds.items() if k == P.MESH_KIND_TEXTURE)


def _q(v: float) -> int:
    return int(round(v * 65536))


def random_blob(rng: random.Random) -> bytes:
    """A few triangles around the origin, with colours, normals and uvs or without."""
    tc = rng.randint(1, 6)
    pos = [[_q(rng.uniform(-1.2, 1.2)), _q(rng.uniform(-1.0, 1.0)), _q(rng.uniform(-0.6, 0.6))]
           for _ in range(3 * tc)]
    idx = [[3 * t, 3 * t + 1, 3 * t + 2] for t in range(tc)]
    colors = [rng.randrange(1 << 24) for _ in pos] if rng.random() < 0.5 else None
    normals = [[0, 0, 65536] for _ in pos] if rng.random() < 0.5 else None
    uvs = [[_q(rng.random()), _q(rng.random())] for _ in pos] if rng.random() < 0.5 else None
    return P.mesh_blob(pos, idx, colors, normals, uvs)


def _arm() -> fa.Rig:
    return fa.from_json(arm_json(3))


def _pose(rng: random.Random, rig: fa.Rig) -> np.ndarray:
    assert rig.animation is not None
    pose = rig.animation.sample(rng.uniform(0, 2)).copy()
    pose[rng.randrange(1, 3)][:4] = fa.quat_axis_angle((0, 0, 1), rng.uniform(-90, 90))
    return pose


class Builder:
    """Draws a random sequence of calls, each a (label, op) pair."""

    def __init__(self, seed: int) -> None:
        self.rng = random.Random(seed)
        self.model = Model()
        self.rig = _arm()
        self.ops: List[Tuple[str, Op]] = []

    def add(self, label: str, op: Op) -> None:
        self.ops.append((label, op))

    def upload_mesh(self, mesh_id: Optional[int] = None) -> None:
        i = self.rng.randrange(MESH_IDS) if mesh_id is None else mesh_id
        blob = random_blob(self.rng)
        self.model.kinds[i] = P.MESH_KIND_TRIS
        self.model.arm_meshes.discard(i)

        def op(d: Device) -> None:
            d.upload_mesh(i, blob)
        self.add(f"upload_mesh({i})", op)

    def upload_texture(self) -> None:
        i = self.rng.randrange(MESH_IDS)
        side = self.rng.choice((2, 4, 8))
        img = np.asarray([[[self.rng.randrange(256) for _ in range(3)] for _ in range(side)]
                          for _ in range(side)], dtype=np.uint8)
        flt, wrap = self.rng.randrange(2), self.rng.randrange(2)
        self.model.kinds[i] = P.MESH_KIND_TEXTURE
        self.model.arm_meshes.discard(i)

        def op(d: Device) -> None:
            d.upload_texture(i, img, filter=flt, wrap=wrap)
        self.add(f"upload_texture({i})", op)

    def delete_mesh(self) -> None:
        if not self.model.kinds:
            return
        i = self.rng.choice(sorted(self.model.kinds))
        del self.model.kinds[i]
        self.model.arm_meshes.discard(i)
        self.add(f"delete_mesh({i})", lambda d: d.delete_mesh(i))

    def set_object(self, obj: Optional[int] = None, mesh_id: Optional[int] = None) -> None:
        tris = self.model.tris()
        if not tris:
            return
        o = self.rng.randrange(OBJECT_IDS) if obj is None else obj
        m = self.rng.choice(tris) if mesh_id is None else mesh_id
        tex = self.rng.choice(self.model.textures() + [None])
        kw = dict(visible=self.rng.random() < 0.9, color=self.rng.randrange(1 << 24),
                  shade=self.rng.randrange(3), cull=0, texture=tex,
                  specular=self.rng.randrange(1 << 24), shininess=self.rng.randrange(256))
        self.model.objects.add(o)
        self.model.bound[o] = m
        self.add(f"set_object({o}, {m}, texture={tex})", lambda d: d.set_object(o, m, **kw))  # type: ignore[arg-type]

    def set_matrix(self) -> None:
        if not self.model.objects:
            return
        o = self.rng.choice(sorted(self.model.objects))
        r = self.rng
        model = mx.trs((r.uniform(-0.8, 0.8), r.uniform(-0.6, 0.6), r.uniform(-0.5, 0.5)),
                       (r.uniform(-40, 40), r.uniform(-40, 40), r.uniform(-180, 180)), (r.uniform(0.4, 1.1),) * 3)
        self.add(f"set_matrix({o})", lambda d: d.set_matrix(o, model))

    def set_camera(self) -> None:
        r = self.rng
        eye = (r.uniform(-1.5, 1.5), r.uniform(-1.5, 1.5), r.uniform(3.0, 5.0))
        view = mx.look_at(eye, (0, 0, 0), (0, 1, 0))
        proj = mx.perspective(r.uniform(45, 70), W / H, 0.5, 20.0)
        self.add("set_camera", lambda d: d.set_camera(view, proj))

    def set_light(self) -> None:
        i = self.rng.randrange(LIGHTS)
        direction = None if self.rng.random() < 0.2 else tuple(self.rng.uniform(-1, 1) for _ in range(2)) + (1.0,)
        color = self.rng.randrange(1 << 24)
        self.add(f"set_light({i})", lambda d: d.set_light(i, direction, color))

    def set_state(self) -> None:
        clear = self.rng.randrange(1 << 24) if self.rng.random() < 0.7 else None
        ambient = self.rng.randrange(1 << 24) if self.rng.random() < 0.7 else None
        full = self.rng.random() < 0.3
        self.add("set_state", lambda d: d.set_state(clear_color=clear, ambient=ambient, full_redraw=full))

    def draw(self) -> None:
        wait = self.rng.random() < 0.4
        self.add(f"draw(wait={wait})", lambda d: d.draw(wait=wait))

    def rig_object(self) -> None:
        """The arm uploaded to a mesh id, an object bound to it, its rig and a pose."""
        # objects 0 and 1 only: the device has FXL_APP_ANIM_SKINS (2) skin slots, and refuses
        # a third skeleton while both are live
        i, o = self.rng.randrange(MESH_IDS), self.rng.randrange(2)
        arm = fmesh.quantize(self.rig.mesh, fmesh.IDENTITY_FIT)
        model = mx.translate(-1.2, -0.3, 0) @ mx.scale(0.8, 0.8, 0.8)
        pose = _pose(self.rng, self.rig)
        rig, wait = self.rig, self.rng.random() < 0.5

        def op(d: Device) -> None:
            d.upload_mesh(i, arm)
            d.set_object(o, i, color=0xFFFFFF, shade=0, cull=0)
            d.set_matrix(o, model)
            fa.upload(d, o, rig)
            fa.send_pose(d, o, pose, wait=wait)
        # a rig not live (its object bound elsewhere) may lose its slot to this one: no pose
        # is sent to it again (the device would refuse it), a reset or not
        for other, m in list(self.model.rigged.items()):
            if other != o and self.model.bound.get(other) != m:
                del self.model.rigged[other]
        self.model.kinds[i] = P.MESH_KIND_TRIS
        self.model.arm_meshes.add(i)
        self.model.objects.add(o)
        self.model.bound[o] = i
        self.model.rigged[o] = i
        self.add(f"rig(object {o}, mesh {i})", op)

    def send_pose(self) -> None:
        live = [o for o, m in self.model.rigged.items()
                if self.model.bound.get(o) == m and self.model.kinds.get(m) == P.MESH_KIND_TRIS]
        if not live:
            return
        o = self.rng.choice(live)
        pose, wait = _pose(self.rng, self.rig), self.rng.random() < 0.3
        self.add(f"send_pose({o})", lambda d: fa.send_pose(d, o, pose, wait=wait))

    def sync(self) -> None:
        self.add("sync", lambda d: d.sync())

    def hello(self) -> None:
        def op(d: Device) -> None:
            d.hello()
        self.add("hello", op)

    def reset(self) -> None:
        """Device.reset(): the device's scene cleared, and the Device's with it."""
        self.model = Model()
        self.add("reset", lambda d: d.reset())

    def build(self) -> List[Tuple[str, Op]]:
        self.upload_mesh(0)
        self.set_object(0, 0)
        self.set_camera()
        self.set_state()
        if self.rng.random() < 0.5:
            self.rig_object()
        edits = [self.upload_mesh, self.upload_texture, self.delete_mesh, self.set_object,
                 self.set_matrix, self.set_matrix, self.set_camera, self.set_light, self.set_state,
                 self.draw, self.draw, self.draw, self.send_pose, self.send_pose, self.sync, self.rig_object,
                 self.hello, self.reset]
        weights = [3, 2, 1, 4, 3, 3, 1, 2, 1, 3, 3, 3, 2, 2, 1, 1, 1, 0.3]
        for _ in range(self.rng.randint(8, 18)):
            self.rng.choices(edits, weights)[0]()
        self.draw()
        return self.ops


def scenario(seed: int) -> List[Tuple[str, Op]]:
    return Builder(seed).build()


@dataclass
class Outcome:
    image: Optional[np.ndarray]
    error: Optional[BaseException]
    resets: int
    frames: int


def _alarm(signum: int, frame: Optional[FrameType]) -> None:
    raise RunTimeout(f"the run took longer than {RUN_SECONDS} s")


def run(ops: List[Tuple[str, Op]], reset_after: int = 0, usr1_before: int = -1) -> Outcome:
    """The sequence on a fresh simulator, then capture(); a reset after reset_after frames the
    device handled, or SIGUSR1 before op usr1_before. The run is bounded by RUN_SECONDS."""
    url = URL + (f"&reset-after={reset_after}" if reset_after else "")
    sent = [0]

    def count(_: bytes) -> None:
        sent[0] += 1
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, RUN_SECONDS)
    dev: Optional[Device] = None
    try:
        dev = Device.connect(url, on_send=count)
        try:
            for k, (_, op) in enumerate(ops):
                if k == usr1_before:
                    dev.transport.sim.signal(signal.SIGUSR1)  # type: ignore[attr-defined]
                op(dev)
            image = dev.capture()
        except LinkIOError as e:
            return Outcome(None, e, dev.resets_seen, sent[0])
        return Outcome(image, None, dev.resets_seen, sent[0])
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        if dev is not None:
            dev.close()


def injections(seed: int, frames: int, ops: int) -> Iterator[Tuple[int, int]]:
    """(reset_after, usr1_before) pairs: a reset after some frames, and every third time a
    SIGUSR1 too (one a simulator)."""
    rng = random.Random(seed * 7919 + 1)
    for k in range(RESETS_PER_SEED):
        yield rng.randint(2, frames), (rng.randrange(1, ops) if k % 3 == 2 else -1)


def check(seed: int) -> None:
    ops = scenario(seed)
    labels = [lbl for lbl, _ in ops]
    base = run(ops)
    assert base.error is None and base.image is not None, f"seed {seed}: without a reset: {base.error}"
    for reset_after, usr1 in injections(seed, base.frames, len(ops)):
        where = f"seed {seed}, reset-after {reset_after}, SIGUSR1 before op {usr1}, ops {labels}"
        try:
            got = run(ops, reset_after, usr1)
        except (Exception, RunTimeout) as e:  # a raw exception, a hang, another error class
            pytest.fail(f"{where}: {type(e).__name__}: {e}")
        if got.error is not None:
            assert got.resets >= 1 and promised(str(got.error), labels), f"{where}: {got.error!r}"
            continue
        assert got.image is not None
        diff = np.argwhere(np.any(got.image != base.image, axis=2))
        assert not len(diff), (f"{where}: resets {got.resets}: {len(diff)} pixels differ from the run "
                               f"without a reset, first at {diff[0].tolist()}")


@pytest.mark.parametrize("seed", range(SEED0, SEED0 + SEEDS))
def test_reset_leaves_the_frame_of_the_run_without_one(seed: int) -> None:
    require(sim_binary().exists(), f"simulator not built: {sim_binary()}")
    check(seed)


def test_scenarios_are_seeded() -> None:
    """The same seed draws the same calls (a failure replays), another seed others."""
    assert [lbl for lbl, _ in scenario(3)] == [lbl for lbl, _ in scenario(3)]
    assert [lbl for lbl, _ in scenario(3)] != [lbl for lbl, _ in scenario(4)]


def test_only_promised_errors_pass() -> None:
    """The check of a LinkIOError's text: what the docstring names, nothing else."""
    ops = ["rig(object 0, mesh 1)", "delete_mesh(1)"]
    assert promised("after a device reset: the rig of object 0 (for mesh 1) was not sent again: x", ops)
    assert promised("after a device reset: object 2 was not sent again: mesh 1 is gone; and the "
                    "texture of object 3 was not sent again: id 0 now holds a mesh", ops)
    assert not promised("after a device reset: object 2 was not sent again: x", ops[:1])
    assert not promised("after a device reset: SET_MATRIX (seq 4), sent earlier, never acknowledged; x", ops)
    assert not promised("the device was reset 3 times during one call", ops)

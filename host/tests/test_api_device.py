"""fixel.api.Device against a scripted device (host/tests/fakedevice.py): refusals and answers
the simulator gives only in rare states, or never."""
from __future__ import annotations

import struct
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np
import pytest

from animrig import arm_json, write_json
from fakedevice import FakeDevice, Reply, ResettingDevice, hello_info
from fixel import anim as fa
from fixel import matrix as Mx
from fixel import protocol as P
from fixel.api import Device
from fixel.errors import LinkIOError, LinkTimeout, UsageError, VerifyError
from fixel.link import DeviceError, DeviceReset
from fixel.mesh import Mesh, quantize
from fixel.rigstate import SET_BIND, SET_BONES, SET_SKELETON, SET_WEIGHTS


class RefusingDevice(FakeDevice):
    """Refuses the request types in `refuse` with ERROR `code`, counting them in its ACKs as
    the device does; MESH_WRITE without an open upload is refused with E_STATE."""

    def __init__(self, refuse: List[int], code: int = P.E_NO_MEMORY) -> None:
        super().__init__(hello_info())
        self.open = False
        self.answers = {P.MESH_STATUS: lambda f: P.MeshStatus(struct.unpack("<H", f.payload)[0]).pack(),
                        P.MESH_CREATE: lambda f: self._create(f, refuse, code),
                        P.MESH_WRITE: lambda f: None if self.open else self._error(f, P.E_STATE),
                        P.STATS: struct.pack("<HH", 0, 0)}

    def _error(self, f: P.Frame, code: int) -> Tuple[int, bytes]:
        self.error_count += 1
        return (P.ERROR, P.ErrorReply(code, f.type, "refused").pack())

    def _create(self, f: P.Frame, refuse: List[int], code: int) -> Optional[Reply]:
        self.open = f.type not in refuse
        return None if self.open else self._error(f, code)


def test_refused_upload_leaves_no_stale_errors() -> None:
    """A MESH_CREATE the device refuses (its store is full): the upload raises that refusal,
    and the calls after it work. The MESH_WRITEs were sent behind the CREATE without waiting,
    each refused in turn, and the next calls raised those, one each."""
    fake = RefusingDevice([P.MESH_CREATE])
    dev = Device(fake)
    with pytest.raises(DeviceError) as err:
        dev.upload_mesh(0, bytes(5000))
    assert err.value.code == P.E_NO_MEMORY and err.value.req_type == P.MESH_CREATE
    assert dev.stats() == {}
    dev.sync()


class StoreDevice(FakeDevice):
    """Keeps one upload as the device's mesh store does (app_scene.c mesh_write): a MESH_WRITE
    must be at the next offset, else E_OFFSET; the one at offset `lose` is refused once (its
    data lost, as when another host's write took the offset); MESH_COMMIT of an incomplete
    upload is E_STATE. Every refusal is counted in the ACKs."""

    def __init__(self, lose: int) -> None:
        super().__init__(hello_info())
        self.lose, self.next, self.size = lose, 0, 0
        self.answers = {P.MESH_STATUS: lambda f: P.MeshStatus(struct.unpack("<H", f.payload)[0]).pack(),
                        P.MESH_CREATE: self._create, P.MESH_WRITE: self._write,
                        P.MESH_COMMIT: lambda f: None if self.next == self.size else self._error(f, P.E_STATE),
                        P.STATS: struct.pack("<HH", 0, 0)}

    def _error(self, f: P.Frame, code: int) -> Tuple[int, bytes]:
        self.error_count += 1
        return (P.ERROR, P.ErrorReply(code, f.type, "refused").pack())

    def _create(self, f: P.Frame) -> None:
        self.next, self.size = 0, P.MeshCreate.unpack(f.payload).size

    def _write(self, f: P.Frame) -> Optional[Reply]:
        w = P.MeshWrite.unpack(f.payload)
        if w.offset != self.next or w.offset == self.lose:
            self.lose = -1
            return self._error(f, P.E_OFFSET)
        self.next += len(w.data)
        return None


def test_refused_write_leaves_no_stale_errors() -> None:
    """A MESH_WRITE the device refuses in the middle of an upload: the upload raises that
    refusal, and the calls after it work. The WRITEs and the COMMIT behind it were refused in
    turn, and the next calls raised those, one each, or asked for the device's last error."""
    fake = StoreDevice(lose=3 * 1018)
    dev = Device(fake)
    with pytest.raises(DeviceError) as err:
        dev.upload_mesh(0, bytes(20000))
    assert err.value.code == P.E_OFFSET and err.value.req_type == P.MESH_WRITE
    assert fake.error_count > 1  # the writes behind it were refused too
    seen = len(fake.received)
    assert dev.stats() == {}
    dev.sync()
    # and a NOP: sync() asks for an ACK, whose error count covers the STATS answered by a reply
    assert [f.type for f in fake.received[seen:]] == [P.STATS, P.NOP]
    assert dev.upload_mesh(0, bytes(20000)).size == 20000


def _writes(frames: List[P.Frame], mesh_id: int) -> int:
    return sum(1 for f in frames if f.type == P.MESH_WRITE and struct.unpack_from("<H", f.payload)[0] == mesh_id)


def test_reset_while_the_scene_is_restored() -> None:
    """The device resets during an upload, and again while the scene set up before it (mesh
    0, an object) is being sent again: the second reset's DeviceReset escaped from the
    restoring to the caller. Now the restoring starts again, and the upload completes."""
    resets = [0]

    def reset(f: P.Frame, applied: List[P.Frame]) -> bool:
        # the first in the second chunk of mesh 1, the second in the second chunk of mesh 0
        # as it is restored
        if f.type == P.MESH_WRITE and _writes(applied, 1 if resets[0] == 0 else 0) == 1 and resets[0] < 2:
            resets[0] += 1
            return True
        return False
    fake = ResettingDevice(reset)
    dev = Device(fake)
    dev.upload_mesh(0, bytes(3000))
    dev.set_object(2, 0)
    result = dev.upload_mesh(1, bytes(5000))
    assert resets[0] == 2 and dev.resets_seen == 2 and dev.link.session == fake.session
    assert result.resumed_from == 0
    types = [f.type for f in fake.applied]
    # the session after the second reset holds the whole scene: mesh 0 again, the object, mesh 1
    assert types.count(P.MESH_COMMIT) == 2 and P.SET_OBJECT in types
    assert _writes(fake.applied, 0) == 3 and _writes(fake.applied, 1) == 5
    dev.sync()


def test_device_that_keeps_resetting_fails_clearly() -> None:
    """A device that resets whenever the scene is being restored: a LinkIOError that says so
    after a bounded number of resets, not a bare DeviceReset."""
    armed = [False]
    fake = ResettingDevice(lambda f, applied: armed[0] and (f.type == P.SET_OBJECT or (
        f.type == P.MESH_WRITE and _writes(applied, 0) == 1)))
    dev = Device(fake)
    dev.upload_mesh(0, bytes(3000))
    armed[0] = True
    with pytest.raises(LinkIOError, match=r"reset 3 times during one call \(the last while its scene "
                                          r"was being restored\); giving up") as err:
        dev.set_object(2, 0)
        dev.sync()
    assert not isinstance(err.value, DeviceReset) and dev.resets_seen == 3


def _armed_reset(typ: int) -> "tuple[List[bool], ResettingDevice]":
    """A ResettingDevice that resets once, on the first request of type typ after armed[0]."""
    armed = [False]

    def reset(f: P.Frame, applied: List[P.Frame]) -> bool:
        if armed[0] and f.type == typ:
            armed[0] = False
            return True
        return False
    return armed, ResettingDevice(reset)


def test_pipelined_draw_taken_by_a_reset_is_drawn_again() -> None:
    """draw(wait=False), then a reset before the device acknowledged it: the scene was sent
    again, but the DRAW_FRAME was dropped without a word, so the frame the caller asked for
    was never drawn. Now it is drawn once the scene is back, before the next call goes on."""
    armed, fake = _armed_reset(P.DRAW_FRAME)
    dev = Device(fake)
    dev.upload_mesh(0, bytes(3000))
    dev.set_object(2, 0)
    armed[0] = True
    dev.draw(wait=False)
    dev.set_matrix(2, np.eye(4))  # pipelined behind the draw: the reset takes it too
    dev.sync()
    assert dev.resets_seen == 1 and dev.link.session == fake.session
    types = [f.type for f in fake.applied]
    assert types.count(P.DRAW_FRAME) == 1 and types.count(P.SET_MATRIX) == 1
    # the frame is drawn of the restored scene, the matrix set after the draw included
    assert types.index(P.DRAW_FRAME) > max(i for i, t in enumerate(types)
                                           if t in (P.SET_OBJECT, P.SET_MATRIX, P.MESH_COMMIT))


def test_draw_that_is_the_interrupted_call_is_drawn_once() -> None:
    """draw(wait=True) met by a reset runs again as the interrupted call: one frame, not two."""
    armed, fake = _armed_reset(P.DRAW_FRAME)
    dev = Device(fake)
    dev.upload_mesh(0, bytes(3000))  # restored: an object needs its mesh
    dev.set_object(2, 0)
    armed[0] = True
    dev.draw()
    assert dev.resets_seen == 1
    assert [f.type for f in fake.applied].count(P.DRAW_FRAME) == 1


def test_pipelined_request_the_scene_does_not_hold_is_named() -> None:
    """A pipelined request that is not part of the scene a Device restores (a message of a
    handler the Device does not know, 0x5E), taken by a reset: it was dropped without a word.
    Now the call that met the reset raises a LinkIOError naming it, after the scene is
    restored; the next calls work."""
    armed, fake = _armed_reset(0x5E)
    dev = Device(fake)
    dev.upload_mesh(0, bytes(3000))  # restored: an object needs its mesh
    dev.set_object(2, 0)
    armed[0] = True
    dev._command(0x5E, bytes(8))
    with pytest.raises(LinkIOError, match=r"after a device reset: 0x[0-9A-F]+ \(seq \d+\), sent earlier, never "
                                          r"acknowledged; the scene was sent again, these are not part of it") as err:
        dev.sync()
    assert not isinstance(err.value, DeviceReset)
    assert P.SET_OBJECT in [f.type for f in fake.applied]  # the scene is back
    dev.sync()
    dev.draw()


RIG = (SET_SKELETON, SET_BIND, SET_WEIGHTS, SET_BONES)


def _rigged(tmp_path: Path, typ: int) -> Tuple[List[bool], ResettingDevice, Device, fa.Rig]:
    """Mesh 0 and object 2 bound to it, the arm rig of animrig uploaded onto object 2 and
    posed, on a ResettingDevice armed to reset at the next request of type typ."""
    rig = fa.load(write_json(tmp_path / "arm.json", arm_json(3)))
    armed, fake = _armed_reset(typ)
    dev = Device(fake)
    dev.upload_mesh(0, quantize(rig.mesh))  # the weights' vertices: the restoring sends as many
    dev.set_object(2, 0)
    fa.upload(dev, 2, rig)
    assert rig.animation is not None
    fa.send_pose(dev, 2, rig.animation.sample(0.0), wait=True)
    armed[0] = True
    return armed, fake, dev, rig


def _sent(frames: List[P.Frame], typ: int) -> List[bytes]:
    return [f.payload for f in frames if f.type == typ]


def test_rig_sent_again_after_the_object_it_belongs_to(tmp_path: Path) -> None:
    """fixel.anim's skeleton, bind matrices, weights and pose were not part of the scene a
    Device sends again after a reset: the object was drawn rigid, the host none the wiser.
    Now they are sent again once its mesh is committed and the object bound to it, as they
    were sent, with the last pose, before the frame the reset took is drawn."""
    _, fake, dev, rig = _rigged(tmp_path, P.DRAW_FRAME)
    first = list(fake.applied)
    assert rig.animation is not None
    bent = rig.animation.sample(0.0).copy()
    bent[1][:4] = fa.quat_axis_angle((0, 0, 1), 90)
    fa.send_pose(dev, 2, bent, wait=True)
    sent = fake.applied[len(first):]
    dev.draw()
    assert dev.resets_seen == 1
    again = fake.applied
    types = [f.type for f in again]
    rig_at = [i for i, t in enumerate(types) if t in RIG]
    assert types[rig_at[0]] == SET_SKELETON
    assert min(rig_at) > max(types.index(P.MESH_COMMIT), types.index(P.SET_OBJECT))
    assert types.index(P.DRAW_FRAME) > max(rig_at)
    for typ in (SET_SKELETON, SET_BIND, SET_WEIGHTS):
        assert _sent(again, typ) == _sent(first, typ)
    assert _sent(again, SET_BONES) == _sent(sent, SET_BONES)  # the last pose only
    assert types.index(SET_WEIGHTS) > types.index(SET_BIND)


def test_pipelined_pose_taken_by_a_reset_is_sent_again(tmp_path: Path) -> None:
    """send_pose() (pipelined) taken by a reset: the next call raised a LinkIOError naming
    the SET_BONES, and the rig was gone. Now the rig is sent again with that pose."""
    _, fake, dev, rig = _rigged(tmp_path, SET_BONES)
    assert rig.animation is not None
    bent = rig.animation.sample(0.0).copy()
    bent[2][:4] = fa.quat_axis_angle((0, 0, 1), 45)
    fa.send_pose(dev, 2, bent)
    dev.sync()
    assert dev.resets_seen == 1
    assert _sent(fake.applied, SET_BONES) == [fa.pack_poses(2, 0, bent)]
    assert len(_sent(fake.applied, SET_SKELETON)) == 1


def test_rig_of_an_object_bound_elsewhere_is_named(tmp_path: Path) -> None:
    """Object 2 bound to another mesh after its rig was sent: it is drawn rigid, and would be
    skinned again once bound back; a reset takes that, and the rig cannot be sent again for
    the mesh it is bound to. The call that met the reset names it, once; the scene is back."""
    armed, fake, dev, _ = _rigged(tmp_path, P.DRAW_FRAME)
    armed[0] = False
    dev.upload_mesh(1, bytes(2000))
    dev.set_object(2, 1)
    armed[0] = True
    with pytest.raises(LinkIOError, match=r"after a device reset: the rig of object 2 \(for mesh 0\) was not "
                                          r"sent again: that object is bound to mesh 1: the object is drawn rigid"):
        dev.draw()
    assert not any(f.type in RIG for f in fake.applied) and P.SET_OBJECT in [f.type for f in fake.applied]
    dev.draw()
    fake.restart()
    dev.hello()  # forgotten: not named again
    dev.sync()


def test_reset_forgets_the_rigs(tmp_path: Path) -> None:
    """Device.reset() clears the device's scene, rigs included: none is sent again later."""
    _, fake, dev, _ = _rigged(tmp_path, P.DRAW_FRAME)
    dev.reset()
    dev.upload_mesh(0, bytes(3000))
    dev.set_object(2, 0)
    dev.draw()
    assert dev.resets_seen == 1 and not any(f.type in RIG for f in fake.applied)


def test_hello_to_a_device_found_reset_sends_the_scene_again() -> None:
    """hello() answered from a new session (the device was reset, a power cut between two
    calls): the Device went on as if its scene were still on the device, which had none, and
    drew nothing. Now the scene is sent again, as after a reset met by any call."""
    fake = ResettingDevice(lambda f, applied: False)
    dev = Device(fake)
    dev.upload_mesh(0, bytes(3000))
    dev.set_object(2, 0)
    dev.sync()
    fake.restart()
    dev.hello()
    assert dev.resets_seen == 1 and dev.link.session == fake.session
    types = [f.type for f in fake.applied]
    assert types.count(P.MESH_COMMIT) == 1 and P.SET_OBJECT in types
    dev.sync()


def test_hello_after_a_reset_took_a_pipelined_draw() -> None:
    """draw(wait=False) taken by a reset, then hello(): the next call raised RequestsLost for
    the DRAW_FRAME and the scene was gone. Now hello() restores the scene and draws the frame."""
    armed, fake = _armed_reset(P.DRAW_FRAME)
    dev = Device(fake)
    dev.upload_mesh(0, bytes(3000))  # restored: an object needs its mesh
    dev.set_object(2, 0)
    dev.sync()
    armed[0] = True
    dev.draw(wait=False)
    dev.hello()
    dev.sync()
    types = [f.type for f in fake.applied]
    assert dev.resets_seen == 1 and types.index(P.SET_OBJECT) < types.index(P.DRAW_FRAME)


def test_device_that_resets_whenever_connected_to_fails_clearly() -> None:
    """A device that resets at the NOP opening every connection: a LinkIOError after a
    bounded number of resets, not a bare DeviceReset."""
    with pytest.raises(LinkIOError, match=r"reset 3 times while it was being connected to; giving up") as err:
        Device(ResettingDevice(lambda f, applied: f.type == P.NOP))
    assert not isinstance(err.value, DeviceReset)


class DeafDevice(ResettingDevice):
    """A ResettingDevice that stops answering (takes no frame at all) at the first request of
    type `deaf_at` once armed, until .deaf is cleared."""

    def __init__(self, reset: Callable[[P.Frame, List[P.Frame]], bool]) -> None:
        super().__init__(reset)
        self.deaf_at: Optional[int] = None
        self.deaf = False

    def write(self, data: bytes) -> None:
        for f in P.FrameReader().feed(bytes(data)):
            self.deaf = self.deaf or f.type == self.deaf_at
            if not self.deaf:
                super().write(P.Frame(f.type, f.payload, f.session, f.seq, f.ack).encode())


@pytest.mark.parametrize("hello", [False, True])
def test_restoring_cut_short_by_a_timeout_is_done_by_the_next_call(hello: bool) -> None:
    """The device resets, and stops answering while the scene is being sent again (the mesh
    uploaded, its COMMIT unanswered): LinkTimeout. The next call raised that LinkTimeout again
    (the link kept the request that had timed out); after hello() the next raised RequestsLost
    for the MESH_COMMIT, and the calls after it went on with the scene half sent, mesh 0 never
    committed and object 2 never set. Now the next call, or hello(), opens the link again and
    sends the scene first."""
    fired = [False]

    def reset(f: P.Frame, applied: List[P.Frame]) -> bool:
        hit = f.type == P.SET_MATRIX and not fired[0]
        fired[0] |= hit
        if hit:
            fake.deaf_at = P.MESH_COMMIT
        return hit
    fake = DeafDevice(reset)
    dev = Device(fake)
    dev.link.max_tries = 2
    dev.upload_mesh(0, bytes(3000))
    dev.set_object(2, 0)
    dev.sync()
    dev.set_matrix(2, np.eye(4))
    with pytest.raises(LinkTimeout):
        dev.sync()
    fake.deaf, fake.deaf_at = False, None
    if hello:
        dev.hello()
    dev.draw()
    types = [f.type for f in fake.applied]
    # the COMMIT that timed out is sent again by the connection that resumes the restoring,
    # which then uploads the mesh in full again
    assert types.count(P.MESH_COMMIT) in (1, 2) and P.SET_OBJECT in types and P.SET_MATRIX in types
    assert len(types) - types[::-1].index(P.MESH_COMMIT) - 1 < types.index(P.SET_OBJECT)
    assert types.index(P.SET_OBJECT) < types.index(P.DRAW_FRAME)


def test_reply_of_another_type_refused() -> None:
    """STATS answered with a MESH_STATUS reply of a size STATS replies can have: it was taken
    for the counters."""
    fake = FakeDevice(answers={P.STATS: (P.MESH_STATUS | P.REPLY, struct.pack("<HH5I", 5, 0, 1, 2, 3, 4, 5))})
    dev = Device(fake)
    with pytest.raises(VerifyError, match="STATS was answered with MESH_STATUS_REPLY"):
        dev.stats()


def test_mesh_status_of_another_mesh_refused() -> None:
    """MESH_STATUS of mesh 1 answered with mesh 3's status: it was returned as mesh 1's, and an
    upload of mesh 1 resumed from mesh 3's offset."""
    other = P.MeshStatus(3, P.MESH_READY, P.MESH_KIND_TRIS, 100, 100, 0x1234, 100).pack()
    dev = Device(FakeDevice(answers={P.MESH_STATUS: other}))
    with pytest.raises(VerifyError, match="mesh 3.*mesh 1"):
        dev.mesh_status(1)


@pytest.mark.parametrize("typ,payload", [(P.READBACK, bytes(5)), (P.MESH_STATUS, bytes(23)),
                                         (P.STATS, struct.pack("<HH", 3, 0) + bytes(4))])
def test_reply_that_does_not_decode(typ: int, payload: bytes) -> None:
    """A reply too short for its header (READBACK under 12 bytes) or of the wrong size was a
    bare ProtocolError (exit 4: 'ProtocolError: Readback: 5 bytes, expected 12'), while the
    READBACK size check beside it was a VerifyError (exit 5)."""
    dev = Device(FakeDevice(answers={typ: payload}))
    call = {P.READBACK: dev.capture, P.MESH_STATUS: lambda: dev.mesh_status(0), P.STATS: dev.stats}[typ]
    with pytest.raises(VerifyError, match=P.type_name(typ)):
        call()


@pytest.mark.parametrize("call", [
    lambda d: d.set_object(8, 0), lambda d: d.set_object(70000, 0), lambda d: d.set_object(-1, 0),
    lambda d: d.set_object(0, 8), lambda d: d.set_object(0, 0, texture=8),
    lambda d: d.set_object(0, 0, texture=0xFFFF), lambda d: d.set_matrix(8, np.eye(4)),
    lambda d: d.set_matrix(1.0, np.eye(4)), lambda d: d.set_light(4), lambda d: d.set_light(300),
    lambda d: d.upload_mesh(8, bytes(8)), lambda d: d.upload_mesh(70000, bytes(8)),
    lambda d: d.upload_texture(8, np.zeros((4, 4, 3), np.uint8)), lambda d: d.mesh_status(-1),
    lambda d: d.delete_mesh(1 << 16)])
def test_ids_out_of_range_refused(call: Callable[[Device], None]) -> None:
    """Ids past the device's limits (HELLO_INFO: 8 meshes, 8 objects, 4 lights here) went out
    and were refused by the device, pipelined ones a few calls later; past their field (u16,
    u8) they escaped as a bare struct.error ('ushort format requires 0 <= number <= 65535')."""
    fake = FakeDevice(hello_info(max_meshes=8, max_objects=8, max_lights=4))
    dev = Device(fake)
    with pytest.raises(UsageError, match="out of range"):
        call(dev)
        dev.sync()
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]


@pytest.mark.parametrize("call", [
    lambda d: d.set_object(0, 0, color=(300, 0, 0)), lambda d: d.set_object(0, 0, color=-1),
    lambda d: d.set_object(0, 0, color=0x1000000), lambda d: d.set_object(0, 0, specular=(0, 0, 256)),
    lambda d: d.set_object(0, 0, color=(0.5, 0.5, 0.5)), lambda d: d.set_object(0, 0, color=(1, 2)),
    lambda d: d.set_light(0, (0, 0, 1), color=(-1, 0, 0)), lambda d: d.set_state(clear_color=(256, 0, 0)),
    lambda d: d.set_state(ambient=0x1FFFFFF)])
def test_colours_out_of_range_refused(call: Callable[[Device], None]) -> None:
    """A colour component past 255 was shifted into the next channel ((300, 0, 0) went out as
    0x012C0000), an integer past 0xFFFFFF or below 0 was masked (-1 was white), fractions were
    cut to 0."""
    fake = FakeDevice()
    dev = Device(fake)
    with pytest.raises(UsageError, match="colour"):
        call(dev)
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]


@pytest.mark.parametrize("colour", [True, np.True_, 0.5, None])
def test_colours_neither_number_nor_sequence_refused(colour: Any) -> None:
    """A bool, a float or None as a colour escaped from set_object and set_light as a bare
    TypeError ('bool' object is not iterable) instead of a UsageError naming the colour."""
    fake = FakeDevice()
    dev = Device(fake)
    with pytest.raises(UsageError, match="colour"):
        dev.set_object(0, 0, color=colour)
    with pytest.raises(UsageError, match="colour"):
        dev.set_light(0, color=colour)
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]


def test_colour_as_numpy_integer() -> None:
    """np.int64(0xFF8000) (a colour taken from an array) failed with a bare IndexError."""
    fake = FakeDevice()
    Device(fake).set_object(0, 0, color=np.int64(0xFF8000),
                            specular=np.array([1, 2, 3], np.uint8))
    obj = P.SetObject.unpack(fake.received[-1].payload)
    assert (obj.color, obj.specular) == (0xFF8000, 0x010203)


@pytest.mark.parametrize("image,match", [
    (np.full((4, 4, 3), 0.5), "float64"), (np.full((4, 4, 3), 300, np.uint16), "0..255"),
    (np.full((4, 4, 3), -1, np.int16), "0..255"), (np.zeros((4, 6, 3), np.uint8), "width 6"),
    (np.zeros((2048, 1, 3), np.uint8), "height 2048")])
def test_texture_images_checked(image: np.ndarray, match: str) -> None:
    """A float image (0..1) was cut to 0, a black texture; uint16 values past 255 wrapped (300
    to 44); a side that is not a power of two up to 1024 was a bare ProtocolError (exit 4)."""
    fake = FakeDevice()
    dev = Device(fake)
    with pytest.raises(UsageError, match=match):
        dev.upload_texture(0, image)
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]


def test_texture_of_small_integers_taken() -> None:
    """An int64 image of values 0..255 (numpy's default integer) is the same texture as uint8."""
    fake = FakeDevice(answers={P.MESH_STATUS: P.MeshStatus().pack()})
    img = np.arange(48, dtype=np.int64).reshape(4, 4, 3) * 5
    up = Device(fake).upload_texture(0, img)
    blob = P.texture_blob(4, 4, P.TEX_RGB565, b"".join(
        struct.pack("<H", ((r >> 3) << 11) | ((g >> 2) << 5) | (b >> 3)) for r, g, b in img.reshape(-1, 3)))
    assert up.crc == P.crc32(blob)


ZERO15 = [0] * 15
EYE_Q16 = [65536 if i % 5 == 0 else 0 for i in range(16)]


@pytest.mark.parametrize("call,match", [
    (lambda d: d.set_matrix(0, [65536.5] + ZERO15, q16=True), "q16 entry 0"),
    (lambda d: d.set_matrix(0, [1 << 31] + ZERO15, q16=True), "q16 entry 0"),
    (lambda d: d.set_matrix(0, ZERO15 + [-(1 << 31) - 1], q16=True), "q16 entry 15"),
    (lambda d: d.set_matrix(0, [1 << 70] + ZERO15, q16=True), "q16 entry 0"),
    (lambda d: d.set_matrix(0, [float("nan")] + ZERO15, q16=True), "q16 entry 0"),
    (lambda d: d.set_matrix(0, list(range(12)), q16=True), "16 integers"),
    (lambda d: d.set_matrix(0, np.full((4, 4), np.inf)), "finite"),
    (lambda d: d.set_matrix(0, np.diag([1.0, 1, 1, 40000])), "40000"),
    (lambda d: d.set_matrix(0, np.eye(3)), "4x4"),
    (lambda d: d.set_matrix(0, [["a"] * 4] * 4), "numbers"),
    (lambda d: d.set_camera(np.eye(4), np.full((4, 4), np.nan)), "projection")])
def test_matrix_values_checked(call: Callable[[Device], None], match: str) -> None:
    """q16=True cast the values to int64: 65536.5 went out as 65536, a value past int32 was a
    bare struct.error, past int64 an OverflowError. A float matrix with NaN, inf or a value
    outside Q16.16 (40000) was a ValueError or ProtocolError (exit 4), as was a wrong shape."""
    fake = FakeDevice()
    with pytest.raises(UsageError, match=match):
        call(Device(fake))
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]


def test_q16_matrix_of_whole_numbers_taken() -> None:
    """Q16.16 integers as an int64 or uint32 array, or as floats of whole values, go out as they are."""
    fake = FakeDevice()
    dev = Device(fake)
    eye = (np.eye(4) * 65536).T.reshape(16)
    for m in (eye, eye.astype(np.int64), eye.astype(np.uint32).reshape(4, 4)):
        dev.set_matrix(0, m, q16=True)
        assert P.SetMatrix.unpack(fake.received[-1].payload).m == [int(v) for v in eye]


@pytest.mark.parametrize("call,match", [
    (lambda d: d.set_matrix(0, Mx.scale(256, 1, 1)), r"model matrix: entry \[0\]\[0\] = 256 .*3x3 part below 256"),
    (lambda d: d.set_matrix(0, Mx.rotate(30, (0, 0, 1)) * 300), r"model matrix: entry \[0\]\[0\]"),
    (lambda d: d.set_matrix(0, Mx.translate(0, 0, -16384)), r"entry \[2\]\[3\] = -16384 .*translation below 16384"),
    (lambda d: d.set_matrix(0, Mx.perspective(60, 1, 0.1, 100)), r"entry \[3\]\[2\] = -1 .*affine"),
    (lambda d: d.set_camera(Mx.scale(1, 1, 2) * 2, Mx.identity()), r"view matrix: entry \[3\]\[3\] = 2 .*affine"),
    (lambda d: d.set_camera(Mx.translate(20000, 0, 0), Mx.identity()), r"view matrix: entry \[0\]\[3\]"),
    (lambda d: d.set_camera(Mx.identity(), Mx.perspective(0.2, 1, 0.1, 100)), r"projection: entry \[0\]\[0\] = 572"),
    (lambda d: d.set_camera(EYE_Q16, [0] * 15 + [-(1 << 31)], q16=True), r"projection: entry \[3\]\[3\]")])
def test_matrices_the_device_refuses_checked(call: Callable[[Device], None], match: str) -> None:
    """Matrices the device refuses (PROTOCOL.md Ranges: model and view affine, 3x3 part below
    256, translation below 16384, projection entries below 256) went out and came back as
    E_ARG, a pipelined SET_MATRIX a few calls later."""
    fake = FakeDevice()
    with pytest.raises(UsageError, match=match):
        call(Device(fake))
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]


@pytest.mark.parametrize("direction", [(1, 0), (0, 0, 1, 0), (0, 0, 0), (0, float("nan"), 1),
                                       (0, float("inf"), 0), ("x", 0, 0), 1.0])
def test_light_direction_checked(direction: object) -> None:
    """A direction of the wrong length was a bare struct.error, a scalar a TypeError, zero,
    NaN and inf a ValueError (exit 4)."""
    fake = FakeDevice()
    with pytest.raises(UsageError, match="light direction"):
        Device(fake).set_light(0, direction)  # type: ignore[arg-type]
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]


@pytest.mark.parametrize("direction,sent", [((1e200, 0, 0), [65536, 0, 0]), ((0, -1e-320, 0), [0, -65536, 0]),
                                            ((1e300, 1e300, 0), [46341, 46341, 0]), ((0, 0, 2), [0, 0, 65536])])
def test_light_direction_of_any_length_normalized(direction: Tuple[float, float, float],
                                                  sent: List[int]) -> None:
    """A huge direction was refused ('must be a finite non-zero vector'): its norm overflowed to
    inf; a tiny one too, its norm 0."""
    fake = FakeDevice()
    Device(fake).set_light(0, direction)
    assert P.SetLight.unpack(fake.received[-1].payload).dir == sent


@pytest.mark.parametrize("field,value,match", [
    ("shininess", 256, "0..255"), ("shininess", -1, "0..255"), ("shininess", 16.5, "0..255"),
    ("shade", 3, "2 lit"), ("shade", 300, "2 lit"), ("cull", 3, "2 front"), ("cull", -1, "2 front"),
    ("persp", 3, "2 affine"), ("persp", 256, "2 affine"), ("depth_test", 2, "True or False"),
    ("depth_write", -1, "True or False"),
    # visible="no" went out as a visible object; an array depth flag was a bare ValueError
    ("visible", "no", "True or False"), ("visible", 2, "True or False"),
    ("depth_test", np.array([1, 0]), "True or False"), ("depth_write", [1], "True or False")])
def test_material_fields_checked(field: str, value: object, match: str) -> None:
    """shininess, shade, cull and persp past their u8 field were a bare struct.error; shade,
    cull or persp 3 (outside render.h's enums as the device takes them) and depth_test 2 went
    out and were refused by the device (E_ARG) a few calls later; shininess 16.5 was cut to 16."""
    fake = FakeDevice()
    with pytest.raises(UsageError, match=f"{field} .*{match}"):
        Device(fake).set_object(0, 0, **{field: value})  # type: ignore[arg-type]
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]


@pytest.mark.parametrize("call,match", [
    (lambda d: d.readback(30, 0, 4, 4), "rectangle 30,0 4x4"), (lambda d: d.readback(0, 0, 0, 4), "rectangle"),
    (lambda d: d.readback(-1, 0, 4, 4), "rectangle"), (lambda d: d.readback(0, 12, 4, 5), "rectangle"),
    (lambda d: d.readback(0.5, 0, 4, 4), "rectangle"),
    # uint8 250 + 10 wrapped to 4, inside the panel: an OverflowError after a RuntimeWarning
    (lambda d: d.readback(np.uint8(250), 0, np.uint8(10), 4), "rectangle 250,0 10x4 is not whole pixels"),
    (lambda d: d.readback(np.int8(-100), 0, np.int8(-100), 4), "rectangle -100,0 -100x4"),
    (lambda d: d.upload_texture(0, np.zeros((4, 4), np.uint8)), r"\(h, w, 3\)"),
    (lambda d: d.upload_texture(0, np.zeros((4, 4, 4), np.uint8)), r"\(h, w, 3\)")])
def test_readback_and_texture_shapes_are_usage_errors(call: Callable[[Device], None], match: str) -> None:
    """A rectangle outside the panel (32x16 here) and a texture that is not (h, w, 3) were a
    ValueError, exit 4 in the CLI; a rectangle at x 0.5 went out as x 0, and its reply was a
    VerifyError (exit 5)."""
    fake = FakeDevice()
    with pytest.raises(UsageError, match=match):
        call(Device(fake))
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]


def _status_of_nothing(f: P.Frame) -> bytes:
    return P.MeshStatus(struct.unpack("<H", f.payload)[0]).pack()


def test_mesh_over_the_device_memory_is_a_usage_error() -> None:
    """A mesh larger than the device's mesh memory was a LinkIOError (exit 4), as if the link
    had failed."""
    fake = FakeDevice(hello_info(mesh_memory=1000))
    with pytest.raises(UsageError, match="2000 bytes exceeds the device's mesh memory"):
        Device(fake).upload_mesh(0, bytes(2000))
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]


def test_mesh_vertex_count_checked() -> None:
    """A mesh of more vertices than HELLO_INFO's max_vertices was uploaded in full and only
    refused by the device at MESH_COMMIT. One of max_vertices is taken."""
    four = Mesh(positions=np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]]), indices=np.array([[0, 1, 2]]))
    fake = FakeDevice(hello_info(max_vertices=3), answers={P.MESH_STATUS: _status_of_nothing})
    dev = Device(fake)
    with pytest.raises(UsageError, match="mesh of 4 vertices: this device takes 3"):
        dev.upload_mesh(0, quantize(four))
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]
    dev.upload_mesh(0, P.mesh_blob([[0, 0, 0]] * 3, [[0, 1, 2]]))
    assert fake.received[-1].type == P.MESH_COMMIT


@pytest.mark.parametrize("option,value", [("filter", 2), ("wrap", 2), ("filter", 256), ("wrap", -1)])
def test_texture_filter_and_wrap_checked(option: str, value: int) -> None:
    """filter or wrap 2 (render.h: filter 0 nearest, 1 bilinear; wrap 0 repeat, 1 clamp) was
    uploaded in full and refused at MESH_COMMIT; past the u8 field it was a bare struct.error."""
    fake = FakeDevice(answers={P.MESH_STATUS: _status_of_nothing})
    with pytest.raises(UsageError, match=f"{option} {value} is out of range"):
        Device(fake).upload_texture(0, np.zeros((4, 4, 3), np.uint8), **{option: value})  # type: ignore[arg-type]
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]


@pytest.mark.parametrize("features,kwargs,match", [
    (P.FEAT_TEXTURE, {}, "depth_test and depth_write .*no depth buffer"),
    (P.FEAT_TEXTURE, {"depth_test": False}, "no depth buffer"),
    (P.FEAT_DEPTH, {"texture": 1}, "texture: this device has no texture support")])
def test_features_the_device_lacks_refused(features: int, kwargs: Dict[str, Any], match: str) -> None:
    """A depth test or write on a device without a depth buffer (FXL_DEPTH_BITS 0, HELLO_INFO
    features bit 0 clear), or a texture on one without texturing (bit 2), went out and was
    refused by the device (E_ARG) a few calls later."""
    fake = FakeDevice(hello_info(features=features))
    dev = Device(fake)
    with pytest.raises(UsageError, match=match):
        dev.set_object(0, 0, **kwargs)
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]
    dev.set_object(0, 0, depth_test=False, depth_write=False)


@pytest.mark.parametrize("told", [True, False])
def test_refusal_named_by_a_reset_is_raised_after_the_restoring(told: bool) -> None:
    """A pipelined request refused just before a device reset (its ERROR in hand, or only
    counted by an ACK): DeviceReset named it (.refused, .unreported), Device dropped that and
    the caller never learnt the request had failed."""
    fired, refused = [False], [False]
    # the ERROR lost: the next call fetches the report (LAST_ERROR), and the device resets there
    at = P.DRAW_FRAME if told else P.LAST_ERROR

    def reset(f: P.Frame, applied: List[P.Frame]) -> bool:
        hit = f.type == at and not fired[0]
        fired[0] |= hit
        return hit
    fake = ResettingDevice(reset)
    err = P.ErrorReply(P.E_NO_OBJECT, P.SET_MATRIX, "unknown object id 2").pack()

    def refuse_once(f: P.Frame) -> Optional[Reply]:
        if refused[0]:
            return None
        refused[0] = True
        fake.error_count += 1
        return (P.ERROR, err) if told else None

    fake.answers[P.SET_MATRIX] = refuse_once
    dev = Device(fake)
    dev.set_light(0, (0.0, 0.0, 1.0))  # a scene to send again
    dev.sync()
    seq = dev.link.next_seq
    dev.set_matrix(2, np.eye(4))  # pipelined: refused
    if not told:
        dev.link.send(P.NOP)  # its ACK counts the refusal
        while dev.link.in_flight:
            dev.link._pump(0.05)  # noqa: SLF001 - only takes the ACKs in
    expected = DeviceError if told else LinkIOError
    with pytest.raises(expected) as raised:
        dev.draw()  # the device resets here
    assert dev.resets_seen == 1
    if told:
        assert (raised.value.seq, raised.value.req_type, raised.value.code) == (seq, P.SET_MATRIX, P.E_NO_OBJECT)
        assert "refused before a device reset" in str(raised.value)
    else:
        assert "1 request(s) sent earlier were refused before it" in str(raised.value)
    # the scene was sent again (the refused matrix, of an object not set up, is not part of it)
    assert [f.type for f in fake.applied if f.type in (P.SET_LIGHT, P.SET_MATRIX)] == [P.SET_LIGHT]
    dev.draw()  # said once


_AS_RAW = r"; to send it as it rounds, give fixel\.matrix\.to_q16\(m\) with q16=True$"


@pytest.mark.parametrize("call,match", [
    (lambda d: d.set_matrix(0, Mx.scale(1, 1e-6, 1)),
     r"^model matrix rounds to a singular one in Q16\.16: entry \[1\]\[1\] = 1e-06 becomes 0 .*: it "
     r"would be drawn flat or not at all" + _AS_RAW),
    (lambda d: d.set_matrix(0, Mx.rotate_xyz(20, 30, 0) @ Mx.scale(2e-5, 2e-5, 2e-5)),
     r"^model matrix loses its shape in Q16\.16: entry \[0\]\[2\] = 9\.39693e-06 becomes .*: it "
     r"would be drawn distorted" + _AS_RAW),
    (lambda d: d.set_camera(Mx.scale(1e-7, 1, 1), Mx.identity()),
     r"^view matrix rounds to a singular one in Q16\.16: entry \[0\]\[0\] = 1e-07 "),
    (lambda d: d.set_camera(Mx.identity(), Mx.ortho(-1e30, 1e30, -1, 1, -1, 1)),
     r"^projection rounds to a singular one in Q16\.16: entry \[0\]\[0\] = 1e-30 .*: the frame "
     r"would be drawn flat or not at all" + _AS_RAW),
    (lambda d: d.set_camera(Mx.identity(), np.zeros((4, 4))),
     r"^projection's x row is all zeros in Q16\.16: nothing would be drawn" + _AS_RAW),
    (lambda d: d.set_camera(Mx.identity(), np.diag([1.0, 1, 1, 0])),
     r"^projection's w, the last row is all zeros in Q16\.16"),
], ids=["model-singular", "model-distorted", "view-singular", "projection-singular",
        "projection-zeros", "projection-no-w"])
def test_matrices_rounding_breaks_refused(call: Callable[[Device], None], match: str) -> None:
    """set_matrix and set_camera sent what the scene loader refuses: a scale of 1e-6 rounded to
    a singular model matrix, a rotated scale of 2e-5 to a distorted one, a projection of zeros
    drew nothing, all without a word."""
    fake = FakeDevice()
    with pytest.raises(UsageError, match=match):
        call(Device(fake))
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]


def test_matrices_meant_as_they_are_sent() -> None:
    """A model matrix singular as given (a planar shadow) is sent; with q16=True the values go
    out as they are, even where rounding made them singular or a projection draws nothing."""
    fake = FakeDevice()
    dev = Device(fake)
    dev.set_matrix(0, np.diag([1.0, 0, 1, 1]))
    tiny = Mx.to_q16(Mx.scale(1, 1e-6, 1))
    dev.set_matrix(0, tiny, q16=True)
    assert P.SetMatrix.unpack(fake.received[-1].payload).m == tiny
    dev.set_camera(EYE_Q16, [0] * 16, q16=True)
    assert [f.type for f in fake.received][-3:] == [P.SET_MATRIX, P.SET_MATRIX, P.SET_CAMERA]


@pytest.mark.parametrize("mesh,match", [
    (Mesh(positions=np.array([[0, 0, 0], [0.5, 0, 0], [0, 0.7, 0]]), indices=np.array([[0, 1, 2]])),
     r"^the mesh's positions are float64, not Q16\.16 integers: give fixel\.mesh\.quantize\(mesh\)$"),
    ("cube.obj", r"^a mesh is a fixel\.mesh\.QuantizedMesh or a kind-1 blob \(bytes\), got str 'cube\.obj'$"),
    (None, r"^a mesh is a fixel\.mesh\.QuantizedMesh .*got NoneType None$")])
def test_upload_of_what_is_not_a_quantized_mesh_refused(mesh: Any, match: str) -> None:
    """A fixel.mesh.Mesh (float positions, not quantized) was uploaded with its positions cast
    to integers: 0.5 and 0.7 went out as 0 Q16.16 units, a mesh of zeros the device drew as
    nothing, without a word. A file name was a bare AttributeError."""
    fake = FakeDevice(answers={P.MESH_STATUS: _status_of_nothing})
    with pytest.raises(UsageError, match=match):
        Device(fake).upload_mesh(0, mesh)
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]


@pytest.mark.parametrize("kwargs,match", [
    ({"kind": 3}, r"^mesh kind 3 is out of range: the device takes 1 \(triangles\) or 2 \(a texture\)$"),
    ({"kind": 257}, r"^mesh kind 257 is out of range"),
    ({"kind": True}, r"^mesh kind True is out of range"), ({"kind": [1]}, r"^mesh kind \[1\] is out"),
    ({"mesh": bytes(7)}, r"^a blob of 7 bytes is shorter than its header: the device takes one of 8 bytes"),
    ({"mesh": bytes(11), "kind": P.MESH_KIND_TEXTURE}, r"^a blob of 11 bytes .* one of 12 bytes"),
    ({"mesh": b""}, r"^a blob of 0 bytes")])
def test_mesh_create_fields_checked(kwargs: Dict[str, Any], match: str) -> None:
    """MESH_CREATE went out with a kind the device does not know (refused: unknown mesh kind;
    past the u8 field a bare struct.error), or a size below the blob's header (refused: mesh
    size below the header size)."""
    fake = FakeDevice(answers={P.MESH_STATUS: _status_of_nothing})
    args: Dict[str, Any] = {"mesh": bytes(64), **kwargs}
    with pytest.raises(UsageError, match=match):
        Device(fake).upload_mesh(0, **args)
    assert [f.type for f in fake.received] == [P.HELLO, P.NOP]

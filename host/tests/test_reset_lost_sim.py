"""Scenes a Device cannot send again in full after a device reset, against the simulator: the
restoring sends what the device takes, the call that met the reset names the rest in a
LinkIOError (fixel.api's docstring), and the panel shows what it showed before the reset."""
from __future__ import annotations

from typing import Iterator

import numpy as np
import pytest

from animrig import arm_json
from fixel import anim as fa
from fixel import matrix as mx
from fixel import mesh as fmesh
from fixel import protocol as P
from fixel.api import Device
from fixel.errors import LinkIOError
from fixel.link import DeviceError
from simserver import SimServer

W, H = 64, 48


@pytest.fixture
def sim() -> Iterator[SimServer]:
    with SimServer(["--width", str(W), "--height", str(H), "--format", "rgb888"]) as s:
        yield s


def quad(x0: float, x1: float) -> bytes:
    """A rectangle from x0 to x1, y -0.8..0.8, with uvs."""
    q = [[int(x * 65536), int(y * 65536), 0] for x, y in ((x0, -0.8), (x1, -0.8), (x1, 0.8), (x0, 0.8))]
    uvs = [[0, 0], [65536, 0], [65536, 65536], [0, 65536]]
    return P.mesh_blob(q, [[0, 1, 2], [0, 2, 3]], uvs=uvs)


def two_objects(dev: Device) -> None:
    """Object 0 (mesh 0, left, textured by texture 2) and object 1 (mesh 1, right)."""
    dev.upload_mesh(0, quad(-0.9, -0.1))
    dev.upload_mesh(1, quad(0.1, 0.9))
    dev.upload_texture(2, np.full((4, 4, 3), (40, 200, 90), dtype=np.uint8))
    dev.set_object(0, 0, color=0xFFFFFF, cull=0, texture=2)
    dev.set_object(1, 1, color=0xFF4020, cull=0)
    dev.set_camera(mx.identity(), mx.ortho(-1, 1, -0.75, 0.75, -1, 1))
    dev.set_state(clear_color=0x101010, full_redraw=True)
    dev.draw()


@pytest.mark.parametrize("edit, named", [
    ("delete 1", r"object 1 was not sent again: mesh 1 is gone \(deleted, or never uploaded through this Device\)"),
    ("texture 1", r"object 1 was not sent again: id 1 now holds a texture"),
    ("delete 2", r"the texture of object 0 was not sent again: texture 2 is gone .*drawn untextured"),
    ("mesh 2", r"the texture of object 0 was not sent again: id 2 now holds a mesh"),
])
def test_object_whose_mesh_or_texture_is_gone(sim: SimServer, edit: str, named: str) -> None:
    """An object's mesh or texture deleted (or its id given to a texture, a mesh) after
    SET_OBJECT: the device keeps the object (drawn without it), and a reset took it. The
    restoring sent the SET_OBJECT again as it was, the device refused it, and the call that
    met the reset raised that bare DeviceError (no committed triangle mesh / texture), the
    call itself not done. Now the object is left out (or sent untextured) and named; the
    frame is the one before the reset."""
    with Device.connect(sim.url) as dev:
        two_objects(dev)
        what, mesh_id = edit.split()
        if what == "delete":
            dev.delete_mesh(int(mesh_id))
        elif what == "texture":
            dev.upload_texture(int(mesh_id), np.zeros((2, 2, 3), dtype=np.uint8))
        else:
            dev.upload_mesh(int(mesh_id), quad(-0.2, 0.2))
        dev.draw()
        before = dev.capture()
        sim.reset_device()
        with pytest.raises(LinkIOError, match=r"^after a device reset: " + named):
            dev.draw()
        assert dev.resets_seen == 1
        assert np.array_equal(dev.capture(), before)
        dev.sync()  # said once


def test_rig_weights_past_a_smaller_mesh(sim: SimServer) -> None:
    """A rigged object's mesh replaced by one of fewer vertices: the device keeps the skin,
    which covers the new mesh, and draws it skinned. After a reset the restoring sent every
    weight again, the device refused those past the new mesh (E_RANGE 'vertices must lie
    below 4'), and the call raised that bare DeviceError. Now the weights the mesh has room
    for are sent, the rest named; the frame is the one before the reset."""
    rig = fa.from_json(arm_json(3))
    with Device.connect(sim.url) as dev:
        two_objects(dev)
        dev.upload_mesh(0, fmesh.quantize(rig.mesh, fmesh.IDENTITY_FIT))
        dev.set_matrix(0, mx.translate(-0.9, 0, 0) @ mx.scale(0.5, 0.5, 0.5))
        fa.upload(dev, 0, rig)
        assert rig.animation is not None
        bent = rig.animation.sample(0.0).copy()
        bent[0][:4] = fa.quat_axis_angle((0, 0, 1), 40)
        fa.send_pose(dev, 0, bent, wait=True)
        dev.upload_mesh(0, quad(0.0, 1.0))  # 4 vertices, the rig's 26 weights kept
        dev.draw()
        before = dev.capture()
        sim.reset_device()
        with pytest.raises(LinkIOError, match=r"^after a device reset: the weights of vertices 4\.\.25 of the "
                                              r"rig of object 0 were not sent again: mesh 0 now has 4 vertices"):
            dev.draw()
        assert dev.resets_seen == 1 and np.array_equal(dev.capture(), before)
        dev.sync()  # said once


def test_rig_whose_skin_slot_was_taken_over(sim: SimServer) -> None:
    """Object 1's rig, then object 1 bound to another mesh (its skin slot no longer live),
    then a rig for object 0: the device gives object 0 that slot, so object 1, bound back to
    the rig's mesh, is drawn rigid. The Device kept object 1's rig and sent it again after a
    reset: drawn skinned, unlike before the reset, and nothing said. Now it knows which slot
    the device took, and forgets that rig as the device did."""
    rig = fa.from_json(arm_json(3))
    arm = fmesh.quantize(rig.mesh, fmesh.IDENTITY_FIT)
    assert rig.animation is not None
    bent = rig.animation.sample(0.0).copy()
    bent[1][:4] = fa.quat_axis_angle((0, 0, 1), 90)
    with Device.connect(sim.url) as dev:
        two_objects(dev)
        dev.upload_mesh(2, arm)
        dev.upload_mesh(3, arm)
        for obj, mesh_id, y in ((1, 2, -0.5), (0, 3, 0.2)):
            dev.set_object(obj, mesh_id, color=0xFFFFFF, cull=0)
            dev.set_matrix(obj, mx.translate(-0.9, y, 0) @ mx.scale(0.4, 0.4, 0.4))
            fa.upload(dev, obj, rig)
            fa.send_pose(dev, obj, bent, wait=True)
            if obj == 1:
                dev.set_object(1, 1, color=0xFFFFFF, cull=0)  # its slot no longer live
        dev.set_object(1, 2, color=0xFFFFFF, cull=0)  # back: the slot is object 0's now
        dev.draw()
        before = dev.capture()
        sim.reset_device()
        dev.draw()
        assert dev.resets_seen == 1 and np.array_equal(dev.capture(), before)


def test_rig_whose_skeleton_another_device_sent(sim: SimServer) -> None:
    """A rig set up through one Device (another program, an earlier run), then the scene
    sent again through a second one that poses it (SET_BONES) without sending the skeleton:
    the device draws it skinned, but the second Device keeps no rig to send again. After a
    reset it was drawn rigid, and nothing said. Now the rig messages sent for an object
    whose SET_SKELETON this Device did not send are named after the restoring."""
    rig = fa.from_json(arm_json(3))
    arm = fmesh.quantize(rig.mesh, fmesh.IDENTITY_FIT)
    assert rig.animation is not None
    bent = rig.animation.sample(0.0).copy()
    bent[1][:4] = fa.quat_axis_angle((0, 0, 1), 90)

    def scene(dev: Device) -> None:
        dev.upload_mesh(0, arm)
        dev.set_object(0, 0, color=0xFFFFFF, cull=0)
        dev.set_matrix(0, mx.translate(-0.9, -0.5, 0) @ mx.scale(0.4, 0.4, 0.4))
        dev.set_camera(mx.identity(), mx.ortho(-1, 1, -0.75, 0.75, -1, 1))
        dev.set_state(clear_color=0x101010, full_redraw=True)

    with Device.connect(sim.url) as first:
        scene(first)
        fa.upload(first, 0, rig)
        assert rig.animation is not None
        fa.send_pose(first, 0, rig.animation.sample(0.0), wait=True)
    with Device.connect(sim.url) as dev:
        scene(dev)
        fa.send_pose(dev, 0, bent, wait=True)
        dev.draw()
        before = dev.capture()
        sim.reset_device()
        with pytest.raises(LinkIOError, match=r"after a device reset: the rig of object 0 was not sent "
                                              r"again: its SET_SKELETON was not sent through this Device"):
            dev.draw()
        assert dev.resets_seen == 1
        dev.draw()
        assert not np.array_equal(dev.capture(), before)  # drawn rigid, as said
        fa.upload(dev, 0, rig)
        fa.send_pose(dev, 0, bent, wait=True)
        dev.draw()
        assert np.array_equal(dev.capture(), before)


@pytest.mark.parametrize("set_up_after", [False, True])
def test_matrix_of_an_object_not_set_up_is_not_sent_again(sim: SimServer, set_up_after: bool) -> None:
    """set_matrix for an object this Device had not set up (the device refuses it: unknown
    object, raised by the next call) was kept and sent again by every restoring: refused
    again, the call that met the reset raised that DeviceError, its work not done. Set up
    afterwards, the object is drawn with the identity the device gives it, and the restoring
    sent it the refused matrix: another frame after the reset. Now such a matrix is not
    kept: the frame is the one before the reset."""
    with Device.connect(sim.url) as dev:
        two_objects(dev)
        dev.set_matrix(2, mx.translate(-1.0, 0.0, 0.5))  # in front of object 0
        with pytest.raises(DeviceError, match="unknown object id 2"):
            dev.sync()
        if set_up_after:
            dev.set_object(2, 1, color=0x2040FF, cull=0)
        dev.draw()
        before = dev.capture()
        sim.reset_device()
        dev.draw()
        assert dev.resets_seen == 1
        assert np.array_equal(dev.capture(), before)

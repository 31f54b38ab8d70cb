"""Picking and skeletal animation end to end against the simulator (fixel-sim serve): a rig
uploaded with fixel.anim, bent by SET_BONES, drawn where its bones put it and picked there,
and so again after a device reset; the device's error replies for a cycle, bad weights and a bone index out of range; and
`fixel pick X Y` / `fixel stream --anim` from the command line."""
from __future__ import annotations

import json
import struct
from pathlib import Path
from typing import Iterator, Optional, Tuple

import numpy as np
import pytest

from animrig import arm_json, write_json
from fixel import anim as fa
from fixel import matrix as mx
from fixel import mesh as fmesh
from fixel import pick as fp
from fixel.api import Device
from fixel.cli import main
from fixel.link import DeviceError
from fixel.rigstate import SET_BIND, SET_BONES, SET_SKELETON, SET_WEIGHTS
from simserver import SimServer

W, H = 128, 96


@pytest.fixture
def sim() -> Iterator[SimServer]:
    with SimServer(["--width", str(W), "--height", str(H), "--format", "rgb888"]) as s:
        yield s


def _scene(dev: Device, rig: fa.Rig) -> None:
    dev.reset()
    dev.upload_mesh(0, fmesh.quantize(rig.mesh, fmesh.IDENTITY_FIT))
    dev.set_object(0, 0, color=0xFFFFFF, shade=0)
    # orthographic, 24 px per unit, the arm's root at pixel (16, 48)
    cx = (W / 2 - 16) / 24
    dev.set_camera(mx.look_at((cx, 0, 5), (cx, 0, 0), (0, 1, 0)),
                   mx.ortho(-W / 48, W / 48, -H / 48, H / 48, 1, 10))
    dev.set_state(clear_color=0x000000, full_redraw=True)
    dev.sync()


def _px(x: float, y: float) -> Tuple[int, int]:
    return int(16 + x * 24), int(48 - y * 24)


def test_bend_draw_and_pick(sim: SimServer, tmp_path: Path) -> None:
    rig = fa.load(write_json(tmp_path / "arm.json", arm_json(3)))
    with Device.connect(sim.url) as dev:
        assert dev.info.features & (1 << 5), "the simulator announces the animation messages"
        _scene(dev, rig)
        fa.upload(dev, 0, rig)
        assert rig.animation is not None
        rest = rig.animation.sample(0.0)
        fa.send_pose(dev, 0, rest, wait=True)
        dev.draw()
        img = dev.capture()
        x, y = _px(2.5, 0)
        assert img[y, x].sum() > 600, "the straight arm covers (2.5, 0)"
        hit = fp.pick(dev, x, y)
        assert hit.object_id == 0 and abs(sum(hit.barycentric) - 1) < 1e-4
        assert abs(hit.point[0] - (x + 0.5 - 16) / 24) < 0.05
        # bend joint 1 by 90 degrees: bones 1 and 2 now point up from (1, 0)
        bent = rest.copy()
        bent[1][:4] = fa.quat_axis_angle((0, 0, 1), 90)
        fa.send_pose(dev, 0, bent, wait=True)
        dev.draw()
        img = dev.capture()
        assert img[_px(2.5, 0)[1], _px(2.5, 0)[0]].sum() == 0
        bx, by = _px(1.0, 1.5)
        assert img[by, bx].sum() > 600
        assert fp.pick(dev, *_px(2.5, 0)).object_id is None
        assert fp.pick(dev, bx, by).object_id == 0
        assert fp.pick(dev, bx, by, no_sphere=True).object_id == 0
        # the device skins as the host's double reference does: the centroid of the last
        # triangle, skinned on the host, is where the device finds that triangle
        ref = fa.skin_positions(rig, fa.compose(rig.skeleton, bent))
        last = rig.mesh.triangle_count - 1
        c = ref[rig.mesh.indices[last]].mean(axis=0)
        hit = fp.pick(dev, *_px(c[0], c[1]))
        assert hit.object_id == 0 and hit.triangle in (last - 1, last)
        assert abs(hit.point[0] - c[0]) < 0.05 and abs(hit.point[1] - c[1]) < 0.05


def _pending(dev: Device, rig: fa.Rig, bent: np.ndarray) -> None:
    """Rig messages that take effect apart from the last composition of the skin matrices: a
    bind matrix and a pose of a bone that is not the last (both wait for the next
    composition) and a skin matrix (mode 1, drawn at once)."""
    bind = rig.skeleton.inverse_bind[1:2].copy()
    bind[0][1, 3] -= 0.3
    dev._command(SET_BIND, fa.pack_bind(0, 1, bind), wait=True)
    pose = bent[0:1].copy()
    pose[0][:4] = fa.quat_axis_angle((0, 0, 1), -20)
    dev._command(SET_BONES, fa.pack_poses(0, 0, pose), wait=True)
    skin = mx.translate(0.0, -0.5, 0.0) @ fa.compose(rig.skeleton, bent)[2]
    dev._command(SET_BONES, fa.pack_matrices(0, 2, skin[None]), wait=True)


def _frame(dev: Device, x: int, y: int) -> Tuple[np.ndarray, Tuple[Optional[int], int]]:
    dev.draw()
    hit = fp.pick(dev, x, y)
    return dev.capture(), (hit.object_id, hit.triangle)


@pytest.mark.parametrize("pending", [False, True])
def test_rig_drawn_skinned_after_a_device_reset(sim: SimServer, tmp_path: Path, pending: bool) -> None:
    """The device resets once the rig is uploaded and bent: the Device sent the meshes,
    objects and camera again, but not the skeleton, weights or pose, so the arm was drawn
    straight (rigid) while the host went on as if it were skinned. Now the rig is sent again
    with the scene: the frames and the picking are those of the run without the reset, the
    messages still waiting for the next composition (pending) included: it composes them
    as it would have."""
    rig = fa.load(write_json(tmp_path / "arm.json", arm_json(3)))
    bx, by = _px(1.0, 1.5)
    with Device.connect(sim.url) as dev:
        _scene(dev, rig)
        fa.upload(dev, 0, rig)
        assert rig.animation is not None
        bent = rig.animation.sample(0.0).copy()
        bent[1][:4] = fa.quat_axis_angle((0, 0, 1), 90)
        fa.send_pose(dev, 0, bent, wait=True)
        if pending:
            _pending(dev, rig, bent)
        before = _frame(dev, bx, by)
        assert before[0][by, bx].sum() > 600 and before[1][0] == 0, "bent up from (1, 0)"
        compose = fa.pack_poses(0, 2, bent[2:3])  # the last bone: composes
        dev._command(SET_BONES, compose, wait=True)
        composed = _frame(dev, bx, by)
        fa.upload(dev, 0, rig)  # as before the first frame: a new skeleton starts afresh
        fa.send_pose(dev, 0, bent, wait=True)
        if pending:
            _pending(dev, rig, bent)
        sim.reset_device()
        after = _frame(dev, bx, by)
        assert dev.resets_seen == 1
        assert after[0][_px(2.5, 0)[1], _px(2.5, 0)[0]].sum() == 0, "drawn straight: the rig was lost"
        assert np.array_equal(after[0], before[0]) and after[1] == before[1]
        dev._command(SET_BONES, compose, wait=True)
        again = _frame(dev, bx, by)
        assert np.array_equal(again[0], composed[0]) and again[1] == composed[1]
        assert pending == (not np.array_equal(composed[0], before[0]))


def test_device_error_replies(sim: SimServer, tmp_path: Path) -> None:
    rig = fa.load(write_json(tmp_path / "arm.json", arm_json(3)))
    with Device.connect(sim.url) as dev:
        _scene(dev, rig)
        with pytest.raises(DeviceError, match="cycle in the bone hierarchy") as e:
            dev._command(SET_SKELETON, fa.pack_skeleton(0, [-1, 2, 1]), wait=True)
        assert e.value.code == 15
        dev._command(SET_SKELETON, fa.pack_skeleton(0, [-1, 0, 1]), wait=True)
        wq = fa.quantize_weights(rig.skin.weights)
        wq[3] = [200, 0, 0, 0]          # sums to 200 / 255
        with pytest.raises(DeviceError, match="do not sum to one: vertex 3"):
            dev._command(SET_WEIGHTS, fa.pack_weights(0, 0, rig.skin.joints[:8], wq[:8]), wait=True)
        j = rig.skin.joints[:8].copy()
        j[5] = [7, 0, 0, 0]
        wq = fa.quantize_weights(rig.skin.weights)
        wq[5] = [255, 0, 0, 0]
        with pytest.raises(DeviceError, match="bone index out of range: vertex 5"):
            dev._command(SET_WEIGHTS, fa.pack_weights(0, 0, j, wq[:8]), wait=True)
        with pytest.raises(DeviceError, match="pixel outside the panel"):
            dev._query(fp.PICK, struct.pack("<HHI", W, 0, 0))


def test_cli_pick_and_stream(sim: SimServer, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    rig_path = write_json(tmp_path / "arm.json", arm_json(3))
    assert main(["-q", "stream", "--anim", str(rig_path), "--port", sim.url, "--frames", "5",
                 "--rate", "0"]) == 0
    capsys.readouterr()
    # stream leaves the rig on screen; something is drawn at the centre row
    with Device.connect(sim.url, restore=False) as dev:
        img = dev.capture()
    ys, xs = np.nonzero(img.sum(axis=2) > 100)
    assert len(xs) > 50
    x, y = int(xs[len(xs) // 2]), int(ys[len(ys) // 2])
    assert main(["pick", str(x), str(y), "--json", "--port", sim.url]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["object"] == 0 and out["triangle"] is not None
    assert main(["pick", "0", "0", "--port", sim.url]) == 0
    assert "nothing" in capsys.readouterr().out
    assert main(["pick", str(W + 5), "0", "--port", sim.url]) == 2

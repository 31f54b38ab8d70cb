"""fixel.anim: glTF and JSON rigs, their checks, weight normalization, sampling, skinning
against an analytic pose, and the wire messages; `fixel stream --anim` refuses a bad rig
before it opens any device."""
from __future__ import annotations

import math
import re
import struct
import warnings
from pathlib import Path
from typing import Any, Callable, Dict, List

import numpy as np
import pytest

from animrig import BONE_LEN, arm_arrays, arm_json, write_gltf, write_json
from fixel import anim as fa
from fixel.cli import main


def test_gltf_rig_loads(tmp_path: Path) -> None:
    rig = fa.load(write_gltf(tmp_path / "arm.gltf"))
    assert rig.skeleton.parents == [-1, 0, 1]
    assert rig.mesh.vertex_count == 26
    np.testing.assert_allclose(rig.skin.weights.sum(axis=1), 1.0)
    np.testing.assert_allclose(rig.skeleton.inverse_bind[2][:3, 3], [-2 * BONE_LEN, 0, 0])
    assert rig.animation is not None and rig.animation.duration == pytest.approx(2.0)
    # halfway: 45 degrees about z for bones 1 and 2; the root keeps its rest pose
    p = rig.animation.sample(1.0)
    np.testing.assert_allclose(p[1][:4], [math.cos(math.pi / 8), 0, 0, math.sin(math.pi / 8)], atol=1e-6)
    np.testing.assert_allclose(p[0][:4], [1, 0, 0, 0], atol=1e-9)
    np.testing.assert_allclose(p[2][4:], [BONE_LEN, 0, 0], atol=1e-6)


def test_skinned_positions_follow_the_bones(tmp_path: Path) -> None:
    rig = fa.load(write_gltf(tmp_path / "arm.gltf"))
    assert rig.animation is not None
    poses = rig.animation.sample(2.0 - 1e-9, loop=False)        # 90 degrees at each joint
    out = fa.skin_positions(rig, fa.compose(rig.skeleton, poses))
    # the tip vertex (x = 3, y = -0.1), (1, -0.1) from bone 2's joint: joint 1 at (1, 0),
    # joint 2 at (1, 1), bone 2 turned half a turn, so the tip is (1, 1) + (-1, 0.1)
    tip = int(np.argmax(rig.mesh.positions[:, 0] - rig.mesh.positions[:, 1]))
    np.testing.assert_allclose(out[tip], [0.0, 1.1, 0.0], atol=1e-5)
    # rest pose: positions unchanged
    rest = fa.skin_positions(rig, fa.compose(rig.skeleton, rig.animation.sample(0.0)))
    np.testing.assert_allclose(rest, rig.mesh.positions, atol=1e-9)


def test_json_rig_and_loop_time(tmp_path: Path) -> None:
    rig = fa.load(write_json(tmp_path / "arm.json", arm_json(4)))
    assert rig.skeleton.parents == [-1, 0, 1, 2]
    assert rig.animation is not None
    a = rig.animation.sample(0.5)
    b = rig.animation.sample(0.5 + 2.0 * 1000)   # a thousand loops later: the same pose
    np.testing.assert_allclose(a, b, atol=1e-9)


def test_weights_not_summing_to_one(tmp_path: Path) -> None:
    pos, tris, j, w = arm_arrays(3)
    w = w.copy()
    w[7] *= 0.9
    with pytest.raises(fa.AnimError, match=r"vertex 7: skin weights sum to 0\.9, not 1"):
        fa.load(write_json(tmp_path / "bad.json", arm_json(3, weights=w)))
    with pytest.raises(fa.AnimError, match=r"arm\.gltf: vertex 7: skin weights sum to 0\.9"):
        fa.load(write_gltf(tmp_path / "arm.gltf", weights=w))
    w[7] = [1.2, -0.2, 0, 0]
    with pytest.raises(fa.AnimError, match=r"vertex 7: weights .* must be finite and >= 0"):
        fa.load(write_json(tmp_path / "neg.json", arm_json(3, weights=w)))


def test_bone_index_out_of_range(tmp_path: Path) -> None:
    pos, tris, j, w = arm_arrays(3)
    j = j.copy()
    j[4] = [5, 0, 0, 0]
    with pytest.raises(fa.AnimError, match=r"vertex 4: bone index 5 out of range \(the skeleton has 3 bones\)"):
        fa.load(write_json(tmp_path / "bad.json", arm_json(3, joints=j)))
    # an unused slot (weight 0) may hold anything
    j[4] = [j[4][0] if False else 0, 9, 0, 0]
    fa.check_skin(j, w, 3)


def test_cycles_and_parents(tmp_path: Path) -> None:
    with pytest.raises(fa.AnimError, match=r"cycle in the bone hierarchy: 1 -> 2 -> 1"):
        fa.load(write_json(tmp_path / "c.json", arm_json(3, parents=[-1, 2, 1])))
    with pytest.raises(fa.AnimError, match=r"bone 2: parent index 7 out of range"):
        fa.check_hierarchy([-1, 0, 7])
    with pytest.raises(fa.AnimError, match="cycle"):
        fa.check_hierarchy([0])          # its own parent
    with pytest.raises(fa.AnimError, match="at most 32"):
        fa.check_hierarchy([-1] * 33)
    fa.check_hierarchy([2, 0, -1, 2])    # any order is fine without a cycle
    assert fa.order([2, 0, -1, 2]) == [2, 0, 3, 1]


def test_quantized_weights_sum_exactly() -> None:
    rng = np.random.default_rng(7)
    w = rng.random((2000, 4)) * (rng.random((2000, 4)) > 0.3)
    w[w.sum(axis=1) == 0, 0] = 1
    w /= w.sum(axis=1, keepdims=True)
    for full in (255, 65535):
        q = fa.quantize_weights(w, full)
        assert (q.sum(axis=1) == full).all() and (q >= 0).all()
        assert np.abs(q / full - w).max() <= 1.0 / full + 1e-12


def test_wire_messages() -> None:
    sk = fa.pack_skeleton(3, [-1, 0, 0])
    assert sk == struct.pack("<HBB3b", 3, 3, 0, -1, 0, 0)
    m = np.eye(4)
    m[:3, 3] = [1.5, -2, 0.25]
    b = fa.pack_bind(1, 2, np.array([m]))
    vals = struct.unpack("<HBB12i", b)
    assert vals[:3] == (1, 2, 1) and vals[3:] == (65536, 0, 0, 0, 65536, 0, 0, 0, 65536, 98304, -131072, 16384)
    w = fa.pack_weights(0, 10, np.array([[1, 2, 0, 0]]), np.array([[200, 55, 0, 0]]))
    assert w == struct.pack("<HBBHH", 0, 0, 0, 10, 1) + bytes([1, 2, 0, 0, 200, 55, 0, 0])
    p = fa.pack_poses(0, 0, np.array([[2.0, 0, 0, 0, 1, 2, 3]]))   # quaternion renormalized
    assert struct.unpack("<HBBBBBB7i", p)[7:] == (65536, 0, 0, 0, 65536, 131072, 196608)
    # chunks fit the payload
    assert list(fa._chunks(10, 28, 8, 64)) == [(0, 2), (2, 2), (4, 2), (6, 2), (8, 2)]


def test_cli_refuses_bad_rig_before_any_device(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    bad = write_json(tmp_path / "cyc.json", arm_json(3, parents=[-1, 2, 1]))
    code = main(["stream", "--anim", str(bad), "--port", "socket://127.0.0.1:9", "--frames", "1"])
    assert code == 2
    assert "cycle in the bone hierarchy" in capsys.readouterr().err


@pytest.mark.parametrize("opts, named", [(["--spin"], "--spin does"),
                                         (["--format", "obj", "--no-fit"], "--format, --no-fit do"),
                                         (["--split"], "--split does")])
def test_cli_refuses_mesh_options_with_anim(tmp_path: Path, opts: List[str], named: str,
                                            capsys: pytest.CaptureFixture) -> None:
    """--anim plays the rig as its file defines it; --spin, --format, --no-fit and --split were
    taken and ignored without a word."""
    rig = write_json(tmp_path / "arm.json", arm_json(3))
    code = main(["stream", "--anim", str(rig), *opts, "--port", "socket://127.0.0.1:9",
                 "--frames", "1"])
    assert code == 2
    assert f"{named} not apply" in capsys.readouterr().err


def _arm_with(change: Callable[[Dict[str, Any]], object]) -> Dict[str, Any]:
    doc = arm_json(3)
    change(doc)
    return doc


@pytest.mark.parametrize("change, match", [
    (lambda d: d["bones"][1].update(parent=0.7), r"bones\[1\]\.parent: expected an integer, got 0\.7"),
    (lambda d: d["animation"]["tracks"][0].update(bone=1.5), r"track bone: expected an integer"),
    (lambda d: d["skin"]["joints"][0].__setitem__(0, 0.9), r"skin joints must be integer"),
    (lambda d: d["bones"].__setitem__(0, [1]), r"bones\[0\]: expected an object, got a list"),
    (lambda d: d["animation"]["tracks"][0]["keys"][0].update(time=10**400),
     r"animation track for bone 1 key 0 time: a number is too large \(beyond the double range\)"),
    (lambda d: d["animation"]["tracks"][1]["keys"][0].update(time=-1),
     r"arm\.json: bone 2: key time -1 is negative; key times are seconds from the "
     r"animation's start, >= 0"),
    (lambda d: d["bones"][1].update(translate=[4096, 0, 0]),
     r"arm\.json: bone 1: a translation key reaches 4096; the device takes bone translations "
     r"below 4096 \(SET_BONES\)"),
], ids=["parent", "track-bone", "joint", "bone-not-object", "huge-int", "time-negative",
        "pose-translation"])
def test_json_rig_bad_values(tmp_path: Path, change: Callable[[Dict[str, Any]], object], match: str) -> None:
    """Fractional indices were truncated (0.7 became bone 0); a bone that is not an object and
    an integer beyond the double range escaped as AttributeError and OverflowError; a negative
    key time (before the animation's start, which glTF refuses too) loaded; a bone translation
    of 4096 or more, which the device's SET_BONES refuses, loaded and failed only on the device."""
    with pytest.raises(fa.AnimError, match=match):
        fa.from_json(_arm_with(change), "arm.json")


@pytest.mark.parametrize("change, match", [
    (lambda d: d.pop("mesh"), r"\(top level\): missing key 'mesh'"),
    (lambda d: d.pop("skin"), r"\(top level\): missing key 'skin'"),
    (lambda d: d["skin"].pop("weights"), r"skin: missing key 'weights'"),
    (lambda d: d["mesh"].pop("indices"), r"mesh: missing key 'indices'"),
    (lambda d: d["animation"].pop("tracks"), r"animation: missing key 'tracks'"),
    (lambda d: d["animation"]["tracks"][1].pop("keys"),
     r"animation\.tracks\[1\]: missing key 'keys'"),
    (lambda d: d["animation"]["tracks"][0]["keys"][2].pop("time"),
     r"animation\.tracks\[0\]\.keys\[2\]: missing key 'time'"),
    (lambda d: d.update(skin=[]), r"skin: expected an object, got a list"),
    (lambda d: d.update(animation=None), r"animation: expected an object, got null"),
    (lambda d: d.update(bones=3), r"bones: expected a list, got a number"),
    (lambda d: d["animation"].update(tracks={}), r"animation\.tracks: expected a list, got an object"),
    (lambda d: d["animation"]["tracks"][0].update(keys={"time": 0}),
     r"animation\.tracks\[0\]\.keys: expected a list, got an object"),
    (lambda d: d["animation"]["tracks"][1]["keys"].__setitem__(1, [1, [0, 0, 1, 30]]),
     r"animation\.tracks\[1\]\.keys\[1\]: expected an object, got a list"),
], ids=["mesh", "skin", "weights", "indices", "tracks", "keys", "time", "skin-list",
        "animation-null", "bones-number", "tracks-object", "keys-object", "key-list"])
def test_json_rig_structure_named_by_path(change: Callable[[Dict[str, Any]], Any], match: str) -> None:
    """A key the format requires, missing, was "malformed animation JSON: KeyError('weights')";
    an object where a list belongs (or the other way round) a bare TypeError of Python's
    indexing; and "tracks": {} loaded as no tracks at all, without a word."""
    with pytest.raises(fa.AnimError, match=r"^arm\.json: " + match + "$"):
        fa.from_json(_arm_with(change), "arm.json")


@pytest.mark.parametrize("change, match", [
    (lambda d: d["bones"][1].update(translate=[10**400, 0, 0]), r"bones\[1\]\.translate"),
    (lambda d: d["bones"][2].update(bind_translate=[0, -10**400, 0]), r"bones\[2\]\.bind_translate"),
    (lambda d: d["animation"]["tracks"][1]["keys"][1].update(rotate=[0, 0, 1, 10**400]),
     r"animation track for bone 2 key 1 rotate"),
    (lambda d: d["skin"]["weights"].__setitem__(3, [10**400, 0, 0, 0]), r"skin weights"),
    (lambda d: d["skin"]["joints"].__setitem__(3, [10**400, 0, 0, 0]), r"skin joints"),
    (lambda d: d["animation"].update(duration=10**400), r"animation duration"),
], ids=["translate", "bind-translate", "rotate", "weights", "joints", "duration"])
def test_json_rig_integer_beyond_the_double_range_named(change: Callable[[Dict[str, Any]], Any],
                                                         match: str) -> None:
    """Python's json reads 10**400 as an exact integer; converting it to a double escaped as
    "malformed animation JSON: OverflowError('int too large to convert to float')"."""
    with pytest.raises(fa.AnimError, match=r"^arm\.json: " + match + r": a number is too large "
                                           r"\(beyond the double range\)$"):
        fa.from_json(_arm_with(change), "arm.json")


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan])
def test_json_rig_index_not_finite_named(value: float) -> None:
    """A parent of NaN or Infinity (both read by Python's json) escaped as a ValueError or
    OverflowError of int()."""
    with pytest.raises(fa.AnimError, match=r"^arm\.json: bones\[1\]\.parent: expected an "
                                           r"integer, got -?(inf|nan)$"):
        fa.from_json(_arm_with(lambda d: d["bones"][1].update(parent=value)), "arm.json")
    with pytest.raises(fa.AnimError, match=r"^arm\.json: animation track bone: expected an integer"):
        fa.from_json(_arm_with(lambda d: d["animation"]["tracks"][0].update(bone=value)), "arm.json")


def test_json_rig_top_level_not_an_object() -> None:
    with pytest.raises(fa.AnimError, match=r"^arm\.json: \(top level\): expected an object, got a list$"):
        fa.from_json([], "arm.json")


def test_json_rig_pose_translation_below_the_device_limit_loads() -> None:
    fa.from_json(_arm_with(lambda d: d["bones"][1].update(translate=[4095.99, 0, -4095.99])), "arm.json")


@pytest.mark.parametrize("change, match", [
    (lambda d: d["bones"][0].update(translate=[1.0]), r"bones\[0\]\.translate: expected 3 numbers, got \[1\.0\]"),
    (lambda d: d["bones"][1].update(bind_translate=[1.0]),
     r"bones\[1\]\.bind_translate: expected 3 numbers, got \[1\.0\]"),
    (lambda d: d["bones"][0].update(bind=[1.0] * 12) or d["bones"][0].pop("bind_translate"),
     r"bones\[0\]\.bind: expected 16 numbers"),
    (lambda d: d["animation"]["tracks"][0]["keys"][0].update(rotate=[0, 0, 1]),
     r"animation track for bone 1 key 0 rotate: expected 4 numbers, got \[0, 0, 1\]"),
    (lambda d: d["animation"]["tracks"][0]["keys"][0].update(translate=[1, 2, 3, 4]),
     r"animation track for bone 1 key 0 translate: expected 3 numbers"),
    (lambda d: d["animation"]["tracks"][0]["keys"][0].update(quat=[1, 0, 0, True])
     or d["animation"]["tracks"][0]["keys"][0].pop("rotate"),
     r"animation track for bone 1 key 0 quat: expected 4 numbers"),
], ids=["translate", "bind-translate", "bind", "rotate", "key-translate", "quat-bool"])
def test_json_rig_vectors_of_the_wrong_length(change: Callable[[Dict[str, Any]], Any], match: str) -> None:
    """A bone translate of one number loaded, and failed in the player (a bare ValueError of
    Animation.sample, once the device was open); a bind_translate of one number was taken
    for all three axes, a pose translate of 4 was kept whole."""
    d = arm_json(3)
    change(d)
    with pytest.raises(fa.AnimError, match=r"x\.json: " + match):
        fa.from_json(d, "x.json")


@pytest.mark.parametrize("change, match", [
    (lambda d: d["bones"][1].update(bind=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -5, 0, 0, 1]),
     r"bones\[1\]: both 'bind' and 'bind_translate' are given; a bone takes one"),
    (lambda d: d["animation"]["tracks"][1]["keys"][2].update(quat=[0, 0, 0, 1]),
     r"animation track for bone 2 key 2: both 'quat' and 'rotate' are given; a key takes one "
     r"rotation"),
], ids=["bind", "rotation"])
def test_json_rig_both_of_a_pair_refused(change: Callable[[Dict[str, Any]], Any], match: str) -> None:
    """A bone with both "bind" and "bind_translate" took "bind" and ignored the other; a key
    with both "quat" and "rotate" took "quat": the file said two things and one was dropped."""
    with pytest.raises(fa.AnimError, match=r"arm\.json: " + match):
        fa.from_json(_arm_with(change), "arm.json")


@pytest.mark.parametrize("duration", [None, 2.0])
def test_json_rig_track_without_keys_refused(duration: Any) -> None:
    """A track with "keys": [] raised "malformed animation JSON: IndexError" (the default
    duration is the last key time), or with a duration got as far as validate."""
    def change(d: Dict[str, Any]) -> None:
        d["animation"]["tracks"][1]["keys"] = []
        if duration is None:
            del d["animation"]["duration"]
    with pytest.raises(fa.AnimError, match=r"^arm\.json: animation track 1 \(bone 2\) has no "
                                           r"keys; a track takes one key or more"):
        fa.from_json(_arm_with(change), "arm.json")


def test_json_rig_bind_and_quat_alone_load() -> None:
    def change(d: Dict[str, Any]) -> None:
        del d["bones"][1]["bind_translate"]
        d["bones"][1]["bind"] = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -1, 0, 0, 1]
        key = d["animation"]["tracks"][1]["keys"][1]
        del key["rotate"]
        key["quat"] = [math.cos(math.radians(15)), 0, 0, math.sin(math.radians(15))]
    rig = fa.from_json(_arm_with(change), "arm.json")
    ref = fa.from_json(arm_json(3), "arm.json")
    np.testing.assert_allclose(rig.skeleton.inverse_bind, ref.skeleton.inverse_bind)
    assert rig.animation is not None and ref.animation is not None
    np.testing.assert_allclose(rig.animation.sample(1.0), ref.animation.sample(1.0), atol=1e-12)


def test_cli_json_rig_translate_of_one_number(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    d = arm_json(3)
    d["bones"][0]["translate"] = [1.0]
    bad = write_json(tmp_path / "bad.json", d)
    assert main(["stream", "--anim", str(bad), "--port", "socket://127.0.0.1:9", "--frames", "1"]) == 2
    assert "bad.json: bones[0].translate: expected 3 numbers" in capsys.readouterr().err


@pytest.mark.parametrize("duration", [0, 0.0, -2.0, math.nan, math.inf, -math.inf, True, "2"],
                         ids=["zero", "zero-float", "negative", "nan", "inf", "minus-inf", "bool",
                              "string"])
def test_json_rig_duration_not_a_loop_length_refused(duration: Any) -> None:
    """Animation.sample loops only over a duration above 0: 0, a negative one or NaN loaded,
    and the arm played its keys once and then stood still; inf never looped."""
    with pytest.raises(fa.AnimError, match=r"arm\.json: animation duration: expected a number "
                                           r"of seconds above 0 \(the loop's length\), got "):
        fa.from_json(_arm_with(lambda d: d["animation"].update(duration=duration)), "arm.json")


def test_json_rig_duration_loads_and_defaults_to_the_last_key(tmp_path: Path) -> None:
    anim = fa.from_json(_arm_with(lambda d: d["animation"].update(duration=2.5)), "arm.json").animation
    assert anim is not None and anim.duration == 2.5
    rig = fa.from_json(_arm_with(lambda d: d["animation"].pop("duration")), "arm.json")
    assert rig.animation is not None and rig.animation.duration == 2.0
    bad = tmp_path / "nan.json"
    bad.write_text(write_json(tmp_path / "ok.json", arm_json(3)).read_text()
                   .replace('"duration": 2.0', '"duration": NaN'))
    with pytest.raises(fa.AnimError, match=r"nan\.json: animation duration: .* got nan"):
        fa.load(bad)


def _still(d: Dict[str, Any], keys: str, duration: Any) -> None:
    a = d["animation"]
    if keys == "none":
        a["tracks"] = []
    else:
        for tr in a["tracks"]:
            tr["keys"] = [{**tr["keys"][1], "time": 0}]
    if duration is None:
        a.pop("duration")
    else:
        a["duration"] = duration


@pytest.mark.parametrize("keys", ["at-0", "none"])
def test_json_rig_still_pose_with_or_without_duration_0(keys: str) -> None:
    """Keys at time 0 only (or "tracks": []) loaded without a duration as a still pose of
    duration 0, but the same file with its duration written out, "duration": 0, was refused
    ("expected a number of seconds above 0"): both are a still pose."""
    rigs = [fa.from_json(_arm_with(lambda d: _still(d, keys, duration)), "arm.json")
            for duration in (None, 0, 0.0)]
    anims = [rig.animation for rig in rigs]
    for anim in anims:
        assert anim is not None and anim.duration == 0
    first = anims[0]
    assert first is not None
    for anim in anims:
        assert anim is not None
        np.testing.assert_allclose(anim.sample(0.0), anim.sample(1.7), atol=0)
        np.testing.assert_allclose(anim.sample(3.0), first.sample(3.0), atol=0)
    turned = 30 if keys == "at-0" else 0
    h = math.radians(turned) / 2
    second = anims[1]
    assert second is not None
    np.testing.assert_allclose(second.sample(5.0)[1][:4],
                               [math.cos(h), 0, 0, math.sin(h)], atol=1e-12)


def test_json_rig_duration_0_with_later_keys_refused() -> None:
    with pytest.raises(fa.AnimError, match=r"^arm\.json: animation duration: expected a number "
                                           r"of seconds above 0 \(the loop's length\), got 0; 0 "
                                           r"is a still pose, for keys at time 0 only$"):
        fa.from_json(_arm_with(lambda d: d["animation"].update(duration=0)), "arm.json")


def test_json_rig_key_after_duration_refused() -> None:
    """A duration of 1.5 s with keys at 0, 1 and 2 s loaded, and the loop started again
    before the key at 2 s, which was never played."""
    def shorter(d: Dict[str, Any]) -> None:
        d["animation"]["duration"] = 1.5
    with pytest.raises(fa.AnimError, match=r"arm\.json: animation track 0 \(bone 1\) key 2: "
                                           r"time 2 s is after the duration 1\.5 s"):
        fa.from_json(_arm_with(shorter), "arm.json")
    # a key at the duration itself ends the loop (the default duration is the last key time)
    rig = fa.from_json(_arm_with(lambda d: d["animation"].update(duration=2)), "arm.json")
    assert rig.animation is not None and rig.animation.duration == 2.0


def test_json_rig_two_tracks_for_one_bone_refused() -> None:
    """The later track replaced the first without a word (glTF loading refuses two channels
    on one target)."""
    def twice(d: Dict[str, Any]) -> None:
        d["animation"]["tracks"].append({"bone": 1, "keys": [{"time": 0, "rotate": [1, 0, 0, 45]}]})
    with pytest.raises(fa.AnimError, match=r"arm\.json: animation tracks 0 and 2 both animate "
                                           r"bone 1; a bone takes one track"):
        fa.from_json(_arm_with(twice), "arm.json")


@pytest.mark.parametrize("change, match", [
    (lambda d: d["skin"]["joints"][0].__setitem__(0, True),
     r"skin joints: expected integer bone indices, got a boolean"),
    (lambda d: d["skin"]["joints"][3].__setitem__(1, False),
     r"skin joints: expected integer bone indices, got a boolean"),
    (lambda d: d["skin"]["weights"][0].__setitem__(0, True), r"skin weights: expected numbers, got a boolean"),
    (lambda d: d["animation"]["tracks"][0]["keys"][1].update(time=True),
     r"animation track for bone 1 key 1 time: expected a number of seconds, got True"),
    (lambda d: d["animation"]["tracks"][0]["keys"][1].update(time="1"),
     r"animation track for bone 1 key 1 time: expected a number of seconds, got '1'"),
    (lambda d: d["mesh"]["indices"][0].__setitem__(1, True),
     r"indices\[0\]\[1\]: expected an integer, got a boolean \(true\)"),
], ids=["joint-true", "joint-false", "weight-true", "time-true", "time-string", "mesh-index-true"])
def test_json_rig_booleans_refused(change: Callable[[Dict[str, Any]], Any], match: str) -> None:
    """true was taken as joint index 1 (false as 0), as a weight of 1, as a key time of 1 s
    and as mesh vertex 1; a key time "1" as 1 s."""
    with pytest.raises(fa.AnimError, match=r"arm\.json: " + match):
        fa.from_json(_arm_with(change), "arm.json")


@pytest.mark.parametrize("change, match", [
    (lambda d: d["skin"]["joints"][0].__setitem__(0, "0"),
     r"skin joints: expected integer bone indices, got a string \('0'\) at \[0\]\[0\]"),
    (lambda d: d["skin"]["joints"][2].__setitem__(3, "1"),
     r"skin joints: expected integer bone indices, got a string \('1'\) at \[2\]\[3\]"),
    (lambda d: d["skin"]["weights"][1].__setitem__(1, "0.25"),
     r"skin weights: expected numbers, got a string \('0\.25'\) at \[1\]\[1\]"),
    (lambda d: d["skin"]["weights"][0].__setitem__(2, None),
     r"skin weights: expected numbers, got null at \[0\]\[2\]"),
    (lambda d: d["skin"]["joints"][0].__setitem__(1, {"bone": 1}),
     r"skin joints: expected integer bone indices, got an object at \[0\]\[1\]"),
], ids=["joint-string", "joint-string-later", "weight-string", "weight-null", "joint-object"])
def test_json_rig_skin_strings_refused(change: Callable[[Dict[str, Any]], Any], match: str) -> None:
    """numpy took the string "0" as joint 0 and "0.25" as a weight of 0.25 (host/ANIM.md says
    strings are refused); null became a weight of NaN."""
    with pytest.raises(fa.AnimError, match=r"arm\.json: " + match):
        fa.from_json(_arm_with(change), "arm.json")


def _pairs(rows: Any) -> Any:
    return [r[k:k + 2] for r in rows for k in (0, 2)]


@pytest.mark.parametrize("change, match", [
    (lambda d: d["skin"].update(joints=_pairs(d["skin"]["joints"])),
     r"skin joints\[0\]: expected a row of 4 integer bone indices \(one per vertex\), got 2 entries"),
    (lambda d: d["skin"].update(weights=[a + b for a, b in zip(d["skin"]["weights"][::2],
                                                                 d["skin"]["weights"][1::2])]),
     r"skin weights\[0\]: expected a row of 4 numbers \(one per vertex\), got 8 entries"),
    (lambda d: d["skin"].update(joints=[x for r in d["skin"]["joints"] for x in r]),
     r"skin joints\[0\]: expected a row of 4 integer bone indices \(one per vertex\), got a number"),
    (lambda d: d["skin"].update(weights=[[[x] for x in r] for r in d["skin"]["weights"]]),
     r"skin weights\[0\]: expected a row of 4 numbers \(one per vertex\), got a list among them"),
], ids=["joints-rows-of-2", "weights-rows-of-8", "joints-flat", "weights-nested"])
def test_json_rig_skin_rows_of_four(change: Callable[[Dict[str, Any]], Any], match: str) -> None:
    """reshape(-1, 4) merged two rows of 2 into one row of 4 (and split rows of 8), read a
    flat list as rows and dropped a level of nesting, so each of these loaded without a word."""
    with pytest.raises(fa.AnimError, match=r"arm\.json: " + match):
        fa.from_json(_arm_with(change), "arm.json")


@pytest.mark.parametrize("change, match", [
    (lambda d: d["bones"][1].update(tranlsate=[5, 0, 0]),
     r"bones\[1\]: unknown key 'tranlsate' \(allowed: parent, bind, bind_translate, translate\)"),
    (lambda d: d["bones"][0].update(rotate=[0, 0, 1, 90]), r"bones\[0\]: unknown key 'rotate'"),
    (lambda d: d["animation"]["tracks"][1]["keys"][2].update(rotation=[0, 0, 1, 45]),
     r"animation\.tracks\[1\]\.keys\[2\]: unknown key 'rotation' \(allowed: time, rotate, "
     r"quat, translate\)"),
    (lambda d: d["animation"]["tracks"][0].update(loop=False),
     r"animation\.tracks\[0\]: unknown key 'loop'"),
    (lambda d: d["animation"].update(durration=5), r"animation: unknown key 'durration'"),
    (lambda d: d["skin"].update(weight=[]), r"skin: unknown key 'weight'"),
    (lambda d: d["mesh"].update(colors=[[255, 0, 0]] * 26), r"mesh: unknown key 'colors'"),
    (lambda d: d.update(animations=[]), r"\(top level\): unknown key 'animations'"),
], ids=["bone-typo", "bone-rotate", "key-typo", "track", "animation", "skin", "mesh", "top"])
def test_json_rig_unknown_key_refused(change: Callable[[Dict[str, Any]], Any], match: str) -> None:
    """A key the format does not have was ignored without a word: a bone's misspelled
    "tranlsate" left it at its default, a key's "rotation" left it unrotated."""
    with pytest.raises(fa.AnimError, match=r"arm\.json: " + match):
        fa.from_json(_arm_with(change), "arm.json")


def test_json_rig_deep_skin_list_is_an_anim_error() -> None:
    """Joints nested a few hundred lists deep raised a bare RecursionError."""
    deep: Any = 0
    for _ in range(5000):
        deep = [deep]
    with pytest.raises(fa.AnimError, match=r"arm\.json: "):
        fa.from_json(_arm_with(lambda d: d["skin"].update(joints=deep)), "arm.json")


@pytest.mark.parametrize("old, new, match", [
    ('"translate": [1.0, 0, 0]', '"translate": [1.0, 0, 0], "translate": [0, 0, 0]',
     r"bones\[1\]: key 'translate' is given twice; JSON keeps only the last one"),
    ('"time": 1,', '"time": 1, "time": 0.5,',
     r"animation\.tracks\[0\]\.keys\[1\]: key 'time' is given twice"),
    ('"skin": {', '"skin": {"joints": [[0, 0, 0, 0]], ',
     r"skin: key 'joints' is given twice"),
    ('{"mesh": ', '{"bones": [], "mesh": ', r"\(top level\): key 'bones' is given twice"),
], ids=["bone-translate", "key-time", "skin-joints", "top-level"])
def test_json_rig_repeated_key_refused(tmp_path: Path, old: str, new: str, match: str) -> None:
    """json.loads kept the last of a repeated key: a bone's second "translate" replaced the
    first without a word (fixel.scene.load refuses them, and now rigs too)."""
    text = write_json(tmp_path / "ok.json", arm_json(3)).read_text()
    assert old in text
    p = tmp_path / "twice.json"
    p.write_text(text.replace(old, new, 1))
    with pytest.raises(fa.AnimError, match=r"twice\.json: " + match):
        fa.load(p)


@pytest.mark.parametrize("depth", [2000, 100_000])
def test_json_rig_nested_too_deeply(tmp_path: Path, depth: int) -> None:
    """json.loads raised a bare RecursionError, not an AnimError, for a file nested this deep
    (fixel.scene.load says "nested too deeply")."""
    p = tmp_path / "deep.json"
    p.write_text('{"mesh": ' + "[" * depth + "]" * depth + "}")
    with pytest.raises(fa.AnimError, match=r"deep\.json: invalid JSON: nested too deeply"):
        fa.load(p)


@pytest.mark.parametrize("joint, named", [(1e20, "1e+20"), (-(2.0 ** 64), "-1.84467e+19")])
def test_json_rig_huge_joint_named_as_given(joint: float, named: str) -> None:
    """A joint index beyond int64 was named as -9223372036854775808, the cast's result, not
    the file's number."""
    def change(d: Dict[str, Any]) -> None:
        d["skin"]["joints"][0] = [joint, 0, 0, 0]
    with pytest.raises(fa.AnimError, match=rf"arm\.json: vertex 0: bone index {re.escape(named)} "
                                           r"out of range \(the skeleton has 3 bones\)"):
        fa.from_json(_arm_with(change), "arm.json")


def test_json_rig_huge_joint_of_zero_weight_loads() -> None:
    def change(d: Dict[str, Any]) -> None:
        d["skin"]["joints"][0] = [0, 1e20, 0, 0]
    rig = fa.from_json(_arm_with(change), "arm.json")
    assert rig.skin.joints[0].tolist() == [0, 0, 0, 0]


def _key(d: Dict[str, Any], rotation: Dict[str, Any]) -> None:
    key = d["animation"]["tracks"][1]["keys"][1]
    key.pop("rotate")
    key.update(rotation)


@pytest.mark.parametrize("rotation, match", [
    ({"rotate": [0, 0, 0, 30]}, r"key 1 rotate: the axis \(0, 0, 0\) has no direction"),
    ({"rotate": [0, 0, 0, 0]}, r"key 1 rotate: the axis \(0, 0, 0\) has no direction"),
    ({"rotate": [math.nan, 0, 1, 30]}, r"key 1 rotate: \(nan, 0, 1, 30\) is not finite"),
    ({"rotate": [0, 0, 1, math.inf]}, r"key 1 rotate: \(0, 0, 1, inf\) is not finite"),
    ({"quat": [0, 0, 0, 0]}, r"key 1 quat: \(w x y z 0 0 0 0\) is zero or not finite"),
    ({"quat": [1, math.nan, 0, 0]}, r"key 1 quat: \(w x y z 1 nan 0 0\) is zero or not finite"),
], ids=["axis-zero", "axis-zero-no-turn", "axis-nan", "degrees-inf", "quat-zero", "quat-nan"])
def test_json_rig_rotation_key_not_a_rotation_named(rotation: Dict[str, Any], match: str) -> None:
    """A rotate axis of (0, 0, 0) raised numpy's RuntimeWarning of a division by zero, and such
    a key (or a zero or NaN quaternion) was then refused as "bone 2: a rotation key is zero or
    not finite", naming the bone but not the key or its field."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(fa.AnimError, match=r"^arm\.json: animation track for bone 2 " + match):
            fa.from_json(_arm_with(lambda d: _key(d, rotation)), "arm.json")


def test_json_rig_rotation_of_huge_numbers_keeps_its_direction() -> None:
    """The norm of an axis (1e300, 1e300, 0) or a quaternion of such numbers is inf: the axis
    became (0, 0, 0) and the key no turn at all, without a word."""
    h = math.radians(30) / 2
    for rotation, want in (({"rotate": [1e300, 0, 1e300, 30]},
                            [math.cos(h), math.sin(h) / math.sqrt(2), 0, math.sin(h) / math.sqrt(2)]),
                           ({"quat": [1e300, 0, 0, 1e300]}, [1 / math.sqrt(2), 0, 0, 1 / math.sqrt(2)])):
        rig = fa.from_json(_arm_with(lambda d: _key(d, rotation)), "arm.json")
        assert rig.animation is not None
        np.testing.assert_allclose(rig.animation.tracks[2].rotations[1], want, atol=1e-12)


@pytest.mark.parametrize("change, match", [
    (lambda d: d["bones"][1].update(parent=10**400),
     r"bone 1: parent index 1e\+400 out of range \(-1 for a root, or 0\.\.2\)"),
    (lambda d: d["bones"][2].update(parent=-10**30), r"bone 2: parent index -1e\+30 out of range \(-1 for a root, or 0\.\.2\)"),
    (lambda d: d["animation"]["tracks"][0].update(bone=10**400),
     r"animation track for bone 1e\+400: no such bone"),
    (lambda d: d["bones"][0].update(translate=[10**400]),
     r"bones\[0\]\.translate: expected 3 numbers, got \[1e\+400\]"),
    (lambda d: d["bones"][0].update(translate=list(range(500))),
     r"bones\[0\]\.translate: expected 3 numbers, got \[0, 1, 2, .{40,50}\.\.\."),
    (lambda d: d["animation"]["tracks"][0]["keys"][0].update(time="9" * 500),
     r"animation track for bone 1 key 0 time: expected a number of seconds, got '9{59}\.\.\."),
    (lambda d: d["bones"][1].update(parent=[10**5000]), r"bones\[1\]\.parent: expected an integer, "
     r"got \[1e\+5000\]"),
], ids=["parent", "parent-negative", "track-bone", "translate", "long-list", "long-string",
        "beyond-str"])
def test_json_rig_long_values_shortened_in_messages(change: Callable[[Dict[str, Any]], Any],
                                                   match: str) -> None:
    """A parent of 10**400 (JSON allows it, Python's json reads it exactly) was refused with
    all its 401 digits in the message, and so were long lists and strings; an integer of more
    than 4300 digits, which str() refuses, escaped as "malformed animation JSON: ValueError"."""
    with pytest.raises(fa.AnimError, match=r"^arm\.json: " + match + r"$") as e:
        fa.from_json(_arm_with(change), "arm.json")
    assert len(str(e.value)) < 160


def test_cli_stream_says_a_still_pose_is_one(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """`stream --anim` summarized a rig whose keys are all at time 0 as "0 s of animation"."""
    doc = arm_json(3)
    doc["animation"] = {"tracks": []}
    rig = write_json(tmp_path / "still.json", doc)
    main(["stream", "--anim", str(rig), "--port", "socket://127.0.0.1:9", "--frames", "1"])
    err = capsys.readouterr().err
    assert "still.json: 26 vertices, 3 bones, a still pose\n" in err
    assert "0 s of animation" not in err

"""Scene-file textures reach the device: `fixel render SCENE` uploads each texture an object uses
and binds it, so the frame equals the same scene built through fixel.api calls, differs from the
untextured one, and `fixel-sim play` / `render` of the recorded stream gives the same frame."""
from __future__ import annotations

import json
import subprocess
from pathlib import Path
from typing import Any, Dict, Iterator

import numpy as np
import pytest

from fixel import matrix as Mx
from fixel import protocol as P
from fixel import scene as fs
from fixel.api import Device, read_ppm
from fixel.cli import main
from fixel.transport.sim import sim_binary
from simserver import SimServer

W, H = 64, 48

# 4x4 texture, no symmetry: each texel its own colour, so a flip or a transpose shows
TEXELS = np.array([[[(17 * (4 * y + x)) % 256, (60 * x + 23 * y) % 256, 255 - 40 * y - 9 * x]
                    for x in range(4)] for y in range(4)], dtype=np.uint8)


@pytest.fixture
def sim() -> Iterator[SimServer]:
    with SimServer(["--width", str(W), "--height", str(H)]) as s:
        yield s


def scene_json(tmp_path: Path, textured: bool = True) -> Path:
    from PIL import Image

    Image.fromarray(TEXELS, "RGB").save(tmp_path / "tex.png")
    doc: Dict[str, Any] = {
        "version": 1,
        "display": {"width": W, "height": H},
        "meshes": {"quad": {"positions": [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]],
                            "uvs": [[0, 1], [1, 1], [1, 0], [0, 0]],
                            "indices": [[0, 1, 2], [0, 2, 3]]}},
        "textures": {"unused": {"file": "tex.png"}, "checker": {"file": "tex.png", "wrap": "clamp"}},
        "objects": [{"mesh": "quad", "scale": 0.9, "rotate": [0, 0, 10], "color": "#ffffff",
                     "state": {"shade": "flat", "cull": "none"}}],
        "camera": {"view": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]},
        "projection": {"type": "orthographic"},
        "clear": "#000000",
    }
    if textured:
        doc["objects"][0]["texture"] = "checker"
    path = tmp_path / ("tex_scene.json" if textured else "plain_scene.json")
    path.write_text(json.dumps(doc))
    return path


def library_frame(url: str) -> np.ndarray:
    """The same scene through the library calls, built independently of fixel.scene."""
    q = P.q16
    quad = P.mesh_blob([[q(-1), q(-1), 0], [q(1), q(-1), 0], [q(1), q(1), 0], [q(-1), q(1), 0]],
                       [(0, 1, 2), (0, 2, 3)], normals=[[0, 0, q(1)]] * 4,
                       uvs=[[0, q(1)], [q(1), q(1)], [q(1), 0], [0, 0]])
    with Device.connect(url) as dev:
        dev.reset()
        dev.upload_mesh(0, quad)
        dev.upload_texture(1, TEXELS, wrap=1)
        dev.set_object(0, 0, color=0xFFFFFF, shade=0, cull=0, texture=1)
        dev.set_matrix(0, Mx.rotate(10, (0, 0, 1)) @ Mx.scale(0.9, 0.9, 0.9))
        dev.set_camera(Mx.identity(), Mx.ortho(-1, 1, -1, 1, -10, 10))
        dev.set_state(clear_color=0, ambient=0x202020, full_redraw=True)
        dev.draw()
        return dev.capture()


def test_scene_texture_ids_follow_the_meshes(tmp_path: Path) -> None:
    sc = fs.load(scene_json(tmp_path))
    # only the texture an object uses is sent, with the first id after the meshes'
    assert [(t.name, tid) for t, tid in sc.device_textures()] == [("checker", 1)]
    assert fs.blob_sizes(sc)[-1] == 12 + 2 * 16
    assert sc.summary().endswith(", 1 textures")


def test_scene_textures_over_the_device_limits(tmp_path: Path) -> None:
    from types import SimpleNamespace

    from fixel.errors import UsageError

    sc = fs.load(scene_json(tmp_path))
    with pytest.raises(UsageError, match="share ids"):
        fs.check_limits(sc, SimpleNamespace(max_meshes=1, max_objects=8, max_lights=2, max_vertices=256,
                                            mesh_memory=8192, features=0xFF))
    with pytest.raises(UsageError, match="no texture support"):
        fs.check_limits(sc, SimpleNamespace(max_meshes=4, max_objects=8, max_lights=2, max_vertices=256,
                                            mesh_memory=8192, features=0))


def test_textured_scene_file_renders_textured(tmp_path: Path, sim: SimServer) -> None:
    scene = scene_json(tmp_path)
    rec = tmp_path / "scene.fxs"
    assert main(["-q", "render", str(scene), "--record", str(rec), "-o", str(tmp_path / "cli.ppm"),
                 "--port", sim.url]) == 0
    cli = read_ppm(str(tmp_path / "cli.ppm"))
    lib = library_frame(sim.url)
    assert cli.shape == (H, W, 3)
    assert np.array_equal(cli, lib), "scene file and library calls disagree"

    assert main(["-q", "render", str(scene_json(tmp_path, textured=False)), "-o", str(tmp_path / "plain.ppm"),
                 "--port", sim.url]) == 0
    plain = read_ppm(str(tmp_path / "plain.ppm"))
    assert not np.array_equal(cli, plain)
    # untextured: one white quad; textured: the texels' colours (RGB565-rounded) inside it
    inside = cli[H // 2 - 8:H // 2 + 8, W // 2 - 8:W // 2 + 8].reshape(-1, 3)
    assert len(np.unique(inside, axis=0)) >= 4
    expect565 = (TEXELS.astype(int) >> np.array([3, 2, 3])) << np.array([3, 2, 3])
    seen = {tuple(int(v) for v in px) for px in cli.reshape(-1, 3)}
    hits = [tuple(int(v) for v in c) for c in expect565.reshape(-1, 3)]
    close = sum(any(max(abs(a - b) for a, b in zip(c, s)) <= 7 for s in seen) for c in hits)
    assert close >= 12, f"only {close} of 16 texel colours appear in the frame"

    sim.close()  # the recording is of the CLI's bytes only: play them back
    exe = sim_binary()
    for cmd in ("play", "render"):
        out = tmp_path / f"{cmd}.ppm"
        r = subprocess.run([str(exe), cmd, str(rec), "-o", str(out), "--width", str(W), "--height", str(H)],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stderr
        assert np.array_equal(read_ppm(str(out)), cli), f"fixel-sim {cmd} of the recording differs"

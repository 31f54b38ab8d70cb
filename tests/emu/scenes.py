"""Scenes streamed by the QEMU end-to-end tests, through the host tool's public API.

stream_test_scene(dev) uploads two meshes and sets up a scene without symmetry (so flips,
swapped axes and offset rows show): a Gouraud-shaded cube with per-vertex colours, rotated
and depth-tested, and a flat-shaded arrow off to one side, then draws it.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from fixel import matrix as M
from fixel import mesh as fmesh

CUBE_POS = [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1),
            (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]
CUBE_TRIS = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
             (3, 7, 6), (3, 6, 2), (0, 4, 7), (0, 7, 3), (1, 2, 6), (1, 6, 5)]
CUBE_RGB = [(255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 0),
            (255, 0, 255), (0, 255, 255), (255, 255, 255), (40, 40, 40)]
ARROW_POS = [(0, 0, 0), (1.0, 0.35, 0), (0, 0.7, 0), (0.25, 0.35, 0), (-0.9, 0.5, 0), (-0.9, 0.2, 0)]
ARROW_TRIS = [(0, 1, 2), (3, 2, 4), (3, 4, 5)]


def quantized(positions: Any, tris: Any, colors: Any = None, name: str = "m") -> fmesh.QuantizedMesh:
    """The mesh as given (no automatic fit), quantized to Q16.16."""
    m = fmesh.from_arrays(positions, [i for t in tris for i in t], colors=colors, name=name)
    return fmesh.quantize(m, fit=fmesh.IDENTITY_FIT)


def stream_test_scene(dev: Any, aspect: float, angle: float = 0.0) -> None:
    dev.reset()
    dev.upload_mesh(0, quantized(CUBE_POS, CUBE_TRIS, CUBE_RGB, "cube"))
    dev.upload_mesh(1, quantized(ARROW_POS, ARROW_TRIS, None, "arrow"))
    dev.set_state(clear_color=0x101010, ambient=0x202020)
    dev.set_camera(M.look_at((0.0, 0.6, 4.5), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
                   M.perspective(45.0, aspect, 0.5, 20.0))
    dev.set_object(0, mesh_id=0, shade=1, cull=1)
    dev.set_matrix(0, M.translate(0.9, 0.0, 0.0) @ M.rotate(30.0 + angle, (0.3, 1.0, 0.2))
                   @ M.scale(0.9, 0.9, 0.9))
    dev.set_object(1, mesh_id=1, shade=0, cull=0, color=0xC08040)
    dev.set_matrix(1, M.translate(-1.6, -0.4, 0.5) @ M.rotate(-20.0, (0.0, 0.0, 1.0)))
    dev.draw()

"""fixel.api: conversions (matrices to q16 column-major, meshes to blobs) and the Device calls
against the simulator (gray panel readback, rectangles, errors for bad arguments)."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import require
from fixel import matrix as Mx
from fixel import protocol as P
from fixel.api import Device, _matrix_q16, blob_from_mesh
from fixel.errors import UsageError
from fixel.mesh import Mesh, quantize
from fixel.transport.sim import sim_binary


def test_matrix_is_column_major_q16() -> None:
    m = Mx.translate(1.5, -2.0, 0.25)
    q = _matrix_q16(m)
    assert q[12:15] == [P.q16(1.5), P.q16(-2.0), P.q16(0.25)] and q[0] == 65536 and q[15] == 65536
    assert _matrix_q16(list(range(16)), q16=True) == list(range(16))
    with pytest.raises(UsageError):
        _matrix_q16(np.full((4, 4), np.nan))
    with pytest.raises(UsageError):
        _matrix_q16(np.eye(3))


def test_blob_from_quantized_mesh() -> None:
    mesh = Mesh(positions=np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]]), indices=np.array([[0, 1, 2]]),
                colors=np.array([[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255]], dtype=np.uint8))
    qm = quantize(mesh)
    blob = blob_from_mesh(qm)
    vc, tc, flags, _ = np.frombuffer(blob[:8], dtype="<u2")
    assert (vc, tc) == (3, 1) and flags == P.MESH_HAS_COLORS | P.MESH_HAS_NORMALS
    assert len(blob) == 8 + 3 * 12 + 3 * 4 + 3 * 12 + 6
    assert blob[8 + 36:8 + 40] == bytes([0, 0, 255, 0])  # 0x00FF0000 little-endian
    with pytest.raises(P.ProtocolError):
        P.mesh_blob([[0, 0, 0]], [[0, 1, 2]])


def test_device_gray_panel_and_rectangles() -> None:
    require(sim_binary().exists(), f"simulator not built: {sim_binary()}")
    mesh = Mesh(positions=np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0.0]]), indices=np.array([[0, 1, 2]]))
    with Device.connect("sim://?width=40&height=30&format=gray8") as dev:
        assert dev.info.pixel_format == 3
        dev.upload_mesh(1, quantize(mesh))
        dev.set_object(4, 1, color=(200, 100, 50), cull=0)
        dev.set_matrix(4, Mx.scale(0.5, 0.5, 1))
        dev.draw()
        img = dev.capture()
        assert img.shape == (30, 40, 3)
        assert np.array_equal(img[..., 0], img[..., 1]) and np.array_equal(img[..., 1], img[..., 2])
        luma = (77 * 200 + 150 * 100 + 29 * 50) // 256
        assert abs(int(img[15, 20, 0]) - luma) <= 1 and img[0, 0, 0] == 0
        with pytest.raises(ValueError):
            dev.readback(30, 0, 20, 5)
        stats = dev.stats()
        assert stats["frames"] == 1 and stats["tris_in"] == 1
        dev.reset()
        assert dev.mesh_status(1).state == P.MESH_NONE
        assert dev.stats()["frames"] == 0

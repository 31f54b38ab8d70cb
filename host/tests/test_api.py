"""fixel.api: conversions (matrices to q16 column-major, meshes to blobs) and the Device calls
against the simulator (gray panel readback, rectangles, errors for bad arguments)."""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Dict, Iterator, List, Tuple, Union

import numpy as np
import pytest

from conftest import require
from fixel import matrix as Mx
from fixel import protocol as P
from fixel.api import Device, MeshUpload, _matrix_q16, blob_from_mesh
from fixel.errors import UsageError
from fixel.link import DeviceError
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
        with pytest.raises(UsageError):
            dev.readback(30, 0, 20, 5)
        stats = dev.stats()
        assert stats["frames"] == 1 and stats["tris_in"] == 1
        dev.reset()
        assert dev.mesh_status(1).state == P.MESH_NONE
        assert dev.stats()["frames"] == 0


TRIANGLE = Mesh(positions=np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0.0]]), indices=np.array([[0, 1, 2]]))
EYE_Q16 = [65536 if i % 5 == 0 else 0 for i in range(16)]
LIM_LINEAR, LIM_RANGE = 1 << 24, 1 << 30  # 256.0 and 16384.0 (PROTOCOL.md Ranges)


@pytest.fixture(scope="module")
def sim_dev() -> Iterator[Device]:
    """The simulator with mesh 0 (a triangle) bound to object 0."""
    require(sim_binary().exists(), f"simulator not built: {sim_binary()}")
    with Device.connect("sim://?width=32&height=16") as dev:
        dev.upload_mesh(0, quantize(TRIANGLE))
        dev.set_object(0, 0)
        dev.sync()
        yield dev


def refused_by_both(dev: Device, call: Callable[[], None], typ: int, payload: bytes) -> None:
    """call is a UsageError, and the request it would have sent is E_ARG from the device."""
    with pytest.raises(UsageError):
        call()
    with pytest.raises(DeviceError) as err:
        dev.link.send(typ, payload)
        dev.link.flush()
    assert err.value.code == P.E_ARG and err.value.req_type == typ


def _eye_with(i: int, v: int) -> List[int]:
    m = list(EYE_Q16)
    m[i] = v
    return m


MATRIX_CASES = [(0, LIM_LINEAR - 1, True), (0, LIM_LINEAR, False), (5, -LIM_LINEAR, False),
                (9, -(1 << 31), False), (12, LIM_RANGE - 1, True), (14, -LIM_RANGE, False),
                (13, LIM_RANGE, False), (3, 1, False), (11, -65536, False), (15, 65535, False)]


@pytest.mark.parametrize("which", ["model", "view", "proj"])
@pytest.mark.parametrize("i,v,ok", MATRIX_CASES)
def test_matrix_ranges_are_the_devices(sim_dev: Device, which: str, i: int, v: int, ok: bool) -> None:
    """What the host refuses in a model, view or projection matrix is what the device refuses
    (E_ARG), at the same limits; the entries just inside them pass both."""
    m = _eye_with(i, v)
    if which == "proj":  # every entry below 256.0, the last row too
        ok = abs(v) < LIM_LINEAR
    calls: Dict[str, Tuple[Callable[[], None], int, Union[P.SetMatrix, P.SetCamera]]] = {
        "model": (lambda: sim_dev.set_matrix(0, m, q16=True), P.SET_MATRIX, P.SetMatrix(0, 0, m)),
        "view": (lambda: sim_dev.set_camera(m, EYE_Q16, q16=True),
                 P.SET_CAMERA, P.SetCamera(m, EYE_Q16)),
        "proj": (lambda: sim_dev.set_camera(EYE_Q16, m, q16=True),
                 P.SET_CAMERA, P.SetCamera(EYE_Q16, m))}
    call, typ, msg = calls[which]
    if ok:
        call()
        sim_dev.sync()
    else:
        refused_by_both(sim_dev, call, typ, msg.pack())


@pytest.mark.parametrize("field,value,ok", [
    ("shade", 2, True), ("shade", 3, False), ("cull", 2, True), ("cull", 3, False),
    ("persp", 2, True), ("persp", 3, False), ("shininess", 255, True),
    ("depth_test", 1, True), ("depth_test", 2, False), ("depth_write", 2, False)])
def test_material_ranges_are_the_devices(sim_dev: Device, field: str, value: int, ok: bool) -> None:
    """A material field the host refuses is E_ARG from the device; the largest it takes passes both."""
    def call() -> None:
        sim_dev.set_object(0, 0, **{field: value})  # type: ignore[arg-type]
    if ok:
        call()
        sim_dev.sync()
    else:
        refused_by_both(sim_dev, call, P.SET_OBJECT, P.SetObject(0, 0, **{field: value}).pack())


@pytest.mark.parametrize("option,value,ok", [("filter", 1, True), ("filter", 2, False),
                                             ("wrap", 1, True), ("wrap", 2, False)])
def test_texture_options_are_the_devices(sim_dev: Device, option: str, value: int, ok: bool) -> None:
    """A texture filter or wrap the host refuses is refused by the device at MESH_COMMIT (E_MESH)."""
    image = np.zeros((4, 4, 3), np.uint8)
    if ok:
        sim_dev.upload_texture(1, image, **{option: value})  # type: ignore[arg-type]
        return
    with pytest.raises(UsageError):
        sim_dev.upload_texture(1, image, **{option: value})  # type: ignore[arg-type]
    blob = P.texture_blob(4, 4, P.TEX_RGB565, bytes(32), **{option: value})  # type: ignore[arg-type]
    with pytest.raises(DeviceError) as err:
        sim_dev._upload(1, blob, None, MeshUpload(1, len(blob), P.crc32(blob), kind=P.MESH_KIND_TEXTURE))
    assert err.value.code == P.E_MESH and err.value.req_type == P.MESH_COMMIT


def test_hello_waits_for_the_pipelined_requests() -> None:
    """set_matrix() and draw(wait=False), then hello() on a device that was not reset: the
    new connection dropped the two requests still in flight (the device had applied them),
    and the next call raised RequestsLost naming them, every time. hello() now waits until
    they are acknowledged; the matrix is the one drawn."""
    require(sim_binary().exists(), f"simulator not built: {sim_binary()}")
    with Device.connect("sim://?width=32&height=24&format=rgb888") as dev:
        dev.upload_mesh(0, P.mesh_blob([[-65536, -65536, 0], [65536, -65536, 0], [0, 65536, 0]], [[0, 1, 2]]))
        dev.set_object(0, 0, color=0xFFFFFF, cull=0, depth_test=False, depth_write=False)
        dev.set_state(clear_color=0)
        dev.sync()
        for k in range(5):
            dev.set_matrix(0, Mx.translate(0.4 * (k - 2), 0, 0))
            dev.draw(wait=False)
            session = dev.link.session
            dev.hello()
            dev.sync()
            assert dev.link.session == session and dev.resets_seen == 0
        lit = np.nonzero(dev.capture().sum(axis=2))[1]
        assert lit.size and lit.mean() > 16 + 3  # moved right by the last matrix


def test_write_ppm_is_whole_or_nothing_and_names_the_file(tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    import os
    from fixel.api import read_ppm, write_ppm
    from fixel.outfile import OutputError
    img = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)
    target = tmp_path / "frame.ppm"
    target.write_bytes(b"older")

    def full_disk(fd: int) -> None:
        raise OSError(28, "No space left on device")
    with monkeypatch.context() as m:
        m.setattr(os, "fsync", full_disk)
        with pytest.raises(OutputError, match="frame.ppm"):
            write_ppm(str(target), img)
    assert target.read_bytes() == b"older"
    assert [p.name for p in tmp_path.iterdir()] == ["frame.ppm"]
    write_ppm(str(target), img)
    assert (read_ppm(str(target)) == img).all()

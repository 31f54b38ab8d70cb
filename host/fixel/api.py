"""fixel.api: drive a Fixel board (or the simulator) from Python.

    from fixel.api import Device
    with Device.connect("sim://?width=160&height=120") as dev:
        dev.upload_mesh(0, quantized_mesh)          # fixel.mesh.QuantizedMesh, or a blob
        dev.set_object(0, mesh_id=0, color=0xFF8000)
        dev.set_camera(view, proj)                   # 4x4 float arrays (fixel.matrix)
        dev.set_matrix(0, model)
        dev.draw()
        image = dev.capture()                        # numpy (H, W, 3) uint8
        dev.capture_png("out.png")
        print(dev.stats())

Every call is one or a few protocol requests (PROTOCOL.md). A device reset in the middle is
survived: the link says HELLO again, the scene this Device had set up (meshes, objects,
fixel.anim's rigs, matrices, camera, lights, state) is sent again, and the interrupted call
resumes; an upload resumes from MESH_STATUS. A rig (the skeleton, bind matrices and weights
of fixel.anim.upload, and the last pose of send_pose: SET_SKELETON, SET_BIND, SET_WEIGHTS,
SET_BONES) is sent again behind the mesh and the object it belongs to, to the state the
device had (fixel.rigstate), in the order of the device's skin slots (one whose slot the
device gave to another object's SET_SKELETON is forgotten, as the device forgot it, and is
not sent again); one whose object is no longer bound to the mesh the rig was
sent for (the device draws it rigid, and would skin it again once bound back) is not: it is
forgotten, and named in a LinkIOError raised as below. So is an object whose mesh is gone
(deleted, replaced by a texture, or never uploaded through this Device: the device draws it
no more, and would draw it again once the mesh is back, but it cannot be bound to a mesh the
device lacks), with its matrix and rig; and an object whose texture is gone (drawn
untextured) is sent again without it, and that is named too; so are the weights of vertices
a rig's mesh no longer has (replaced by a smaller one: the device keeps them, and skins a
larger mesh put there again; SET_WEIGHTS takes the mesh's vertices only), the rest of the rig
being sent again. A Device keeps a rig from its SET_SKELETON on: the SET_BIND, SET_WEIGHTS and
SET_BONES sent for an object whose skeleton it did not send (another Device sent it, an
earlier run) are not kept, and the restoring names that object's rig as not sent again.
A reset while that scene is being
sent again starts the sending again; a third reset in one call is a LinkIOError (something
keeps resetting the device).
A reset also takes the requests of earlier calls the device had not acknowledged yet (the
pipelined ones: set_matrix(), draw(wait=False), fixel.anim.send_pose()...). Those that set
the scene are in the scene sent again; a lost DRAW_FRAME is drawn again once the scene is
back (one frame, of the scene as it then stands, however many draws were lost); any other
lost request (one the restored scene does not hold: a message of a handler this Device does
not know) is a LinkIOError naming it, raised by the call that met the reset before it does
anything else. So is a request of an earlier call refused before the reset whose refusal was
not raised yet (DeviceReset.refused, .unreported): the first such refusal as a DeviceError
(its code, type and seq; the other losses named in it), refusals whose report was lost as a
LinkIOError. hello() that finds the device reset (a new session) does the same. A restoring cut short by another error (a LinkTimeout: the
device stopped answering) is done again, first, by the next call.
Device() says HELLO again when the device resets before the connection is open (at most
twice).
Errors: UsageError (exit code 2: an argument the device would refuse, by HELLO_INFO's limits
or PROTOCOL.md's ranges, raised before anything is sent), DeviceError (the device rejected a
request: code and message), LinkTimeout / LinkIOError (4), NoDeviceError (3), VerifyError (5).
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, replace
from typing import Any, Callable, Dict, List, Literal, Optional, Sequence, Set, Tuple, TypeVar, Union, overload

import numpy as np

from . import protocol as P
from .errors import LinkIOError, UsageError, VerifyError
from .link import DeviceError, DeviceReset, Link, RequestsLost, _names
from .matrix import unit
from .outfile import replace_with
from .rigstate import RIG_TYPES, SET_SKELETON, Rig, object_of, skeleton_bones
from .transport import Transport, open_transport

__all__ = ["Device", "DeviceError", "DeviceReset", "MeshUpload", "NativeImage", "PIXEL_FORMATS"]

# render.h fxl_format_t, by value (HELLO_INFO.pixel_format)
PIXEL_FORMATS = ("RGB565_LE", "RGB565_BE", "RGB888", "GRAY8", "GRAY4", "MONO1")
FMT_RGB565_LE, FMT_RGB565_BE, FMT_RGB888, FMT_GRAY8, FMT_GRAY4, FMT_MONO1 = range(6)
# how a format packs a rectangle (PROTOCOL.md READBACK): a grid of units of rows x cols pixels,
# bytes each; RGB888 READBACK (format 1) is the (1, 1, 3) grid whatever the panel
_UNITS = {FMT_RGB565_LE: (1, 1, 2), FMT_RGB565_BE: (1, 1, 2), FMT_RGB888: (1, 1, 3),
          FMT_GRAY8: (1, 1, 1), FMT_GRAY4: (1, 2, 1), FMT_MONO1: (8, 1, 1)}


def native_bytes(fmt: int, w: int, h: int) -> int:
    """Bytes of a w x h rectangle packed in panel format fmt."""
    ur, uc, bpu = _UNITS[fmt]
    return -(-h // ur) * -(-w // uc) * bpu


@dataclass
class NativeImage:
    """A rectangle in the panel's own pixel format (render.h fxl_format_t), packed as a buffer
    `width` pixels wide: RGB565 2 bytes a pixel in the panel's byte order, GRAY8 1, GRAY4 two a
    byte (high nibble left, rows padded to a byte), MONO1 in pages of 8 rows (byte [page * width
    + x], bit n = row 8 * page + n, 1 = lit)."""
    data: bytes
    format: int
    width: int
    height: int

    @property
    def format_name(self) -> str:
        return PIXEL_FORMATS[self.format] if 0 <= self.format < len(PIXEL_FORMATS) else str(self.format)

    def to_rgb(self) -> np.ndarray:
        """(height, width, 3) uint8, expanded as the device expands it for RGB888 READBACK."""
        w, h, fmt = self.width, self.height, self.format
        b = np.frombuffer(self.data, dtype=np.uint8)
        if fmt in (FMT_RGB565_LE, FMT_RGB565_BE):
            v = b.view("<u2" if fmt == FMT_RGB565_LE else ">u2").reshape(h, w).astype(np.uint16)
            r, g, bl = (v >> 11) & 31, (v >> 5) & 63, v & 31
            out = np.stack([(r << 3) | (r >> 2), (g << 2) | (g >> 4), (bl << 3) | (bl >> 2)], axis=-1)
            return out.astype(np.uint8)
        if fmt == FMT_RGB888:
            return b.reshape(h, w, 3).copy()
        if fmt == FMT_GRAY8:
            gray = b.reshape(h, w)
        elif fmt == FMT_GRAY4:
            rows = b.reshape(h, -(-w // 2))
            gray = (np.stack([rows >> 4, rows & 15], axis=-1).reshape(h, -1)[:, :w] * 17).astype(np.uint8)
        elif fmt == FMT_MONO1:
            pages = b.reshape(-(-h // 8), w)
            bits = (pages[:, None, :] >> np.arange(8, dtype=np.uint8)[None, :, None]) & 1
            gray = (bits.reshape(-1, w)[:h] * 255).astype(np.uint8)
        else:
            raise ValueError(f"unknown pixel format {fmt}")
        return np.repeat(gray[:, :, None], 3, axis=2)

T = TypeVar("T")
Matrix = Union[np.ndarray, Sequence[Sequence[float]]]
# What _rgb takes: 0xRRGGBB as an int or a numpy integer (a colour read from an array), or
# (r, g, b) as a sequence or an array.
Colour = Union[int, "np.integer[Any]", Sequence[int], np.ndarray]
ProgressFn = Callable[[int, int], None]


def _q16_raw(what: str, m: Union[Matrix, Sequence[int]]) -> List[int]:
    """16 Q16.16 integers as given (q16=True), each a whole number that fits the wire's int32.
    Cast to int64 as they were, fractions were cut off and values past int32 were a bare
    struct.error."""
    vals: List[Any] = list(np.asarray(m, dtype=object).reshape(-1))
    if len(vals) != 16:
        raise UsageError(f"{what}: a q16 matrix is 16 integers, column-major, got {len(vals)}")
    for i, v in enumerate(vals):
        if not _whole(v) or not -(1 << 31) <= int(v) < (1 << 31):
            raise UsageError(f"{what}: q16 entry {i} {v!r} is not an integer of the int32 range")
    return [int(v) for v in vals]


def _whole(v: Any) -> bool:
    """An integer (numpy's too), or a float of a whole value; not a bool."""
    if isinstance(v, (int, np.integer)):
        return not isinstance(v, bool)
    return isinstance(v, (float, np.floating)) and bool(np.isfinite(v)) and float(v).is_integer()


def _q16_float(what: str, x: float) -> int:
    """x in Q16.16, or a UsageError: NaN, inf and |x| >= 32768 have no Q16.16 value."""
    if not abs(x) < 32768.0:
        raise UsageError(f"{what}: {x!r} is not a finite number inside Q16.16 (|x| < 32768)")
    try:
        return P.q16(x)
    except P.ProtocolError:  # just below 32768.0, rounded up to it
        raise UsageError(f"{what}: {x!r} is outside the Q16.16 range (|x| < 32768)") from None


def _matrix_q16(m: Union[Matrix, Sequence[int]], q16: bool = False, what: str = "matrix") -> List[int]:
    try:
        if q16:
            return _q16_raw(what, m)
        arr = np.asarray(m, dtype=np.float64)
    except (TypeError, ValueError) as e:  # ragged or not numbers
        raise UsageError(f"{what}: not a matrix of numbers ({e})") from None
    if arr.shape != (4, 4):
        raise UsageError(f"{what}: expected a 4x4 matrix, got shape {arr.shape}")
    return [_q16_float(what, float(v)) for v in arr.T.reshape(16)]


# The device's ranges for matrices (PROTOCOL.md "Ranges"; firmware/app/app_scene.c LIM_LINEAR,
# LIM_RANGE, affine_ok, proj_ok), which HELLO_INFO does not carry. Past them the device answers
# E_ARG, for pipelined SET_MATRIX a few calls later.
LIM_LINEAR = 1 << 24  # 256.0: the 3x3 part of model and view matrices, every projection entry
LIM_RANGE = 1 << 30   # 16384.0: the translation of model and view matrices


def _entry(what: str, m: List[int], r: int, c: int, rule: str) -> UsageError:
    return UsageError(f"{what}: entry [{r}][{c}] = {m[c * 4 + r] / 65536:g} is out of range: {rule}")


def _check_affine(what: str, m: List[int]) -> List[int]:
    """m (column-major q16) as the device takes a model or view matrix: last row 0 0 0 1, the
    3x3 part below 256.0 and the translation below 16384.0 in magnitude."""
    for c in range(4):
        for r in range(3):
            lim, part = (LIM_RANGE, "the translation") if c == 3 else (LIM_LINEAR, "the 3x3 part")
            if abs(m[c * 4 + r]) >= lim:
                raise _entry(what, m, r, c, f"the device takes {part} below {lim / 65536:g}")
        if m[c * 4 + 3] != (65536 if c == 3 else 0):
            raise _entry(what, m, 3, c, "the device takes affine matrices only (last row 0 0 0 1)")
    return m


def _check_projection(m: List[int]) -> List[int]:
    for i, v in enumerate(m):
        if abs(v) >= LIM_LINEAR:
            raise _entry("projection", m, i % 4, i // 4, "the device takes every entry below 256")
    return m


def device_matrix(what: str, m: Union[Matrix, Sequence[int]],
                  kind: Literal["affine", "projection"] = "affine") -> List[int]:
    """m (a 4x4 float array) as the device takes it for SET_MATRIX and SET_CAMERA (affine: a
    model or view matrix), in Q16.16 column-major; a UsageError naming `what` otherwise. What
    Device.set_matrix and set_camera check, for checking a whole scene before it is sent."""
    q = _matrix_q16(m, False, what)
    return _check_projection(q) if kind == "projection" else _check_affine(what, q)


def _as_rounded(what: str, m: Union[Matrix, Sequence[int]], q: List[int], q16: bool,
                kind: str = "affine") -> List[int]:
    """q (m in Q16.16), unless rounding m made it singular or distorted it, as the scene loader
    refuses (fixel.scene.rounding_problem): then a UsageError. With q16=True the caller gives
    the exact values and they are sent as they are. q is what the checks look at: _q16_float
    rounds as fixel.matrix.to_q16 (the same double operations), so m is not rounded again."""
    if not q16:
        from fixel.scene import rounding_problem

        problem = rounding_problem(np.asarray(m, dtype=np.float64), what, kind, q)
        if problem:
            raise UsageError(f"{problem}; to send it as it rounds, give fixel.matrix.to_q16(m) "
                             f"with q16=True")
    return q


def _vertex_count(blob: bytes) -> int:
    """The vertex count of a kind-1 blob (its header's first u16)."""
    return struct.unpack_from("<H", blob)[0] if len(blob) >= 2 else 0


def _decode(typ: int, unpack: Callable[[bytes], T], payload: bytes) -> T:
    """A reply's payload decoded; one that does not decode is a VerifyError, as a reply that
    decodes but does not answer the request."""
    try:
        return unpack(payload)
    except P.ProtocolError as e:
        raise VerifyError(f"{P.type_name(typ)} answered with a reply that does not decode: {e}") from None


def _rgb(c: Colour) -> int:
    """0xRRGGBB, or (r, g, b) of 0..255 (more items, as an alpha, are ignored). Out of range
    is refused: masked or shifted into the next channel, it was another colour."""
    if isinstance(c, (int, np.integer)) and not isinstance(c, bool):
        if not 0 <= c <= 0xFFFFFF:
            raise UsageError(f"colour {c!r} is not 0xRRGGBB")
        return int(c)
    if isinstance(c, bool):
        raise UsageError(f"colour {c!r} is not 0xRRGGBB or (r, g, b)")
    try:
        parts = list(c)[:3]
    except TypeError:  # 0.5, None, np.True_: neither a number nor a sequence
        raise UsageError(f"colour {c!r} is not 0xRRGGBB or (r, g, b)") from None
    if len(parts) != 3 or not all(isinstance(v, (int, float, np.integer, np.floating)) and 0 <= v <= 255
                                  and v == int(v) for v in parts):
        raise UsageError(f"colour {c!r} is not (r, g, b) of whole numbers 0..255")
    r, g, b = (int(v) for v in parts)
    return (r << 16) | (g << 8) | b


def _field(what: str, value: Any, top: int, takes: str) -> int:
    """A u8 field as the device takes it: a material's (app_scene.c set_object: shade, cull and
    persp up to FXL_SHADE_LIT, FXL_CULL_FRONT, FXL_PERSP_AFFINE of render.h) or a texture's
    (parse_texture: filter, wrap). Past its u8 it was a bare struct.error; past top the device
    refused it, a few calls later or after the whole upload."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 0 <= value <= top:
        raise UsageError(f"{what} {value!r} is out of range: the device takes {takes}")
    return int(value)


def _flag(what: str, value: Any) -> int:
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    return _field(what, value, 1, "True or False (1 or 0)")


def _direction(d: Any) -> List[int]:
    """A light direction as 3 q16 of unit length (fixel.matrix.unit: scaled down first, so
    (1e200, 0, 0) and (1e-320, 0, 0) are normalized too)."""
    try:
        a = np.asarray(d, dtype=np.float64)
    except (TypeError, ValueError):
        a = np.zeros(0)
    if a.shape != (3,) or not np.all(np.isfinite(a)) or not a.any():
        raise UsageError(f"light direction {d!r} is not 3 finite numbers, not all zero")
    return [P.q16(float(v)) for v in unit(a)]


def blob_from_mesh(mesh: Any) -> bytes:
    """A kind-1 blob from a fixel.mesh.QuantizedMesh (positions/normals q16, uint16 indices,
    optional RGBA colours and q16 uvs). Anything else is a UsageError: a fixel.mesh.Mesh (its
    float positions cast to integers, it went out as a mesh of zeros and was drawn as nothing)
    and what has no positions (a file name: AttributeError)."""
    _check_quantized(mesh)
    positions = np.asarray(mesh.positions, dtype=np.int64).tolist()
    indices = np.asarray(mesh.indices, dtype=np.int64).tolist()
    normals = getattr(mesh, "normals", None)
    colors = getattr(mesh, "colors", None)
    uvs = getattr(mesh, "uvs", None)
    packed_colors = None
    if colors is not None:
        c = np.asarray(colors, dtype=np.int64)
        packed_colors = ((c[:, 0] << 16) | (c[:, 1] << 8) | c[:, 2]).tolist()
    return P.mesh_blob(positions, indices, packed_colors,
                       None if normals is None else np.asarray(normals, dtype=np.int64).tolist(),
                       None if uvs is None else np.asarray(uvs, dtype=np.int64).tolist())


def _check_quantized(mesh: Any) -> None:
    if getattr(mesh, "positions", None) is None or getattr(mesh, "indices", None) is None:
        raise UsageError(f"a mesh is a fixel.mesh.QuantizedMesh or a kind-1 blob (bytes), "
                         f"got {type(mesh).__name__} {mesh!r:.60}")
    for name in ("positions", "normals", "uvs", "indices"):
        values = getattr(mesh, name, None)
        if values is not None and np.asarray(values).dtype.kind not in "iu":
            raise UsageError(f"the mesh's {name} are {np.asarray(values).dtype}, not Q16.16 integers: "
                             f"give fixel.mesh.quantize(mesh)")


# the bytes of a blob's header by kind, the least MESH_CREATE takes (app_scene.c mesh_create:
# MESH_HEADER_BYTES, TEX_HEADER_BYTES); another kind it refuses
_MESH_HEADERS = {P.MESH_KIND_TRIS: 8, P.MESH_KIND_TEXTURE: 12}


@dataclass
class MeshUpload:
    mesh_id: int
    size: int
    crc: int
    resumed_from: int = 0
    retries: int = 0
    kind: int = P.MESH_KIND_TRIS


# requests whose effect is part of the scene a Device sends again after a device reset (or
# that the restoring does again: an upload, its status, a keep-alive)
_RESTORED = frozenset({P.SET_OBJECT, P.SET_MATRIX, P.SET_CAMERA, P.SET_LIGHT, P.SET_STATE,
                       P.MESH_CREATE, P.MESH_WRITE, P.MESH_COMMIT, P.MESH_STATUS, P.NOP}) | RIG_TYPES


class Device:
    """A connected board. Use Device.connect(url); close() (or `with`) releases the port."""

    def __init__(self, transport: Transport, *, restore: bool = True, max_payload: int = P.MAX_PAYLOAD,
                 connect_timeout: float = 5.0, on_send: Optional[Callable[[bytes], None]] = None) -> None:
        self.transport = transport
        self.link = Link(transport, max_payload=max_payload, connect_timeout=connect_timeout,
                         on_send=on_send)
        self.restore = restore
        self.resets_seen = 0
        # what this Device set up, to send again after a device reset
        self._meshes: Dict[int, Tuple[bytes, int]] = {}
        self._objects: Dict[int, bytes] = {}
        self._matrices: Dict[int, bytes] = {}
        self._camera: Optional[bytes] = None
        self._lights: Dict[int, bytes] = {}
        self._state: Dict[int, int] = {}
        self._rigs: Dict[int, Rig] = {}  # by object: fixel.anim's skeleton, binds, weights, pose
        self._slots: List[Optional[int]] = []  # the device's skin slots by index: whose skeleton
        self._foreign: Set[int] = set()  # objects posed (SET_BIND/WEIGHTS/BONES) with no rig kept
        # a reset seen and the scene not sent again in full yet; what resets took of earlier
        # calls and the restoring owes: a DRAW_FRAME, requests the scene does not hold
        self._unrestored = False
        self._redraw = False
        self._unkept: List[Tuple[int, int]] = []
        self._lost_parts: List[str] = []  # what the restoring could not send again, named
        self._refused: List[DeviceError] = []  # refusals a reset named, raised after the restoring
        self._restores = 0
        self.info = self._first_hello()

    @classmethod
    def connect(cls, url: str, **kwargs: Any) -> "Device":
        transport = open_transport(url)
        try:
            return cls(transport, **kwargs)
        except BaseException:
            transport.close()
            raise

    def close(self) -> None:
        self.transport.close()

    def __enter__(self) -> "Device":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ link plumbing
    def _first_hello(self, resets: int = 2) -> P.HelloInfo:
        """link.connect(), said again when the device resets before the connection is open (at
        its NOP: a board that restarts as its port opens): that escaped as a bare DeviceReset.
        Nothing is lost, nothing having been set up yet. More than `resets` is a LinkIOError."""
        for seen in range(1, resets + 2):
            try:
                return self.link.connect()
            except DeviceReset as e:
                self.resets_seen += 1
                if seen > resets:
                    raise LinkIOError(f"the device was reset {seen} times while it was being connected "
                                      f"to; giving up: is something resetting it (power, a watchdog)? "
                                      f"[{e}]") from e
        raise AssertionError("unreachable")

    def hello(self) -> P.HelloInfo:
        """Says HELLO again (info refreshed). A device that answers from a new session was
        reset: its scene is sent again, as after a reset met by any call (restore=False: a
        LinkIOError). It went on as if the scene were still there, the device's empty.
        Requests sent before are acknowledged first (sync())."""
        old, restores = self.link.session, self._restores

        def run() -> P.HelloInfo:
            if self._restores != restores:
                return self.info  # said again, and the scene restored, after a reset
            self.link.flush()
            info = self.link.connect()
            if self.link.session != old:
                # a reset as one met mid-call: what it took is what connect() dropped, and the
                # refusals not raised yet that connect() kept
                refused, unreported = self.link.take_reset_refusals()
                lost: List[Tuple[int, int]] = []
                try:
                    self.link.flush()
                except RequestsLost as e:
                    lost = e.requests
                raise DeviceReset(old, self.link.session, lost, refused, unreported)
            return info
        self.info = self._resilient(run)
        return self.info

    @property
    def width(self) -> int:
        return self.info.width

    @property
    def height(self) -> int:
        return self.info.height

    def _id(self, what: str, value: int, limit: int, wire: int = 0xFFFF) -> int:
        """An id checked before it goes out: a whole number below the device's limit
        (HELLO_INFO; 0 states none) that fits its field. Past the field it was a bare
        struct.error; past the limit the device refused it, pipelined requests a few calls on."""
        top = min(limit, wire + 1) if limit else wire + 1
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 0 <= value < top:
            raise UsageError(f"{what} {value!r} is out of range: this device takes 0..{top - 1}")
        return int(value)

    def _needs(self, feature: int, name: str, what: str) -> None:
        """A feature the device announces it lacks (HELLO_INFO features; app_scene.c set_object
        refuses a depth test without a depth buffer, a texture with FXL_TEXTURE 0): asked for,
        the device refused it (E_ARG), a few calls later."""
        if not self.info.features & feature:
            raise UsageError(f"{what}: this device has no {name} (HELLO_INFO features 0x{self.info.features:X})")

    def _resilient(self, fn: Callable[[], T], resets: int = 2) -> T:
        """fn(), run again after each device reset once the scene is restored. A reset while
        the scene is being restored starts the restoring again: it escaped as a bare
        DeviceReset. More than `resets` resets in one call are a LinkIOError. A restoring
        that another error cut short (a timeout) is done again by the next call, first: the
        calls after it went on with the scene half sent.

        A reset also takes the requests of earlier calls still unacknowledged (pipelined:
        draw(wait=False), set_matrix()...; DeviceReset.lost). Those that set the scene are
        in the restored scene; a DRAW_FRAME is drawn again once the scene is back (one,
        however many were lost); any other is a LinkIOError naming it, raised once the scene
        is restored and before fn() runs. They were dropped without a word."""
        seen = 0
        start: Optional[int] = self.link.next_seq  # fn()'s first request; None while restoring
        while True:
            try:
                if self._unrestored:
                    start = None
                    try:
                        self._after_reset()
                    except (DeviceError, VerifyError):
                        self._unrestored = False  # refused: it would be refused again
                        raise
                    self._unrestored = False
                    if self._redraw:
                        self.link.send(P.DRAW_FRAME, P.U32(0).pack(), work=self._frame_work())
                        self._redraw = False
                    if self._unkept or self._lost_parts or self._refused:
                        raise self._lost_error()
                    start = self.link.next_seq
                return fn()
            except DeviceReset as e:
                # fn()'s own requests are left to it: it runs again
                self._owe([r for r in e.lost if start is None or P.seq_before(r[0], start)])
                self._note_refusals(e.refused, e.unreported)
                seen += 1
                self.resets_seen += 1
                if seen > resets:
                    during = " (the last while its scene was being restored)" if start is None else ""
                    raise LinkIOError(f"the device was reset {seen} times during one call{during}; "
                                      f"giving up: is something resetting it (power, a watchdog)? "
                                      f"[{e}]") from e
                self._unrestored = True

    def _lost_error(self) -> Union[DeviceError, LinkIOError]:
        """What the restoring could not send again, and the refusals the reset named, once: the
        first refusal as a DeviceError (its code, type and seq), the rest named in it; without
        one a LinkIOError."""
        parts: List[str] = []
        refused, self._refused = self._refused, []
        parts += [f"{P.type_name(e.req_type)} (seq {e.seq}) was refused before it too: {e.device_message} "
                  f"[{P.ERROR_NAMES.get(e.code, f'error {e.code}')}]" for e in refused[1:]]
        if self._unkept:
            parts.append(f"{_names(self._unkept)}, sent earlier, never acknowledged; the scene was "
                         f"sent again, these are not part of it: send them again")
        parts += self._lost_parts
        self._unkept, self._lost_parts = [], []
        if refused:
            first = refused[0]
            return DeviceError(first.code, first.req_type, first.seq,
                               "; ".join([f"{first.device_message} (refused before a device reset; the "
                                          f"scene was sent again)"] + parts))
        return LinkIOError("after a device reset: " + "; and ".join(parts))

    def _note_refusals(self, refused: List[DeviceError], unreported: int) -> None:
        """Refusals a reset named, raised once the scene is restored (_lost_error)."""
        self._refused += refused
        if unreported:
            self._lost_parts.append(f"{unreported} request(s) sent earlier were refused before "
                                    f"it, the report lost on the way (the device's last error "
                                    f"went with the reset)")

    def _owe(self, lost: List[Tuple[int, int]]) -> None:
        """Notes what the restoring owes for requests of earlier calls that were lost."""
        for seq, typ in lost:
            if typ == P.DRAW_FRAME:
                self._redraw = True
            elif typ not in _RESTORED:
                self._unkept.append((seq, typ))

    def _after_reset(self) -> None:
        self.info = self.link.connect()
        # one more reset found by connect() itself: its refusals too, not raised mid-restoring
        self._note_refusals(*self.link.take_reset_refusals())
        self._restores += 1
        try:
            self.link.flush()
        except RequestsLost as e:
            # left unacknowledged by a connection that ended without a reset seen (a restoring
            # cut short by a timeout): applied or not, the restoring sends the scene anyway
            self._owe(e.requests)
        if not self.restore:
            self._unrestored = False  # said once
            raise LinkIOError("device was reset and restore=False: its scene is gone")
        for mesh_id, (blob, kind) in self._meshes.items():
            self._upload(mesh_id, blob, None, MeshUpload(mesh_id, len(blob), P.crc32(blob), kind=kind))
        self._restore_objects()
        self._restore_rigs()
        for payload in self._matrices.values():
            self.link.send(P.SET_MATRIX, payload)
        if self._camera is not None:
            self.link.send(P.SET_CAMERA, self._camera)
        for payload in self._lights.values():
            self.link.send(P.SET_LIGHT, payload)
        if self._state:
            self.link.send(P.SET_STATE, P.pack_state(sorted(self._state.items())))
        self.link.flush()

    def _gone(self, mesh_id: int, kind: int) -> str:
        """Why mesh_id holds no committed mesh of kind after the restoring, or ''."""
        held = self._meshes.get(mesh_id)
        if held is None:
            return f"{'texture' if kind == P.MESH_KIND_TEXTURE else 'mesh'} {mesh_id} is gone (deleted, " \
                   f"or never uploaded through this Device)"
        if held[1] != kind:
            return f"id {mesh_id} now holds a {'texture' if held[1] == P.MESH_KIND_TEXTURE else 'mesh'}"
        return ""

    def _restore_objects(self) -> None:
        """The objects, each bound to its mesh again. The device keeps an object bound to a
        mesh id that no longer holds a mesh (not drawn) or to a texture that is gone (drawn
        untextured), and draws it as before once they are uploaded again; SET_OBJECT takes
        neither, and was refused here (a bare DeviceError, the rest of the scene not sent
        again). Such an object is forgotten, with its matrix, or sent without its texture;
        either is named after the restoring."""
        for obj, payload in list(self._objects.items()):
            o = P.SetObject.unpack(payload)
            why = self._gone(o.mesh_id, P.MESH_KIND_TRIS)
            if why:
                del self._objects[obj]
                self._matrices.pop(obj, None)
                self._lost_parts.append(f"object {obj} was not sent again: {why}; set it up again "
                                        f"once its mesh is uploaded")
                continue
            why = "" if o.texture_id == P.NO_TEXTURE else self._gone(o.texture_id, P.MESH_KIND_TEXTURE)
            if why:
                payload = replace(o, texture_id=P.NO_TEXTURE).pack()
                self._objects[obj] = payload
                self._lost_parts.append(f"the texture of object {obj} was not sent again: {why}; the "
                                        f"object is drawn untextured; set it again once the texture "
                                        f"is uploaded")
            self.link.send(P.SET_OBJECT, payload)

    def _restore_rigs(self) -> None:
        """The rigs, behind the objects they belong to (a skin slot wants its object bound to a
        committed mesh). A rig whose object is no longer bound to the mesh it was sent for (or
        whose mesh is gone) is drawn rigid, and the device could have drawn it skinned again
        once bound back: that is lost here, forgotten and named after the restoring. They go
        in the order of the device's skin slots, which it fills from the first again: the
        slot a later SET_SKELETON takes over is the same rig's as without the reset."""
        order = [o for o in self._slots if o is not None and o in self._rigs]
        self._slots = []
        for obj in sorted(o for o in self._foreign if o in self._objects and o not in self._rigs):
            self._lost_parts.append(f"the rig of object {obj} was not sent again: its SET_SKELETON was "
                                    f"not sent through this Device, which keeps no rig for it (a rig the "
                                    f"device held for it is gone: the object is drawn rigid); send the "
                                    f"rig again (fixel.anim.upload)")
        self._foreign.clear()
        for obj in order + [o for o in self._rigs if o not in order]:
            rig = self._rigs[obj]
            bound = self._objects.get(obj)
            mesh_id = P.SetObject.unpack(bound).mesh_id if bound is not None else None
            if mesh_id != rig.mesh_id or rig.mesh_id not in self._meshes:
                del self._rigs[obj]
                why = ("that object is not set up" if mesh_id is None else
                       f"that object is bound to mesh {mesh_id}" if mesh_id != rig.mesh_id else
                       f"mesh {mesh_id} was deleted")
                self._lost_parts.append(f"the rig of object {obj} (for mesh {rig.mesh_id}) was not sent "
                                        f"again: {why}: the object is drawn rigid; bind it to that mesh "
                                        f"and send the rig again (fixel.anim.upload)")
                continue
            vertices = _vertex_count(self._meshes[rig.mesh_id][0])
            loaded = rig.weights_loaded
            if rig.fit(vertices):
                self._lost_parts.append(
                    f"the weights of vertices {vertices}..{loaded - 1} of the rig of object {obj} were not "
                    f"sent again: mesh {rig.mesh_id} now has {vertices} vertices (the object is drawn "
                    f"skinned; bound to a mesh of more vertices it is drawn rigid); send the rig again "
                    f"(fixel.anim.upload) for such a mesh")
            for typ, payload in rig.messages(self.link.max_payload):
                self.link.send(typ, payload)
            self._slots.append(obj)

    def _rig_live(self, obj: Optional[int]) -> bool:
        """obj's skin slot is one the device keeps for it (anim.c slot_live, object_mesh): obj
        bound to the mesh its rig was sent for, and that id holding a mesh."""
        rig = self._rigs.get(obj) if obj is not None else None
        bound = self._objects.get(obj) if obj is not None else None
        return (rig is not None and bound is not None and rig.mesh_id in self._meshes
                and P.SetObject.unpack(bound).mesh_id == rig.mesh_id)

    def _take_slot(self, obj: int) -> None:
        """The skin slot the device gives a SET_SKELETON of obj (anim.c set_skeleton): obj's
        own live one, else the first that is not live, whose rig the device then no longer
        holds (it was kept here and sent again after a reset: drawn skinned, where the device
        drew that object rigid). obj's other slots are freed."""
        slots = self._slots
        at = next((i for i, o in enumerate(slots) if o == obj and self._rig_live(o)), None)
        if at is None:
            at = next((i for i, o in enumerate(slots) if not self._rig_live(o)), len(slots))
        if at < len(slots) and slots[at] not in (None, obj):
            self._rigs.pop(slots[at], None)  # type: ignore[arg-type]
        slots[:] = [None if o == obj else o for o in slots]
        if at == len(slots):
            slots.append(obj)
        else:
            slots[at] = obj

    def _keep_rig(self, typ: int, payload: bytes) -> None:
        """A rig message (fixel.anim) sent, kept for the restoring. A SET_SKELETON replaces
        the object's rig, for the mesh the object is bound to now; one for an object this
        Device did not set up cannot be sent again with it, and is not kept."""
        obj = object_of(payload)
        if obj is None:
            return
        if typ == SET_SKELETON:
            if not skeleton_bones(payload):
                return  # refused by the device, which keeps the rig it had
            bound = self._objects.get(obj)
            self._take_slot(obj)
            self._rigs.pop(obj, None)
            if bound is not None:
                self._rigs[obj] = Rig(P.SetObject.unpack(bound).mesh_id, bytes(payload))
                self._foreign.discard(obj)
        elif obj in self._rigs:
            self._rigs[obj].take(typ, bytes(payload))
        else:  # a skeleton sent another way (another Device), or one the device refuses
            self._foreign.add(obj)

    def _command(self, typ: int, payload: bytes, *, work: float = 0.0, wait: bool = False) -> None:
        def run() -> None:
            self.link.send(typ, payload, work=work)
            if wait:
                self.link.flush()
        self._resilient(run)
        if typ in RIG_TYPES:
            self._keep_rig(typ, payload)

    def _query(self, typ: int, payload: bytes = b"", *, work: float = 0.0) -> P.Frame:
        return self._resilient(lambda: self._ask(typ, payload, work=work))

    def _ask(self, typ: int, payload: bytes = b"", *, work: float = 0.0) -> P.Frame:
        """One request and its reply, a device reset raised to the caller (_resilient)."""
        frame = self.link.send(typ, payload, reply=True, work=work)
        assert frame is not None
        if frame.type != typ | P.REPLY:
            raise VerifyError(f"{P.type_name(typ)} was answered with {P.type_name(frame.type)}")
        return frame

    def sync(self) -> None:
        """Waits until the device has applied everything sent so far."""
        self._resilient(self.link.flush)

    # ------------------------------------------------------------------ meshes
    def mesh_status(self, mesh_id: int) -> P.MeshStatus:
        mesh_id = self._id("mesh id", mesh_id, self.info.max_meshes)
        return self._resilient(lambda: self._mesh_status(mesh_id))

    def _mesh_status(self, mesh_id: int) -> P.MeshStatus:
        status = _decode(P.MESH_STATUS, P.MeshStatus.unpack,
                         self._ask(P.MESH_STATUS, P.MeshId(mesh_id).pack()).payload)
        if status.mesh_id != mesh_id:
            raise VerifyError(f"MESH_STATUS answered for mesh {status.mesh_id}, asked for mesh {mesh_id}")
        return status

    def upload_mesh(self, mesh_id: int, mesh: Any, progress: Optional[ProgressFn] = None,
                    kind: int = P.MESH_KIND_TRIS) -> MeshUpload:
        """Uploads a mesh (a QuantizedMesh or a kind-1 blob) in chunks and commits it. An upload
        that was interrupted (host or device gone) resumes where MESH_STATUS says. kind is
        P.MESH_KIND_TRIS, or P.MESH_KIND_TEXTURE for a kind-2 blob (upload_texture)."""
        if (isinstance(kind, bool) or not isinstance(kind, (int, np.integer))
                or int(kind) not in _MESH_HEADERS):
            raise UsageError(f"mesh kind {kind!r} is out of range: the device takes "
                             f"{P.MESH_KIND_TRIS} (triangles) or {P.MESH_KIND_TEXTURE} (a texture)")
        kind = int(kind)
        mesh_id = self._id("texture id" if kind == P.MESH_KIND_TEXTURE else "mesh id", mesh_id,
                           self.info.max_meshes)
        blob = mesh if isinstance(mesh, (bytes, bytearray)) else blob_from_mesh(mesh)
        blob = bytes(blob)
        if len(blob) < _MESH_HEADERS[kind]:
            raise UsageError(f"a blob of {len(blob)} bytes is shorter than its header: the device "
                             f"takes one of {_MESH_HEADERS[kind]} bytes or more for this kind")
        if len(blob) > self.info.mesh_memory:
            raise UsageError(f"mesh of {len(blob)} bytes exceeds the device's mesh memory "
                             f"({self.info.mesh_memory} bytes)")
        if kind == P.MESH_KIND_TRIS:
            self._check_vertex_count(blob)
        result = MeshUpload(mesh_id, len(blob), P.crc32(blob), kind=kind)

        def run() -> MeshUpload:
            return self._upload(mesh_id, blob, progress, result)
        self._resilient(run)
        self._meshes[mesh_id] = (blob, kind)
        return result

    def _check_vertex_count(self, blob: bytes) -> None:
        """The device takes max_vertices (HELLO_INFO) a mesh, and checks it at MESH_COMMIT:
        after the whole upload."""
        count = _vertex_count(blob)
        if self.info.max_vertices and count > self.info.max_vertices:
            raise UsageError(f"mesh of {count} vertices: this device takes {self.info.max_vertices} a mesh")

    def _upload(self, mesh_id: int, blob: bytes, progress: Optional[ProgressFn], result: MeshUpload) -> MeshUpload:
        # called inside _resilient (upload_mesh, _after_reset): a reset is raised to it, so
        # that one count bounds the resets of a call, those while restoring included
        status = self._mesh_status(mesh_id) if self.link.info else None
        start = 0
        if (status is not None and status.state in (P.MESH_UPLOADING, P.MESH_READY_UPLOADING)
                and status.size == result.size and status.crc == result.crc and status.kind == result.kind):
            start = status.next_offset  # resume
        else:
            self.link.send(P.MESH_CREATE, P.MeshCreate(mesh_id, result.kind, 0, result.size, result.crc).pack())
            # a refused CREATE (its store full) is raised before any WRITE goes:
            # each WRITE behind it would be refused too, and raised by the calls that follow
            self.link.flush()
        result.resumed_from = start
        try:
            self._write_chunks(mesh_id, blob, start, progress)
            # verifying the CRC costs the device a pass over the blob
            self.link.send(P.MESH_COMMIT, P.MeshId(mesh_id).pack(), work=len(blob) * 2e-7)
            self.link.flush()
        except DeviceError:
            # a refused WRITE (not at the device's next offset): the WRITEs and the COMMIT
            # already sent behind it are refused in turn; their refusals belong to this
            # upload, not to the calls that follow
            self._drain()
            raise
        return result

    def _write_chunks(self, mesh_id: int, blob: bytes, offset: int, progress: Optional[ProgressFn]) -> None:
        chunk = self.link.max_payload - 6
        while offset < len(blob):
            data = blob[offset:offset + chunk]
            self.link.send(P.MESH_WRITE, P.MeshWrite(mesh_id, offset, data).pack())
            offset += len(data)
            if progress is not None:
                progress(offset, len(blob))

    def _drain(self) -> None:
        """Waits until every request sent is acknowledged, dropping the refusals that come
        back (each raised once, so the device's error count is accounted for too)."""
        while True:
            try:
                self.link.flush()
                return
            except DeviceError:
                continue

    def upload_texture(self, texture_id: int, image: Any, *, filter: int = 0, wrap: int = 0,
                       progress: Optional[ProgressFn] = None) -> MeshUpload:
        """Uploads an RGB image ((h, w, 3) uint8 array, or a PIL image) as an RGB565 texture.
        Textures share the id space of meshes (texture_id < info.max_meshes); sides are powers
        of two up to 1024. Objects use it through set_object(..., texture=texture_id)."""
        texture_id = self._id("texture id", texture_id, self.info.max_meshes)
        raw = np.asarray(image.convert("RGB") if hasattr(image, "convert") else image)
        if raw.ndim != 3 or raw.shape[2] != 3:
            raise UsageError(f"a texture is an (h, w, 3) RGB image, got shape {raw.shape}")
        # cast as it is, floats in 0..1 were cut to 0 (black) and 300 wrapped to 44
        if raw.dtype != np.uint8 and not (raw.dtype.kind in "iu" and (raw.size == 0 or (
                int(raw.min()) >= 0 and int(raw.max()) <= 255))):
            raise UsageError(f"a texture's values are whole numbers 0..255 (uint8), got {raw.dtype}"
                             + (f" from {raw.min()} to {raw.max()}" if raw.size and raw.dtype.kind in "iuf" else ""))
        for side, label in zip(raw.shape[1::-1], ("width", "height")):
            if not 1 <= side <= 1024 or side & (side - 1):
                raise UsageError(f"texture {label} {side} must be a power of two, 1..1024")
        arr = raw.astype(np.uint8)
        r, g, b = (arr[..., i].astype(np.uint16) for i in range(3))
        texels = ((r >> 3) << 11) | ((g >> 2) << 5) | (b >> 3)
        # render.h fxl_texture_t; the device checks them at MESH_COMMIT, after the whole upload
        blob = P.texture_blob(arr.shape[1], arr.shape[0], P.TEX_RGB565, texels.astype("<u2").tobytes(),
                              filter=_field("filter", filter, 1, "0 nearest, 1 bilinear"),
                              wrap=_field("wrap", wrap, 1, "0 repeat, 1 clamp"))
        return self.upload_mesh(texture_id, blob, progress, kind=P.MESH_KIND_TEXTURE)

    def delete_mesh(self, mesh_id: int) -> None:
        mesh_id = self._id("mesh id", mesh_id, self.info.max_meshes)
        self._command(P.MESH_DELETE, P.MeshId(mesh_id).pack(), wait=True)
        self._meshes.pop(mesh_id, None)

    # ------------------------------------------------------------------ scene
    def set_object(self, object_id: int, mesh_id: int, *, visible: bool = True,
                   color: Colour = 0xFFFFFF, specular: Colour = 0,
                   shininess: int = 16, shade: int = 0, cull: int = 1, persp: int = 0,
                   depth_test: bool = True, depth_write: bool = True, texture: Optional[int] = None) -> None:
        """Binds object_id to a committed mesh with a material (render.h fxl_material_t:
        shade 0 flat, 1 gouraud, 2 lit; cull 0 none, 1 back, 2 front; texture: the id of an
        uploaded texture, which modulates the colour through the mesh's uvs)."""
        object_id = self._id("object id", object_id, self.info.max_objects)
        mesh_id = self._id("mesh id", mesh_id, self.info.max_meshes)
        if texture is not None:  # 0xFFFF is the wire's "no texture"
            texture = self._id("texture id", texture, self.info.max_meshes, P.NO_TEXTURE - 1)
            self._needs(P.FEAT_TEXTURE, "texture support", "texture")
        # checked first: visible="no" was a visible object, and a depth_test that is an array
        # a bare ValueError (its truth value ambiguous)
        shown, test, write = (_flag(k, v) for k, v in (
            ("visible", visible), ("depth_test", depth_test), ("depth_write", depth_write)))
        if test or write:
            self._needs(P.FEAT_DEPTH, "depth buffer", "depth_test and depth_write (pass False)")
        payload = P.SetObject(object_id, mesh_id, P.OBJ_VISIBLE if shown else 0, _rgb(color), _rgb(specular),
                              _field("shininess", shininess, 255, "0..255"),
                              _field("shade", shade, 2, "0 flat, 1 gouraud, 2 lit"),
                              _field("cull", cull, 2, "0 none, 1 back, 2 front"),
                              _field("persp", persp, 2, "0 exact, 1 subdiv, 2 affine"),
                              test, write, P.NO_TEXTURE if texture is None else texture).pack()
        self._command(P.SET_OBJECT, payload)
        self._objects[object_id] = payload

    def set_matrix(self, object_id: int, model: Union[Matrix, Sequence[int]], *, q16: bool = False) -> None:
        """Sets an object's model matrix: a 4x4 float array (row-major as numpy writes it), or with
        q16=True 16 Q16.16 integers column-major. Pipelined: returns before the device applies it.
        A float matrix that Q16.16 rounding makes singular or distorts (as the scene loader
        refuses: a scale of 1e-6 on one axis, a rotation scaled by 2e-5) is a UsageError;
        one singular as given (a planar shadow) is sent. With q16=True the values are sent
        as they are. The matrix of an object this Device did not set up (set_object) is not
        sent again after a device reset: the device refuses it, the object not being there
        (and set up later, the object starts from the identity)."""
        object_id = self._id("object id", object_id, self.info.max_objects)
        m = _check_affine("model matrix", _as_rounded("model matrix", model,
                                                      _matrix_q16(model, q16, "model matrix"), q16))
        payload = P.SetMatrix(object_id, 0, m).pack()
        self._command(P.SET_MATRIX, payload)
        if object_id in self._objects:
            self._matrices[object_id] = payload

    def set_camera(self, view: Union[Matrix, Sequence[int]], proj: Union[Matrix, Sequence[int]], *,
                   q16: bool = False) -> None:
        """Sets the view and projection matrices (4x4 float arrays, or with q16=True 16 Q16.16
        integers each, column-major). As set_matrix, float matrices that Q16.16 rounding makes
        singular or distorts are a UsageError, and so is a projection whose x, y or last row
        rounds to zeros (nothing would be drawn); with q16=True they are sent as they are."""
        v = _as_rounded("view matrix", view, _matrix_q16(view, q16, "view matrix"), q16)
        p = _as_rounded("projection", proj, _matrix_q16(proj, q16, "projection"), q16, "projection")
        payload = P.SetCamera(_check_affine("view matrix", v), _check_projection(p)).pack()
        self._command(P.SET_CAMERA, payload)
        self._camera = payload

    def set_light(self, index: int, direction: Optional[Sequence[float]] = (0.0, 0.0, 1.0),
                  color: Colour = 0xFFFFFF) -> None:
        """A directional light (direction towards the light, normalised here); None turns it off."""
        index = self._id("light index", index, self.info.max_lights, 0xFF)
        if direction is None:
            payload = P.SetLight(index, P.LIGHT_OFF, 0, [0, 0, 0], 0).pack()
        else:
            payload = P.SetLight(index, P.LIGHT_DIRECTIONAL, 0, _direction(direction), _rgb(color)).pack()
        self._command(P.SET_LIGHT, payload)
        self._lights[index] = payload

    def set_state(self, *, clear_color: Optional[Colour] = None,
                  ambient: Optional[Colour] = None, full_redraw: bool = False) -> None:
        pairs: List[Tuple[int, int]] = []
        if clear_color is not None:
            pairs.append((P.STATE_CLEAR_RGB, _rgb(clear_color)))
        if ambient is not None:
            pairs.append((P.STATE_AMBIENT_RGB, _rgb(ambient)))
        if full_redraw:
            pairs.append((P.STATE_FULL_REDRAW, 1))
        if not pairs:
            return
        self._command(P.SET_STATE, P.pack_state(pairs))
        for k, v in pairs:
            if k != P.STATE_FULL_REDRAW:
                self._state[k] = v

    def _frame_work(self) -> float:
        return self.info.width * self.info.height * 1e-6 + 0.05

    def draw(self, wait: bool = True) -> None:
        """Renders and flushes a frame; with wait=True returns once the device has drawn it."""
        self._command(P.DRAW_FRAME, P.U32(0).pack(), work=self._frame_work(), wait=wait)

    def reset(self) -> None:
        """Clears the device's scene (meshes, objects, camera, lights, state, counters)."""
        self._command(P.RESET, P.U32(0).pack(), wait=True)
        self._meshes.clear()
        self._objects.clear()
        self._matrices.clear()
        self._camera = None
        self._lights.clear()
        self._state.clear()
        self._rigs.clear()
        self._slots.clear()
        self._foreign.clear()

    # ------------------------------------------------------------------ reading back
    @overload
    def readback(self, x: int = ..., y: int = ..., w: Optional[int] = ..., h: Optional[int] = ..., *,
                 native: Literal[False] = ...) -> np.ndarray: ...

    @overload
    def readback(self, x: int = ..., y: int = ..., w: Optional[int] = ..., h: Optional[int] = ..., *,
                 native: Literal[True]) -> NativeImage: ...

    def readback(self, x: int = 0, y: int = 0, w: Optional[int] = None, h: Optional[int] = None, *,
                 native: bool = False) -> Union[np.ndarray, NativeImage]:
        """The rectangle as an (h, w, 3) uint8 RGB array or, with native=True, as a NativeImage:
        the bytes in the panel's own format (HELLO_INFO.pixel_format) plus that format. Read in
        as many READBACK requests as the payload limit needs (each re-renders the current scene
        on the device)."""
        w = self.info.width - x if w is None else w
        h = self.info.height - y if h is None else h
        if not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in (x, y, w, h)):
            raise UsageError(f"rectangle {x},{y} {w}x{h} is not whole pixels inside the "
                             f"{self.info.width}x{self.info.height} panel")
        # Python ints: numpy's small ones wrapped (uint8 250 + 10 is 4) past the check below
        x, y, w, h = int(x), int(y), int(w), int(h)
        if w <= 0 or h <= 0 or x < 0 or y < 0 or x + w > self.info.width or y + h > self.info.height:
            raise UsageError(f"rectangle {x},{y} {w}x{h} is not whole pixels inside the "
                             f"{self.info.width}x{self.info.height} panel")
        if not native:
            grid = self._read_grid(x, y, w, h, P.PIX_RGB888, _UNITS[FMT_RGB888])
            return grid.reshape(h, w, 3)
        fmt = self.info.pixel_format
        if fmt not in _UNITS:
            raise VerifyError(f"the device announces an unknown pixel format {fmt}")
        grid = self._read_grid(x, y, w, h, P.PIX_NATIVE, _UNITS[fmt])
        return NativeImage(grid.tobytes(), fmt, w, h)

    def _read_grid(self, x: int, y: int, w: int, h: int, pix: int, unit: Tuple[int, int, int]) -> np.ndarray:
        """The rectangle as its byte grid (rows of units x unit bytes), read in tiles whose
        corners fall on unit boundaries, so that the tiles' packed bytes line up."""
        ur, uc, bpu = unit
        gw, gh = -(-w // uc), -(-h // ur)
        out = np.zeros((gh, gw * bpu), dtype=np.uint8)
        room = self.link.max_payload - 12
        cols_u = min(gw, room // bpu)
        rows_u = max(1, room // (bpu * cols_u))
        for gy in range(0, gh, rows_u):
            ty, th = gy * ur, min(rows_u * ur, h - gy * ur)
            for gx in range(0, gw, cols_u):
                tx, tw = gx * uc, min(cols_u * uc, w - gx * uc)
                req = P.Readback(x + tx, y + ty, tw, th, pix).pack()
                frame = self._query(P.READBACK, req, work=self._frame_work())
                head = _decode(P.READBACK, P.Readback.unpack, frame.payload[:12])
                tgw, tgh = -(-tw // uc), -(-th // ur)
                if ((head.x, head.y, head.w, head.h, head.format) != (x + tx, y + ty, tw, th, pix)
                        or len(frame.payload) != 12 + tgw * tgh * bpu):
                    raise VerifyError(f"READBACK answered {head} with {len(frame.payload)} bytes")
                tile = np.frombuffer(frame.payload[12:], dtype=np.uint8).reshape(tgh, tgw * bpu)
                out[gy:gy + tgh, gx * bpu:(gx + tgw) * bpu] = tile
        return out

    def capture(self) -> np.ndarray:
        """The whole panel as (height, width, 3) uint8 RGB."""
        return self.readback()

    def capture_png(self, path: str) -> None:
        from PIL import Image
        Image.fromarray(self.capture(), "RGB").save(path)

    def stats(self) -> P.Stats:
        """STATS: per-stage counters since boot or reset (PROTOCOL.md lists them); times are in
        ticks of info.clock_hz, 64-bit where the device sends their high words (.bits(name)).
        Counters wrap: take differences of two replies with fixel.protocol.stats_delta."""
        return _decode(P.STATS, P.unpack_stats, self._query(P.STATS).payload)

    def fault_record(self, clear: bool = False) -> P.FaultRecord:
        """FAULT_RECORD: the board's last HardFault (count 0: none since power-up or the last
        clear); clear=True clears the record once read. fixel.fault names CFSR's and HFSR's
        bits. Boards announce it (HELLO_INFO features bit 6); the simulator does not, and
        would answer E_TYPE. A board that also announces bit 7 (FEAT_FAULT_LONG) is asked for
        the long reply: the record's streak (faults in a row) and mode (safe_mode: the board
        started without its panel) are set; they are None from a board without bit 7, which
        would refuse the long request.

        clear=True reads the record first, then clears it (two requests; none to clear when
        the count is 0). One request that read and cleared lost the record when a device reset
        took its reply: sent again after the reset, it read the emptied record. Now, after a
        reset, a record found empty is the one this call cleared, and the one read before is
        returned; a record found again (the clear not applied, or a newer fault since) is
        cleared and returned. A LinkIOError (a timeout, too many resets) while the clear is
        not confirmed names the record read, which the device may have cleared."""
        if not self.info.features & P.FEAT_FAULT:
            raise UsageError(f"fault_record: this device has no fault record (HELLO_INFO features "
                             f"0x{self.info.features:X}, bit 6 clear): boards keep one, the simulator does not")
        if not _flag("clear", clear):
            return self._resilient(lambda: self._fault_ask(0))
        read: Optional[P.FaultRecord] = None  # read by this call, its clear not confirmed

        def run() -> P.FaultRecord:
            nonlocal read
            rec = self._fault_ask(0)
            if not rec.count:
                return rec if read is None else read  # cleared by this call, its reply lost
            read = rec
            return self._fault_ask(P.FAULT_CLEAR)
        try:
            return self._resilient(run)
        except LinkIOError as e:
            if read is None:
                raise
            from .fault import describe  # fixel.fault imports fixel.protocol only
            raise LinkIOError(f"{e}; the fault record read before it, which the device may have "
                              f"cleared: {'; '.join(' '.join(line.split()) for line in describe(read))}") from e

    def _fault_ask(self, flags: int) -> P.FaultRecord:
        long = bool(self.info.features & P.FEAT_FAULT_LONG)
        frame = self._ask(P.FAULT_RECORD, P.U32(flags | (P.FAULT_LONG if long else 0)).pack())
        return _decode(P.FAULT_RECORD, lambda p: P.FaultRecord.unpack(p, long), frame.payload)


def ppm_bytes(image: np.ndarray) -> bytes:
    """An (h, w, 3) image as a binary (P6, maxval 255) PPM."""
    h, w, _ = image.shape
    return f"P6\n{w} {h}\n255\n".encode() + np.ascontiguousarray(image, dtype=np.uint8).tobytes()


def write_ppm(path: str, image: np.ndarray) -> None:
    """Writes image to path as a PPM, whole or not at all (fixel.outfile): a failed write
    leaves an older file as it was and is an OutputError naming path."""
    replace_with(path, ppm_bytes(image))


def read_ppm(path: str) -> np.ndarray:
    """A binary (P6, maxval 255) PPM as (h, w, 3) uint8."""
    data = open(path, "rb").read()
    fields: List[bytes] = []
    i = 0
    while len(fields) < 4:
        while i < len(data) and data[i:i + 1].isspace():
            i += 1
        if data[i:i + 1] == b"#":
            while i < len(data) and data[i:i + 1] != b"\n":
                i += 1
            continue
        j = i
        while j < len(data) and not data[j:j + 1].isspace():
            j += 1
        fields.append(data[i:j])
        i = j
    if fields[0] != b"P6" or fields[3] != b"255":
        raise ValueError(f"{path}: not a binary 8-bit PPM")
    w, h = int(fields[1]), int(fields[2])
    pixels = data[i + 1:i + 1 + w * h * 3]
    return np.frombuffer(pixels, dtype=np.uint8).reshape(h, w, 3)

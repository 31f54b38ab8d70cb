"""Fixel wire protocol: COBS framing, CRC-32, frame header and message payloads.

The same format as firmware/proto (spec: firmware/proto/PROTOCOL.md); both codecs are checked
against tests/vectors/. On the wire a frame is COBS(header | payload | crc32) followed by 0x00;
the header is <BBHHHH: version, type, session, seq, ack, length (little-endian).
"""
from __future__ import annotations

import struct
import zlib
from dataclasses import Field, dataclass, field, fields
from typing import (Any, ClassVar, Dict, FrozenSet, Iterable, List, Mapping, Optional, Sequence, Tuple,
                    Type, TypeVar)

VERSION = 1
HEADER = struct.Struct("<BBHHHH")
HEADER_BYTES = HEADER.size
CRC_BYTES = 4
DEFAULT_PAYLOAD = 256
MAX_PAYLOAD = 4096
MAX_MSG = 64
REPLY = 0x80

# message types (proto.h)
HELLO = 0x00
ACK = 0x01
ERROR = 0x02
NOP = 0x03
LAST_ERROR = 0x04
HELLO_INFO = HELLO | REPLY
MESH_CREATE = 0x10
MESH_WRITE = 0x11
MESH_STATUS = 0x12
MESH_COMMIT = 0x13
MESH_DELETE = 0x14
SET_OBJECT = 0x18
SET_MATRIX = 0x19
SET_CAMERA = 0x1A
SET_LIGHT = 0x1B
SET_STATE = 0x1C
DRAW_FRAME = 0x20
READBACK = 0x21
STATS = 0x22
RESET = 0x23
BOOT_FIRST, BOOT_LAST = 0x40, 0x4F
ANIM_FIRST, ANIM_LAST = 0x50, 0x5F
BOARD_FIRST, BOARD_LAST = 0x60, 0x6F  # board support (firmware/boards/common)
FAULT_RECORD = 0x60

TYPE_NAMES: Dict[int, str] = {
    HELLO: "HELLO", ACK: "ACK", ERROR: "ERROR", NOP: "NOP", LAST_ERROR: "LAST_ERROR",
    HELLO_INFO: "HELLO_INFO", MESH_CREATE: "MESH_CREATE", MESH_WRITE: "MESH_WRITE",
    MESH_STATUS: "MESH_STATUS", MESH_STATUS | REPLY: "MESH_STATUS_REPLY",
    MESH_COMMIT: "MESH_COMMIT", MESH_DELETE: "MESH_DELETE", SET_OBJECT: "SET_OBJECT",
    SET_MATRIX: "SET_MATRIX", SET_CAMERA: "SET_CAMERA", SET_LIGHT: "SET_LIGHT",
    SET_STATE: "SET_STATE", DRAW_FRAME: "DRAW_FRAME", READBACK: "READBACK",
    READBACK | REPLY: "READBACK_REPLY", STATS: "STATS", STATS | REPLY: "STATS_REPLY",
    RESET: "RESET", FAULT_RECORD: "FAULT_RECORD", FAULT_RECORD | REPLY: "FAULT_RECORD_REPLY",
}


def type_name(t: int) -> str:
    return TYPE_NAMES.get(t, f"0x{t:02X}")


# error codes (proto_err_t)
E_FRAME, E_VERSION, E_LENGTH, E_TOO_LARGE, E_TYPE, E_SESSION = 1, 2, 3, 4, 5, 6
E_RANGE, E_NO_OBJECT, E_NO_MESH, E_NO_MEMORY, E_OFFSET, E_CRC = 7, 8, 9, 10, 11, 12
E_STATE, E_MESH, E_ARG, E_OVERRUN = 13, 14, 15, 16
ERROR_NAMES: Dict[int, str] = {
    E_FRAME: "bad frame", E_VERSION: "wrong protocol version", E_LENGTH: "bad length",
    E_TOO_LARGE: "frame too large", E_TYPE: "unknown message type", E_SESSION: "wrong session",
    E_RANGE: "index out of range", E_NO_OBJECT: "unknown object", E_NO_MESH: "unknown mesh",
    E_NO_MEMORY: "out of device memory", E_OFFSET: "bad offset", E_CRC: "CRC mismatch",
    E_STATE: "invalid in this state", E_MESH: "invalid mesh", E_ARG: "bad argument",
    E_OVERRUN: "receive overrun",
}

ERROR_FRAME = 1  # ERROR flag: about a frame as a whole, not a request of this session
# HELLO_INFO features, bit i named FEATURE_NAMES[i] (proto.h PROTO_FEAT_*)
FEATURE_NAMES: Tuple[str, ...] = ("depth", "lighting", "texture", "bands", "boot", "anim", "fault",
                                  "fault_streak")
(FEAT_DEPTH, FEAT_LIGHTING, FEAT_TEXTURE, FEAT_BANDS, FEAT_BOOT, FEAT_ANIM, FEAT_FAULT,
 FEAT_FAULT_LONG) = (1 << i for i in range(len(FEATURE_NAMES)))
FAULT_CLEAR = 1  # FAULT_RECORD flags bit 0: clear the record once read
# FAULT_RECORD flags bit 1: the long reply, with streak and mode. Only to a board announcing
# FEAT_FAULT_LONG: firmware before it refuses the bit (E_ARG).
FAULT_LONG = 2
FAULT_MODE_SAFE = 1  # FaultRecord.mode bit 0: the board runs in safe mode
FAULT_MODE_PANEL = 2  # FaultRecord.mode bit 1: the panel failed its bring-up, left out

MESH_KIND_TRIS = 1
MESH_KIND_TEXTURE = 2
TEX_RGB565, TEX_PAL8, TEX_GRAY8 = 0, 1, 2
MESH_NONE, MESH_UPLOADING, MESH_READY, MESH_READY_UPLOADING = 0, 1, 2, 3
OBJ_VISIBLE = 1
NO_TEXTURE = 0xFFFF
LIGHT_OFF, LIGHT_DIRECTIONAL = 0, 1
STATE_CLEAR_RGB, STATE_AMBIENT_RGB, STATE_FULL_REDRAW = 1, 2, 3
PIX_NATIVE, PIX_RGB888 = 0, 1

STAT_NAMES: List[str] = [
    "frames", "objects_drawn", "objects_culled", "vertices_transformed", "tris_in",
    "tris_culled_backface", "tris_culled_zero_area", "tris_culled_frustum", "tris_clipped",
    "tris_dropped", "tris_drawn", "pixels_written", "bytes_flushed", "t_transform", "t_setup",
    "t_raster", "t_flush", "rx_bytes", "rx_frames", "rx_bad_frames", "rx_oversize",
    "rx_duplicates", "rx_out_of_order", "errors_sent", "tx_bytes", "rx_overruns",
    "panel_errors",
    "t_transform_hi", "t_setup_hi", "t_raster_hi", "t_flush_hi",
]
# High words of the 64-bit counters: the high word's name -> the counter whose low word it extends.
STAT_HIGH_WORDS: Dict[str, str] = {f"{t}_hi": t for t in ("t_transform", "t_setup", "t_raster", "t_flush")}


class ProtocolError(ValueError):
    """A frame or payload that does not decode; .code is the proto_err_t it corresponds to."""

    def __init__(self, code: int, message: str) -> None:
        super().__init__(message)
        self.code = code


def crc32(data: bytes, crc: int = 0) -> int:
    return zlib.crc32(data, crc) & 0xFFFFFFFF


def cobs_encode(data: bytes) -> bytes:
    out = bytearray([0])
    code_at, code = 0, 1
    for b in data:
        if b == 0:
            out[code_at] = code
            code_at, code = len(out), 1
            out.append(0)
        else:
            out.append(b)
            code += 1
            if code == 0xFF:
                out[code_at] = code
                code_at, code = len(out), 1
                out.append(0)
    out[code_at] = code
    return bytes(out)


def cobs_decode(data: bytes) -> bytes:
    out = bytearray()
    i, n = 0, len(data)
    while i < n:
        code = data[i]
        i += 1
        if code == 0 or code - 1 > n - i:
            raise ProtocolError(E_FRAME, "malformed COBS block")
        block = data[i:i + code - 1]
        if 0 in block:
            raise ProtocolError(E_FRAME, "0x00 inside a COBS frame")
        out += block
        i += code - 1
        if code != 0xFF and i < n:
            out.append(0)
    return bytes(out)


def wire_bytes(payload_len: int) -> int:
    """Worst-case encoded frame size including the delimiter (PROTO_WIRE_BYTES)."""
    raw = HEADER_BYTES + payload_len + CRC_BYTES
    return raw + raw // 254 + 2


@dataclass(frozen=True)
class Frame:
    type: int
    payload: bytes = b""
    session: int = 0
    seq: int = 0
    ack: int = 0
    version: int = VERSION

    def encode(self) -> bytes:
        if len(self.payload) > MAX_PAYLOAD:
            raise ProtocolError(E_TOO_LARGE, f"payload of {len(self.payload)} bytes > {MAX_PAYLOAD}")
        head = HEADER.pack(self.version, self.type, self.session & 0xFFFF, self.seq & 0xFFFF,
                           self.ack & 0xFFFF, len(self.payload))
        raw = head + self.payload
        return cobs_encode(raw + struct.pack("<I", crc32(raw))) + b"\x00"

    @property
    def name(self) -> str:
        return type_name(self.type)


def decode_frame(body: bytes) -> Frame:
    """Decodes one frame's COBS bytes (without the delimiter). Raises ProtocolError with the
    code the C decoder returns: E_FRAME, E_VERSION or E_LENGTH."""
    raw = cobs_decode(body)
    if len(raw) < HEADER_BYTES + CRC_BYTES:
        raise ProtocolError(E_FRAME, f"frame of {len(raw)} bytes is shorter than a header")
    (crc,) = struct.unpack_from("<I", raw, len(raw) - CRC_BYTES)
    if crc32(raw[:-CRC_BYTES]) != crc:
        raise ProtocolError(E_FRAME, "CRC mismatch")
    version, typ, session, seq, ack, length = HEADER.unpack_from(raw)
    if version != VERSION:
        raise ProtocolError(E_VERSION, f"protocol version {version}, expected {VERSION}")
    payload = raw[HEADER_BYTES:-CRC_BYTES]
    if length != len(payload):
        raise ProtocolError(E_LENGTH, f"header length {length} but {len(payload)} payload bytes")
    return Frame(typ, payload, session, seq, ack, version)


class FrameReader:
    """Splits a byte stream at 0x00 delimiters and decodes frames; bad frames are counted and
    skipped, which resynchronises on the next delimiter."""

    def __init__(self, max_wire: int = wire_bytes(MAX_PAYLOAD)) -> None:
        self._buf = bytearray()
        self._overflow = False
        self.max_wire = max_wire
        self.bad_frames = 0
        self.oversize = 0
        self.last_error: Optional[ProtocolError] = None

    def feed(self, data: bytes) -> List[Frame]:
        frames: List[Frame] = []
        start = 0
        while True:
            end = data.find(b"\x00", start)
            chunk = data[start:] if end < 0 else data[start:end]
            if not self._overflow:
                if len(self._buf) + len(chunk) > self.max_wire:
                    self._overflow = True
                    self._buf.clear()
                else:
                    self._buf += chunk
            if end < 0:
                return frames
            start = end + 1
            if self._overflow:
                self.oversize += 1
                self._overflow = False
            elif self._buf:
                try:
                    frames.append(decode_frame(bytes(self._buf)))
                except ProtocolError as exc:
                    self.bad_frames += 1
                    self.last_error = exc
            self._buf.clear()


# ---------------------------------------------------------------------------- messages
M = TypeVar("M", bound="Message")


class Message:
    """A fixed-layout payload: FORMAT is a struct format over the dataclass fields in order
    (array fields are flattened)."""

    FORMAT: ClassVar[str] = ""
    TYPE: ClassVar[int] = -1
    # set by @dataclass on each subclass; declared so that fields() takes a Message
    __dataclass_fields__: ClassVar[Dict[str, Field[Any]]]

    def pack(self) -> bytes:
        values: List[int] = []
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, (list, tuple)):
                values.extend(int(x) for x in v)
            else:
                values.append(int(v))
        return struct.pack(self.FORMAT, *values)

    @classmethod
    def unpack(cls: Type[M], payload: bytes) -> M:
        st = struct.Struct(cls.FORMAT)
        if len(payload) != st.size:
            raise ProtocolError(E_LENGTH, f"{cls.__name__}: {len(payload)} bytes, expected {st.size}")
        values = list(st.unpack(payload))
        kwargs: Dict[str, Any] = {}
        for f in fields(cls):
            default = f.default_factory() if callable(f.default_factory) else None
            if isinstance(default, list):
                n = len(default)
                kwargs[f.name], values = values[:n], values[n:]
            else:
                kwargs[f.name], values = values[0], values[1:]
        return cls(**kwargs)


def _zeros(n: int) -> List[int]:
    return field(default_factory=lambda: [0] * n)


@dataclass
class Hello(Message):
    FORMAT: ClassVar[str] = "<IHH"
    TYPE: ClassVar[int] = HELLO
    host_features: int = 0
    max_payload: int = MAX_PAYLOAD
    reserved: int = 0


@dataclass
class HelloInfo(Message):
    FORMAT: ClassVar[str] = "<BBHIHHIIIHHHHIHHI"
    TYPE: ClassVar[int] = HELLO_INFO
    proto_version: int = VERSION
    pixel_format: int = 0
    max_payload: int = DEFAULT_PAYLOAD
    rx_window: int = 0
    width: int = 0
    height: int = 0
    mesh_memory: int = 0
    features: int = 0
    fw_version: int = 0
    max_meshes: int = 0
    max_objects: int = 0
    max_vertices: int = 0
    band_rows: int = 0
    clock_hz: int = 0
    session: int = 0
    max_lights: int = 0
    mesh_free: int = 0


@dataclass
class ErrorReply:
    code: int
    req_type: int
    message: str
    reserved: int = 0

    def pack(self) -> bytes:
        text = self.message.encode("ascii", "replace")[:MAX_MSG]
        return struct.pack("<BBH", self.code, self.req_type, self.reserved) + text

    @classmethod
    def unpack(cls, payload: bytes) -> "ErrorReply":
        if not 4 <= len(payload) <= 4 + MAX_MSG:
            raise ProtocolError(E_LENGTH, f"ERROR of {len(payload)} bytes")
        code, req_type, reserved = struct.unpack_from("<BBH", payload)
        return cls(code, req_type, payload[4:].decode("ascii", "replace"), reserved)


@dataclass
class MeshCreate(Message):
    FORMAT: ClassVar[str] = "<HBBII"
    TYPE: ClassVar[int] = MESH_CREATE
    mesh_id: int = 0
    kind: int = MESH_KIND_TRIS
    flags: int = 0
    size: int = 0
    crc: int = 0


@dataclass
class MeshWrite:
    TYPE: ClassVar[int] = MESH_WRITE
    mesh_id: int
    offset: int
    data: bytes

    def pack(self) -> bytes:
        return struct.pack("<HI", self.mesh_id, self.offset) + self.data

    @classmethod
    def unpack(cls, payload: bytes) -> "MeshWrite":
        if len(payload) <= 6:
            raise ProtocolError(E_LENGTH, f"MESH_WRITE of {len(payload)} bytes")
        mesh_id, offset = struct.unpack_from("<HI", payload)
        return cls(mesh_id, offset, payload[6:])


@dataclass
class MeshId(Message):
    FORMAT: ClassVar[str] = "<H"
    mesh_id: int = 0


@dataclass
class MeshStatus(Message):
    FORMAT: ClassVar[str] = "<HBBIIII"
    TYPE: ClassVar[int] = MESH_STATUS | REPLY
    mesh_id: int = 0
    state: int = MESH_NONE
    kind: int = 0
    size: int = 0
    next_offset: int = 0
    crc: int = 0
    committed_size: int = 0


@dataclass
class SetObject(Message):
    FORMAT: ClassVar[str] = "<HHIIIBBBBBBH"
    TYPE: ClassVar[int] = SET_OBJECT
    object_id: int = 0
    mesh_id: int = 0
    flags: int = OBJ_VISIBLE
    color: int = 0xFFFFFF
    specular: int = 0
    shininess: int = 16
    shade: int = 0
    cull: int = 1
    persp: int = 0
    depth_test: int = 1
    depth_write: int = 1
    texture_id: int = NO_TEXTURE


@dataclass
class SetMatrix(Message):
    FORMAT: ClassVar[str] = "<HH16i"
    TYPE: ClassVar[int] = SET_MATRIX
    object_id: int = 0
    reserved: int = 0
    m: List[int] = _zeros(16)


@dataclass
class SetCamera(Message):
    FORMAT: ClassVar[str] = "<16i16i"
    TYPE: ClassVar[int] = SET_CAMERA
    view: List[int] = _zeros(16)
    proj: List[int] = _zeros(16)


@dataclass
class SetLight(Message):
    FORMAT: ClassVar[str] = "<BBH3iI"
    TYPE: ClassVar[int] = SET_LIGHT
    index: int = 0
    kind: int = LIGHT_DIRECTIONAL
    reserved: int = 0
    dir: List[int] = _zeros(3)
    rgb: int = 0xFFFFFF


@dataclass
class U32(Message):
    FORMAT: ClassVar[str] = "<I"
    value: int = 0


@dataclass
class Readback(Message):
    FORMAT: ClassVar[str] = "<HHHHBBBB"
    TYPE: ClassVar[int] = READBACK
    x: int = 0
    y: int = 0
    w: int = 0
    h: int = 0
    format: int = PIX_RGB888
    r0: int = 0
    r1: int = 0
    r2: int = 0


@dataclass
class FaultRecord(Message):
    """FAULT_RECORD's reply: the board's last HardFault (PROTOCOL.md "Fault record"). count is
    the number of faults since power-up or the last clear (0: none, pc to hfsr 0); pc, lr and
    xpsr come from the exception stack frame; cfsr and hfsr are the ARMv7-M fault status
    registers, 0 on ARMv6-M, which has neither (fixel.fault names their bits).

    The long reply (flags bit 1, boards with FEAT_FAULT_LONG) adds streak, the faults in a
    row, and mode (bit 0, FAULT_MODE_SAFE: the board started in safe mode, without its panel;
    bit 1, FAULT_MODE_PANEL: its panel failed to initialise and is not driven); both are None
    in a short reply, which packs as 24 bytes again."""
    FORMAT: ClassVar[str] = "<6I"
    LONG_FORMAT: ClassVar[str] = "<8I"
    TYPE: ClassVar[int] = FAULT_RECORD | REPLY
    count: int = 0
    pc: int = 0
    lr: int = 0
    xpsr: int = 0
    cfsr: int = 0
    hfsr: int = 0
    streak: Optional[int] = None
    mode: Optional[int] = None

    @property
    def safe_mode(self) -> Optional[bool]:
        """True while the board runs in safe mode; None when the reply did not say (short)."""
        return None if self.mode is None else bool(self.mode & FAULT_MODE_SAFE)

    @property
    def panel_failed(self) -> Optional[bool]:
        """True when the panel failed its bring-up at this start and is left out; None when
        the reply did not say (short)."""
        return None if self.mode is None else bool(self.mode & FAULT_MODE_PANEL)

    def pack(self) -> bytes:
        words = [self.count, self.pc, self.lr, self.xpsr, self.cfsr, self.hfsr]
        if self.streak is None and self.mode is None:
            return struct.pack(self.FORMAT, *words)
        return struct.pack(self.LONG_FORMAT, *words, self.streak or 0, self.mode or 0)

    @classmethod
    def unpack(cls, payload: bytes, long: Optional[bool] = None) -> "FaultRecord":
        """24 bytes (short) or 32 (long); long=False or True accepts only that one."""
        sizes = {False: struct.calcsize(cls.FORMAT), True: struct.calcsize(cls.LONG_FORMAT)}
        want = list(sizes.values()) if long is None else [sizes[long]]
        if len(payload) not in want:
            raise ProtocolError(E_LENGTH, f"{cls.__name__}: {len(payload)} bytes, expected "
                                          f"{' or '.join(map(str, want))}")
        if len(payload) == sizes[False]:
            return cls(*struct.unpack(cls.FORMAT, payload))
        return cls(*struct.unpack(cls.LONG_FORMAT, payload))


def pack_state(pairs: Sequence[Tuple[int, int]]) -> bytes:
    if not pairs:
        raise ProtocolError(E_LENGTH, "SET_STATE needs at least one key")
    return b"".join(struct.pack("<HHI", k, 0, v & 0xFFFFFFFF) for k, v in pairs)


def unpack_state(payload: bytes) -> List[Tuple[int, int]]:
    if not payload or len(payload) % 8:
        raise ProtocolError(E_LENGTH, f"SET_STATE of {len(payload)} bytes")
    return [(k, v) for k, _, v in struct.iter_unpack("<HHI", payload)]


class Stats(Dict[str, int]):
    """A STATS reply: counter name -> total since boot or RESET, in the device's order. Each
    total runs modulo 2 ** bits(name): 64 for a stage time whose high word the reply carried
    (unpack_stats joins the two words under the time's name), 32 for every other counter, and
    for the times of a device without high words (PROTOCOL.md "STATS")."""

    def __init__(self, values: Optional[Mapping[str, int]] = None, wide: Iterable[str] = ()) -> None:
        super().__init__(values or {})
        self.wide: FrozenSet[str] = frozenset(wide)

    def bits(self, name: str) -> int:
        return 64 if name in self.wide else 32


def unpack_stats(payload: bytes) -> Stats:
    if len(payload) < 4:
        raise ProtocolError(E_LENGTH, "STATS reply too short")
    count, _ = struct.unpack_from("<HH", payload)
    if len(payload) != 4 + 4 * count:
        raise ProtocolError(E_LENGTH, f"STATS reply of {len(payload)} bytes for {count} counters")
    values = struct.unpack_from(f"<{count}I", payload, 4)
    words = {STAT_NAMES[i] if i < len(STAT_NAMES) else f"stat_{i}": v for i, v in enumerate(values)}
    out: Dict[str, int] = {}
    wide: List[str] = []
    for name, v in words.items():
        low = STAT_HIGH_WORDS.get(name)
        if low is None:
            out[name] = v
        elif low in out:  # the high word follows its low word: one 64-bit total
            out[low] |= v << 32
            wide.append(low)
    return Stats(out, wide)


def stats_delta(earlier: Stats, later: Stats) -> Dict[str, int]:
    """later - earlier for each counter of both replies, modulo the counter's width: right
    across a wrap (a u32 of 72 MHz ticks wraps every 60 s) while no counter wrapped twice in
    between and no RESET or reboot came between the two."""
    out: Dict[str, int] = {}
    for name, v in later.items():
        if name in earlier:
            bits = min(earlier.bits(name), later.bits(name))
            out[name] = (v - earlier[name]) % (1 << bits)
    return out


def q16(x: float) -> int:
    """Rounds x to Q16.16 (ties away from zero) and checks its range."""
    v = int(abs(x) * 65536.0 + 0.5)
    v = -v if x < 0 else v
    if not -(1 << 31) <= v < (1 << 31):
        raise ProtocolError(E_ARG, f"{x} is outside the Q16.16 range")
    return v


def seq_before(a: int, b: int) -> bool:
    d = (a - b) & 0xFFFF
    return d >= 0x8000


# ---------------------------------------------------------------------------- mesh blob
MESH_HAS_COLORS, MESH_HAS_NORMALS, MESH_HAS_UVS = 1, 2, 4


def mesh_blob(positions: Sequence[Sequence[int]], indices: Sequence[Sequence[int]],
              colors: Optional[Sequence[int]] = None,
              normals: Optional[Sequence[Sequence[int]]] = None,
              uvs: Optional[Sequence[Sequence[int]]] = None) -> bytes:
    """The kind-1 mesh blob MESH_CREATE/WRITE upload (PROTOCOL.md): header <HHHH (vertex count,
    triangle count, flags, 0), then positions (3 x q16 per vertex), colours (u32 0x00RRGGBB),
    normals (3 x q16), uvs (2 x q16) and the uint16 indices, all little-endian."""
    vc, tc = len(positions), len(indices)
    if not 1 <= vc <= 0xFFFF or not 1 <= tc <= 0xFFFF:
        raise ProtocolError(E_MESH, f"mesh needs 1..65535 vertices and triangles, has {vc} and {tc}")
    flags = (MESH_HAS_COLORS if colors is not None else 0) | (MESH_HAS_NORMALS if normals is not None else 0) \
        | (MESH_HAS_UVS if uvs is not None else 0)
    out = bytearray(struct.pack("<HHHH", vc, tc, flags, 0))
    out += b"".join(struct.pack("<3i", *p) for p in positions)
    if colors is not None:
        out += b"".join(struct.pack("<I", c & 0xFFFFFF) for c in colors)
    if normals is not None:
        out += b"".join(struct.pack("<3i", *n) for n in normals)
    if uvs is not None:
        out += b"".join(struct.pack("<2i", *t) for t in uvs)
    for tri in indices:
        if any(not 0 <= i < vc for i in tri):
            raise ProtocolError(E_MESH, f"triangle {tuple(tri)} indexes past {vc} vertices")
        out += struct.pack("<3H", *tri)
    return bytes(out)


def texture_blob(width: int, height: int, fmt: int, texels: bytes, palette: Optional[Sequence[int]] = None,
                 filter: int = 0, wrap: int = 0) -> bytes:
    """The kind-2 (texture) blob: header <HHBBBBHH (width, height, format, filter, wrap, 0,
    palette count, 0), the palette (u32 0x00RRGGBB, PAL8 only), then the texels row by row from
    the top: RGB565 as u16, PAL8 and GRAY8 one byte each."""
    for side in (width, height):
        if not 1 <= side <= 1024 or side & (side - 1):
            raise ProtocolError(E_MESH, f"texture side {side} is not a power of two in 1..1024")
    pal = list(palette or [])
    if (fmt == TEX_PAL8) != bool(pal) or len(pal) > 256:
        raise ProtocolError(E_MESH, "a palette of 1..256 entries goes with PAL8 textures only")
    per = 2 if fmt == TEX_RGB565 else 1
    if len(texels) != width * height * per:
        raise ProtocolError(E_MESH, f"{len(texels)} texel bytes for {width}x{height}, expected {width * height * per}")
    head = struct.pack("<HHBBBBHH", width, height, fmt, filter, wrap, 0, len(pal), 0)
    return head + b"".join(struct.pack("<I", c & 0xFFFFFF) for c in pal) + bytes(texels)

"""fixel.protocol: the shared vectors, COBS/CRC, the stream reader and bit-flip rejection."""
from __future__ import annotations

import json
import random
import struct
from pathlib import Path
from typing import Any, Dict, List

import pytest

from fixel import protocol as P

VECTORS = Path(__file__).resolve().parents[2] / "tests" / "vectors"
EXPECT = {"frame": P.E_FRAME, "version": P.E_VERSION, "length": P.E_LENGTH}


def load_vectors() -> List[Dict[str, Any]]:
    return json.loads((VECTORS / "vectors.json").read_text())


@pytest.mark.parametrize("vec", load_vectors(), ids=lambda v: v["file"])
def test_shared_vector(vec: Dict[str, Any]) -> None:
    wire = (VECTORS / vec["file"]).read_bytes()
    assert wire.endswith(b"\x00") and wire.count(0) == 1
    if vec["expect"] != "ok":
        with pytest.raises(P.ProtocolError) as err:
            P.decode_frame(wire[:-1])
        assert err.value.code == EXPECT[vec["expect"]]
        return
    frame = P.decode_frame(wire[:-1])
    assert (frame.version, frame.type, frame.session, frame.seq, frame.ack) == (
        vec["version"], vec["type"], vec["session"], vec["seq"], vec["ack"])
    assert frame.payload.hex() == vec["payload"] and len(frame.payload) == vec["length"]
    assert frame.encode() == wire


def test_vectors_cover_every_message() -> None:
    types = {v["type"] for v in load_vectors() if v["expect"] == "ok"}
    for t in (P.HELLO, P.HELLO_INFO, P.ACK, P.ERROR, P.MESH_CREATE, P.MESH_WRITE, P.MESH_STATUS,
              P.MESH_COMMIT, P.SET_OBJECT, P.SET_MATRIX, P.SET_CAMERA, P.SET_LIGHT, P.SET_STATE,
              P.DRAW_FRAME, P.READBACK, P.STATS, P.RESET, P.FAULT_RECORD,
              P.FAULT_RECORD | P.REPLY):
        assert t in types, P.type_name(t)


def test_message_payloads_decode() -> None:
    by_name = {v["file"]: bytes.fromhex(v.get("payload", "")) for v in load_vectors()}
    m = P.SetMatrix.unpack(by_name["set_matrix.bin"])
    assert m.object_id == 2 and m.m[0] == 65536 and m.m[12] == 32768 and m.m[13] == -131072
    c = P.MeshCreate.unpack(by_name["mesh_create.bin"])
    assert (c.mesh_id, c.kind, c.size, c.crc) == (3, 1, 1234, 0xDEADBEEF)
    e = P.ErrorReply.unpack(by_name["error.bin"])
    assert e.code == P.E_NO_MESH and e.message == "mesh 3 not committed"
    assert P.unpack_state(by_name["set_state.bin"]) == [(1, 0x102030), (2, 0x404040)]
    hi = P.HelloInfo.unpack(by_name["hello_info.bin"])
    assert (hi.width, hi.height, hi.rx_window, hi.session) == (160, 120, 4096, 0x1234)
    assert P.U32.unpack(by_name["fault_record.bin"]) == P.U32(P.FAULT_CLEAR)
    fr = P.FaultRecord.unpack(by_name["fault_record_reply.bin"])
    assert (fr.count, fr.pc, fr.lr, fr.xpsr) == (2, 0x12A4, 0xF31, 0x61000000)
    assert (fr.cfsr, fr.hfsr) == (0x00010000, 0x40000000)
    for name, cls in (("set_matrix.bin", P.SetMatrix), ("set_camera.bin", P.SetCamera),
                      ("fault_record_reply.bin", P.FaultRecord)):
        with pytest.raises(P.ProtocolError):
            cls.unpack(by_name[name][:-1])


def test_crc_and_cobs() -> None:
    assert P.crc32(b"123456789") == 0xCBF43926
    assert P.cobs_encode(bytes([0x11, 0x22, 0x00, 0x33])) == bytes([3, 0x11, 0x22, 2, 0x33])
    rnd = random.Random(1)
    for n in list(range(0, 600)) + [1000, 4096]:
        data = bytes(rnd.choice((0, 0xFF, rnd.randrange(256))) for _ in range(n))
        enc = P.cobs_encode(data)
        assert 0 not in enc and len(enc) <= n + n // 254 + 1
        assert P.cobs_decode(enc) == data
    with pytest.raises(P.ProtocolError):
        P.cobs_decode(b"\x05\x01")


def test_reader_resynchronises() -> None:
    good = [P.Frame(P.NOP, b"", 1, s).encode() for s in range(4)]
    oversize = P.Frame(P.MESH_WRITE, bytes(3000), 1, 9).encode()
    stream = b"junk\x00" + good[0] + b"\x00\x00" + good[1][:7] + b"\x00" + good[2] + oversize + good[3]
    reader = P.FrameReader(max_wire=P.wire_bytes(1024))
    frames = []
    for i in range(0, len(stream), 5):
        frames += reader.feed(stream[i:i + 5])
    assert [f.seq for f in frames] == [0, 2, 3]
    assert reader.bad_frames == 2 and reader.oversize == 1


def test_bit_flips_never_accepted() -> None:
    """10^5 frames with 1-4 flipped bits: none decodes (the C test runs the same trial)."""
    rnd = random.Random(7)
    accepted = 0
    for _ in range(100_000):
        n = rnd.randrange(120)
        frame = P.Frame(rnd.randrange(0x60), rnd.randbytes(n), rnd.randrange(65536), rnd.randrange(65536))
        wire = bytearray(frame.encode())
        orig = bytes(wire)
        for _ in range(rnd.randint(1, 4)):
            wire[rnd.randrange(len(wire) - 1)] ^= 1 << rnd.randrange(8)
        if bytes(wire) == orig:
            continue
        for body in bytes(wire[:-1]).split(b"\x00"):
            if not body:
                continue
            try:
                P.decode_frame(body)
                accepted += 1
            except P.ProtocolError:
                pass
    assert accepted == 0


def test_q16_and_seq() -> None:
    assert P.q16(1.0) == 65536 and P.q16(-0.5) == -32768
    with pytest.raises(P.ProtocolError):
        P.q16(40000.0)
    assert P.seq_before(0xFFFF, 0) and not P.seq_before(0, 0xFFFF)
    assert struct.calcsize(P.HelloInfo.FORMAT) == 44
    assert struct.calcsize(P.SetObject.FORMAT) == 24
    assert struct.calcsize(P.SetLight.FORMAT) == 20


def _stats_reply(words: List[int]) -> bytes:
    return struct.pack(f"<HH{len(words)}I", len(words), 0, *words)


def test_stats_of_a_device_without_high_words_are_32_bit() -> None:
    """A device of 26 counters: the stage times are its u32 totals, modulo 2^32 ticks."""
    words = list(range(100, 126))
    stats = P.unpack_stats(_stats_reply(words))
    assert list(stats) == P.STAT_NAMES[:26]
    assert stats["t_transform"] == 113 and stats["rx_overruns"] == 125
    assert stats.bits("t_transform") == 32 and stats.bits("frames") == 32


def test_stats_high_words_join_their_times() -> None:
    """The four high words appended after panel_errors make the stage times 64-bit totals under their own names;
    a counter past the ones known keeps its stat_N name."""
    words = [0] * 27 + [1, 2, 3, 0xFFFFFFFF, 7]
    words[P.STAT_NAMES.index("t_transform")] = 5
    words[P.STAT_NAMES.index("t_flush")] = 0xFFFFFFFF
    stats = P.unpack_stats(_stats_reply(words))
    assert stats["t_transform"] == (1 << 32) + 5
    assert stats["t_setup"] == 2 << 32 and stats["t_raster"] == 3 << 32
    assert stats["t_flush"] == (1 << 64) - 1
    assert "t_transform_hi" not in stats and stats["stat_31"] == 7
    assert {n for n in stats if stats.bits(n) == 64} == {"t_transform", "t_setup", "t_raster", "t_flush"}


def test_stats_delta_across_a_wrap() -> None:
    """Differences of two replies are modulo each counter's width: a u32 counter that wrapped
    (pixels_written, an old device's time) and a 64-bit time across its low word's wrap."""
    old = [0] * 27
    old[P.STAT_NAMES.index("pixels_written")] = 0xFFFFFF00
    old[P.STAT_NAMES.index("t_raster")] = 0xFFFFFFF0
    new = list(old)
    new[P.STAT_NAMES.index("pixels_written")] = 0x100
    new[P.STAT_NAMES.index("t_raster")] = 0x10
    narrow = P.stats_delta(P.unpack_stats(_stats_reply(old)), P.unpack_stats(_stats_reply(new)))
    assert narrow["pixels_written"] == 0x200 and narrow["t_raster"] == 0x20 and narrow["frames"] == 0
    wide = P.stats_delta(P.unpack_stats(_stats_reply(old + [0, 0, 4, 0])),
                         P.unpack_stats(_stats_reply(new + [0, 0, 7, 0])))
    assert wide["t_raster"] == (1 << 33) + 0x20 and wide["pixels_written"] == 0x200

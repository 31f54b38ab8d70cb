#!/usr/bin/env python3
"""Writes the shared protocol test vectors: one .bin per frame (the wire bytes, with the 0x00
delimiter) and vectors.json describing each (header fields, payload hex, expected decode result).

The C test (tests/unit/test_proto_vectors.c) and the Python test (host/tests/test_protocol.py)
both decode every .bin, compare with the description, and re-encode the valid ones byte for byte.
Run it again only when the protocol changes; the files are committed.
"""
from __future__ import annotations

import json
import struct
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "host"))

from fixel import protocol as P  # noqa: E402


def q(x: float) -> int:
    return P.q16(x)


def valid() -> list[tuple[str, P.Frame]]:
    ident = [q(1) if i % 5 == 0 else 0 for i in range(16)]
    persp = [q(v) for v in (1.299, 0, 0, 0, 0, 1.732, 0, 0, 0, 0, -1.002, -1, 0, 0, -0.2002, 0)]
    return [
        ("hello", P.Frame(P.HELLO, P.Hello(0, 4096).pack())),
        ("hello_info", P.Frame(P.HELLO_INFO, P.HelloInfo(1, 0, 1024, 4096, 160, 120, 32768, 0x0B,
                                                          0x000100, 8, 16, 1024, 16, 1000000,
                                                          0x1234, 4, 32000).pack(), 0x1234, 0, 0)),
        ("ack", P.Frame(P.ACK, struct.pack("<H", 2), 0x1234, 0, 17)),
        ("error", P.Frame(P.ERROR, P.ErrorReply(P.E_NO_MESH, P.SET_OBJECT, "mesh 3 not committed").pack(),
                          0x1234, 9, 10)),
        ("nop", P.Frame(P.NOP, b"", 0x1234, 0, 0)),
        ("mesh_create", P.Frame(P.MESH_CREATE, P.MeshCreate(3, 1, 0, 1234, 0xDEADBEEF).pack(), 0x1234, 1)),
        ("mesh_write", P.Frame(P.MESH_WRITE, P.MeshWrite(3, 256, bytes(range(250))).pack(), 0x1234, 2)),
        ("mesh_write_zeros", P.Frame(P.MESH_WRITE, P.MeshWrite(0, 0, bytes(600)).pack(), 0x1234, 3)),
        ("mesh_write_ff", P.Frame(P.MESH_WRITE, P.MeshWrite(1, 0, b"\xff" * 508).pack(), 0x1234, 4)),
        ("mesh_status", P.Frame(P.MESH_STATUS, P.MeshId(3).pack(), 0x1234, 5)),
        ("mesh_status_reply", P.Frame(P.MESH_STATUS | P.REPLY, P.MeshStatus(3, 1, 1, 1234, 512,
                                                                              0xDEADBEEF, 0).pack(), 0x1234, 5, 6)),
        ("mesh_commit", P.Frame(P.MESH_COMMIT, P.MeshId(3).pack(), 0x1234, 6)),
        ("mesh_delete", P.Frame(P.MESH_DELETE, P.MeshId(3).pack(), 0x1234, 7)),
        ("set_object", P.Frame(P.SET_OBJECT, P.SetObject(2, 3, 1, 0xFF8000, 0x202020, 32, 2, 1, 0, 1, 1,
                                                           0xFFFF).pack(), 0x1234, 8)),
        ("set_matrix", P.Frame(P.SET_MATRIX, P.SetMatrix(2, 0, ident[:12] + [q(0.5), q(-2), q(-5), q(1)]).pack(),
                               0x1234, 0xFFFF)),
        ("set_camera", P.Frame(P.SET_CAMERA, P.SetCamera(ident, persp).pack(), 0x1234, 0)),
        ("set_light", P.Frame(P.SET_LIGHT, P.SetLight(0, 1, 0, [q(0.577), q(0.577), q(0.577)], 0xFFFFFF).pack(),
                              0x1234, 1)),
        ("set_state", P.Frame(P.SET_STATE, P.pack_state([(P.STATE_CLEAR_RGB, 0x102030),
                                                        (P.STATE_AMBIENT_RGB, 0x404040)]), 0x1234, 2)),
        ("draw_frame", P.Frame(P.DRAW_FRAME, P.U32(0).pack(), 0x1234, 3)),
        ("readback", P.Frame(P.READBACK, P.Readback(0, 8, 160, 4, P.PIX_RGB888).pack(), 0x1234, 4)),
        ("readback_native", P.Frame(P.READBACK, P.Readback(3, 5, 11, 13, P.PIX_NATIVE).pack(), 0x1234, 4)),
        ("stats", P.Frame(P.STATS, b"", 0x1234, 5)),
        ("reset", P.Frame(P.RESET, P.U32(0).pack(), 0x1234, 6)),
        # a board's last HardFault: an undefined instruction on a Cortex-M3 (CFSR UNDEFINSTR,
        # HFSR FORCED), read and cleared
        ("fault_record", P.Frame(P.FAULT_RECORD, P.U32(P.FAULT_CLEAR).pack(), 0x1234, 7)),
        ("fault_record_reply", P.Frame(P.FAULT_RECORD | P.REPLY,
                                       P.FaultRecord(2, 0x000012A4, 0x00000F31, 0x61000000,
                                                     0x00010000, 0x40000000).pack(), 0x1234, 7, 8)),
    ]


def invalid(frames: dict[str, bytes]) -> list[tuple[str, bytes, str]]:
    good = frames["set_matrix"]
    raw = P.cobs_decode(good[:-1])
    flipped = bytearray(raw)
    flipped[20] ^= 0x04
    bad_version = bytearray(raw[:-4])
    bad_version[0] = 2
    bad_version += struct.pack("<I", P.crc32(bytes(bad_version)))
    bad_length = bytearray(raw[:-4])
    struct.pack_into("<H", bad_length, 8, 67)
    bad_length += struct.pack("<I", P.crc32(bytes(bad_length)))
    short = b"\x01\x19\x34\x12"
    short_raw = short + struct.pack("<I", P.crc32(short))
    return [
        ("bad_crc", P.cobs_encode(bytes(flipped)) + b"\x00", "frame"),
        ("bad_version", P.cobs_encode(bytes(bad_version)) + b"\x00", "version"),
        ("bad_length", P.cobs_encode(bytes(bad_length)) + b"\x00", "length"),
        ("truncated", good[:40] + b"\x00", "frame"),
        ("too_short", P.cobs_encode(short_raw) + b"\x00", "frame"),
        ("cobs_overrun", b"\x09\x01\x02\x00", "frame"),
    ]


def main() -> None:
    entries = []
    encoded: dict[str, bytes] = {}
    for name, frame in valid():
        wire = frame.encode()
        encoded[name] = wire
        (HERE / f"{name}.bin").write_bytes(wire)
        entries.append({"file": f"{name}.bin", "expect": "ok", "version": frame.version,
                        "type": frame.type, "session": frame.session, "seq": frame.seq,
                        "ack": frame.ack, "length": len(frame.payload), "payload": frame.payload.hex()})
    for name, wire, expect in invalid(encoded):
        (HERE / f"{name}.bin").write_bytes(wire)
        entries.append({"file": f"{name}.bin", "expect": expect})
    text = "[\n" + ",\n".join(json.dumps(e, sort_keys=True) for e in entries) + "\n]\n"
    (HERE / "vectors.json").write_text(text)
    print(f"{len(entries)} vectors written to {HERE}")


if __name__ == "__main__":
    main()

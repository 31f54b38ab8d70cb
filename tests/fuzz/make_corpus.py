#!/usr/bin/env python3
"""Writes the seed inputs of tests/fuzz/fuzz_proto.c into tests/fuzz/corpus_proto/ (committed;
new entries the fuzzer finds go to build/fuzz/corpus_proto/, not here)."""
from __future__ import annotations

import struct
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "host"))
from fixel import protocol as P  # noqa: E402


def rec(typ: int, payload: bytes, flags: int = 0) -> bytes:
    return struct.pack("<BBH", flags, typ, len(payload)) + payload


def main() -> None:
    out = HERE / "corpus_proto"
    out.mkdir(exist_ok=True)
    q = P.q16
    blob = P.mesh_blob([[q(-1), q(-1), 0], [q(1), q(-1), 0], [q(0), q(1), 0]], [[0, 1, 2]], [0xFF0000, 0xFF00, 0xFF])
    ident = [q(1) if i % 5 == 0 else 0 for i in range(16)]
    scene = b"".join([
        rec(P.MESH_CREATE, P.MeshCreate(0, 1, 0, len(blob), P.crc32(blob)).pack(), 32),
        rec(P.MESH_WRITE, P.MeshWrite(0, 0, blob[:20]).pack()),
        rec(P.MESH_WRITE, P.MeshWrite(0, 20, blob[20:]).pack()),
        rec(P.MESH_STATUS, P.MeshId(0).pack()),
        rec(P.MESH_COMMIT, P.MeshId(0).pack()),
        rec(P.SET_OBJECT, P.SetObject(0, 0, 1, 0xFFFFFF, 0, 8, 1, 0, 0, 1, 1).pack()),
        rec(P.SET_MATRIX, P.SetMatrix(0, 0, ident).pack()),
        rec(P.SET_CAMERA, P.SetCamera(ident, ident).pack()),
        rec(P.SET_LIGHT, P.SetLight(0, 1, 0, [0, 0, q(1)], 0xFFFFFF).pack()),
        rec(P.SET_STATE, P.pack_state([(1, 0x203040), (2, 0x101010)])),
        rec(P.DRAW_FRAME, P.U32(0).pack()),
        rec(P.READBACK, P.Readback(0, 0, 40, 2, 1).pack()),
        rec(P.READBACK, P.Readback(3, 1, 7, 5, 0).pack()),  # native format, odd rectangle
        rec(P.STATS, b""),
        rec(P.SET_MATRIX, P.SetMatrix(0, 0, ident).pack(), 2),
        rec(P.MESH_WRITE, P.MeshWrite(0, 0, blob[:8]).pack(), 4),
        rec(P.RESET, P.U32(0).pack()),
    ])
    (out / "scene").write_bytes(b"\x00" + scene)
    (out / "scene_gray4").write_bytes(bytes([4 << 1]) + scene)  # byte 0: mode 0, format 4
    (out / "scene_mono1").write_bytes(bytes([5 << 1]) + scene)
    tex = P.texture_blob(2, 2, P.TEX_PAL8, bytes([0, 1, 1, 0]), [0xFF0000, 0x00FF00])
    (out / "texture").write_bytes(b"\x00" + b"".join([
        rec(P.MESH_CREATE, P.MeshCreate(0, 1, 0, len(blob), P.crc32(blob)).pack()),
        rec(P.MESH_WRITE, P.MeshWrite(0, 0, blob).pack()),
        rec(P.MESH_COMMIT, P.MeshId(0).pack()),
        rec(P.MESH_CREATE, P.MeshCreate(1, 2, 0, len(tex), P.crc32(tex)).pack()),
        rec(P.MESH_WRITE, P.MeshWrite(1, 0, tex).pack()),
        rec(P.MESH_COMMIT, P.MeshId(1).pack()),
        rec(P.SET_OBJECT, P.SetObject(0, 0, 1, 0xFFFFFF, 0, 8, 1, 0, 0, 0, 0, 1).pack()),
        rec(P.DRAW_FRAME, P.U32(0).pack()),
        rec(P.MESH_DELETE, P.MeshId(1).pack()),
        rec(P.DRAW_FRAME, P.U32(0).pack()),
    ]))
    (out / "faults").write_bytes(b"\x00" + rec(P.NOP, b"", 1) + rec(P.SET_MATRIX, bytes(68), 8)
                                 + rec(0, b"\x13\x00garbage\x00", 16) + rec(P.LAST_ERROR, b""))
    stream = b"".join(P.Frame(P.NOP, b"", 0, s).encode() for s in range(3))
    (out / "raw_stream").write_bytes(b"\x01" + b"junk\x00" + stream + b"\x05\x01\x00")
    print(f"seeds written to {out}")


if __name__ == "__main__":
    main()

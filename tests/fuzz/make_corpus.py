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
from fixel import pick  # noqa: E402

# animation messages (fixel/app_anim.h; host/fixel/anim.py packs them the same way, with numpy)
SET_SKELETON, SET_BIND, SET_WEIGHTS, SET_BONES = 0x50, 0x51, 0x52, 0x53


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
        rec(P.SET_OBJECT, P.SetObject(0, 0, 3, 0xFFFFFF, 0, 8, 1, 0, 0, 0, 0, 1).pack()),  # flags bit 1
        rec(P.DRAW_FRAME, P.U32(0).pack()),
        rec(P.MESH_DELETE, P.MeshId(1).pack()),
        rec(P.DRAW_FRAME, P.U32(0).pack()),
    ]))
    # reserved fields not 0: each refused (E_ARG) before the rest of its request is looked at
    reserved = b"".join([
        rec(P.SET_MATRIX, P.SetMatrix(0, 1, ident).pack()),
        rec(P.SET_LIGHT, P.SetLight(0, 1, 0x100, [0, 0, q(1)], 0xFFFFFF).pack()),
        rec(P.SET_STATE, P.pack_state([(1, 0x203040)]) + struct.pack("<HHI", 2, 1, 0)),
        rec(P.READBACK, P.Readback(0, 0, 4, 2, 1, 0, 0, 1).pack()),
        rec(P.MESH_CREATE, P.MeshCreate(0, 1, 1, len(blob), P.crc32(blob)).pack()),
        rec(SET_SKELETON, struct.pack("<HBB2b", 0, 2, 1, -1, 0)),
        rec(SET_WEIGHTS, struct.pack("<HBBHH4B4B", 0, 0, 1, 0, 1, 0, 0, 0, 0, 255, 0, 0, 0)),
        rec(SET_BONES, struct.pack("<HBBBBBB7i", 0, 0, 1, 0, 0, 0, 1, q(1), 0, 0, 0, 0, 0, 0)),
        rec(P.DRAW_FRAME, P.U32(1).pack()),
        rec(P.RESET, P.U32(1).pack()),
        rec(pick.PICK, pick.pack_request(0, 0, 2)),
    ])
    (out / "reserved").write_bytes(b"\x00" + reserved)
    (out / "faults").write_bytes(b"\x00" + rec(P.NOP, b"", 1) + rec(P.SET_MATRIX, bytes(68), 8)
                                 + rec(0, b"\x13\x00garbage\x00", 16) + rec(P.LAST_ERROR, b""))
    # a skinned quad: mesh and object first (the animation messages need both), then a
    # skeleton of two bones, bind matrices, weights in both formats, poses and skin matrices,
    # a frame and picks; then the refusals: not unit, past the bones, past the vertices, a cycle,
    # and a RESET that forgets the skeleton
    quad = P.mesh_blob([[q(-1), q(-1), 0], [q(1), q(-1), 0], [q(1), q(1), 0], [q(-1), q(1), 0]],
                       [[0, 1, 2], [0, 2, 3]], [0xFF0000, 0xFF00, 0xFF, 0xFFFFFF])
    affine = [q(1), 0, 0, 0, q(1), 0, 0, 0, q(1), 0, 0, 0]          # upper 3x4, column-major
    lifted = affine[:10] + [q(0.25), 0]
    c45 = q(0.70710678)
    poses = [[q(1), 0, 0, 0, 0, 0, 0], [c45, 0, 0, c45, q(0.5), 0, 0]]  # w x y z, translation
    skel = struct.pack("<HBB2b", 0, 2, 0, -1, 0)

    def bones(first: int, mode: int, rows: list[list[int]]) -> bytes:
        return struct.pack("<HBBBBBB", 0, first, len(rows), mode, 0, 0, 0) + b"".join(
            struct.pack(f"<{len(r)}i", *r) for r in rows)

    def weights(fmt: int, first: int, rows: list[tuple[list[int], list[int]]]) -> bytes:
        return struct.pack("<HBBHH", 0, fmt, 0, first, len(rows)) + b"".join(
            struct.pack("<4B", *b) + struct.pack("<4B" if fmt == 0 else "<4H", *w) for b, w in rows)

    skin = b"".join([
        rec(P.MESH_CREATE, P.MeshCreate(0, 1, 0, len(quad), P.crc32(quad)).pack(), 32),
        rec(P.MESH_WRITE, P.MeshWrite(0, 0, quad).pack()),
        rec(P.MESH_COMMIT, P.MeshId(0).pack()),
        rec(P.SET_OBJECT, P.SetObject(0, 0, 1, 0xFFFFFF, 0, 8, 1, 0, 0, 1, 1).pack()),
        rec(P.SET_CAMERA, P.SetCamera(ident, ident).pack()),
        rec(SET_SKELETON, skel),
        rec(SET_BIND, struct.pack("<HBB", 0, 0, 2) + struct.pack("<24i", *affine, *affine)),
        rec(SET_WEIGHTS, weights(0, 0, [([0, 0, 0, 0], [255, 0, 0, 0]), ([0, 1, 0, 0], [128, 127, 0, 0])])),
        rec(SET_WEIGHTS, weights(1, 2, [([1, 0, 0, 0], [65535, 0, 0, 0]), ([1, 0, 0, 0], [65535, 0, 0, 0])])),
        rec(SET_BONES, bones(0, 0, poses)),
        rec(P.DRAW_FRAME, P.U32(0).pack()),
        rec(pick.PICK, pick.pack_request(20, 12)),
        rec(pick.PICK, pick.pack_request(30, 6, 1)),
        rec(SET_BONES, bones(1, 1, [lifted])),
        rec(P.DRAW_FRAME, P.U32(0).pack()),
        rec(pick.PICK, pick.pack_request(20, 12)),
        rec(SET_BONES, bones(1, 0, [[q(0.5), 0, 0, 0, 0, 0, 0]])),
        rec(SET_BONES, bones(1, 0, [poses[0], poses[1]])),
        rec(SET_WEIGHTS, weights(0, 3, [([0, 0, 0, 0], [255, 0, 0, 0])] * 2)),
        rec(SET_SKELETON, struct.pack("<HBB3b", 0, 3, 0, -1, 2, 1)),
        rec(P.RESET, P.U32(0).pack()),
        rec(SET_WEIGHTS, weights(0, 0, [([0, 0, 0, 0], [255, 0, 0, 0])])),
    ])
    (out / "skin").write_bytes(b"\x00" + skin)
    (out / "skin_mono1").write_bytes(bytes([5 << 1]) + skin)
    stream = b"".join(P.Frame(P.NOP, b"", 0, s).encode() for s in range(3))
    (out / "raw_stream").write_bytes(b"\x01" + b"junk\x00" + stream + b"\x05\x01\x00")
    print(f"seeds written to {out}")


if __name__ == "__main__":
    main()

"""Small mesh-file writers for tests: good and deliberately broken OBJ, STL and PLY files."""
from __future__ import annotations

import struct
from pathlib import Path
from typing import Iterable, List, Sequence, Tuple

Vec = Tuple[float, float, float]


def write_obj(path: Path, verts: Iterable[Sequence[float]], faces: Iterable[Sequence[int]],
              one_based: bool = True) -> Path:
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in verts]
    off = 1 if one_based else 0
    lines += ["f " + " ".join(str(i + off) for i in f) for f in faces]
    path.write_text("\n".join(lines) + "\n")
    return path


def stl_bytes(tris: Sequence[Tuple[Vec, Vec, Vec]]) -> bytes:
    out = bytearray(b"fixel test".ljust(80, b"\0"))
    out += struct.pack("<I", len(tris))
    for a, b, c in tris:
        out += struct.pack("<12fH", 0, 0, 0, *a, *b, *c, 0)
    return bytes(out)


def write_ply_ascii(path: Path, verts: Sequence[Sequence[float]], faces: Sequence[Sequence[int]],
                    colors: Sequence[Sequence[int]] = ()) -> Path:
    head = ["ply", "format ascii 1.0", f"element vertex {len(verts)}",
            "property float x", "property float y", "property float z"]
    if colors:
        head += ["property uchar red", "property uchar green", "property uchar blue"]
    head += [f"element face {len(faces)}", "property list uchar int vertex_indices", "end_header"]
    body = []
    for i, v in enumerate(verts):
        row = " ".join(repr(float(c)) for c in v)
        if colors:
            row += " " + " ".join(str(int(c)) for c in colors[i])
        body.append(row)
    body += [f"{len(f)} " + " ".join(str(i) for i in f) for f in faces]
    path.write_text("\n".join(head + body) + "\n")
    return path


def grid(n: int) -> Tuple[List[Tuple[float, float, float]], List[Tuple[int, int, int]]]:
    """An n x n vertex grid in the z=0 plane, two CCW triangles per cell."""
    verts = [(x / (n - 1), y / (n - 1), 0.0) for y in range(n) for x in range(n)]
    faces: List[Tuple[int, int, int]] = []
    for y in range(n - 1):
        for x in range(n - 1):
            a = y * n + x
            faces.append((a, a + 1, a + n + 1))
            faces.append((a, a + n + 1, a + n))
    return verts, faces


def write_big_obj(path: Path, n_vertices: int) -> Path:
    """An OBJ strip with n_vertices vertices (fast to write: no Python-per-face formatting cost)."""
    cols = 1000
    rows = (n_vertices + cols - 1) // cols
    with path.open("w") as fh:
        count = 0
        for y in range(rows):
            for x in range(cols):
                if count == n_vertices:
                    break
                fh.write(f"v {x} {y} 0\n")
                count += 1
        for y in range(rows - 1):
            for x in range(cols - 1):
                a = y * cols + x + 1
                if a + cols + 1 > n_vertices:
                    break
                fh.write(f"f {a} {a + 1} {a + cols + 1}\nf {a} {a + cols + 1} {a + cols}\n")
    return path


TETRA_V = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
TETRA_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]

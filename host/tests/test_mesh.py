"""Mesh loading, validation, splitting and quantization."""
from __future__ import annotations

import math
import re
import struct
from pathlib import Path
from typing import Any, Dict, Sequence, Tuple

import numpy as np
import pytest

from fixel import mesh as fm
from fixel.errors import InputError
from meshgen import TETRA_F, TETRA_V, grid, stl_bytes, write_big_obj, write_obj, write_ply_ascii


def test_obj_loads_and_fits(tmp_path: Path) -> None:
    verts = [(10 + 2 * x, 20 + 2 * y, 30 + 2 * z) for x, y, z in TETRA_V]
    m = fm.load(write_obj(tmp_path / "t.obj", verts, TETRA_F))
    assert m.vertex_count == 4 and m.triangle_count == 4
    (q,) = fm.prepare(m)
    # bbox 10..12 on each axis: centre 11, half-extent 1 -> scale 1
    assert q.fit.centre == (11.0, 11.0 + 10, 11.0 + 20)
    assert q.fit.scale == pytest.approx(1.0)
    assert q.positions.min() == -65536 and q.positions.max() == 65536
    assert "scaled by 1" in q.fit.describe() and "centred on (11, 21, 31)" in q.fit.describe()
    # fitted back through the model matrix gives the file coordinates again
    back = (q.fit.model_matrix() @ np.c_[q.positions / 65536.0, np.ones(4)].T).T[:, :3]
    assert np.allclose(back, verts)


def test_fit_scales_small_mesh_up(tmp_path: Path) -> None:
    verts = [(x * 1e-3, y * 1e-3, z * 1e-3) for x, y, z in TETRA_V]
    (q,) = fm.prepare(fm.load(write_obj(tmp_path / "s.obj", verts, TETRA_F)))
    assert q.fit.scale == pytest.approx(2000.0)
    assert q.positions.max() == 65536


def test_no_fit_keeps_file_units(tmp_path: Path) -> None:
    (q,) = fm.prepare(fm.load(write_obj(tmp_path / "t.obj", TETRA_V, TETRA_F)), fit=False)
    assert q.positions.tolist() == [[0, 0, 0], [65536, 0, 0], [0, 65536, 0], [0, 0, 65536]]


def test_no_fit_refuses_huge_coordinates(tmp_path: Path) -> None:
    verts = [(x * 1e6, y, z) for x, y, z in TETRA_V]
    m = fm.load(write_obj(tmp_path / "h.obj", verts, TETRA_F))
    with pytest.raises(InputError, match="Q16.16"):
        fm.prepare(m, fit=False)
    assert fm.prepare(m)[0].positions.max() == 65536  # fitting makes it usable


def test_normals_computed_when_missing(tmp_path: Path) -> None:
    verts, faces = grid(3)
    (q,) = fm.prepare(fm.load(write_obj(tmp_path / "g.obj", verts, faces)))
    assert q.normals_computed
    # a CCW grid in z=0 faces +z
    assert (q.normals == [0, 0, 65536]).all()


def test_normals_from_file_kept(tmp_path: Path) -> None:
    p = tmp_path / "n.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 1 0 0\nf 1//1 2//1 3//1\n")
    (q,) = fm.prepare(fm.load(p))
    assert not q.normals_computed
    assert (q.normals == [65536, 0, 0]).all()


def test_compute_normals_area_weighted() -> None:
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]])
    n = fm.compute_normals(p, np.array(TETRA_F))
    # the vertex at the origin touches three faces with normals -z, -y, -x of equal area
    assert np.allclose(n[0], -np.ones(3) / math.sqrt(3))
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)


def test_stl_binary(tmp_path: Path) -> None:
    p = tmp_path / "t.stl"
    p.write_bytes(stl_bytes([((0, 0, 0), (1, 0, 0), (0, 1, 0)), ((0, 0, 0), (0, 1, 0), (-1, 0, 0))]))
    m = fm.load(p)
    assert m.triangle_count == 2
    assert fm.prepare(m)[0].normals_computed


def test_ply_with_colours(tmp_path: Path) -> None:
    p = write_ply_ascii(tmp_path / "c.ply", TETRA_V, TETRA_F,
                        colors=[(255, 0, 0), (0, 255, 0), (0, 0, 255), (9, 8, 7)])
    (q,) = fm.prepare(fm.load(p))
    assert q.colors is not None and q.colors[3].tolist() == [9, 8, 7, 255]


def test_quantize_rounding() -> None:
    m = fm.from_arrays([[0.5 / 65536, -0.5 / 65536, 1.0 / 3.0], [1, 0, 0], [0, 1, 0]], [0, 1, 2])
    (q,) = fm.prepare(m, fit=False)
    assert q.positions[0].tolist() == [1, -1, 21845]


# --- bad files: each is refused with a message that names the file and the problem -----------

def test_nan_refused(tmp_path: Path) -> None:
    p = tmp_path / "nan.obj"
    p.write_text("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(InputError, match=r"nan\.obj: line 2: vertex 2 has a non-finite "
                                         r"coordinate \(nan, 0\.0, 0\.0\) \(1 such vertices\)$"):
        fm.load(p)


@pytest.mark.parametrize("text, match", [
    # trimesh dropped the unused first vertex and called the NaN one vertex 2
    ("v 9 9 9\nv 0 0 0\nv 1 0 0\nv nan 1 0\nf 2 3 4\n",
     r"line 4: vertex 4 has a non-finite coordinate \(nan, 1\.0, 0\.0\) \(1 such vertices\)$"),
    # no face uses the NaN (or inf) vertex: it loaded without a word
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 1 0\nf 1 2 3\n", r"line 4: vertex 4 has a non-finite"),
    ("# c\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nvt 0 0\r\nv 1 1 -inf\r\nv 2 2 1e400\r\nf 1 2 3\r\n",
     r"line 6: vertex 4 has a non-finite coordinate \(1\.0, 1\.0, -inf\) \(2 such vertices\)$"),
    # a second object's vertex: OBJ numbers vertices through the whole file
    ("o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\no b\nv 5 5 5\nv 0 0 0\nv 1 0 0\nv NaN 1 0\nf 5 6 7\n",
     r"line 10: vertex 7 has a non-finite coordinate"),
], ids=["renumbered", "unused", "unused-crlf-inf", "second-object"])
def test_obj_non_finite_vertex_named_as_in_the_file(tmp_path: Path, text: str, match: str) -> None:
    """trimesh drops the vertices no face uses and numbers the rest anew, so the message named
    another vertex than the file's, and a NaN vertex no face used was accepted."""
    p = tmp_path / "v.obj"
    p.write_bytes(text.encode())
    with pytest.raises(InputError, match=r"v\.obj: " + match):
        fm.load(p)


_OBJ_VERTS = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"


@pytest.mark.parametrize("text, match", [
    # the face's first vertex takes the third vn line: "normals of vertex 0 are not finite"
    (_OBJ_VERTS + "vn 0 0 1\nvn 0 0 1\nvn nan 0 1\nf 1//3 2//2 3//1\n",
     r"line 6: normal 3 has a non-finite component \(nan, 0\.0, 1\.0\) \(1 such normals\)$"),
    (_OBJ_VERTS + "vt 0 0\nvt inf 0\nvt 0 1\nf 1/3 2/2 3/1\n",
     r"line 5: texture coordinate 2 has a non-finite component \(inf, 0\.0\) \(1 such texture "
     r"coordinates\)$"),
    # no face uses the NaN normal: it loaded without a word
    (_OBJ_VERTS + "vn 0 0 1\nvn 0 0 1\nvn 0 0 1\nvn 0 -1e400 1\nvn 0 NaN 1\nf 1//1 2//2 3//3\n",
     r"line 7: normal 4 has a non-finite component \(0\.0, -inf, 1\.0\) \(2 such normals\)$"),
    # the first in the file, whatever its kind
    (_OBJ_VERTS + "vt 0 nan\nvn 0 0 1\nv nan 0 0\nf 1/1/1 2/1/1 3/1/1\n",
     r"line 4: texture coordinate 1 has a non-finite component"),
], ids=["normal", "uv", "unused-normal", "first-of-kinds"])
def test_obj_non_finite_normal_or_uv_named_by_its_line(tmp_path: Path, text: str, match: str) -> None:
    """A NaN on a vn or vt line was refused as "normals of vertex 0 are not finite" (or
    "uvs of vertex 1"), trimesh's number of the vertex the face entry made, not the file's
    line; a vn line no face used loaded with its NaN without a word."""
    p = tmp_path / "n.obj"
    p.write_bytes(text.encode())
    with pytest.raises(InputError, match=r"n\.obj: " + match):
        fm.load(p)


def test_obj_large_finite_coordinates_still_load(tmp_path: Path) -> None:
    p = tmp_path / "big.obj"
    p.write_text("v 1e-400 0 0\nv 1.5e+300 0 0\nv 0 1E100 0\nv 0 0 " + "1" * 300 + "\nf 1 2 3\n")
    assert fm.load(p).vertex_count == 3


def test_inf_in_ply_refused(tmp_path: Path) -> None:
    p = write_ply_ascii(tmp_path / "inf.ply", [(0, 0, 0), (1, 0, 0), (0, float("inf"), 0)], [(0, 1, 2)])
    with pytest.raises(InputError, match="vertex 2 has a non-finite"):
        fm.load(p)


@pytest.mark.parametrize("face", ["1 2 7", "1 2 -9", "0 1 2"])
def test_obj_index_out_of_range(tmp_path: Path, face: str) -> None:
    p = tmp_path / "oor.obj"
    p.write_text(f"v 0 0 0\nv 1 0 0\nv 0 1 0\nf {face}\n")
    with pytest.raises(InputError, match=r"oor\.obj: line 4: face entry '-?\d+' refers to vertex "
                                         r"-?\d+, but (only 3|OBJ indices start at 1)"):
        fm.load(p)


def test_ply_index_out_of_range(tmp_path: Path) -> None:
    p = write_ply_ascii(tmp_path / "oor.ply", TETRA_V, [(0, 1, 9)])
    with pytest.raises(InputError, match=r"oor\.ply: .*vertex"):
        fm.load(p)


def test_inline_index_out_of_range() -> None:
    with pytest.raises(InputError, match="triangle 1 refers to vertex 5, but there are only 3"):
        fm.from_arrays([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [0, 1, 2, 0, 2, 5], name="inline")


@pytest.mark.parametrize("ext", ["obj", "stl", "ply"])
def test_empty_refused(tmp_path: Path, ext: str) -> None:
    p = tmp_path / f"empty.{ext}"
    p.write_bytes(b"")
    with pytest.raises(InputError, match="empty"):
        fm.load(p)


def test_obj_without_faces_refused(tmp_path: Path) -> None:
    p = tmp_path / "pts.obj"
    p.write_text("v 0 0 0\nv 1 0 0\n")
    with pytest.raises(InputError, match="no triangles"):
        fm.load(p)


@pytest.mark.parametrize("cut", [1, 30, 49, 60, 100])
def test_truncated_stl(tmp_path: Path, cut: int) -> None:
    data = stl_bytes([((0, 0, 0), (1, 0, 0), (0, 1, 0))] * 2)
    p = tmp_path / "cut.stl"
    p.write_bytes(data[:-cut])
    with pytest.raises(InputError, match=r"cut\.stl: .*(truncated|too short)"):
        fm.load(p)


def test_truncated_ply(tmp_path: Path) -> None:
    full = write_ply_ascii(tmp_path / "full.ply", TETRA_V, TETRA_F).read_bytes()
    p = tmp_path / "cut.ply"
    p.write_bytes(full[: len(full) - 12])
    with pytest.raises(InputError, match=r"cut\.ply"):
        fm.load(p)


def test_truncated_ascii_stl(tmp_path: Path) -> None:
    p = tmp_path / "a.stl"
    p.write_text("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n")
    with pytest.raises(InputError, match="truncated"):
        fm.load(p)


def test_unknown_format(tmp_path: Path) -> None:
    p = tmp_path / "m.fbx"
    p.write_text("x")
    with pytest.raises(InputError, match="unknown mesh format 'fbx'"):
        fm.load(p)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="cannot read"):
        fm.load(tmp_path / "nope.obj")


def test_100k_vertices_refused_or_split(tmp_path: Path) -> None:
    m = fm.load(write_big_obj(tmp_path / "big.obj", 100_000))
    assert m.vertex_count == 100_000
    with pytest.raises(InputError, match=r"100000 vertices and \d+ triangles: .* at most 65535 .*--split"):
        fm.prepare(m)
    parts = fm.prepare(m, allow_split=True)
    assert len(parts) >= 2
    assert all(p.vertex_count <= fm.MAX_VERTICES for p in parts)
    assert all(p.triangle_count <= fm.MAX_TRIANGLES for p in parts)
    assert sum(p.triangle_count for p in parts) == m.triangle_count
    assert all(p.fit == parts[0].fit for p in parts)  # one fit for the whole mesh


def test_split_preserves_geometry() -> None:
    verts, faces = grid(12)
    m = fm.from_arrays(verts, [i for f in faces for i in f])
    parts = fm.split(m, max_vertices=20, max_triangles=15)
    assert len(parts) > 3 and all(p.vertex_count <= 20 and p.triangle_count <= 15 for p in parts)
    got = sorted(tuple(map(tuple, p.positions[p.indices].reshape(-1, 9).reshape(-1, 3, 3).tolist()))
                 for p in parts for _ in [0])
    tris = sorted(tuple(tuple(t) for t in m.positions[m.indices].tolist()))
    flat = sorted(t for part in got for t in part)
    assert flat == tris


def _binary_ply(verts: Sequence[Sequence[float]], faces: Sequence[Sequence[int]]) -> bytes:
    import struct
    head = ("ply\nformat binary_little_endian 1.0\n"
            f"element vertex {len(verts)}\nproperty float x\nproperty float y\nproperty float z\n"
            f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
    body = b"".join(struct.pack("<3f", *v) for v in verts)
    body += b"".join(struct.pack("<B3i", 3, *f) for f in faces)
    return head.encode() + body


def test_binary_ply_loads(tmp_path: Path) -> None:
    p = tmp_path / "b.ply"
    p.write_bytes(_binary_ply(TETRA_V, TETRA_F))
    assert fm.load(p).triangle_count == 4


@pytest.mark.parametrize("cut", [1, 13, 20, 40])
def test_truncated_binary_ply(tmp_path: Path, cut: int) -> None:
    p = tmp_path / "cut.ply"
    p.write_bytes(_binary_ply(TETRA_V, TETRA_F)[:-cut])
    with pytest.raises(InputError, match=r"cut\.ply: .*truncated"):
        fm.load(p)


def test_uvs_out_of_q16_range() -> None:
    m = fm.from_arrays([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [0, 1, 2], uvs=[[0, 0], [1e6, 0], [0, 1]],
                       name="uv")
    with pytest.raises(InputError, match="uv: texture coordinates: .*Q16.16 range"):
        fm.prepare(m)


@pytest.mark.parametrize("data", [
    b"\xef\xbb\xbfv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n",  # UTF-8 byte order mark
    b"v 0 0 0\nv\t1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf\t2 4 3\n",  # tabs
    b"v 0 0 0\n  v 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\n  f 2 4 3\n",  # indented lines
    "# caf\u00e9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n".encode("latin-1"),
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n".encode("utf-16"),
    b"v 0 0 0 # origin\nv 1 0 0\t# x\nv 0 1 0#y\nv 1 1 0\nf 1 2 3 # first\nf 2 4 3#\n",
    b"v 0 0 0\rv 1 0 0\rv 0 1 0\rv 1 1 0\rf 1 2 3\rf 2 4 3\r",
    b"v 0 0 0\rv 1 0 0\rv 0 1 0\rv 1 1 0\rf -4 -3 -2 # relative\rf 2 4 3\r",
], ids=["bom", "tab", "indent", "latin1", "utf16", "comments", "cr", "cr-relative"])
def test_obj_text_variants_keep_every_vertex_and_face(tmp_path: Path, data: bytes) -> None:
    """Each of these was read with a vertex or a face skipped, the faces after it naming the
    wrong vertices, or refused for want of an optional package, or (a comment after a line's
    data, CR-only line ends) refused as unparsable."""
    p = tmp_path / "v.obj"
    p.write_bytes(data)
    m = fm.load(p)
    assert m.positions.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]
    assert m.indices.tolist() == [[0, 1, 2], [1, 3, 2]]


@pytest.mark.parametrize("big", [1e200, 1e308])
def test_huge_coordinates_fit(tmp_path: Path, big: float) -> None:
    """Coordinates near the double limit: the extent overflowed and the mesh was fitted to
    zero (1e308), or the normals' cross product overflowed (ValueError, not an InputError)."""
    p = write_obj(tmp_path / "huge.obj", [(-big, -big, 0.0), (big, -big, 0.0), (-big, big, 0.0)],
                  [(0, 1, 2)])
    (q,) = fm.prepare(fm.load(p))
    assert q.positions.tolist() == [[-65536, -65536, 0], [65536, -65536, 0], [-65536, 65536, 0]]
    assert (q.normals == [0, 0, 65536]).all()


def test_too_small_to_fit_refused() -> None:
    m = fm.from_arrays([[0, 0, 0], [1e-310, 0, 0], [0, 1e-310, 0]], [0, 1, 2], name="tiny")
    with pytest.raises(InputError, match="tiny: the mesh is too small to fit"):
        fm.prepare(m)


def _ply_ascii_faces(faces: str) -> bytes:
    return ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
            f"end_header\n0 0 0\n1 0 0\n0 1 0\n{faces}").encode()


@pytest.mark.parametrize("ext, data", [
    ("obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2\n"),
    ("obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nf -1\n"),
    ("ply", _ply_ascii_faces("3 0 1 2\n2 0 1\n")),
    ("ply", _binary_ply(TETRA_V, [(0, 1, 2)]).replace(b"face 1", b"face 2")
     + bytes([2]) + (0).to_bytes(4, "little") + (1).to_bytes(4, "little")),
], ids=["obj", "obj-relative", "ply", "ply-binary"])
def test_face_with_two_vertices_refused(tmp_path: Path, ext: str, data: bytes) -> None:
    """trimesh dropped such a face and loaded the rest as if the file held no more."""
    p = tmp_path / f"short.{ext}"
    p.write_bytes(data)
    with pytest.raises(InputError, match=r"short\.\w+: .*face.* (fewer than 3|needs at least 3)"):
        fm.load(p)


def _ply_one_triangle(fmt: str, colour_type: str, colours: Sequence[Tuple[float, ...]], index_type: str,
                      face: Tuple[float, ...]) -> bytes:
    import struct
    head = (f"ply\nformat {fmt} 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\n" + "".join(f"property {colour_type} {c}\n" for c in ("red", "green", "blue"))
            + f"element face 1\nproperty list uchar {index_type} vertex_indices\nend_header\n")
    verts = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
    if fmt == "ascii":
        rows = [" ".join(str(x) for x in v + c) for v, c in zip(verts, colours)]
        return (head + "\n".join(rows) + "\n3 " + " ".join(str(i) for i in face) + "\n").encode()
    code = {"int": "i", "uchar": "B", "float": "f"}
    body = b"".join(struct.pack(f"<3f3{code[colour_type]}", *v, *c) for v, c in zip(verts, colours))
    return head.encode() + body + struct.pack(f"<B3{code[index_type]}", 3, *face)


GOOD_RGB = [(255, 0, 0), (0, 255, 0), (0, 0, 255)]


@pytest.mark.parametrize("fmt, ctype, colours, itype, face, message", [
    ("ascii", "int", [(300, 0, 0)] + GOOD_RGB[1:], "int", (0, 1, 2), r"vertex 0 has red 300 \(int\): integer colours are 0\.\.255"),
    ("ascii", "int", [(0, -1, 0)] + GOOD_RGB[1:], "int", (0, 1, 2), r"vertex 0 has green -1"),
    ("ascii", "uchar", [(300, 0, 0)] + GOOD_RGB[1:], "int", (0, 1, 2), r"vertex 0: red '300' is not an integer 0\.\.255 \(uchar\)"),
    ("ascii", "float", [(2.0, 0, 0), (0, 1.0, 0), (0, 0, 0.5)], "int", (0, 1, 2), r"vertex 0 has red 2 \(float\): float colours are 0\.\.1"),
    ("ascii", "uchar", GOOD_RGB, "int", (0, "1.5", 2), r"face 0: vertex_indices '1\.5' is not an integer"),
    ("ascii", "uchar", GOOD_RGB, "float", (0, 1.5, 2), r"face 0: vertex_indices '1\.5' is not a whole number"),
    ("binary_little_endian", "int", [(300, 0, 0)] + GOOD_RGB[1:], "int", (0, 1, 2), r"vertex 0 has red 300"),
    ("binary_little_endian", "float", [(0, 0, 1.5)] + [(0, 1.0, 0), (0, 0, 1.0)], "int", (0, 1, 2), r"vertex 0 has blue 1\.5"),
    ("binary_little_endian", "uchar", GOOD_RGB, "float", (0, 1.5, 2), r"face 0: vertex_indices '1\.5' is not a whole number"),
], ids=["int-colour", "negative-colour", "uchar-colour", "float-colour", "int-index", "float-index",
        "binary-int-colour", "binary-float-colour", "binary-float-index"])
def test_ply_values_trimesh_would_change_refused(tmp_path: Path, fmt: str, ctype: str,
                                                 colours: Sequence[Tuple[float, ...]], itype: str,
                                                 face: Tuple[float, ...], message: str) -> None:
    """trimesh wrapped integer colours (300 became 44, -1 255), clipped float colours to 0..1
    and truncated face indices (1.5 became 1), all without a word."""
    p = tmp_path / "v.ply"
    p.write_bytes(_ply_one_triangle(fmt, ctype, colours, itype, face))
    with pytest.raises(InputError, match=r"v\.ply: " + message):
        fm.load(p)
    # the same file with values in range loads
    good = [(1.0, 0, 0), (0, 1.0, 0), (0, 0, 0.5)] if ctype == "float" else GOOD_RGB
    p.write_bytes(_ply_one_triangle(fmt, ctype, good, itype, (0, 1, 2)))
    m = fm.load(p)
    assert m.indices.tolist() == [[0, 1, 2]]
    assert m.colors is not None
    assert m.colors[:, :3].tolist() == [[255, 0, 0], [0, 255, 0], [0, 0, 128 if ctype == "float" else 255]]


def test_ply_ascii_count_not_a_number(tmp_path: Path) -> None:
    """A face row starting with a word escaped as a bare ValueError (exit 4, not 2)."""
    p = tmp_path / "w.ply"
    p.write_bytes(_ply_ascii_faces("3 0 1 2\nx 0 1 2\n"))
    with pytest.raises(InputError, match=r"w\.ply: face 1: count 'x' is not an integer"):
        fm.load(p)


@pytest.mark.parametrize("faces, message", [
    ("vn 0 0 1\nf 1//1 2//1 3//5\n", r"normal 5, but only 1 normals \('vn' lines\) are defined"),
    ("f 1//1 2//1 3//1\n", r"normal 1, but only 0 normals"),
    ("vt 0 0\nf 1/1 2/1 3/2\n", r"texture coordinate 2, but only 1 texture coordinates \('vt'"),
    ("vt 0 0\nvn 0 0 1\nf 1/1/1 2/0/1 3/1/1\n", r"texture coordinate 0, but OBJ indices start at 1"),
    ("vt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/2\n", r"normal 2, but only 1"),
    ("vn 0 0 1\nf -3//-1 -2//-1 -1//-2\n", r"normal -2, but only 1 normals \('vn' lines\) are defined before it"),
    ("vt 0 0\nf -3/1 -2/1 -1/3\n", r"texture coordinate 3, but only 1"),
], ids=["vn", "no-vn", "vt", "vt-zero", "vt-vn", "relative-vn", "relative-vt"])
def test_obj_normal_or_uv_out_of_range(tmp_path: Path, faces: str, message: str) -> None:
    """trimesh dropped the file's normals or texture coordinates and the normals were computed
    instead, without a word."""
    p = tmp_path / "r.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n" + faces)
    with pytest.raises(InputError, match=r"r\.obj: line \d+: face entry '[^']+' refers to " + message):
        fm.load(p)



def test_zero_length_normal_is_computed(tmp_path: Path) -> None:
    """A normal (0, 0, 0), in a file or inline, became +z: here the triangle faces +x."""
    p = tmp_path / "z.obj"
    p.write_text("v 0 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 0\nvn 0 1 0\nf 1//1 2//2 3//1\n")
    (q,) = fm.prepare(fm.load(p), fit=False)
    assert q.normals.tolist() == [[65536, 0, 0], [0, 65536, 0], [65536, 0, 0]]
    m = fm.from_arrays([[0, 0, 0], [0, 1, 0], [0, 0, 1]], [0, 1, 2],
                       normals=[[0, 0, 0], [0, 2, 0], [0, 0, 0]], name="inline")
    (q,) = fm.prepare(m)
    assert q.normals.tolist() == [[65536, 0, 0], [0, 65536, 0], [65536, 0, 0]]


_ASCII_STL = (b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
              b"endloop\nendfacet\nendsolid t\n")


@pytest.mark.parametrize("ext, data", [
    ("stl", b"\xef\xbb\xbf" + _ASCII_STL),
    ("stl", _ASCII_STL.replace(b"\n", b"\r")),
    ("ply", _ply_ascii_faces("3 0 1 2\n3 0 2 1\n").replace(b"\n", b"\r")),
    ("ply", _ply_ascii_faces("3 0 1 2\n3 0 2 1\n").replace(b"ascii 1.0\n",
                                                           b"ascii 1.0\ncomment caf\xe9\n")),
    ("ply", b"ply\nformat binary_little_endian 1.0\nobj_info \xa9 1999\nelement vertex 3\n"
            b"property float x\nproperty float y\nproperty float z\nelement face 1\n"
            b"property list uchar int vertex_indices\nend_header\n"
            + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<B3i", 3, 0, 1, 2)),
    ("stl", _ASCII_STL.replace(b"solid t", b"solid caf\xe9 \x93q\x94").replace(b"\n", b"\r\n")),
    ("ply", b"\xef\xbb\xbf" + _ply_ascii_faces("3 0 1 2\n3 0 2 1\n").replace(b"\n", b"\r\n")),
    ("ply", b"\xef\xbb\xbfply\nformat binary_little_endian 1.0\nelement vertex 3\n"
            b"property float x\nproperty float y\nproperty float z\nelement face 1\n"
            b"property list uchar int vertex_indices\nend_header\n"
            + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<B3i", 3, 0, 1, 2)),
], ids=["stl-bom", "stl-cr", "ply-cr", "ply-latin1-comment", "ply-binary-latin1-info",
        "stl-cp1252-name", "ply-bom-crlf", "ply-binary-bom"])
def test_valid_text_variants_load(tmp_path: Path, ext: str, data: bytes) -> None:
    """Refused with unclear messages: an ASCII STL after a UTF-8 byte order mark was taken for
    a binary one of 1818521189 triangles; CR-only line ends gave "cannot parse" (STL) and
    "the file has 0 rows: truncated" (PLY); a PLY header comment in Latin-1 "cannot parse as
    PLY: UnicodeDecodeError"; an ASCII STL whose solid name is in Windows-1252 "cannot parse
    as STL: ModuleNotFoundError: No module named 'charset_normalizer'"; a PLY after a UTF-8
    byte order mark "not a PLY file, or its header is cut short"."""
    p = tmp_path / f"t.{ext}"
    p.write_bytes(data)
    m = fm.load(p)
    assert m.positions.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert m.indices.tolist()[0] == [0, 1, 2]


@pytest.mark.parametrize("fmt", ["binary_little_endian", "ascii"])
@pytest.mark.parametrize("props, missing", [("xy", "z"), ("xzw", "y")])
def test_ply_vertex_without_a_coordinate_refused(tmp_path: Path, fmt: str, props: str,
                                                  missing: str) -> None:
    """A PLY whose vertex element declared no z (a 2D file, say) ended in "cannot parse as
    PLY: KeyError: 'z'", which named no element and no property."""
    head = (f"ply\nformat {fmt} 1.0\nelement vertex 3\n"
            + "".join(f"property float {a}\n" for a in props)
            + "element face 1\nproperty list uchar int vertex_indices\nend_header\n").encode()
    n = len(props)
    body = (struct.pack(f"<{3 * n}f", *range(3 * n)) + struct.pack("<B3i", 3, 0, 1, 2)
            if fmt != "ascii" else ("".join(f"{' '.join(['1'] * n)}\n" for _ in range(3))
                                    + "3 0 1 2\n").encode())
    p = tmp_path / "flat.ply"
    p.write_bytes(head + body)
    with pytest.raises(InputError, match=rf"flat\.ply: element 'vertex' has no property "
                                         rf"'{missing}'; a vertex needs the numbers x, y and z"):
        fm.load(p)


@pytest.mark.parametrize("fmt", ["binary_little_endian", "ascii"])
def test_ply_repeated_property_refused(tmp_path: Path, fmt: str) -> None:
    """A binary PLY whose vertex element named a property twice ended in "ValueError: field
    'x' occurs more than once" (exit code 4, an I/O error) instead of naming the file."""
    head = (f"ply\nformat {fmt} 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float x\nelement face 1\nproperty list uchar int vertex_indices\n"
            "end_header\n").encode()
    body = (struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<B3i", 3, 0, 1, 2)
            if fmt != "ascii" else b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    p = tmp_path / "dup.ply"
    p.write_bytes(head + body)
    with pytest.raises(InputError, match=r"dup\.ply: element 'vertex' declares property 'x' twice"):
        fm.load(p)


@pytest.mark.parametrize("text, line, entry", [
    (b"v 0 0 0\nv 1 0\nv 0 1 0 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n", 2, "v 1 0"),
    (b"v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nvn 0 1\r\nvn 0 0 1\r\nf 1//1 2//2 3//2\r\n", 4, "vn 0 1"),
])
def test_obj_vertex_with_two_numbers_refused(tmp_path: Path, text: bytes, line: int,
                                             entry: str) -> None:
    """trimesh read the numbers of every v line as one list cut in threes: 'v 1 0' followed
    by 'v 0 1 0 0' loaded without a word, the third vertex (1, 0, 0) taken from the second
    line's data."""
    p = tmp_path / "short.obj"
    p.write_bytes(text)
    with pytest.raises(InputError, match=rf"short\.obj: line {line}: '{entry}' has fewer than 3"):
        fm.load(p)


@pytest.mark.parametrize("text, line, entry", [
    (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.5\nvt 0 0\nvt 1 0\nf 1/1 2/2 3/3\n", 4, "vt 0.5"),
    (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0\nvt 1\nvt 0.5\nf 1/1 2/2 3/3\n", 4, "vt 0"),
    (b"v 0 0 0\r\nv 1 0 0\r\n\tvt 0 0\r\nv 0 1 0\r\nvt 1\r\nf 1/1 2/1 3/1\r\n", 5, "vt 1"),
    (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt\nvt 0 0\nvt 1 0\nf 1/1 2/2 3/3\n", 4, "vt"),
], ids=["one-of-three", "all-one", "crlf-tab", "none"])
def test_obj_uv_with_one_number_refused(tmp_path: Path, text: bytes, line: int,
                                        entry: str) -> None:
    """A vt line of one number ended in "uvs must have one entry per vertex (3), got shape
    (3, 1)" (trimesh cut every vt line to one column), naming neither the line nor the
    entry; a bare 'vt' was skipped, and the faces' texture coordinates were then named out
    of range."""
    p = tmp_path / "short.obj"
    p.write_bytes(text)
    with pytest.raises(InputError, match=rf"short\.obj: line {line}: '{entry}' has fewer than "
                                         r"2 numbers \(u v\)$"):
        fm.load(p)


@pytest.mark.parametrize("fmt", ["binary_little_endian", "ascii"])
def test_ply_negative_element_count_refused(tmp_path: Path, fmt: str) -> None:
    """'element vertex -3' in a binary PLY ended in "ValueError: buffer size must be a
    multiple of element size" (exit code 4); in an ASCII one, "3 vertices but no triangles"."""
    head = (f"ply\nformat {fmt} 1.0\nelement vertex -3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            "end_header\n").encode()
    body = (struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<B3i", 3, 0, 1, 2)
            if fmt != "ascii" else b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    p = tmp_path / "neg.ply"
    p.write_bytes(head + body)
    with pytest.raises(InputError, match=r"neg\.ply: bad PLY element line 'element vertex -3'"):
        fm.load(p)


def test_cut_binary_stl_with_a_solid_header_keeps_its_sizes(tmp_path: Path) -> None:
    """A binary STL whose header starts with "solid" and whose data is not UTF-8 is not read
    as Latin-1 text: the sizes in the message are the file's own."""
    tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1.5, 0, 0, 0, 1.5, 0, 0)
    p = tmp_path / "cut.stl"
    p.write_bytes(b"solid exported".ljust(80, b" ") + struct.pack("<I", 2) + tri)
    with pytest.raises(InputError, match=r"cut\.stl: binary STL header says 2 triangles \(184 "
                                         r"bytes\), but the file has 134 bytes"):
        fm.load(p)


@pytest.mark.parametrize("data, match", [
    (b"solid empty\nendsolid empty\n", r"ASCII STL without facets: the file has no triangles"),
    (b"solid exported by a tool with a long name, and no facets at all\r\n"
     b"endsolid exported by a tool with a long name\r\n",
     r"ASCII STL without facets: the file has no triangles"),
    (b"solid part_0001 written by the exporter of a modelling program\n"
     b"endsolid part_0001 written by the exporter of a modelling program\n",
     r"ASCII STL without facets: the file has no triangles"),
    (b"solid cut right after its first line\n", r"ASCII STL without 'endsolid': the file is truncated"),
], ids=["short", "name-with-facet", "long", "cut"])
def test_ascii_stl_without_facets_refused_as_ascii(tmp_path: Path, data: bytes, match: str) -> None:
    """An ASCII STL without a facet was taken for a binary one ("27 bytes is too short for an
    STL file", from 84 bytes on "binary STL header says 1920409649 triangles"), or with the
    word in its name, "no vertices found"."""
    p = tmp_path / "none.stl"
    p.write_bytes(data)
    with pytest.raises(InputError, match=r"^" + re.escape(str(p)) + r": " + match + r"$"):
        fm.load(p)


def test_ascii_stl_vertex_without_three_numbers_refused(tmp_path: Path) -> None:
    """trimesh read the numbers of every vertex line as one list cut in threes: 'vertex 1 0'
    then 'vertex 0 1 0 0' loaded without a word as the triangle (0, 0, 0), (1, 0, 0),
    (1, 0, 0): the third vertex shifted by one number."""
    p = tmp_path / "shift.stl"
    p.write_bytes(b"solid t\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0\n"
                  b"  vertex 0 1 0 0\n endloop\nendfacet\nendsolid t\n")
    with pytest.raises(InputError, match=r"shift\.stl: line 5: 'vertex 1 0' does not have the 3"):
        fm.load(p)


_FACET = b"facet normal 0 0 1\n outer loop\n%s endloop\nendfacet\n"
_V3 = b"  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n"


@pytest.mark.parametrize("body, match", [
    (_FACET % b"  vertex 0 0 0\n  vertex 1 0 x\n  vertex 0 1 0\n",
     r"line 5: 'vertex 1 0 x': 'x' is not a number"),
    (_FACET % _V3 + _FACET.replace(b"normal 0 0 1", b"normal 0 z 1") % _V3,
     r"line 9: 'facet normal 0 z 1': 'z' is not a number"),
    (_FACET % _V3 + _FACET % b"  vertex 0 0 0\n  vertex 1 0 0\n",
     r"line 9: a facet of 2 vertices; an STL facet is a triangle of 3 vertex lines"),
    (_FACET % b"  vertex 0 0 0\n  vertex 1 0 0\n" + _FACET % (_V3 + b"  vertex 1 1 0\n"),
     r"line 2: a facet of 2 vertices; an STL facet is a triangle of 3 vertex lines"),
    (_FACET % (_V3 + b"  vertex 1 1 0\n"), r"line 2: a facet of 4 vertices; an STL facet is a "
                                             r"triangle of 3 vertex lines"),
    (_FACET % _V3 + b"vertex 5 5 5\n" + _FACET % _V3, r"line 9: a vertex line outside a facet"),
], ids=["word", "word-in-normal", "two-vertices", "two-then-four", "four-vertices", "stray-vertex"])
def test_ascii_stl_facet_problems_named_by_line(tmp_path: Path, body: bytes, match: str) -> None:
    """A word among the numbers and a facet of 2 or 4 vertices failed as trimesh's "cannot
    parse as STL: ValueError: ..." without a line (trimesh reads every vertex line's numbers
    as one list, cut in threes); a facet of 2 before one of 4 loaded without a word, its
    triangles shifted by a vertex; a word in a facet normal dropped every normal unsaid."""
    p = tmp_path / "f.stl"
    p.write_bytes(b"solid t\n" + body + b"endsolid t\n")
    with pytest.raises(InputError, match=r"^" + re.escape(str(p)) + r": " + match + r"$"):
        fm.load(p)


_CAPS_STL = (b"SOLID PART\nFACET NORMAL 0 0 1\n OUTER LOOP\n  VERTEX 0 0 0\n  VERTEX 1 0 0\n"
             b"  VERTEX 0 1 0\n ENDLOOP\nENDFACET\nENDSOLID PART\n")


def test_ascii_stl_in_capitals_loads(tmp_path: Path) -> None:
    """An ASCII STL written in capitals (SOLID, FACET, ENDSOLID, as some exporters write it)
    was taken for a binary STL and refused as "binary STL header says 807415840 triangles",
    though trimesh reads the keywords in any case."""
    p = tmp_path / "caps.stl"
    p.write_bytes(_CAPS_STL)
    m = fm.load(p)
    assert m.positions.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert m.indices.tolist() == [[0, 1, 2]]


@pytest.mark.parametrize("data, match", [
    (_CAPS_STL.replace(b"VERTEX 1 0 0", b"VERTEX 1 0 X"), r"line 5: 'VERTEX 1 0 X': 'X' is not a "
                                                          r"number"),
    (_CAPS_STL.replace(b"  VERTEX 0 1 0\n", b""), r"line 2: a facet of 2 vertices; an STL "
                                                   r"facet is a triangle of 3 vertex lines"),
    (_CAPS_STL.replace(b"ENDSOLID PART\n", b""), r"ASCII STL without 'endsolid': the file is "
                                                  r"truncated"),
], ids=["word", "two-vertices", "no-endsolid"])
def test_ascii_stl_in_capitals_checked(tmp_path: Path, data: bytes, match: str) -> None:
    """The checks of an ASCII STL apply to one in capitals too."""
    p = tmp_path / "caps.stl"
    p.write_bytes(data)
    with pytest.raises(InputError, match=r"^" + re.escape(str(p)) + r": " + match + r"$"):
        fm.load(p)


def test_ascii_stl_numbers_of_every_form_load(tmp_path: Path) -> None:
    p = tmp_path / "ok.stl"
    p.write_bytes(b"solid t\n" + _FACET % b"  vertex 0 0 0\n  vertex 1.5E+00 -0 .5\n"
                  b"  vertex +0 1e-3 0\n" + _FACET % _V3 + b"endsolid t\nsolid u\n"
                  + _FACET % _V3 + b"endsolid u\n")
    m = fm.load(p)
    assert m.triangle_count == 3
    np.testing.assert_allclose(m.positions[1], [1.5, 0, 0.5])


def test_ascii_ply_row_with_wrong_value_count_refused(tmp_path: Path) -> None:
    """Vertex rows of 5, 7 and 6 values for 6 properties (x y z red green blue) loaded
    without a word and without the colours: trimesh dropped them."""
    p = tmp_path / "rows.ply"
    p.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                  b"property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
                  b"element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                  b"0 0 0 255 0\n1 0 0 0 255 0 0\n0 1 0 0 0 255\n3 0 1 2\n")
    with pytest.raises(InputError, match=r"rows\.ply: vertex 0 has 5 values, the header declares 6"):
        fm.load(p)


_TRI = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]


@pytest.mark.parametrize("kwargs, message", [
    # true was taken as vertex 1, false as 0, the string "2" as 2
    ({"indices": [0, True, 2]}, r"t: indices\[1\]: expected an integer, got a boolean \(true\)"),
    ({"indices": [[0, 1, False]]}, r"t: indices\[0\]\[2\]: expected an integer, got a boolean"),
    ({"indices": [0, 1, "2"]}, r"t: indices\[2\]: expected an integer, got a string \('2'\)"),
    ({"indices": [0, 1, None]}, r"t: indices\[2\]: expected an integer, got null"),
    ({"indices": [0, 1, 1.5]}, r"t: indices\[2\]: expected an integer, got 1\.5"),
    ({"indices": [[0, 1, [2]]]}, r"t: indices\[0\]\[2\]: expected an integer, got a list"),
    ({"indices": [[0, 1], [2]]}, r"t: indices\[0\]: expected \[a, b, c\], got 2 entries"),
    ({"indices": [0, 1, 2 ** 70]}, r"t: triangle 0 refers to vertex 1\.18059e\+21, but there"),
    ({"indices": np.array([[False, True, True]])}, r"t: indices: expected numbers, got an array of booleans"),
    ({"positions": [[0, 0, True], [1, 0, 0], [0, 1, 0]]},
     r"t: positions\[0\]\[2\]: expected a number, got a boolean \(true\)"),
    ({"positions": [[0, 0, "0"], [1, 0, 0], [0, 1, 0]]}, r"t: positions\[0\]\[2\]: expected a number, got a string"),
    # one row of 9 numbers was read as three vertices
    ({"positions": [[0, 0, 0, 1, 0, 0, 0, 1, 0]]}, r"t: positions\[0\]: expected \[x, y, z\], got 9 entries"),
    ({"positions": np.array(_TRI, dtype=bool)}, r"t: positions: expected numbers, got an array of booleans"),
    ({"normals": [[0, 0, 1], [0, 0, 1], [0, 0, True]]}, r"t: normals\[2\]\[2\]: expected a number, got a boolean"),
    ({"uvs": [[0, 0], [1, "0"], [0, 1]]}, r"t: uvs\[1\]\[1\]: expected a number, got a string"),
    ({"colors": [[255, 0, 0], [0, 255, 0], [0, 0, True]]}, r"t: colours\[2\]\[2\]: expected an integer, got a boolean"),
    # 127.5 was truncated to 127
    ({"colors": [[255, 0, 0], [0, 255, 0], [0, 0, 127.5]]}, r"t: colours\[2\]\[2\]: expected an integer, got 127\.5"),
    ({"colors": [[255, 0, 0], [0, 255, 0], [0, 0, 256]]}, r"t: colours\[2\]\[2\]: colour components must be 0\.\.255"),
])
def test_from_arrays_refuses_what_is_not_a_number(kwargs: Dict[str, Any], message: str) -> None:
    args = {"positions": _TRI, "indices": [0, 1, 2], **kwargs}
    with pytest.raises(InputError, match=message):
        fm.from_arrays(args.pop("positions"), args.pop("indices"), name="t", **args)


def test_from_arrays_takes_numpy_and_flat_lists() -> None:
    m = fm.from_arrays(np.array(_TRI, dtype=np.float32), np.array([0, 1, 2], dtype=np.uint16),
                       colors=[255, 0, 0, 0, 255, 0, 0, 0, 255], uvs=[(0, 0), (1, 0), (0, 1)])
    assert m.indices.tolist() == [[0, 1, 2]] and m.positions.dtype == np.float64
    assert m.colors is not None and m.colors[2].tolist() == [0, 0, 255, 255]


_OBJ_TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"


@pytest.mark.parametrize("text, match", [
    ("v x 1 0\n" + _OBJ_TRI + "f 2 3 4\n", r"line 1: 'v x 1 0': 'x' is not a number$"),
    (_OBJ_TRI + "v 1 1 0 x\nf 1 2 4\n", r"line 4: 'v 1 1 0 x': 'x' is not a number$"),
    (_OBJ_TRI + "v 1.5e 1 0\nf 1 2 4\n", r"line 4: 'v 1\.5e 1 0': '1\.5e' is not a number$"),
    (_OBJ_TRI + "vt 0 0\nvt a 0\nf 1/1 2/1 3/2\n", r"line 5: 'vt a 0': 'a' is not a number$"),
    (_OBJ_TRI + "vn x 0 1\nf 1//1 2//1 3//1\n", r"line 4: 'vn x 0 1': 'x' is not a number$"),
    (_OBJ_TRI + "f 1 2 3\nf 1 2 x\n", r"line 5: face entry 'x' is not a vertex index"),
    (_OBJ_TRI + "f 1/a 2 3\n", r"line 4: face entry '1/a' is not a vertex index"),
    (_OBJ_TRI + "f 1//2/3 2 3\n", r"line 4: face entry '1//2/3' is not a vertex index"),
    (_OBJ_TRI + "vn 0 0 1\nf 1//1 2/-/1 3//1\n", r"line 5: face entry '2/-/1' is not a vertex index"),
    (_OBJ_TRI + "f 1 2 3\nf 0 1 2\n", r"line 5: face entry '0' refers to vertex 0, but OBJ indices "
                                  r"start at 1"),
    (_OBJ_TRI + "f 1 2 3\nf 1 2 4\n", r"line 5: face entry '4' refers to vertex 4, but only 3 "
                                  r"vertices are defined \(OBJ indices start at 1\)$"),
    (_OBJ_TRI + "vt 0 0\nf 1/1 2/1 3/0\n", r"line 5: face entry '3/0' refers to texture coordinate 0"),
    (_OBJ_TRI + "vn 0 0 1\nf 1//1 2//1 3//2\n", r"line 5: face entry '3//2' refers to normal 2, but "
                                             r"only 1 normals \('vn' lines\) are defined"),
], ids=["v-word", "v-fourth", "v-exponent", "vt-word", "vn-word", "f-word", "f-slot-word",
        "f-slots", "f-minus", "f-zero", "f-beyond", "vt-zero", "vn-beyond"])
def test_obj_bad_entry_named_by_line(tmp_path: Path, text: str, match: str) -> None:
    """A word among the numbers of a v, vt or vn line gave trimesh's "cannot parse as OBJ:
    ValueError: string or file could not be read to its end" without a line; a bad face entry
    or index was named without its line."""
    p = tmp_path / "bad.obj"
    p.write_text(text)
    with pytest.raises(InputError, match=r"bad\.obj: " + match):
        fm.load(p)


@pytest.mark.parametrize("text", [
    _OBJ_TRI + "v +1.5E+00 -.5 1.\nf 1 2 3\nf 1 3 4\n",
    "f 1 2 3\n" + _OBJ_TRI,  # a face before its vertices: trimesh reads the vertices first
    _OBJ_TRI + "vt 0 0\nvt 1 0\nvn 0 0 1\nf 1/1/1 2/2/1 3/-1/-1\n",
], ids=["numbers", "forward", "slots"])
def test_obj_good_entries_load(tmp_path: Path, text: str) -> None:
    p = tmp_path / "ok.obj"
    p.write_text(text)
    assert fm.load(p).triangle_count >= 1


@pytest.mark.parametrize("text", [
    _OBJ_TRI + "f -3 -2 -1\nv 1 1 0\nf 2 4 3\n",
    _OBJ_TRI + "f -3 -2 -1\nv 1 1 0\nv 5 5 0\nv 5 6 0\nf -3 -2 -1\n",
    "v 9 9 9\n" + _OBJ_TRI + "f -3 -2 -1\no second\nv 1 1 0\nf -3 -1 -2\n",
], ids=["then-absolute", "twice", "objects"])
def test_obj_relative_indices_count_back_from_the_face(tmp_path: Path, text: str) -> None:
    """trimesh counted a negative index back from the end of the file, not from the face: a
    face -3 -2 -1 followed by more v lines was drawn with the wrong vertices."""
    p = tmp_path / "rel.obj"
    p.write_text(text)
    m = fm.load(p)
    np.testing.assert_array_equal(m.positions[m.indices[0]], [[0, 0, 0], [1, 0, 0], [0, 1, 0]])


def test_obj_relative_uv_and_normal_count_back_from_the_face(tmp_path: Path) -> None:
    p = tmp_path / "rel.obj"
    p.write_text(_OBJ_TRI + "vt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
                 "f 1/-3/-1 2/-2/-1 3/-1/-1\nvt 7 7\nvn 1 0 0\n")
    m = fm.load(p)
    assert m.uvs is not None and m.normals is not None
    order = [m.positions.tolist().index(v) for v in ([0, 0, 0], [1, 0, 0], [0, 1, 0])]
    np.testing.assert_array_equal(m.uvs[order], [[0, 0], [1, 0], [0, 1]])
    np.testing.assert_array_equal(m.normals[order], [[0, 0, 1]] * 3)


@pytest.mark.parametrize("face, entry, what", [
    ("1 2 99999999999999999999", "99999999999999999999", "vertex"),
    ("1/1 2/1 3/99999999999999999999", "3/99999999999999999999", "texture coordinate"),
])
def test_obj_index_beyond_int64_refused(tmp_path: Path, face: str, entry: str, what: str) -> None:
    """An index of 20 digits escaped as a bare OverflowError (int64) from the OBJ check."""
    p = tmp_path / "big.obj"
    p.write_text(_OBJ_TRI + "vt 0 0\nf " + face + "\n")
    with pytest.raises(InputError, match=rf"big\.obj: line 5: face entry '{entry}' refers to "
                                         rf"{what} 99999999999999999999, but only [13] "):
        fm.load(p)


@pytest.mark.parametrize("face, first, other", [
    ("1//1 2//1 3", "1//1", "3"),
    ("1/1 2 3", "1/1", "2"),
    ("1/1/1 2/1/1 3//1", "1/1/1", "3//1"),
    ("1 2/1 3/1", "1", "2/1"),
], ids=["vn-then-v", "vt-then-v", "vt-vn-then-vn", "v-then-vt"])
def test_obj_face_of_mixed_entry_forms_refused(tmp_path: Path, face: str, first: str,
                                                other: str) -> None:
    """trimesh read the numbers of such a face in its first entry's form: f 1//1 2//1 3 was
    drawn as the triangle of vertices 1, 1 and 2."""
    p = tmp_path / "mix.obj"
    p.write_text(_OBJ_TRI + "vt 0 0\nvn 0 0 1\nf " + face + "\n")
    with pytest.raises(InputError, match=rf"mix\.obj: line 6: face entries '{first}' and "
                                         rf"'{other}' differ in form"):
        fm.load(p)


_OBJ_CURVE = "".join(f"v {i} {i * i} 0\n" for i in range(8)) + "vt 0 0\nvt 1 1\nvn 0 0 1\n"


@pytest.mark.parametrize("faces, uvs, normals", [
    ("f 3 4 5 6 7 8\nf 1/1 2/2 3/1\n", False, False),
    ("f 1/1 2/2 3/1\nf 4//1 5//1 6//1\n", False, False),
    ("f 1/1/1 2/2/1 3/1/1\nf 4/1 5/2 6/1\n", True, False),
    ("f 1/1/1 2/2/1 3/1/1\nf 4//1 5//1 6//1\n", False, True),
], ids=["v-then-vt", "vt-then-vn", "vt-vn-then-vt", "vt-vn-then-vn"])
def test_obj_faces_of_different_forms_load_right(tmp_path: Path, faces: str, uvs: bool,
                                                 normals: bool) -> None:
    """trimesh read every f line in the first one's form when they have the same count of
    numbers: f 3 4 5 6 7 8 then f 1/1 2/2 3/1 read the second as a hexagon of vertices 1, 1,
    2, 2, 3, 1, and the normal indices of one line were taken as the texture coordinates of
    another. What only some faces give is not read."""
    p = tmp_path / "forms.obj"
    p.write_text(_OBJ_CURVE + faces)
    m = fm.load(p)
    tris = [tuple(map(tuple, m.positions[t].tolist())) for t in m.indices]
    assert ((0, 0, 0), (1, 1, 0), (2, 4, 0)) in tris
    assert all(len(set(t)) == 3 for t in tris)
    assert (m.uvs is not None) == uvs
    if normals:
        assert m.normals is not None
        np.testing.assert_allclose(m.normals, [[0, 0, 1]] * len(m.normals))


@pytest.mark.parametrize("text", [
    "v 0 0 0 1 0 0\nv 1 0 0 0 1\nv 0 1 0 0 0 1 1\nf 1 2 3\n",
    "v 0 0 0 1\nv 1 0 0\nv 0 1 0 1 1\nf 1 2 3\n",
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0 0\nvt 1 0\nvt 0 1 0 0\nf 1/1 2/2 3/3\n",
], ids=["v-colours", "v-w", "vt"])
def test_obj_lines_of_different_counts_load_right(tmp_path: Path, text: str) -> None:
    """trimesh read the numbers of all v (or vt) lines in rows of the first line's count when
    they came to a whole number of rows: v lines of 6, 5 and 7 numbers loaded the third vertex
    at (1, 0, 0), taken from the second line's colour."""
    p = tmp_path / "rows.obj"
    p.write_text(text)
    m = fm.load(p)
    np.testing.assert_array_equal(m.positions[m.indices[0]], [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    if m.uvs is not None:
        np.testing.assert_array_equal(m.uvs[m.indices[0]], [[0, 0], [1, 0], [0, 1]])
    assert ("vt" in text) == (m.uvs is not None)


def test_obj_line_continuation_is_read(tmp_path: Path) -> None:
    """A line that ends in a backslash goes on in the next (OBJ's line continuation, which
    trimesh reads): the checks read the lines apart and refused the backslash as a word."""
    p = tmp_path / "cont.obj"
    p.write_text("v 0 0 0\nv 1 0 \\\n0\nv 0 1 0\nf 1 \\\n 2 \\\n3\n")
    m = fm.load(p)
    np.testing.assert_array_equal(m.positions[m.indices[0]], [[0, 0, 0], [1, 0, 0], [0, 1, 0]])


def test_obj_line_after_a_continuation_keeps_its_number(tmp_path: Path) -> None:
    p = tmp_path / "cont.obj"
    p.write_text("v 0 0 0\nv 1 0 \\\n0\nv 0 1 0\nf 1 2 \\\n3\nf 1 2 x\n")
    with pytest.raises(InputError, match=r"cont\.obj: line 7: face entry 'x' is not a vertex index"):
        fm.load(p)


@pytest.mark.parametrize("ext, data", [
    ("stl", _ASCII_STL.decode().encode("utf-16")),
    ("stl", b"\xfe\xff" + _ASCII_STL.replace(b"\n", b"\r\n").decode().encode("utf-16-be")),
    ("ply", _ply_ascii_faces("3 0 1 2\n3 0 2 1\n").decode().encode("utf-16")),
    ("ply", b"\xfe\xff" + _ply_ascii_faces("3 0 1 2\n3 0 2 1\n").replace(b"\n", b"\r\n").decode()
     .encode("utf-16-be")),
], ids=["stl-le", "stl-be-crlf", "ply-le", "ply-be-crlf"])
def test_utf16_text_with_a_byte_order_mark_loads(tmp_path: Path, ext: str, data: bytes) -> None:
    """An ASCII STL in UTF-16 (as a Windows editor saves it) was refused as "binary STL header
    says 7471205 triangles", an ASCII PLY as "not a PLY file"; OBJ already read UTF-16."""
    p = tmp_path / f"t.{ext}"
    p.write_bytes(data)
    m = fm.load(p)
    assert m.positions.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert m.indices.tolist()[0] == [0, 1, 2]


def test_binary_ply_with_a_utf16_header_refused_clearly(tmp_path: Path) -> None:
    head = (b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
            b"property float y\nproperty float z\nend_header\n").decode().encode("utf-16")
    p = tmp_path / "t.ply"
    p.write_bytes(head + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0))
    with pytest.raises(InputError, match=r"t\.ply: a PLY header in UTF-16: the header of a "
                                         r"binary PLY must be ASCII"):
        fm.load(p)


def _corrupt_count(at: int, count: int) -> bytes:
    """The tetrahedron as a binary PLY whose face `at` has list count `count` (a signed char)."""
    data = bytearray(_binary_ply(TETRA_V, TETRA_F).replace(b"list uchar", b"list char"))
    data[len(data) - (len(TETRA_F) - at) * 13] = count & 0xFF
    return bytes(data)


@pytest.mark.parametrize("at, count, match", [
    (1, 100, r"face 1: vertex_indices count 100 does not fit the data: it needs 400 bytes of "
             r"int, 38 remain \(a corrupt count, not a short file\)"),
    (3, 4, r"face 3: vertex_indices count 4 does not fit the data: it needs 16 bytes of int, "
           r"12 remain"),
])
def test_binary_ply_corrupt_list_count_named(tmp_path: Path, at: int, count: int,
                                             match: str) -> None:
    """A list count that needs more bytes than the file holds, in a file of the right size,
    was reported as "the data ends inside element 'face' ...: truncated"."""
    p = tmp_path / "bad.ply"
    p.write_bytes(_corrupt_count(at, count))
    with pytest.raises(InputError, match=r"bad\.ply: " + match):
        fm.load(p)


def test_binary_ply_negative_list_count_named(tmp_path: Path) -> None:
    p = tmp_path / "bad.ply"
    p.write_bytes(_corrupt_count(2, -100).replace(b"vertex_indices", b"texcoord"))
    with pytest.raises(InputError, match=r"bad\.ply: face 2: texcoord count -100 is negative "
                                         r"\(a corrupt count\)"):
        fm.load(p)


@pytest.mark.parametrize("ext, data, article", [
    ("obj", b"# no data\no empty\n", "an OBJ"),
    ("stl", bytes(84), "an STL"),
    ("ply", b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
            b"property float z\nend_header\n", "a PLY"),
], ids=["obj", "stl", "ply"])
def test_no_vertices_message_names_the_format(tmp_path: Path, ext: str, data: bytes,
                                              article: str) -> None:
    """The message said "not a OBJ file" and "not a STL file"."""
    p = tmp_path / f"t.{ext}"
    p.write_bytes(data)
    with pytest.raises(InputError, match=rf"t\.{ext}: no vertices found \(empty, truncated or "
                                         rf"not {article} file\)$"):
        fm.load(p)


def test_ply_ascii_list_row_of_wrong_length_named_by_its_row(tmp_path: Path) -> None:
    """Said "a edge row has the wrong number of entries" (and "a face row"), without the row."""
    data = _ply_ascii_faces("3 0 1 2\n3 0 2 1\n") + b"2 0 1\n2 1\n"
    data = data.replace(b"end_header", b"element edge 2\nproperty list uchar int vertex_pair\n"
                                       b"end_header")
    p = tmp_path / "t.ply"
    p.write_bytes(data)
    with pytest.raises(InputError, match=r"t\.ply: edge 1 has the wrong number of entries: "
                                         r"'2 1' \(truncated\?\)"):
        fm.load(p)


def _ply_faces_with_a_short_one(fmt: str) -> bytes:
    """Four faces of the tetrahedron, the fourth (face 3) of 2 vertices."""
    faces = [list(f) for f in TETRA_F[:3]] + [[0, 1]]
    if fmt == "ascii":
        head = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                "property float z\nelement face 4\nproperty list uchar int vertex_indices\n"
                "end_header\n")
        rows = [" ".join(str(x) for x in v) for v in TETRA_V]
        rows += [" ".join(str(x) for x in [len(f)] + f) for f in faces]
        return (head + "\n".join(rows) + "\n").encode()
    data = _binary_ply(TETRA_V, TETRA_F[:3]).replace(b"face 3", b"face 4")
    return data + struct.pack("<B2i", 2, 0, 1)


@pytest.mark.parametrize("fmt", ["ascii", "binary"])
def test_ply_face_of_two_vertices_named_by_its_row(tmp_path: Path, fmt: str) -> None:
    """Said "a face has 2 vertices" without saying which face."""
    p = tmp_path / "s.ply"
    p.write_bytes(_ply_faces_with_a_short_one(fmt))
    with pytest.raises(InputError, match=r"s\.ply: face 3 has 2 vertices; a face needs at "
                                         r"least 3$"):
        fm.load(p)


def _signed_areas(m: fm.Mesh) -> np.ndarray:
    """The area of each triangle of a mesh in the z = 0 plane, positive if counter-clockwise."""
    a, b, c = (m.positions[m.indices[:, k], :2] for k in range(3))
    d, e = b - a, c - a
    return np.asarray((d[:, 0] * e[:, 1] - d[:, 1] * e[:, 0]) / 2)


def _shoelace(points: Sequence[Tuple[float, float]]) -> float:
    return sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1)
               in zip(points, list(points[1:]) + [points[0]])) / 2


DART = [(2.0, 0.0), (0.5, 0.5), (0.0, 2.0), (0.0, 0.0)]  # the notch at the second vertex
ELL = [(2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0), (0.0, 0.0)]


@pytest.mark.parametrize("outline", [DART, ELL], ids=["dart", "ell"])
def test_obj_concave_face_split_inside_it(tmp_path: Path, outline: Sequence[Tuple[float, float]]) -> None:
    """trimesh split every face as a fan from its first vertex: in these the fan leaves the
    face, and the dart drew a triangle turned away and one over its notch."""
    p = tmp_path / "c.obj"
    p.write_text("".join(f"v {x} {y} 0\n" for x, y in outline)
                 + "f " + " ".join(str(k + 1) for k in range(len(outline))) + "\n")
    m = fm.load(p)
    areas = _signed_areas(m)
    assert m.triangle_count == len(outline) - 2
    assert (areas > 0).all()
    assert areas.sum() == pytest.approx(_shoelace(outline))


def test_obj_concave_face_keeps_its_texture_coordinates(tmp_path: Path) -> None:
    p = tmp_path / "c.obj"
    p.write_text("".join(f"v {x} {y} 0\nvt {x / 2} {y / 2}\n" for x, y in DART)
                 + "vn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n")
    m = fm.load(p)
    assert (_signed_areas(m) > 0).all()
    assert m.uvs is not None
    assert np.allclose(m.uvs, m.positions[:, :2] / 2)


def test_obj_concave_face_that_crosses_itself_refused(tmp_path: Path) -> None:
    p = tmp_path / "x.obj"
    p.write_text("v 0 0 0\nv 2 2 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 3 4\n")
    with pytest.raises(InputError, match=r"x\.obj: line 6: face 'f 1 2 3 4' crosses itself; it "
                                         r"cannot be split into triangles"):
        fm.load(p)


@pytest.mark.parametrize("text, want", [
    ("v 0 0 0\nv 1 0 0\nv 1 1 1\nv 0 1 0\nf 1 2 3 4\n", [[0, 1, 2], [2, 3, 0]]),  # not planar
    ("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3 4\n", [[0, 1, 2], [2, 3, 0]]),  # no area
    ("v 0 0 0\nv 1 0 0\nv 1.5 1 0\nv 0.5 1.5 0\nv -0.5 1 0\nf 1 2 3 4 5\n",
     [[0, 1, 2], [0, 2, 3], [0, 3, 4]]),
], ids=["non-planar-quad", "no-area", "convex-pentagon"])
def test_obj_convex_faces_split_as_a_fan(tmp_path: Path, text: str, want: Any) -> None:
    """A convex face (or one of no area) is split as trimesh splits it, as before."""
    p = tmp_path / "f.obj"
    p.write_text(text)
    assert fm.load(p).indices.tolist() == want


@pytest.mark.parametrize("cut", ["ply\nformat ascii ", "ply\nformat ascii 1.0\nelement vertex 3\n"])
def test_utf16_ply_without_end_header_refused_clearly(tmp_path: Path, cut: str) -> None:
    """The format of a UTF-16 header without end_header was looked for in all but its last
    character (find gave -1): a header cut after "format ascii " was refused as "a PLY header in
    UTF-16: the header of a binary PLY must be ASCII"."""
    p = tmp_path / "t.ply"
    p.write_bytes(cut.encode("utf-16"))
    with pytest.raises(InputError, match=r"t\.ply: a PLY header in UTF-16 without end_header: "
                                         r"the header is cut short$"):
        fm.load(p)


def _ply_ascii_face_props(extra: str, rows: str) -> bytes:
    """The triangle and a second face, in an ASCII PLY whose face element declares `extra`
    (property lines) after its vertex list."""
    return ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
            f"{extra}end_header\n0 0 0\n1 0 0\n0 1 0\n{rows}").encode()


@pytest.mark.parametrize("extra, rows, message", [
    ("property uchar red\n", "3 0 1 2 7\n3 0 2 1 300\n", r"face 1: red '300' is not an integer 0\.\.255"),
    ("property uchar red\n", "3 0 1 2 7\n2 0 1 9\n", r"face 1 has 2 vertices; a face needs at least 3$"),
    ("property uchar red\n", "3 0 1 2 7\n3 0 1.5 2 9\n", r"face 1: vertex_indices '1\.5' is not an integer"),
    ("property uchar red\n", "3 0 1 2 7\n3 0 2 1\n", r"face 1 has the wrong number of entries: '3 0 2 1'"),
    ("property list uchar float texcoord\n", "3 0 1 2 6 0 0 1 0 0 1\n3 0 2 1.5 6 0 0 0 1 1 0\n",
     r"face 1: vertex_indices '1\.5' is not an integer"),
    ("property list uchar float texcoord\n", "3 0 1 2 6 0 0 1 0 0 1\n3 0 2 1 6 0 0 0 1 1\n",
     r"face 1 has the wrong number of entries"),
    ("property list uchar float texcoord\nproperty list float int ids\n",
     "3 0 1 2 0 1 7\n3 0 2 1 0 1.5 7 8\n", r"face 1: ids count '1\.5' is not a whole number >= 0 \(float\)"),
], ids=["colour", "short-face", "index", "row-short", "texcoord-index", "texcoord-short", "float-count"])
def test_ascii_ply_face_with_more_properties_checked(tmp_path: Path, extra: str, rows: str,
                                                     message: str) -> None:
    """The checks of ASCII face rows were skipped when the face element had a property besides
    its vertex list: a uchar colour of 300, a face of 2 vertices and an index of 1.5 loaded
    (as 44, dropped, as 1) without a word."""
    p = tmp_path / "f.ply"
    p.write_bytes(_ply_ascii_face_props(extra, rows))
    with pytest.raises(InputError, match=r"f\.ply: " + message):
        fm.load(p)


def test_ascii_ply_face_with_texcoords_loads(tmp_path: Path) -> None:
    p = tmp_path / "t.ply"
    p.write_bytes(_ply_ascii_face_props("property uchar red\nproperty list uchar float texcoord\n",
                                        "3 0 1 2 7 6 0 0 1 0 0 1\n3 0 2 1 9 6 0 0 0 1 1 0\n"))
    m = fm.load(p)
    assert m.triangle_count == 2
    assert m.uvs is not None
    assert np.allclose(m.uvs, m.positions[:, :2])


def _ply_polygon_file(fmt: str, outline: Sequence[Tuple[float, float]],
                      faces: Sequence[Sequence[int]], texcoord: bool = False,
                      vertex_list: bool = False) -> bytes:
    """A PLY of the points of `outline` (z = 0) and `faces`; with texcoord, each face corner
    has the texture coordinate (x / 2, y / 2) of its vertex in a face list; with vertex_list,
    each vertex has a list of 2 floats after its position."""
    import struct
    extra = [1.0, 2.0] if vertex_list else []
    head = (f"ply\nformat {fmt} 1.0\nelement vertex {len(outline)}\nproperty float x\n"
            f"property float y\nproperty float z\n"
            + ("property list uchar float extra\n" if vertex_list else "")
            + f"element face {len(faces)}\n"
            "property list uchar int vertex_indices\nproperty uchar red\n"
            + ("property list uchar float texcoord\n" if texcoord else "") + "end_header\n")
    uv = [[c / 2 for k in f for c in outline[k]] for f in faces]
    if fmt == "ascii":
        rows = [" ".join(str(v) for v in [x, y, 0] + ([len(extra), *extra] if extra else []))
                for x, y in outline]
        rows += [" ".join(str(v) for v in [len(f), *f, 7] + ([len(t), *t] if texcoord else []))
                 for f, t in zip(faces, uv)]
        return (head + "\n".join(rows) + "\n").encode()
    body = b"".join(struct.pack("<3f", x, y, 0)
                    + (struct.pack(f"<B{len(extra)}f", len(extra), *extra) if extra else b"")
                    for x, y in outline)
    for f, t in zip(faces, uv):
        body += struct.pack(f"<B{len(f)}iB", len(f), *f, 7)
        body += struct.pack(f"<B{len(t)}f", len(t), *t) if texcoord else b""
    return head.encode() + body


PLY_FORMATS = ["ascii", "binary_little_endian"]


@pytest.mark.parametrize("fmt", PLY_FORMATS)
@pytest.mark.parametrize("outline", [DART, ELL], ids=["dart", "ell"])
def test_ply_concave_face_split_inside_it(tmp_path: Path, fmt: str,
                                          outline: Sequence[Tuple[float, float]]) -> None:
    """trimesh split every PLY face of 4 or more vertices as a fan: the dart drew a triangle
    turned away and one over its notch, as an OBJ did before its faces were ear-clipped."""
    p = tmp_path / "c.ply"
    p.write_bytes(_ply_polygon_file(fmt, outline, [list(range(len(outline)))]))
    m = fm.load(p)
    areas = _signed_areas(m)
    assert m.triangle_count == len(outline) - 2
    assert (areas > 0).all()
    assert areas.sum() == pytest.approx(_shoelace(outline))


@pytest.mark.parametrize("fmt", PLY_FORMATS)
def test_ply_concave_face_split_inside_it_beside_a_vertex_list(tmp_path: Path, fmt: str) -> None:
    """A binary PLY whose vertex element holds a list kept trimesh's fan for its concave
    faces (a triangle turned away over the dart's notch); the ASCII file was ear-clipped."""
    p = tmp_path / "v.ply"
    p.write_bytes(_ply_polygon_file(fmt, DART, [[0, 1, 2, 3], [3, 0, 2]], texcoord=True,
                                    vertex_list=True))
    m = fm.load(p)
    areas = _signed_areas(m)
    assert m.triangle_count == 3 and (areas > 0).all()
    assert areas.sum() == pytest.approx(_shoelace(DART) + 2)
    assert m.uvs is not None and np.allclose(m.uvs, m.positions[:, :2] / 2)


@pytest.mark.parametrize("fmt", PLY_FORMATS)
def test_ply_concave_face_keeps_its_texture_coordinates(tmp_path: Path, fmt: str) -> None:
    p = tmp_path / "c.ply"
    p.write_bytes(_ply_polygon_file(fmt, DART, [[0, 1, 2, 3]], texcoord=True))
    m = fm.load(p)
    assert (_signed_areas(m) > 0).all()
    assert m.uvs is not None
    assert np.allclose(m.uvs, m.positions[:, :2] / 2)


@pytest.mark.parametrize("fmt", PLY_FORMATS)
def test_ply_concave_face_that_crosses_itself_refused(tmp_path: Path, fmt: str) -> None:
    p = tmp_path / "x.ply"
    p.write_bytes(_ply_polygon_file(fmt, [(0, 0), (2, 2), (2, 0), (0, 1)],
                                    [[0, 2, 1, 3], [0, 1, 2], [0, 1, 2, 3]]))
    with pytest.raises(InputError, match=r"x\.ply: face 2 \(vertices 0 1 2 3\) crosses itself; "
                                         r"it cannot be split into triangles"):
        fm.load(p)


SQUARE = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]


@pytest.mark.parametrize("fmt", PLY_FORMATS)
def test_ply_convex_faces_keep_their_triangles_beside_a_concave_one(tmp_path: Path,
                                                                    fmt: str) -> None:
    """Convex quads are split as trimesh splits them, (0, 1, 2) and (2, 3, 0), when a
    concave face in the same file is clipped."""
    outline = SQUARE + [(x + 2, y) for x, y in DART]
    p = tmp_path / "q.ply"
    p.write_bytes(_ply_polygon_file(fmt, outline, [[0, 1, 2, 3], [4, 5, 6, 7]]))
    tris = fm.load(p).indices.tolist()
    assert [0, 1, 2] in tris and [2, 3, 0] in tris
    assert len(tris) == 4 and (_signed_areas(fm.load(p)) > 0).all()
    # without the concave face, trimesh's own split of the quad, as before
    p.write_bytes(_ply_polygon_file(fmt, SQUARE, [[0, 1, 2, 3], [0, 1, 2, 3]]))
    assert fm.load(p).indices.tolist() == [[0, 1, 2], [0, 1, 2], [2, 3, 0], [2, 3, 0]]


def test_binary_ply_of_triangles_and_quads_loads(tmp_path: Path) -> None:
    """trimesh read every row of a binary face element with the first row's list count, and
    refused a file of triangles and quads as "cannot parse as PLY: ValueError: PLY is
    unexpected length"; the ASCII file loaded."""
    outline = SQUARE + [(2.0, 0.0)]
    faces = [[0, 1, 2, 3], [1, 4, 2], [0, 1, 2, 3]]
    p = tmp_path / "m.ply"
    p.write_bytes(_ply_polygon_file("binary_little_endian", outline, faces, texcoord=True))
    got = fm.load(p)
    p.write_bytes(_ply_polygon_file("ascii", outline, faces))
    want = fm.load(p)
    assert got.positions[got.indices].tolist() == want.positions[want.indices].tolist()
    assert got.triangle_count == 5 and got.uvs is not None
    assert np.allclose(got.uvs, got.positions[:, :2] / 2)


def test_ascii_ply_of_triangles_and_quads_with_texcoords_loads(tmp_path: Path) -> None:
    """Refused as "cannot parse as PLY: ValueError: setting an array element with a sequence":
    trimesh could not place texcoord lists of different lengths."""
    p = tmp_path / "m.ply"
    p.write_bytes(_ply_polygon_file("ascii", SQUARE + [(2.0, 0.0)], [[0, 1, 2, 3], [1, 4, 2]],
                                    texcoord=True))
    m = fm.load(p)
    assert m.triangle_count == 3 and (_signed_areas(m) > 0).all()
    assert m.uvs is not None
    assert np.allclose(m.uvs, m.positions[:, :2] / 2)


@pytest.mark.parametrize("fmt", PLY_FORMATS)
def test_ply_element_declared_twice_refused(tmp_path: Path, fmt: str) -> None:
    """trimesh kept one element of a name declared twice and read only the rows of the
    first: a second face element of one more triangle loaded as if it were not there."""
    data = _ply_polygon_file(fmt, SQUARE, [[0, 1, 2], [0, 2, 3]])
    head, _, body = data.partition(b"end_header\n")
    extra = (b"3 0 2 3 7\n" if fmt == "ascii" else bytes([3]) + struct.pack("<3i", 0, 2, 3) + bytes([7]))
    data = (head + b"element face 1\nproperty list uchar int vertex_indices\nproperty uchar red\n"
            b"end_header\n" + body + extra)
    p = tmp_path / "d.ply"
    p.write_bytes(data)
    with pytest.raises(InputError, match=r"d\.ply: the PLY header declares element 'face' twice$"):
        fm.load(p)


@pytest.mark.parametrize("rows", ["\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                                  "0 0 0\n1 0 0\n0 1 0\n\n \n3 0 1 2\n"],
                         ids=["before-vertices", "before-faces"])
def test_ascii_ply_with_blank_lines_in_its_body_loads(tmp_path: Path, rows: str) -> None:
    """trimesh took a blank line for a row of no values: such a file failed as "cannot parse
    as PLY: ValueError: setting an array element with a sequence" (before the vertices) or
    "UnboundLocalError" (before the faces)."""
    p = tmp_path / "b.ply"
    p.write_bytes(("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                   "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                   "end_header\n" + rows).encode())
    m = fm.load(p)
    assert m.indices.tolist() == [[0, 1, 2]]
    assert m.positions.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]]


@pytest.mark.parametrize("count", [3.0, 3.5])
def test_binary_ply_float_list_count_refused(tmp_path: Path, count: float) -> None:
    """A binary list count of type float failed as "cannot parse as PLY: SyntaxError: '(' was
    never closed" (3.0), or said it "needs 14.0 bytes of int" (3.5)."""
    data = _binary_ply(TETRA_V, [(0, 1, 2)]).replace(b"list uchar", b"list float")
    data = data[:-13] + struct.pack("<f3i", count, 0, 1, 2)
    p = tmp_path / "f.ply"
    p.write_bytes(data)
    with pytest.raises(InputError, match=r"f\.ply: element 'face': list 'vertex_indices' has a "
                                         r"count of type float; a binary PLY list count must be "
                                         r"of an integer type$"):
        fm.load(p)


@pytest.mark.parametrize("fmt", PLY_FORMATS)
def test_ply_with_an_edge_element_loads(tmp_path: Path, fmt: str) -> None:
    """The edge element of the PLY format's own example (int vertex1, int vertex2) failed as
    "cannot parse as PLY: ModuleNotFoundError: No module named 'scipy'": trimesh made a path
    of it. The renderer draws faces; the edges are not read."""
    data = _ply_polygon_file(fmt, SQUARE, [[0, 1, 2], [0, 2, 3]])
    head, _, body = data.partition(b"end_header\n")
    edges = (b"0 1 9\n1 2 9\n" if fmt == "ascii"
             else struct.pack("<iiB", 0, 1, 9) + struct.pack("<iiB", 1, 2, 9))
    p = tmp_path / "e.ply"
    p.write_bytes(head + b"element edge 2\nproperty int vertex1\nproperty int vertex2\n"
                  b"property uchar red\nend_header\n" + body + edges)
    assert fm.load(p).indices.tolist() == [[0, 1, 2], [0, 2, 3]]


@pytest.mark.parametrize("fmt", PLY_FORMATS)
def test_ply_unknown_property_type_named(tmp_path: Path, fmt: str) -> None:
    """An ASCII PLY with a property of a type trimesh does not know failed as "cannot parse as
    PLY: KeyError: 'half'"; a binary one named the type but not the property."""
    data = _ply_polygon_file(fmt, SQUARE, [[0, 1, 2]]).replace(b"uchar red", b"half red")
    p = tmp_path / "u.ply"
    p.write_bytes(data)
    with pytest.raises(InputError, match=r"u\.ply: unknown PLY property type 'half' \(element "
                                         r"'face', property 'red'\)$"):
        fm.load(p)


@pytest.mark.parametrize("line", ["element face 1 x", "element face"])
def test_ply_element_line_of_wrong_length_refused(tmp_path: Path, line: str) -> None:
    """Such a line was skipped and its properties taken for the vertex element's: the file
    was refused as "vertex 0 has the wrong number of entries", naming a good row."""
    data = _ply_polygon_file("ascii", SQUARE, [[0, 1, 2]]).replace(b"element face 1", line.encode())
    p = tmp_path / "e.ply"
    p.write_bytes(data)
    with pytest.raises(InputError, match=rf"e\.ply: bad PLY element line '{line}': expected "
                                         rf"'element <name> <count>'$"):
        fm.load(p)


@pytest.mark.parametrize("extra", [b"\n", bytes(13)])
def test_binary_ply_with_bytes_after_its_data_refused_clearly(tmp_path: Path, extra: bytes) -> None:
    """Refused as "cannot parse as PLY: ValueError: PLY is unexpected length! (truncated or
    corrupt?)", which is not truncated and did not say by how much."""
    p = tmp_path / "x.ply"
    data = _binary_ply(TETRA_V, TETRA_F)
    p.write_bytes(data + extra)
    with pytest.raises(InputError, match=rf"x\.ply: {len(extra)} bytes after the 100 bytes of "
                                         rf"data the header declares: an element count is wrong "
                                         rf"or the file is corrupt$"):
        fm.load(p)


@pytest.mark.parametrize("extra, rows, message", [
    ("", "0 0 0\n1 0 0\n0 abc 0\n3 0 1 2 7\n", r"vertex 2: y 'abc' is not a number$"),
    ("property list uchar float texcoord\n", "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 7 6 0 0 1 0 0 x\n",
     r"face 0: texcoord 'x' is not a number$"),
], ids=["vertex", "texcoord"])
def test_ascii_ply_word_among_numbers_named(tmp_path: Path, extra: str, rows: str,
                                            message: str) -> None:
    """A word where an ASCII PLY gives a float failed as "cannot parse as PLY: ValueError:
    string or file could not be read to its end due to unmatched data", naming no row."""
    p = tmp_path / "w.ply"
    p.write_bytes(("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                   "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                   f"property uchar red\n{extra}end_header\n{rows}").encode())
    with pytest.raises(InputError, match=r"w\.ply: " + message):
        fm.load(p)


@pytest.mark.parametrize("fmt", PLY_FORMATS)
@pytest.mark.parametrize("comment", ["comment made by my_end_header 2.1",
                                     "comment end_header follows the faces",
                                     "obj_info end_header"], ids=["inside-a-word", "word", "obj-info"])
def test_ply_comment_naming_end_header_loads(tmp_path: Path, fmt: str, comment: str) -> None:
    """The checks took the header to end at the text end_header anywhere, and trimesh at a
    line with the word: such a comment among the elements made the rest of the header rows
    of data ("vertex 1 has 5 values, the header declares 3: 'property list ...'")."""
    data = _ply_polygon_file(fmt, SQUARE, [[0, 1, 2], [0, 2, 3]])
    p = tmp_path / "c.ply"
    p.write_bytes(data.replace(b"element face", comment.encode() + b"\nelement face"))
    assert fm.load(p).indices.tolist() == [[0, 1, 2], [0, 2, 3]]

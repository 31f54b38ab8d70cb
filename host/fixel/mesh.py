"""Mesh input: load OBJ, STL and PLY through trimesh, validate, split, quantize to Q16.16.

Everything here runs before a device is opened, so a bad file is refused whole and nothing is
sent half-way. Errors are `InputError`s that name the file and say what is wrong with it.
"""
from __future__ import annotations

import codecs
import io
import math
import os
import re
import struct
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Set, Tuple, Union

import numpy as np
import numpy.typing as npt

from fixel.errors import InputError
from fixel.matrix import Q16_ONE, q16_array

#: fxl_mesh_t (firmware/include/fixel/render.h) counts vertices and triangles in uint16_t.
MAX_VERTICES = 65535
MAX_TRIANGLES = 65535
#: render.h: |position| < 16384 in object space (Q16.16 holds +-32768; the rest is headroom).
MAX_COORD = 16384.0

FORMATS = ("obj", "stl", "ply")


@dataclass
class Mesh:
    """A triangle mesh in floating point, as read from a file or a scene."""

    positions: np.ndarray  # (N, 3) float64
    indices: np.ndarray  # (M, 3) int64
    normals: Optional[np.ndarray] = None  # (N, 3) float64, per vertex
    colors: Optional[np.ndarray] = None  # (N, 4) uint8 RGBA, per vertex
    uvs: Optional[np.ndarray] = None  # (N, 2) float64
    name: str = "mesh"
    normals_computed: bool = False
    source: str = ""  # the file it came from, for messages

    @property
    def vertex_count(self) -> int:
        return int(self.positions.shape[0])

    @property
    def triangle_count(self) -> int:
        return int(self.indices.shape[0])

    @property
    def label(self) -> str:
        return self.source or self.name


@dataclass(frozen=True)
class Fit:
    """The affine map applied before quantization: q = (p - centre) * scale."""

    centre: Tuple[float, ...] = (0.0, 0.0, 0.0)
    scale: float = 1.0

    def apply(self, positions: np.ndarray) -> np.ndarray:
        return (positions - np.asarray(self.centre)) * self.scale

    def describe(self) -> str:
        c = ", ".join(f"{v:.6g}" for v in self.centre)
        step = 1.0 / (Q16_ONE * self.scale)
        return (f"centred on ({c}), scaled by {self.scale:.6g}; "
                f"quantization step {step:.3g} in file units")

    def model_matrix(self) -> np.ndarray:
        """The matrix that maps the fitted mesh back to the file's own coordinates."""
        m = np.eye(4) / self.scale
        m[3, 3] = 1.0
        m[:3, 3] = self.centre
        return m


IDENTITY_FIT = Fit()


@dataclass
class QuantizedMesh:
    """A mesh ready for the wire or a C header: Q16.16 positions and normals, uint16 indices."""

    positions: np.ndarray  # (N, 3) int32 Q16.16
    normals: np.ndarray  # (N, 3) int32 Q16.16, unit length
    indices: np.ndarray  # (M, 3) uint16
    colors: Optional[np.ndarray] = None  # (N, 4) uint8
    uvs: Optional[np.ndarray] = None  # (N, 2) int32 Q16.16
    fit: Fit = field(default_factory=Fit)
    name: str = "mesh"
    normals_computed: bool = False

    @property
    def vertex_count(self) -> int:
        return int(self.positions.shape[0])

    @property
    def triangle_count(self) -> int:
        return int(self.indices.shape[0])

    def bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        """(min, max) of the quantized positions, as Q16.16 int arrays."""
        return self.positions.min(axis=0), self.positions.max(axis=0)

    def bounding_radius(self) -> int:
        """Radius in Q16.16 of a sphere at the origin that holds every vertex (rounded up)."""
        p: np.ndarray = self.positions.astype(np.float64)
        return int(np.ceil(np.sqrt((p * p).sum(axis=1).max()))) if len(p) else 0


# ---------------------------------------------------------------------------------------------
# Validation

def _where(name: str) -> str:
    return f"{name}: " if name else ""


def validate(mesh: Mesh, where: str = "") -> None:
    """Raise InputError for anything the renderer cannot take. `where` prefixes every message."""
    w = _where(where or mesh.label)
    p = np.asarray(mesh.positions)
    if p.ndim != 2 or p.shape[1] != 3:
        raise InputError(f"{w}positions must be N x 3, got shape {p.shape}")
    n = p.shape[0]
    if n == 0:
        raise InputError(f"{w}the mesh has no vertices (empty or unreadable file)")
    bad = ~np.isfinite(p).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise InputError(f"{w}vertex {i} has a non-finite coordinate {tuple(float(v) for v in p[i])}"
                         f" ({int(bad.sum())} such vertices)")
    t = np.asarray(mesh.indices)
    if t.ndim != 2 or t.shape[1] != 3:
        raise InputError(f"{w}indices must be M x 3 (triangles), got shape {t.shape}")
    if t.shape[0] == 0:
        raise InputError(f"{w}the mesh has no triangles")
    if not np.issubdtype(t.dtype, np.integer):
        if not np.all(np.isfinite(t)) or not np.all(np.equal(np.mod(t, 1), 0)):
            raise InputError(f"{w}indices must be integers")
    oob = (t < 0) | (t >= n)
    if oob.any():
        tri = int(np.argmax(oob.any(axis=1)))
        idx = int(t[tri][oob[tri]][0])
        raise InputError(f"{w}triangle {tri} refers to vertex {idx}, but there are only {n} vertices"
                         f" (valid indices 0..{n - 1})")
    for label, arr, width in (("normals", mesh.normals, 3), ("uvs", mesh.uvs, 2),
                              ("colours", mesh.colors, None)):
        if arr is None:
            continue
        a = np.asarray(arr)
        if a.ndim != 2 or a.shape[0] != n or (width is not None and a.shape[1] != width):
            raise InputError(f"{w}{label} must have one entry per vertex ({n}), got shape {a.shape}")
        if label != "colours" and not np.isfinite(a).all():
            i = int(np.argmax(~np.isfinite(a).all(axis=1)))
            raise InputError(f"{w}{label} of vertex {i} are not finite")


# ---------------------------------------------------------------------------------------------
# Normals, fitting, splitting, quantizing

def compute_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Area-weighted per-vertex normals (CCW front faces); unused or degenerate vertices get +z."""
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(indices, dtype=np.int64)
    fn = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    vn = np.zeros_like(p)
    for k in range(3):
        np.add.at(vn, t[:, k], fn)
    return _normalize(vn)


def given_normals(normals: np.ndarray, positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """A mesh's own normals, normalized; a zero-length one (0, 0, 0) says nothing about the
    surface, so that vertex gets the computed normal (area-weighted, as for a mesh without
    normals) rather than an arbitrary direction."""
    n = np.asarray(normals, dtype=np.float64)
    zero = ~(n != 0).any(axis=1)
    out = _normalize(n)
    if zero.any():
        out[zero] = compute_normals(positions, indices)[zero]
    return out


def _normalize(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    big = np.abs(v).max(axis=1, initial=0.0)
    v = v / np.where(big > 0, big, 1.0)[:, None]  # the norm of (1e200, 0, 0) is not inf
    ln = np.linalg.norm(v, axis=1)
    out = np.tile(np.array([0.0, 0.0, 1.0]), (len(v), 1))
    ok = ln > 1e-300
    out[ok] = v[ok] / ln[ok, None]
    return out


def auto_fit(mesh: Mesh, radius: float = 1.0) -> Fit:
    """Centre the bounding box on the origin and scale its largest half-extent to `radius`."""
    lo = mesh.positions.min(axis=0) / 2.0  # halved first: hi - lo overflows near 1e308
    hi = mesh.positions.max(axis=0) / 2.0
    centre = lo + hi
    half = float((hi - lo).max())
    s = radius / half if half > 0 else 1.0
    if not np.isfinite(s):
        raise InputError(f"{_where(mesh.label)}the mesh is too small to fit: it spans "
                         f"{2 * half:.3g} in file units")
    return Fit(tuple(float(c) for c in centre), float(s))


def split(mesh: Mesh, max_vertices: int = MAX_VERTICES,
          max_triangles: int = MAX_TRIANGLES) -> List[Mesh]:
    """Split into parts of at most max_vertices vertices and max_triangles triangles each,
    keeping triangles whole and in order."""
    if max_vertices < 3 or max_triangles < 1:
        raise ValueError("max_vertices must be at least 3 and max_triangles at least 1")
    if mesh.vertex_count <= max_vertices and mesh.triangle_count <= max_triangles:
        return [mesh]
    parts: List[Mesh] = []
    tris = np.asarray(mesh.indices, dtype=np.int64)
    start = 0
    while start < len(tris):
        # The longest run of triangles from `start` whose distinct vertices fit: the count of
        # distinct vertices only grows with the run, so a binary search finds it.
        lo, hi = start + 1, min(len(tris), start + max_triangles)
        if len(np.unique(tris[start:hi])) > max_vertices:
            while lo < hi:
                mid = (lo + hi + 1) // 2
                if len(np.unique(tris[start:mid])) <= max_vertices:
                    lo = mid
                else:
                    hi = mid - 1
        else:
            lo = hi
        end = lo
        used = np.unique(tris[start:end])
        lut: np.ndarray = np.full(mesh.vertex_count, -1, dtype=np.int64)
        lut[used] = np.arange(len(used))
        sub: Callable[[Optional[np.ndarray]], Optional[np.ndarray]] = (
            lambda a: None if a is None else np.asarray(a)[used])
        parts.append(Mesh(
            positions=mesh.positions[used], indices=lut[tris[start:end]],
            normals=sub(mesh.normals), colors=sub(mesh.colors), uvs=sub(mesh.uvs),
            name=f"{mesh.name}.{len(parts)}", normals_computed=mesh.normals_computed,
            source=mesh.source))
        start = end
    return parts


def quantize(mesh: Mesh, fit: Optional[Fit] = None) -> QuantizedMesh:
    """Validate and quantize one mesh. fit=None centres and scales it automatically (auto_fit)."""
    validate(mesh)
    w = _where(mesh.label)
    if mesh.vertex_count > MAX_VERTICES or mesh.triangle_count > MAX_TRIANGLES:
        raise InputError(
            f"{w}{mesh.vertex_count} vertices and {mesh.triangle_count} triangles, but a mesh holds "
            f"at most {MAX_VERTICES} of each (uint16); split it into parts (fixel: --split) or "
            f"simplify the mesh")
    f = auto_fit(mesh) if fit is None else fit
    p = f.apply(np.asarray(mesh.positions, dtype=np.float64))
    if np.abs(p).max() >= MAX_COORD:
        raise InputError(
            f"{w}coordinates reach {np.abs(p).max():.6g} after fitting, beyond the +-{MAX_COORD:g} "
            f"Q16.16 can hold with headroom; let the tool fit the mesh (drop --no-fit) or scale it")
    computed = mesh.normals is None
    # from the fitted positions: the file's own can overflow the cross product (beyond 1e154)
    normals = (compute_normals(p, mesh.indices) if mesh.normals is None
               else given_normals(mesh.normals, p, mesh.indices))
    colors = None
    if mesh.colors is not None:
        c = np.asarray(mesh.colors)
        if c.shape[1] == 3:
            c = np.concatenate([c, np.full((len(c), 1), 255)], axis=1)
        colors = np.clip(c, 0, 255).astype(np.uint8)
    try:
        uvs = None if mesh.uvs is None else q16_array(mesh.uvs)
    except ValueError as e:
        raise InputError(f"{w}texture coordinates: {e}") from None
    return QuantizedMesh(
        positions=q16_array(p), normals=q16_array(normals),
        indices=np.asarray(mesh.indices, dtype=np.int64).astype(np.uint16),
        colors=colors, uvs=uvs,
        fit=f, name=mesh.name, normals_computed=computed or mesh.normals_computed)


def prepare(mesh: Mesh, *, fit: Union[Fit, bool] = True, allow_split: bool = False,
            max_vertices: int = MAX_VERTICES) -> List[QuantizedMesh]:
    """Validate, fit, optionally split and quantize: everything, before any byte is sent.

    fit=True fits the whole mesh once (all parts share one Fit); fit=False keeps file units.
    """
    validate(mesh)
    f = auto_fit(mesh) if fit is True else (IDENTITY_FIT if fit is False else fit)
    too_many = mesh.vertex_count > max_vertices or mesh.triangle_count > MAX_TRIANGLES
    if too_many and not allow_split:
        raise InputError(
            f"{_where(mesh.label)}{mesh.vertex_count} vertices and {mesh.triangle_count} triangles: "
            f"a mesh holds at most {max_vertices} vertices and {MAX_TRIANGLES} triangles (uint16); "
            f"use --split to send it in parts, or simplify the mesh")
    return [quantize(part, f) for part in split(mesh, max_vertices)]


# ---------------------------------------------------------------------------------------------
# Loading

_OBJ_V = re.compile(rb"^[ \t]*v[ \t]", re.M)
_OBJ_F = re.compile(rb"^[ \t]*f[ \t]+([^\r\n#]*)", re.M)
_OBJ_REF = re.compile(rb"(?<![/\w-])(-?\d+)")
_OBJ_VT = re.compile(rb"^[ \t]*vt[ \t]", re.M)
_OBJ_VN = re.compile(rb"^[ \t]*vn[ \t]", re.M)
#: the texture coordinate and normal of a face entry v/vt/vn (either may be empty)
_OBJ_SLOTS = re.compile(rb"(?<![/\w-])-?\d+/(-?\d*)(?:/(-?\d*))?")
_OBJ_WHAT = ("texture coordinate", "vt"), ("normal", "vn")
#: a v or vn line with fewer than the 3 numbers x y z (after _obj_text)
_OBJ_SHORT_V = re.compile(rb"^vn?(?: +[^ \n]+){0,2} *$", re.M)
#: a vt line with fewer than the 2 numbers u v (after _obj_text)
_OBJ_SHORT_VT = re.compile(rb"^vt(?: +[^ \n]+)? *$", re.M)
#: a number of a v, vt or vn line as trimesh reads it (nan and inf are checked apart)
_OBJ_NUMBER = (rb"[-+]?(?:(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
               rb"|[nN][aA][nN]|[iI][nN][fF](?:[iI][nN][iI][tT][yY])?)")
#: a face entry: v, v/vt, v//vn or v/vt/vn (trimesh also reads an empty slot at the end)
_OBJ_ENTRY = rb"-?\d+(?:/(?:-?\d+)?(?:/(?:-?\d+)?)?)?"
#: a v, vt or vn line, or an f line, with an entry that is not one (after _obj_text)
_OBJ_BAD_NUMBERS = re.compile(rb"^(?:v|vt|vn) (?! *" + _OBJ_NUMBER + rb"(?: +" + _OBJ_NUMBER
                              + rb")* *$)", re.M)
_OBJ_BAD_ENTRIES = re.compile(rb"^f (?! *" + _OBJ_ENTRY + rb"(?: +" + _OBJ_ENTRY + rb")* *$)",
                              re.M)
#: a face index of 19 digits or more, which int64 may not hold
_OBJ_LONG_INDEX = re.compile(rb"\d{19}")
#: an f line with a negative (relative) index
_OBJ_F_RELATIVE = re.compile(rb"^f [^\n]*-", re.M)
_OBJ_NUMBER_RE = re.compile(_OBJ_NUMBER)
_OBJ_ENTRY_RE = re.compile(_OBJ_ENTRY)
#: what a face entry's slots refer to: (kind, plural, the lines that define them)
_OBJ_SLOT_NAMES = (("vertex", "vertices", ""), ("texture coordinate", "texture coordinates", " ('vt' lines)"),
                   ("normal", "normals", " ('vn' lines)"))

_OBJ_INDENT = re.compile(rb"^[ \t]+", re.M)
#: a comment after the data of a v, vt, vn, vp, f, l or p line
_OBJ_TRAILING = re.compile(rb"^((?:v|vt|vn|vp|f|l|p) [^#\n]*)#[^\n]*", re.M)


_UTF16_BOMS = ((codecs.BOM_UTF16_LE, "utf-16-le"), (codecs.BOM_UTF16_BE, "utf-16-be"))


def _utf16_text(data: bytes) -> Optional[bytes]:
    """Text after a UTF-16 byte order mark (as Windows editors save it) in UTF-8, without the
    mark; None if data does not start with one."""
    for bom, codec in _UTF16_BOMS:
        if data.startswith(bom):
            return data[len(bom):].decode(codec, errors="replace").encode("utf-8")
    return None


def _obj_text(data: bytes) -> bytes:
    """OBJ bytes as trimesh reads them right: UTF-8 without a byte order mark, lines ending in
    LF, no tabs, no indentation, no comment after a line's data. trimesh takes only lines that
    start exactly with "v " or "f ", so it skipped a vertex written after a BOM, with a tab or
    indented, and every face after it then named the wrong vertices; it refused CR-only line
    ends and a trailing "# comment"; and it needs an optional package to read text that is not
    UTF-8."""
    text = _utf16_text(data)
    if text is not None:
        data = text
    elif data.startswith(codecs.BOM_UTF8):
        data = data[len(codecs.BOM_UTF8):].decode("utf-8", errors="replace").encode("utf-8")
    else:
        try:
            data.decode("utf-8")
        except UnicodeDecodeError:  # names and comments in a legacy 8-bit encoding
            data = data.decode("latin-1").encode("utf-8")
    data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n").replace(b"\t", b" ")
    return _OBJ_TRAILING.sub(rb"\1", _OBJ_INDENT.sub(b"", _obj_joined(data)))


def _obj_joined(data: bytes) -> bytes:
    """OBJ bytes with each line that ends in a backslash joined to the next, as trimesh
    joins them (OBJ's line continuation), and an empty line after the joined one for each
    line joined, so that the lines after keep their numbers in messages. The checks read
    line by line, and refused the backslash of 'v 1 2 \\' and 'f 1 2 \\'."""
    if b"\\\n" not in data:
        return data
    out: List[bytes] = []
    joined = 0
    for line in data.split(b"\n"):
        if out and out[-1].endswith(b"\\"):
            out[-1] = out[-1][:-1] + line
            joined += 1
            continue
        out.extend([b""] * joined)
        joined = 0
        out.append(line)
    out.extend([b""] * joined)
    return b"\n".join(out)


def _stl_text(data: bytes) -> bytes:
    """An ASCII STL as trimesh reads it: without a UTF-8 byte order mark (it took the BOM for
    a binary header), with LF line ends (it refused CR-only ones) and in UTF-8 (a solid name
    in a legacy 8-bit encoding, as Windows exporters write it, failed as "cannot parse as STL:
    ModuleNotFoundError": trimesh needs an optional package to read such text), or in UTF-16
    after a byte order mark (taken for a binary STL of 7471205 triangles). A binary STL, whose
    80-byte header may hold anything, is left as it is."""
    if len(data) >= 84 and len(data) == 84 + 50 * struct.unpack_from("<I", data, 80)[0]:
        return data
    utf16 = _utf16_text(data)
    text = (utf16 if utf16 is not None else
            data[len(codecs.BOM_UTF8):] if data.startswith(codecs.BOM_UTF8) else data)
    if text.lstrip()[:5].lower() != b"solid":
        return data
    try:
        text.decode("utf-8")
    except UnicodeDecodeError:  # only names hold such bytes: the numbers are ASCII
        if b"\0" in text:  # a cut binary STL whose header starts with "solid": left as it is
            return data
        text = text.decode("latin-1").encode("utf-8")
    return text.replace(b"\r\n", b"\n").replace(b"\r", b"\n")


def _precheck_obj(data: bytes, name: str) -> None:
    """The v, vt, vn and f lines of an OBJ, checked here since trimesh reports a word among
    the numbers only as "cannot parse as OBJ: ValueError", a face index out of range as an
    IndexError or not at all, and drops a face of fewer than 3 vertices: each problem is named
    by its line and its entry. A fast pass finds whether there is one; _precheck_obj_lines
    then names it (and checks the negative, relative indices, which count back from the
    lines before them)."""
    shorts = [(m.start(), m.group(0), need) for m, need in
              ((_OBJ_SHORT_V.search(data), "3 numbers (x y z)"),
               (_OBJ_SHORT_VT.search(data), "2 numbers (u v)")) if m is not None]
    if shorts:  # trimesh read the numbers of all lines as one list, in threes (in twos for
        # vt; a vt of one number gave uvs of one column, refused as a bare shape)
        at, text, need = min(shorts)
        line = data.count(b"\n", 0, at) + 1
        raise InputError(f"{name}: line {line}: '{text.decode(errors='replace')}' has fewer "
                         f"than {need}")
    _precheck_obj_finite(data, name)
    if not _obj_lines_ok(data):
        _precheck_obj_lines(data, name)


def _obj_lines_ok(data: bytes) -> bool:
    """True if every v, vt and vn entry is a number and every face has 3 or more entries of
    positive indices within the counts of the file; False if _precheck_obj_lines must look."""
    if _OBJ_BAD_NUMBERS.search(data) or _OBJ_BAD_ENTRIES.search(data):
        return False
    bodies = _OBJ_F.findall(data)
    if any(len(b.split()) < 3 for b in bodies):
        return False
    faces = b"\n".join(bodies)
    if b"-" in faces or _OBJ_LONG_INDEX.search(faces):  # past int64: Python ints look there
        return False
    refs = np.array([int(r) for r in _OBJ_REF.findall(faces)], dtype=np.int64)
    if refs.size and (refs.min() < 1 or refs.max() > len(_OBJ_V.findall(data))):
        return False
    if b"/" not in faces:
        return True
    slots = _OBJ_SLOTS.findall(faces)
    for k, pattern in zip((0, 1), (_OBJ_VT, _OBJ_VN)):
        refs = np.array([int(t[k]) for t in slots if t[k]], dtype=np.int64)
        if refs.size and (refs.min() < 1 or refs.max() > len(pattern.findall(data))):
            return False
    return len(_obj_forms(faces, slots)) == 1


def _obj_forms(faces: bytes, slots: List[Tuple[bytes, bytes]]) -> Set[Tuple[bool, bool]]:
    """The forms of the face entries of the file's f line bodies (their _OBJ_SLOTS): whether
    each gives a texture coordinate and a normal."""
    forms = {(bool(vt), bool(vn)) for vt, vn in slots}
    if len(slots) < len(_OBJ_REF.findall(faces)):  # some entries are a vertex index alone
        forms.add((False, False))
    return forms


def _obj_form(tok: bytes) -> Tuple[bool, bool]:
    parts = tok.split(b"/") + [b"", b""]
    return bool(parts[1]), bool(parts[2])


def _precheck_obj_lines(data: bytes, name: str) -> None:
    """The first v, vt, vn or f line with a problem, named by its line and its entry. A
    positive index counts from the first line of its kind in the file (trimesh reads them
    all before the faces); a negative one back from the lines before the face."""
    totals = [len(p.findall(data)) for p in (_OBJ_V, _OBJ_VT, _OBJ_VN)]
    seen = [0, 0, 0]
    kinds = {b"v": 0, b"vt": 1, b"vn": 2}
    for n, line in enumerate(data.split(b"\n"), 1):
        head, _, rest = line.partition(b" ")
        text = line.decode(errors="replace")
        if head in kinds:
            seen[kinds[head]] += 1
            tok = next((t for t in rest.split() if not _OBJ_NUMBER_RE.fullmatch(t)), None)
            if tok is not None:
                raise InputError(f"{name}: line {n}: '{text}': {tok.decode(errors='replace')!r} "
                                 f"is not a number")
        elif head == b"f":
            entries = rest.split()
            if len(entries) < 3:  # trimesh drops such a face without a word
                raise InputError(f"{name}: line {n}: face '{text}' has fewer than 3 vertices")
            for tok in entries:
                _check_obj_entry(tok, totals, seen, f"{name}: line {n}: face entry")
            other = next((t for t in entries[1:] if _obj_form(t) != _obj_form(entries[0])), None)
            if other is not None:  # trimesh read the numbers in the first entry's form
                raise InputError(f"{name}: line {n}: face entries "
                                 f"{entries[0].decode(errors='replace')!r} and "
                                 f"{other.decode(errors='replace')!r} differ in form (v, v/vt, "
                                 f"v//vn or v/vt/vn); a face gives the same for each vertex")


def _obj_absolute(data: bytes) -> bytes:
    """OBJ bytes (checked by _precheck_obj) with each negative face index written as the
    positive one it means. A negative index counts back from the lines before its face, but
    trimesh counts it back from the end of the file: a face -3 -2 -1 followed by another v
    line was drawn with the wrong vertices (and so were vt and vn references)."""
    if not _OBJ_F_RELATIVE.search(data):
        return data
    kinds = {b"v": 0, b"vt": 1, b"vn": 2}
    seen = [0, 0, 0]
    lines = data.split(b"\n")
    for n, line in enumerate(lines):
        head, _, rest = line.partition(b" ")
        if head in kinds:
            seen[kinds[head]] += 1
        elif head == b"f" and b"-" in rest:
            lines[n] = b" ".join([b"f"] + [b"/".join(
                str(seen[k] + int(part) + 1).encode() if part.startswith(b"-") else part
                for k, part in enumerate(tok.split(b"/"))) for tok in rest.split()])
    return b"\n".join(lines)


def _obj_rows(data: bytes) -> bytes:
    """OBJ bytes (checked by _precheck_obj) whose v lines give one count of numbers, and so
    their vt and vn lines: a line is cut to the fewest numbers a line of its kind gives, as
    trimesh cuts them when it reads the lines one by one. But when the numbers of all the
    lines of a kind are a whole number of the first line's count, it reads them in rows of
    that count: v lines of 6, 5 and 7 numbers (x y z, then colours) made 3 vertices of 6, and
    the third vertex took the second's colour as its position."""
    for kind in (b"v", b"vt", b"vn"):
        pattern = re.compile(rb"^" + kind + rb" ([^\n]*)", re.M)
        counts = {len(body.split()) for body in pattern.findall(data)}
        if len(counts) > 1:
            keep = min(counts)
            data = pattern.sub(lambda m: kind + b" " + b" ".join(m.group(1).split()[:keep]), data)
    return data


def _obj_uniform(data: bytes) -> bytes:
    """OBJ bytes (checked by _precheck_obj) whose faces give their entries in one form: the
    texture coordinates or normals that only some faces give are left out of every face, as
    trimesh leaves them out of such a file when it reads faces one by one. But when the f lines
    have the same count of numbers it reads them all in the first one's form, so a hexagon
    f 1 2 3 4 5 6 followed by f 1/1 2/2 3/1 drew the triangle 1, 1, 2."""
    faces = b"\n".join(_OBJ_F.findall(data))
    if b"/" not in faces:
        return data
    forms = _obj_forms(faces, _OBJ_SLOTS.findall(faces))
    if len(forms) == 1:
        return data
    vt, vn = all(f[0] for f in forms), all(f[1] for f in forms)

    def entry(tok: bytes) -> bytes:
        parts = tok.split(b"/") + [b"", b""]
        return parts[0] + (b"/" + parts[1] if vt else b"") + (b"//" + parts[2] if vn else b"")

    lines = data.split(b"\n")
    for n, line in enumerate(lines):
        if line.startswith(b"f "):
            lines[n] = b" ".join([b"f"] + [entry(t) for t in line[2:].split()])
    return b"\n".join(lines)


#: an f line of more than 3 entries (after _obj_text)
_OBJ_POLYGON = re.compile(rb"^f(?: +[^ \n]+){4,} *$", re.M)
#: the numbers of a v line (after _obj_text)
_OBJ_V_BODY = re.compile(rb"^v ([^\n]*)", re.M)


def _obj_polygons(data: bytes, name: str) -> bytes:
    """OBJ bytes (checked, with positive indices) whose faces that are not convex are written as
    the triangles of an ear clipping, one f line each on the line of the face. trimesh splits
    a face of n vertices into the fan (1, 2, 3), (1, 3, 4)...: right for a convex face, but in
    a concave one the fan can leave the face, so a dart-shaped quad drew a triangle outside
    it and one turned away. A face is read in the plane of its mean (Newell) normal, so a
    face that is not quite planar is split as it looks along that normal; a face of no area
    (its vertices in a line) is left to the fan, as a triangle of no area is kept. A concave
    face that crosses itself cannot be split and is refused."""
    if not _OBJ_POLYGON.search(data):
        return data
    verts = np.array([b.split()[:3] for b in _OBJ_V_BODY.findall(data)]
                     ).astype(np.float64)
    lines = data.split(b"\n")
    by_size: Dict[int, List[Tuple[int, List[bytes]]]] = {}
    for n, line in enumerate(lines):
        if line.startswith(b"f "):
            entries = line.split()[1:]
            if len(entries) > 3:
                by_size.setdefault(len(entries), []).append((n, entries))
    for size, faces in by_size.items():
        refs = _OBJ_REF.findall(b" ".join(b" ".join(e) for _, e in faces))  # the v of each entry
        idx = np.array(refs).astype(np.int64).reshape(len(faces), size) - 1
        for j in np.flatnonzero(_concave(verts[idx])):
            n, entries = faces[int(j)]
            tris = _ear_clip(verts[idx[j]])
            if tris is None:
                raise InputError(f"{name}: line {n + 1}: face '{lines[n].decode(errors='replace')}'"
                                 f" crosses itself; it cannot be split into triangles")
            lines[n] = b"\n".join(b"f " + b" ".join(entries[k] for k in t) for t in tris)
    return b"\n".join(lines)


def _concave(p: np.ndarray) -> np.ndarray:
    """For polygons p (m x k x 3), whether each turns the other way at some vertex, seen along
    its Newell normal (twice its area vector); a polygon of no area is not."""
    nrm = np.cross(p, np.roll(p, -1, axis=1)).sum(axis=1)
    edge = np.roll(p, -1, axis=1) - p
    turn = np.einsum("mkc,mc->mk", np.cross(edge, np.roll(edge, -1, axis=1)), nrm)
    scale = (edge * edge).sum(axis=2).max(axis=1) * np.linalg.norm(nrm, axis=1)
    return np.asarray((turn < -1e-12 * scale[:, None]).any(axis=1))


def _ear_clip(p: np.ndarray) -> Optional[List[Tuple[int, int, int]]]:
    """The triangles of the polygon p (k x 3) in its own winding, by ear clipping in the plane
    of its Newell normal; None if there is no ear to cut (the polygon crosses itself)."""
    nrm = np.cross(p, np.roll(p, -1, axis=0)).sum(axis=0)
    nrm /= np.linalg.norm(nrm)
    u = np.cross(nrm, [1.0, 0.0, 0.0] if abs(nrm[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    q = np.stack([p @ u, p @ np.cross(nrm, u)], axis=1)  # counter-clockwise in (u, v)
    q = q - q.mean(axis=0)
    eps = 1e-12 * float((q * q).sum(axis=1).max())

    def turn(a: int, b: int, c: int) -> float:
        d, e = q[b] - q[a], q[c] - q[b]
        return float(d[0] * e[1] - d[1] * e[0])

    left = list(range(len(q)))
    out: List[Tuple[int, int, int]] = []
    while len(left) > 3:
        for j in range(len(left)):
            a, b, c = left[j - 1], left[j], left[(j + 1) % len(left)]
            if turn(a, b, c) > eps and not any(
                    _inside(q[m], q[a], q[b], q[c], eps) for m in left if m not in (a, b, c)):
                out.append((a, b, c))
                del left[j]
                break
        else:
            return None
    if turn(left[0], left[1], left[2]) <= eps:
        return None
    out.append((left[0], left[1], left[2]))
    return out


def _inside(m: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray, eps: float) -> bool:
    """Whether the point m is in the counter-clockwise triangle a, b, c or on its edges."""
    def side(s: np.ndarray, t: np.ndarray) -> float:
        return float((t[0] - s[0]) * (m[1] - s[1]) - (t[1] - s[1]) * (m[0] - s[0]))
    return side(a, b) >= -eps and side(b, c) >= -eps and side(c, a) >= -eps


def _check_obj_entry(tok: bytes, totals: List[int], seen: List[int], where: str) -> None:
    """One face entry: its form (v, v/vt, v//vn, v/vt/vn) and each index it gives."""
    entry = tok.decode(errors="replace")
    if not _OBJ_ENTRY_RE.fullmatch(tok):
        raise InputError(f"{where} {entry!r} is not a vertex index (v, v/vt, v//vn or v/vt/vn)")
    for k, part in enumerate(tok.split(b"/")):
        if not part:
            continue
        i = int(part)
        what, plural, lines = _OBJ_SLOT_NAMES[k]
        if i == 0:
            raise InputError(f"{where} {entry!r} refers to {what} 0, but OBJ indices start at 1 "
                             f"(or count back from -1, the last one before the face)")
        if i > totals[k]:
            raise InputError(f"{where} {entry!r} refers to {what} {i}, but only {totals[k]} "
                             f"{plural}{lines} are defined (OBJ indices start at 1)")
        if -i > seen[k]:
            raise InputError(f"{where} {entry!r} refers to {what} {i}, but only {seen[k]} "
                             f"{plural}{lines} are defined before it (OBJ indices start at 1)")


#: a v, vt or vn line (after _obj_text) that may hold a number without a finite double value:
#: nan, inf, an exponent of 3 digits or 300 digits in a row (1e400 and 1000...0 read as inf)
_OBJ_V_ODD = re.compile(rb"^(vt|vn|v) [^\n]*(?:[nN][aA][nN]|[iI][nN][fF]|[eE]\+?\d{3}|\d{300})[^\n]*",
                        re.M)
#: what a v, vt or vn line defines, its plural, and what its numbers are
_OBJ_FINITE_NAMES = {b"v": ("vertex", "vertices", "coordinate"),
                     b"vt": ("texture coordinate", "texture coordinates", "component"),
                     b"vn": ("normal", "normals", "component")}
_OBJ_KIND_LINE = {b"v": _OBJ_V, b"vt": _OBJ_VT, b"vn": _OBJ_VN}


def _precheck_obj_finite(data: bytes, name: str) -> None:
    """A vertex, normal or texture coordinate with a non-finite number, named by its line and
    its number in the file (from 1, as faces refer to it). Checked here since trimesh drops the
    vertices no face uses and numbers the rest anew: validate() named another vertex ("normals
    of vertex 0 are not finite" for a NaN on the file's second vn line), and a NaN vertex that
    no face used loaded without a word."""
    bad: Dict[bytes, List[Tuple[int, Tuple[float, ...]]]] = {}
    for m in _OBJ_V_ODD.finditer(data):
        try:
            xyz = tuple(float(t) for t in m.group(0).split()[1:4])
        except ValueError:  # not a number at all: _precheck_obj_lines says so
            continue
        if not all(map(math.isfinite, xyz)):
            bad.setdefault(m.group(1), []).append((m.start(), xyz))
    if bad:
        kind, found = min(bad.items(), key=lambda kv: kv[1][0][0])
        at, xyz = found[0]
        what, plural, numbers = _OBJ_FINITE_NAMES[kind]
        line = data.count(b"\n", 0, at) + 1
        number = len(_OBJ_KIND_LINE[kind].findall(data, 0, at)) + 1
        raise InputError(f"{name}: line {line}: {what} {number} has a non-finite {numbers} "
                         f"{xyz} ({len(found)} such {plural})")


#: an ASCII STL vertex or facet normal line without exactly 3 entries (after _stl_text). The
#: keywords of ASCII STL are matched in any case, as trimesh reads them (exporters write FACET)
_STL_BAD_VERTEX = re.compile(rb"^[ \t]*(?:vertex|facet[ \t]+normal)"
                             rb"(?![ \t]+[^\s]+[ \t]+[^\s]+[ \t]+[^\s]+[ \t]*$)[^\n]*", re.M | re.I)
#: such a line with a character no number has: a fast look for a word among the numbers
_STL_ODD = re.compile(rb"^[ \t]*(?:vertex|facet[ \t]+normal)[ \t][^\n]*[^-+.0-9eEnNaAiIfFtTyY \t\n]",
                      re.M | re.I)
#: such a line with an entry that is not a number
_STL_BAD_NUMBER = re.compile(rb"^[ \t]*(?:vertex|facet[ \t]+normal)(?![ \t]+" + _OBJ_NUMBER
                             + rb"[ \t]+" + _OBJ_NUMBER + rb"[ \t]+" + _OBJ_NUMBER
                             + rb"[ \t]*$)[^\n]*", re.M | re.I)
#: the first letter of each facet, vertex and endfacet line of an ASCII STL
_STL_KEYWORD = re.compile(rb"^[ \t]*(f|v|e)(?:acet|ertex|ndfacet)\b", re.M | re.I)
#: a facet line (a solid name may hold the word "facet")
_STL_FACET_LINE = re.compile(rb"^[ \t]*facet\b", re.M | re.I)
#: facets of 3 vertices each (endfacet optional: trimesh reads only the vertex lines)
_STL_FACETS = re.compile(rb"(?:fvvve*)*")


def _precheck_stl_ascii(data: bytes, name: str) -> None:
    """The vertex and facet normal lines of an ASCII STL, and its facets of 3 vertices each,
    named by line: trimesh reads the numbers of all vertex lines as one list cut in threes, so a
    word among them, or a facet of 2 or 4 vertices, failed as "cannot parse as STL: ValueError"
    with no line, or (a facet of 2 and one of 4) loaded with the triangles shifted."""
    bad = _STL_BAD_VERTEX.search(data)
    if bad is None and _STL_ODD.search(data):
        bad = _STL_BAD_NUMBER.search(data)
    if bad is not None:
        line = data.count(b"\n", 0, bad.start()) + 1
        text = bad.group(0).strip().decode(errors="replace")
        words = bad.group(0).split()[2 if text[:5].lower() == "facet" else 1:]
        word = next((t for t in words if not _OBJ_NUMBER_RE.fullmatch(t)), None)
        if len(words) == 3 and word is not None:
            raise InputError(f"{name}: line {line}: '{text}': "
                             f"{word.decode(errors='replace')!r} is not a number")
        raise InputError(f"{name}: line {line}: '{text}' does not have the 3 numbers x y z")
    shape = b"".join(_STL_KEYWORD.findall(data)).lower()
    pos = _STL_FACETS.match(shape).end()  # type: ignore[union-attr]  # (...)* always matches
    if pos == len(shape):
        return
    facet = shape.rfind(b"f", 0, pos + 1)  # the facet of the line at pos, if it is in one
    inside = facet >= 0 and b"e" not in shape[facet:pos]
    mark = facet if inside else pos
    at = [m.start() for m in _STL_KEYWORD.finditer(data)][mark]
    line = data.count(b"\n", 0, at) + 1
    if not inside:
        raise InputError(f"{name}: line {line}: a vertex line outside a facet")
    count = len(shape) - facet - 1 - len(shape[facet + 1:].lstrip(b"v"))
    raise InputError(f"{name}: line {line}: a facet of {count} vertices; an STL facet is a "
                     f"triangle of 3 vertex lines")


def _precheck_stl(data: bytes, name: str) -> None:
    if len(data) >= 84:
        n = struct.unpack_from("<I", data, 80)[0]
        if len(data) == 84 + 50 * n:
            return
    head = data[:512].lstrip()
    # text without a NUL byte is ASCII too, even with no facet: a binary STL always holds NULs
    if head[:5].lower() == b"solid" and (b"facet" in data[:4096].lower() or b"\0" not in data):
        if b"endsolid" not in data[-256:].lower():
            raise InputError(f"{name}: ASCII STL without 'endsolid': the file is truncated")
        if not _STL_FACET_LINE.search(data):  # once taken for a cut binary STL
            raise InputError(f"{name}: ASCII STL without facets: the file has no triangles")
        _precheck_stl_ascii(data, name)
        return
    if len(data) < 84:
        raise InputError(f"{name}: {len(data)} bytes is too short for an STL file (truncated?)")
    n = struct.unpack_from("<I", data, 80)[0]
    raise InputError(f"{name}: binary STL header says {n} triangles ({84 + 50 * n} bytes), "
                     f"but the file has {len(data)} bytes: truncated or corrupt")


def _ply_text(data: bytes, name: str) -> bytes:
    """A PLY as trimesh reads it: a header in UTF-8 (a comment or obj_info line in a legacy
    8-bit encoding made it refuse the file) and, for ASCII, LF line ends (with CR-only ones the
    file was taken for an empty, truncated one), without a UTF-8 byte order mark before "ply"
    (refused as "not a PLY file"); an ASCII PLY in UTF-16 after a byte order mark is read
    as UTF-8 (it was "not a PLY file" too). A binary body is never touched. A UTF-16 header
    without end_header is refused as cut short: its format was looked for in all but the last
    character of the text, and a header cut after "format ascii " was called binary."""
    utf16 = _utf16_text(data)
    if utf16 is not None and utf16.startswith(b"ply"):
        end = _ply_end(utf16)
        if end < 0:
            raise InputError(f"{name}: a PLY header in UTF-16 without end_header: the header "
                             f"is cut short")
        if b"format ascii " in utf16[:end]:
            data = utf16
    if data.startswith(codecs.BOM_UTF8 + b"ply"):
        data = data[len(codecs.BOM_UTF8):]
    end = _ply_end(data)
    if end > 0:
        try:
            data[:end].decode("utf-8")
        except UnicodeDecodeError:
            head = data[:end].decode("latin-1").encode("utf-8")
            data, end = head + data[end:], len(head)
    if end > 0 and b"\n" not in data[:end] and b"\rformat ascii " in data[:end]:
        data = data.replace(b"\r", b"\n")
        end = _ply_end(data)
    if end > 0 and _PLY_END_IN_COMMENT.search(data, 0, end):
        data = _PLY_END_IN_COMMENT.sub(b"", data[:end]) + data[end:]
    return _ply_without_blank_rows(data)


#: the end_header line of a PLY header (not a comment that names it, nor my_end_header)
_PLY_END = re.compile(rb"(?:^|(?<=\r))[ \t]*end_header(?!\S)", re.M)  # CR-only lines too
#: a comment or obj_info line with the word end_header, where trimesh ends the header
_PLY_END_IN_COMMENT = re.compile(rb"^[ \t]*(?:comment|obj_info)(?!\S)[^\n]*(?<!\S)end_header"
                                 rb"(?!\S)[^\n]*\n", re.M)


def _ply_end(data: bytes) -> int:
    """Where the end_header line of a PLY starts, or -1. The checks looked for the text
    anywhere, so a comment "made by my_end_header" ended the header for them."""
    m = _PLY_END.search(data)
    return m.start() if m else -1


def _ply_without_blank_rows(data: bytes) -> bytes:
    """An ASCII PLY without the blank lines of its body: trimesh took each for a row of no
    values, so one among the vertices failed as "cannot parse as PLY: ValueError: setting an
    array element with a sequence" and one before the faces as an UnboundLocalError. The
    checks already count rows without them."""
    end = _ply_end(data)
    nl = data.find(b"\n", end)
    if end < 0 or nl < 0 or b"format ascii " not in data[:end]:
        return data
    rows = data[nl + 1:].splitlines()
    if all(r.strip() for r in rows):
        return data
    return data[:nl + 1] + b"".join(r + b"\n" for r in rows if r.strip())


_PLY_TYPES = {"char": "b", "int8": "b", "uchar": "B", "uint8": "B", "short": "h", "int16": "h",
              "ushort": "H", "uint16": "H", "int": "i", "int32": "i", "uint": "I", "uint32": "I",
              "float": "f", "float32": "f", "double": "d", "float64": "d"}


#: types trimesh reads beyond those of the PLY format (and _PLY_TYPES); not checked here
_PLY_WIDE = ("int64", "uint64", "float16")

_PlyProp = Tuple[str, str, str, str]  # a PLY property: (kind, count_type, item_type, name)


_PlyElement = Tuple[str, int, List[_PlyProp]]  # (name, count, [property])


def _ply_header(data: bytes, name: str) -> Tuple[str, List[_PlyElement], bytes]:
    """The format, the elements and the body of a PLY that has an end_header line."""
    end = _ply_end(data)
    nl = data.find(b"\n", end)
    body = data[nl + 1:] if nl >= 0 else b""
    fmt = ""
    elements: List[_PlyElement] = []
    for raw in data[:end].decode("ascii", errors="replace").splitlines():
        t = raw.split()
        if not t:
            continue
        if t[0] == "format" and len(t) > 1:
            fmt = t[1]
        elif t[0] == "element":
            if len(t) != 3:  # skipped, its properties were taken for the element before
                raise InputError(f"{name}: bad PLY element line {raw!r}: expected 'element "
                                 f"<name> <count>'")
            try:
                count = int(t[2])
            except ValueError:
                count = -1
            if count < 0:  # a binary one reached np.frombuffer, which raised ValueError
                raise InputError(f"{name}: bad PLY element line {raw!r}: the count must be a "
                                 f"whole number >= 0")
            if any(e[0] == t[1] for e in elements):  # trimesh kept one, read as the first
                raise InputError(f"{name}: the PLY header declares element {t[1]!r} twice")
            elements.append((t[1], count, []))
        elif t[0] == "property" and elements:
            props = elements[-1][2]
            prop = (("list", t[2], t[3], t[4]) if len(t) >= 5 and t[1] == "list"
                    else ("scalar", t[1], t[1], t[2]) if len(t) >= 3 else None)
            if prop is None:
                continue
            typ = next((u for u in prop[1:3] if u not in _PLY_TYPES and u not in _PLY_WIDE), None)
            if typ is not None:  # trimesh raised a bare KeyError: 'half' on an ASCII one
                raise InputError(f"{name}: unknown PLY property type {typ!r} (element "
                                 f"{elements[-1][0]!r}, property {prop[3]!r})")
            if any(q[3] == prop[3] for q in props):  # numpy refused the row dtype: ValueError
                raise InputError(f"{name}: element {elements[-1][0]!r} declares property "
                                 f"{prop[3]!r} twice")
            props.append(prop)
    return fmt, elements, body


def _precheck_ply(data: bytes, name: str) -> None:
    """Check that a PLY body holds every element its header declares (trimesh reads short files
    without complaint and silently drops what is missing)."""
    end = _ply_end(data)
    if _utf16_text(data[:8]) == b"ply":  # a binary one: _ply_text took an ASCII one
        raise InputError(f"{name}: a PLY header in UTF-16: the header of a binary PLY must be "
                         f"ASCII text")
    if not data.startswith(b"ply") or end < 0:
        raise InputError(f"{name}: not a PLY file, or its header is cut short (no end_header)")
    fmt, elements, body = _ply_header(data, name)
    for ename, count, props in elements:  # without one, trimesh raised a bare KeyError: 'z'
        missing = [a for a in "xyz" if not any(q[0] == "scalar" and q[3] == a for q in props)]
        if ename == "vertex" and count and missing:
            raise InputError(f"{name}: element 'vertex' has no property {missing[0]!r}; a "
                             f"vertex needs the numbers x, y and z")
    if fmt == "ascii":
        rows = [ln for ln in body.splitlines() if ln.strip()]
        need = sum(e[1] for e in elements)
        if len(rows) < need:
            raise InputError(f"{name}: the header declares {need} rows of data but the file has "
                             f"{len(rows)}: truncated")
        pos = 0
        for ename, count, props in elements:
            _check_ply_ascii_rows(name, ename, props, rows[pos:pos + count])
            pos += count
        return
    order = "<" if fmt == "binary_little_endian" else ">" if fmt == "binary_big_endian" else None
    if order is None:
        raise InputError(f"{name}: unknown PLY format {fmt!r}")
    for ename, _, props in elements:  # trimesh wrote the count into a dtype: SyntaxError
        bad = next((p for p in props if p[0] == "list" and _PLY_TYPES.get(p[1]) in ("f", "d")),
                   None)
        if bad is not None:
            raise InputError(f"{name}: element {ename!r}: list {bad[3]!r} has a count of type "
                             f"{bad[1]}; a binary PLY list count must be of an integer type")
    off = 0
    for ename, count, props in elements:
        try:
            if all(p[0] == "scalar" for p in props):
                row: np.dtype[Any] = np.dtype([(p[3], order + _PLY_TYPES[p[1]]) for p in props])
                if off + count * row.itemsize <= len(body):
                    values = np.frombuffer(body, row, count, off)
                    _check_ply_colours(name, ename, props, lambda k: values[props[k][3]])
                off += count * row.itemsize
                continue
            last: Dict[str, int] = {}  # the count of each list in the row before
            for i in range(count):
                for prop in props:
                    kind, ctype, itype, _ = prop
                    if kind == "scalar":
                        off += struct.calcsize(_PLY_TYPES[ctype])
                    else:
                        c = struct.unpack_from(order + _PLY_TYPES[ctype], body, off)[0]
                        _check_ply_polygon(name, ename, i, prop, c)
                        off += struct.calcsize(_PLY_TYPES[ctype])
                        _check_ply_list_fits(name, f"{ename} {i}", prop, c, last.get(prop[3], 3),
                                             len(body) - off)
                        last[prop[3]] = c
                        if _PLY_TYPES[itype] in "fd":
                            items = struct.unpack_from(f"{order}{c}{_PLY_TYPES[itype]}", body, off)
                            _check_ply_integers(name, prop, np.array(items), lambda _: f"{ename} {i}")
                        off += c * struct.calcsize(_PLY_TYPES[itype])
        except KeyError as e:
            raise InputError(f"{name}: unknown PLY property type {e}") from None
        except struct.error:
            off = len(body) + 1
        if off > len(body):
            raise InputError(f"{name}: the data ends inside element {ename!r} "
                             f"({len(body)} bytes of data): truncated")
    if off < len(body):  # trimesh: "PLY is unexpected length!"
        raise InputError(f"{name}: {len(body) - off} bytes after the {off} bytes of data the "
                         f"header declares: an element count is wrong or the file is corrupt")


def _check_ply_list_fits(name: str, row: str, prop: _PlyProp, count: int, usual: int,
                         left: int) -> None:
    """A list count of a binary PLY row that cannot be one: negative, or needing more bytes
    than remain while a list of the row before's count (`usual`) would fit. That file is not
    short but corrupt, and was reported as truncated. A list that the end of the data cuts at
    its usual count is left for the caller's "truncated"."""
    size = struct.calcsize(_PLY_TYPES[prop[2]])
    if count < 0:
        raise InputError(f"{name}: {row}: {prop[3]} count {count} is negative (a corrupt count)")
    if count * size > left and usual * size <= left:
        raise InputError(f"{name}: {row}: {prop[3]} count {count} does not fit the data: it "
                         f"needs {count * size} bytes of {prop[2]}, {left} remain (a corrupt "
                         f"count, not a short file)")


def _check_ply_ascii_rows(name: str, element: str, props: List[_PlyProp], rows: List[bytes]) -> None:
    """The rows of one element of an ASCII PLY: a list has as many entries as its count says,
    a value of an integer type is an integer of that type (trimesh truncated 1.5 to 1 and
    wrapped 300 in a uchar to 44), and colours are in range. A row with lists is read in the
    header's order of properties, each list by its count, so a face's vertex list is checked
    with a colour after it or a texcoord list beside it (such rows were not checked at all)."""
    if any(p[0] == "list" for p in props):
        split = [r.split() for r in rows]
        spans = _ply_ascii_spans(name, element, props, rows, split)
        for j, prop in enumerate(props):
            ends = np.cumsum([s[j][1] - s[j][0] - (prop[0] == "list") for s in spans])
            values = np.array([x for t, s in zip(split, spans)
                               for x in t[s[j][0] + (prop[0] == "list"):s[j][1]]])
            if values.size:  # ends maps an entry to its row
                _check_ply_integers(name, prop, values, _ply_row_of(element, ends))
        return
    split = [r.split() for r in rows]
    # a row of 5 values and one of 7 among rows of 6: trimesh dropped the colours unsaid
    bad = next((k for k, t in enumerate(split) if len(t) != len(props)), None)
    if bad is not None:
        raise InputError(f"{name}: {element} {bad} has {len(split[bad])} values, the header "
                         f"declares {len(props)}: {rows[bad].decode(errors='replace')!r}")
    table = np.array(split).reshape(len(rows), len(props))
    for k, prop in enumerate(props):
        _check_ply_integers(name, prop, table[:, k], lambda r: f"{element} {r}")
    _check_ply_colours(name, element, props, lambda k: _ply_numbers(table[:, k]))


def _ply_ascii_spans(name: str, element: str, props: List[_PlyProp], rows: List[bytes],
                     split: List[List[bytes]]) -> List[List[Tuple[int, int]]]:
    """Where each property of each ASCII row lies among its tokens, (start, end): a scalar is
    one token, a list its count and the entries the count gives. A row that ends inside its
    properties or goes on past them is refused, named by its row, and so is a count that is
    not a whole number of its type, or a face of fewer than 3 vertices."""
    out: List[List[Tuple[int, int]]] = []
    for k, tok in enumerate(split):
        spans: List[Tuple[int, int]] = []
        pos = 0
        for prop in props:
            if pos >= len(tok):
                break
            if prop[0] == "scalar":
                spans.append((pos, pos + 1))
                pos += 1
                continue
            c = _ply_ascii_count(name, f"{element} {k}", prop, tok[pos])
            _check_ply_polygon(name, element, k, prop, c)
            spans.append((pos, pos + 1 + c))
            pos += 1 + c
        if len(spans) < len(props) or pos != len(tok):  # named as "edge 3", not "a edge row"
            raise InputError(f"{name}: {element} {k} has the wrong number of entries: "
                             f"{rows[k].decode(errors='replace')!r} (truncated?)")
        out.append(spans)
    return out


def _ply_row_of(element: str, ends: np.ndarray) -> Callable[[int], str]:
    """Names the row of entry k of a column whose rows end (cumulatively) at `ends`."""
    return lambda k: f"{element} {int(np.searchsorted(ends, k, side='right'))}"


#: the largest value of each integer type of a list count
_PLY_COUNT_MAX = {t: int(np.iinfo(c).max) for t, c in _PLY_TYPES.items() if c not in "fd"}


def _ply_ascii_count(name: str, row: str, prop: _PlyProp, tok: bytes) -> int:
    """The count of an ASCII list: a whole number >= 0 in the range of its type."""
    try:
        c = int(tok)
    except ValueError:
        c = -1
    if 0 <= c <= _PLY_COUNT_MAX.get(prop[1], c):
        return c
    _check_ply_integers(name, ("scalar", prop[1], prop[1], "count"), np.array([tok]),
                        lambda _: row)
    v = float(_ply_numbers(np.array([tok]))[0])
    if not (v >= 0 and v == math.floor(v)):  # a float count ("3.0"): no type range said so
        raise InputError(f"{name}: {row}: {prop[3]} count {tok.decode(errors='replace')!r} is "
                         f"not a whole number >= 0 ({prop[1]})")
    return int(v)


def _check_ply_integers(name: str, prop: _PlyProp, values: np.ndarray,
                        where: Callable[[int], str]) -> None:
    """Values of a property of an integer type must be integers in the type's range, and
    vertex indices whole numbers whatever their type; ASCII values of a float type must be
    numbers. where(i) names the row of values[i]."""
    code = _PLY_TYPES.get(prop[2])
    index_list = prop[0] == "list" and prop[3] in ("vertex_indices", "vertex_index")
    if code is not None and code in "fd" and not index_list and values.dtype.kind == "S":
        _check_ply_ascii_floats(name, prop, values, where)
    if code is None or (code in "fd" and not index_list):
        return
    v = _ply_numbers(values)
    lo, hi = (-np.inf, np.inf) if code in "fd" else (np.iinfo(code).min, np.iinfo(code).max)
    bad = ~((v == np.floor(v)) & (v >= lo) & (v <= hi))
    if bad.any():
        i = int(np.argmax(bad))
        t = values[i]
        text = t.decode(errors="replace") if isinstance(t, bytes) else f"{float(t):g}"
        want = "a whole number" if code in "fd" else f"an integer {lo}..{hi}"
        raise InputError(f"{name}: {where(i)}: {prop[3]} {text!r} is not {want} ({prop[2]})")


def _check_ply_ascii_floats(name: str, prop: _PlyProp, values: np.ndarray,
                            where: Callable[[int], str]) -> None:
    """ASCII tokens of a float property must be numbers (nan and inf are, validate() refuses
    them where they matter): trimesh failed on a word as "cannot parse as PLY: ValueError:
    string or file could not be read to its end due to unmatched data"."""
    for i in np.flatnonzero(np.isnan(_ply_numbers(values))):
        t = values[i]
        if not _OBJ_NUMBER_RE.fullmatch(t):
            raise InputError(f"{name}: {where(int(i))}: {prop[3]} {t.decode(errors='replace')!r} "
                             f"is not a number")


def _ply_numbers(values: np.ndarray) -> np.ndarray:
    """ASCII tokens (or numbers) as float64; a token that is not a number becomes nan."""
    try:
        return values.astype(np.float64)
    except ValueError:
        out = []
        for t in values.tolist():
            try:
                out.append(float(t))
            except ValueError:
                out.append(float("nan"))
        return np.array(out)


_PLY_COLOURS = ("red", "green", "blue", "alpha")


def _check_ply_colours(name: str, element: str, props: List[_PlyProp],
                       column: Callable[[int], np.ndarray]) -> None:
    """Vertex colours as trimesh would take them: an integer that is signed is used as it is,
    so it must be 0..255 (300 wrapped to 44); a float is 0..1 (it was clipped). Unsigned
    types are scaled from their own range (ushort 65535 is 255)."""
    if element != "vertex":
        return
    for k, prop in enumerate(props):
        code = _PLY_TYPES.get(prop[1])
        if prop[3] not in _PLY_COLOURS or code is None or code in "BHI":
            continue
        v = np.asarray(column(k), dtype=np.float64)
        top, kind = ((1.0, "float colours are 0..1") if code in "fd"
                     else (255.0, "integer colours are 0..255"))
        bad = ~((v >= 0) & (v <= top))
        if bad.any():
            i = int(np.argmax(bad))
            raise InputError(f"{name}: vertex {i} has {prop[3]} {v[i]:g} ({prop[1]}): {kind}")


def _check_ply_polygon(name: str, element: str, row: int, prop: _PlyProp, count: int) -> None:
    """A face with fewer than 3 vertices, which trimesh drops without a word; named by its
    row in the element, from 0, as the other PLY messages name it."""
    if element == "face" and prop[3] in ("vertex_indices", "vertex_index") and count < 3:
        raise InputError(f"{name}: face {row} has {count} vertices; a face needs at least 3")


#: the names trimesh takes for the vertex list of a face, in the order it looks for them
_PLY_INDEX_NAMES = ("vertex_index", "vertex_indices")
#: a face corner list: (row of the face element, its 3 corners in the face's vertex list)
_PlyCorners = List[Tuple[int, Tuple[int, int, int]]]


#: an element line of a PLY header declaring edges
_PLY_EDGE = re.compile(rb"^([ \t]*element[ \t]+)edge(?=[ \t])", re.M)


def _ply_without_edges(data: bytes) -> bytes:
    """PLY bytes (checked) whose edge element trimesh does not read: it turned vertex1 and
    vertex2 into a path, which needs scipy, so a file with such an element failed as "cannot
    parse as PLY: ModuleNotFoundError: No module named 'scipy'". The renderer draws faces
    only; the element is renamed, and its rows are skipped as any other element's."""
    end = _ply_end(data)
    if not _PLY_EDGE.search(data, 0, end):
        return data
    return _PLY_EDGE.sub(rb"\1fixel_unread_edge", data[:end]) + data[end:]


def _ply_polygons(data: bytes, name: str) -> bytes:
    """PLY bytes (checked by _precheck_ply) whose faces that are not convex are written as
    the triangles of an ear clipping, as _obj_polygons does for OBJ: trimesh split a face of 4
    or more vertices as a fan, which in a concave face leaves it. The face element is then
    written as triangles in the order trimesh gives them (triangles, the first and then the
    second half of each quad, the fans of larger faces), the triangles of a clipped face
    where a triangle of its row would be; each triangle row keeps its face's other
    properties, and a list of k entries per vertex (texcoord) gives its corners' entries. A
    concave face that crosses itself is refused, named by its row. The faces of a binary PLY
    of faces of different sizes (triangles and quads) are written as triangles too: trimesh
    refused such a file as "PLY is unexpected length", and so are those of an ASCII one with
    a texcoord list, which failed as "setting an array element with a sequence". A binary
    vertex element that holds a list is read for its positions as an ASCII one is (its
    faces were left to trimesh's fan)."""
    fmt, elements, body = _ply_header(data, name)
    names = [e[0] for e in elements]
    if "face" not in names or "vertex" not in names or len(set(names)) < len(names):
        return data
    fprops = elements[names.index("face")][2]
    j = next((k for k, p in enumerate(fprops) if p[0] == "list" and p[3] in _PLY_INDEX_NAMES),
             None)
    if j is None:
        return data
    read = _ply_ascii_faces if fmt == "ascii" else _ply_binary_faces
    got = read(name, fmt, elements, body, j)
    if got is None:
        return data
    verts, idx, rewrite = got
    polys = [k for k, ix in enumerate(idx) if len(ix) > 3]
    if not polys or any(min(idx[k]) < 0 or max(idx[k]) >= len(verts) for k in polys):
        return data  # validate() names an index out of range
    clipped = _ply_clip(name, verts, idx, polys)
    # trimesh reads every row of a binary element with the first row's list counts, and
    # could not place texcoord lists of different lengths
    other = any(p[0] == "list" for k, p in enumerate(fprops) if k != j)
    mixed = len({len(ix) for ix in idx}) > 1 and (fmt != "ascii" or other)
    if not clipped and not mixed:
        return data
    tri: _PlyCorners = []
    halves: Tuple[_PlyCorners, _PlyCorners] = ([], [])
    fans: _PlyCorners = []
    for k, ix in enumerate(idx):
        if len(ix) == 3:
            tri.append((k, (0, 1, 2)))
        elif k in clipped:
            tri.extend((k, t) for t in clipped[k])
        elif len(ix) == 4:
            halves[0].append((k, (0, 1, 2)))
            halves[1].append((k, (2, 3, 0)))
        else:
            fans.extend((k, (0, m, m + 1)) for m in range(1, len(ix) - 1))
    out = tri + halves[0] + halves[1] + fans
    head = data[:len(data) - len(body)]
    head = re.sub(rb"^([ \t]*element[ \t]+face[ \t]+)\d+",
                  lambda m: m.group(1) + str(len(out)).encode(), head, count=1, flags=re.M)
    return head + rewrite(out)


def _ply_clip(name: str, verts: np.ndarray, idx: List[List[int]],
              polys: List[int]) -> Dict[int, List[Tuple[int, int, int]]]:
    """The ear clipping of each concave face among the rows `polys`, by row; the first face
    that crosses itself is refused."""
    by_size: Dict[int, List[int]] = {}
    for k in polys:
        by_size.setdefault(len(idx[k]), []).append(k)
    concave: List[int] = []
    for rows in by_size.values():
        ix = np.array([idx[k] for k in rows], dtype=np.int64)
        concave.extend(rows[int(r)] for r in np.flatnonzero(_concave(verts[ix])))
    clipped: Dict[int, List[Tuple[int, int, int]]] = {}
    for k in sorted(concave):
        tris = _ear_clip(verts[np.array(idx[k], dtype=np.int64)])
        if tris is None:
            raise InputError(f"{name}: face {k} (vertices {' '.join(map(str, idx[k]))}) "
                             f"crosses itself; it cannot be split into triangles")
        clipped[k] = tris
    return clipped


def _ply_corner_items(count: int, n: int, corners: Tuple[int, int, int]) -> Optional[List[int]]:
    """The entries of a list of `count` entries that the 3 corners of a face of n vertices
    take: k entries each when count is k per vertex; None for a list of some other count."""
    if count == 0 or count % n:
        return None
    k = count // n
    return [c * k + i for c in corners for i in range(k)]


_PlyFaces = Tuple[np.ndarray, List[List[int]], Callable[[_PlyCorners], bytes]]
_PlyRewrite = Tuple[List[List[int]], Callable[[_PlyCorners], bytes]]


def _ply_ascii_faces(name: str, fmt: str, elements: List[_PlyElement], body: bytes,
                     j: int) -> Optional[_PlyFaces]:
    """The positions, the vertex lists of the faces, and a writer of the body with the face
    element as the given triangles, of an ASCII PLY."""
    rows = [ln for ln in body.splitlines() if ln.strip()]
    first = {}
    pos = 0
    for ename, count, props in elements:
        first[ename] = (pos, count, props)
        pos += count
    fs, fcount, fprops = first["face"]
    frows = rows[fs:fs + fcount]
    split = [r.split() for r in frows]
    spans = _ply_ascii_spans(name, "face", fprops, frows, split)
    idx = [[int(float(x)) for x in t[s[j][0] + 1:s[j][1]]] for t, s in zip(split, spans)]
    if all(len(ix) == 3 for ix in idx):
        return None
    vs, vcount, vprops = first["vertex"]
    vsplit = [r.split() for r in rows[vs:vs + vcount]]
    cols = [next(k for k, p in enumerate(vprops) if p[0] == "scalar" and p[3] == a) for a in "xyz"]
    if any(p[0] == "list" for p in vprops):
        vspans = _ply_ascii_spans(name, "vertex", vprops, rows[vs:vs + vcount], vsplit)
        verts = np.array([[t[s[c][0]] for c in cols] for t, s in zip(vsplit, vspans)])
    else:
        verts = np.array(vsplit)[:, cols] if vsplit else np.zeros((0, 3))
    verts = _ply_numbers(verts.reshape(-1)).reshape(-1, 3)  # a word is nan: not concave

    def row(k: int, corners: Tuple[int, int, int]) -> bytes:
        t, out = split[k], []
        for m, (a, b) in enumerate(spans[k]):
            pick = (list(corners) if m == j else None if fprops[m][0] == "scalar"
                    else _ply_corner_items(b - a - 1, len(idx[k]), corners))
            out.extend(t[a:b] if pick is None else [str(len(pick)).encode()]
                       + [t[a + 1 + i] for i in pick])
        return b" ".join(out)

    def rewrite(tris: _PlyCorners) -> bytes:
        return b"\n".join(rows[:fs] + [row(k, c) for k, c in tris] + rows[fs + fcount:]) + b"\n"

    return verts, idx, rewrite


def _ply_binary_faces(name: str, fmt: str, elements: List[_PlyElement], body: bytes,
                      j: int) -> Optional[_PlyFaces]:
    """As _ply_ascii_faces, for a binary PLY."""
    order = "<" if fmt == "binary_little_endian" else ">"
    starts: Dict[str, int] = {}
    spans: Dict[str, List[List[Tuple[int, int]]]] = {}  # an element's rows one by one
    fast: Dict[str, np.ndarray] = {}  # an element with lists whose rows have one layout
    off = 0
    for ename, count, props in elements:
        starts[ename] = off
        if all(p[0] == "scalar" for p in props):
            off += count * struct.calcsize(order + "".join(_PLY_TYPES[p[1]] for p in props))
            continue
        same = _ply_binary_uniform(body, order, props, count, off)
        if same is not None:
            fast[ename] = same
            off += same.nbytes
        else:
            spans[ename], off = _ply_binary_rows(body, order, props, count, off)
    fcount, fprops = next((c, p) for e, c, p in elements if e == "face")
    verts = _ply_binary_positions(body, order, elements, starts["vertex"],
                                  fast.get("vertex"), spans.get("vertex", []))
    fspans = spans.get("face", [])
    ffast = fast.get("face")
    if ffast is not None:  # no mixed sizes: only a concave face needs the rows one by one
        ix = np.asarray(ffast[fprops[j][3]], dtype=np.int64)
        if (ix.shape[1] == 3 or ix.min() < 0 or ix.max() >= len(verts)
                or not _concave(verts[ix]).any()):
            return None
        fspans = _ply_binary_rows(body, order, fprops, fcount, starts["face"])[0]
    got = _ply_binary_rewrite(body, order, fprops, j, starts["face"], fspans)
    return None if got is None else (verts, got[0], got[1])


def _ply_binary_positions(body: bytes, order: str, elements: List[_PlyElement], off: int,
                          fast: Optional[np.ndarray], rows: List[List[Tuple[int, int]]]) -> np.ndarray:
    """x, y, z of each vertex of a binary PLY whose vertex element starts at `off`: read as
    one array, or row by row from their spans (`rows`) when a list in it varies in length."""
    vcount, vprops = next((c, p) for e, c, p in elements if e == "vertex")
    if all(p[0] == "scalar" for p in vprops):
        vrow: np.dtype[Any] = np.dtype([(p[3], order + _PLY_TYPES[p[1]]) for p in vprops])
        fast = np.frombuffer(body, vrow, vcount, off)
    if fast is not None:
        return np.stack([fast[a].astype(np.float64) for a in "xyz"], axis=1)
    cols = [next(k for k, p in enumerate(vprops) if p[0] == "scalar" and p[3] == a) for a in "xyz"]
    return np.array([[struct.unpack_from(order + _PLY_TYPES[vprops[c][1]], body, r[c][0])[0]
                      for c in cols] for r in rows], dtype=np.float64).reshape(-1, 3)


def _ply_binary_rewrite(body: bytes, order: str, fprops: List[_PlyProp], j: int, fs: int,
                        spans: List[List[Tuple[int, int]]]) -> Optional[_PlyRewrite]:
    """The vertex lists of a binary PLY's faces (the rows `spans` from `fs`) and a writer of
    the body with the face element as the given triangles; None if all are triangles."""
    csize, isize = (struct.calcsize(order + _PLY_TYPES[t]) for t in fprops[j][1:3])
    counts = [(b - a - csize) // isize for a, b in (s[j] for s in spans)]
    if all(c == 3 for c in counts):
        return None
    idx = [[int(v) for v in struct.unpack_from(f"{order}{c}{_PLY_TYPES[fprops[j][2]]}", body,
                                               s[j][0] + csize)] for c, s in zip(counts, spans)]

    def row(k: int, corners: Tuple[int, int, int]) -> bytes:
        out = []
        for m, (a, b) in enumerate(spans[k]):
            prop = fprops[m]
            if prop[0] == "scalar":
                out.append(body[a:b])
                continue
            cs, its = (struct.calcsize(order + _PLY_TYPES[t]) for t in prop[1:3])
            pick = list(corners) if m == j else _ply_corner_items((b - a - cs) // its,
                                                                  len(idx[k]), corners)
            if pick is None:
                out.append(body[a:b])
                continue
            out.append(struct.pack(order + _PLY_TYPES[prop[1]], len(pick)))
            out.extend(body[a + cs + i * its:a + cs + (i + 1) * its] for i in pick)
        return b"".join(out)

    def rewrite(tris: _PlyCorners) -> bytes:
        end = spans[-1][-1][1] if spans else fs
        return body[:fs] + b"".join(row(k, c) for k, c in tris) + body[end:]

    return idx, rewrite


def _ply_binary_uniform(body: bytes, order: str, props: List[_PlyProp], count: int,
                        off: int) -> Optional[np.ndarray]:
    """The rows of a binary element with lists from `off` as one numpy array, when every row
    has the list counts of the first (a list's count is the field "<name> count"); None if
    they differ, or there are no rows."""
    if count == 0:
        return None
    first = _ply_binary_rows(body, order, props, 1, off)[0][0]
    fields: List[Any] = []
    lists: List[Tuple[str, int]] = []
    for (kind, ctype, itype, pname), (a, b) in zip(props, first):
        if kind == "scalar":
            fields.append((pname, order + _PLY_TYPES[ctype]))
            continue
        n = (b - a - struct.calcsize(_PLY_TYPES[ctype])) // struct.calcsize(_PLY_TYPES[itype])
        fields += [(f"{pname} count", order + _PLY_TYPES[ctype]),
                   (pname, order + _PLY_TYPES[itype], (n,))]
        lists.append((pname, n))
    row: np.dtype[Any] = np.dtype(fields)
    if off + count * row.itemsize > len(body):
        return None
    rows = np.frombuffer(body, row, count, off)
    return rows if all((rows[f"{p} count"] == n).all() for p, n in lists) else None


def _ply_binary_rows(body: bytes, order: str, props: List[_PlyProp], count: int,
                     off: int) -> Tuple[List[List[Tuple[int, int]]], int]:
    """The byte span of each property of each row of a binary element from `off` (checked by
    _precheck_ply to fit the body), and where the element ends."""
    rows: List[List[Tuple[int, int]]] = []
    for _ in range(count):
        spans = []
        for kind, ctype, itype, _name in props:
            size = struct.calcsize(order + _PLY_TYPES[ctype])
            n = 0
            if kind == "list":
                n = int(struct.unpack_from(order + _PLY_TYPES[ctype], body, off)[0])
            end = off + size + n * struct.calcsize(order + _PLY_TYPES[itype])
            spans.append((off, end))
            off = end
        rows.append(spans)
    return rows, off


def _detect_format(path: Path, fmt: Optional[str]) -> str:
    f = (fmt or path.suffix.lstrip(".")).lower()
    if f not in FORMATS:
        raise InputError(f"{path}: unknown mesh format {f!r}; use one of {', '.join(FORMATS)}")
    return f


def load(path: Union[str, os.PathLike[str]], fmt: Optional[str] = None) -> Mesh:
    """Read a mesh file into a validated Mesh. Raises InputError naming the file."""
    p = Path(path)
    name = str(p)
    kind = _detect_format(p, fmt)
    try:
        data = p.read_bytes()
    except OSError as e:
        raise InputError(f"{name}: cannot read: {e.strerror or e}") from None
    return load_bytes(data, kind, name=name, label=p.stem)


def load_bytes(data: bytes, kind: str, name: str = "mesh", label: Optional[str] = None) -> Mesh:
    import trimesh  # heavy: imported only when a mesh is read

    if not data.strip():
        raise InputError(f"{name}: the file is empty")
    if kind == "obj":
        data = _obj_text(data)
        _precheck_obj(data, name)
        data = _obj_polygons(_obj_rows(_obj_uniform(_obj_absolute(data))), name)
    elif kind == "stl":
        data = _stl_text(data)
        _precheck_stl(data, name)
    elif kind == "ply":
        data = _ply_text(data, name)
        _precheck_ply(data, name)
        data = _ply_polygons(_ply_without_edges(data), name)
    try:
        loaded = trimesh.load(io.BytesIO(data), file_type=kind, process=False)
        # A file with several objects loads as a Scene: take its meshes with their transforms.
        found = list(loaded.dump()) if isinstance(loaded, trimesh.Scene) else [loaded]
        geoms = [g for g in found if isinstance(g, trimesh.Trimesh)]
    except InputError:
        raise
    except IndexError as e:
        raise InputError(f"{name}: a face refers to a vertex that does not exist ({e})") from None
    except Exception as e:  # trimesh raises many types on malformed input
        raise InputError(f"{name}: cannot parse as {kind.upper()}: {type(e).__name__}: {e}"
                         f" (truncated or corrupt?)") from None
    loose = len(getattr(loaded, "vertices", ()))  # a point cloud: vertices, no faces
    if not geoms and loose > 0:
        raise InputError(f"{name}: {loose} vertices but no triangles")
    if not geoms or sum(len(g.vertices) for g in geoms) == 0:
        article = "a" if kind == "ply" else "an"  # an OBJ, an STL (said "ess")
        raise InputError(f"{name}: no vertices found (empty, truncated or not {article} "
                         f"{kind.upper()} file)")
    pos_l, face_l, nrm_l, col_l, uv_l = [], [], [], [], []
    base = 0
    for g in geoms:
        v = np.asarray(g.vertices, dtype=np.float64)
        pos_l.append(v)
        face_l.append(np.asarray(g.faces, dtype=np.int64).reshape(-1, 3) + base)
        base += len(v)
        cache = getattr(getattr(g, "_cache", None), "cache", {})
        nrm_l.append(np.asarray(g.vertex_normals, dtype=np.float64) if "vertex_normals" in cache
                     else None)
        visual = getattr(g, "visual", None)
        vkind = getattr(visual, "kind", None)
        col_l.append(np.asarray(getattr(visual, "vertex_colors"), dtype=np.uint8)
                     if vkind == "vertex" else None)
        uv = getattr(visual, "uv", None) if vkind == "texture" else None
        uv_l.append(np.asarray(uv, dtype=np.float64) if uv is not None and len(uv) == len(v)
                    else None)
    positions = np.concatenate(pos_l)
    faces = np.concatenate(face_l)
    if faces.size == 0:
        raise InputError(f"{name}: {len(positions)} vertices but no triangles")
    both: Callable[[List[Optional[np.ndarray]]], Optional[np.ndarray]] = (
        lambda items: np.concatenate(items) if all(i is not None for i in items) else None)
    normals, colors, uvs = both(nrm_l), both(col_l), both(uv_l)
    mesh = Mesh(positions=positions, indices=faces, normals=normals, colors=colors, uvs=uvs,
                name=label or name, source=name)
    validate(mesh, where=name)
    return mesh


def from_arrays(positions: npt.ArrayLike, indices: npt.ArrayLike, *,
                normals: Optional[npt.ArrayLike] = None, colors: Optional[npt.ArrayLike] = None,
                uvs: Optional[npt.ArrayLike] = None,
                name: str = "mesh") -> Mesh:
    """A Mesh from plain lists or numpy arrays (scene files, scripts): one row per vertex or
    triangle, or a flat list grouped by the row width. Every entry must be a number (an
    integer for indices and colours): numpy alone took true as 1 and the string "2" as 2, so
    a boolean, a string, null or a row of the wrong length is an InputError naming the field
    and the entry."""
    p = _table(positions, name, "positions", (3,), "[x, y, z]", "vertices")
    t = _table(indices, name, "indices", (3,), "[a, b, c]", "triangles", integer=True)
    n = None if normals is None else _table(normals, name, "normals", (3,), "[x, y, z]", "vertices")
    c = None if colors is None else _colors(colors, name)
    u = None if uvs is None else _table(uvs, name, "uvs", (2,), "[u, v]", "vertices")
    huge = np.abs(t) >= 2.0 ** 62  # beyond int64: the cast would wrap it into the vertex range
    if huge.any():
        tri = int(np.argmax(huge.any(axis=1)))
        raise InputError(f"{_where(name)}triangle {tri} refers to vertex {float(t[huge][0]):g}, but "
                         f"there are only {len(p)} vertices")
    m = Mesh(positions=p, indices=t.astype(np.int64), normals=n, colors=c, uvs=u, name=name)
    validate(m)
    return m


def _scalar_problem(x: Any) -> Optional[str]:
    """None for a number (a Python or numpy int or float); else what x is, for a message."""
    if type(x) in (int, float):
        return None
    if isinstance(x, (bool, np.bool_)):
        return f"a boolean ({str(bool(x)).lower()})"
    if isinstance(x, (int, float, np.integer, np.floating)):
        return None
    if x is None:
        return "null"
    if isinstance(x, (str, bytes)):
        return f"a string ({x!r})"
    if isinstance(x, (list, tuple, np.ndarray)):
        return "a list"
    return type(x).__name__


def _row_items(row: Any) -> Optional[List[Any]]:
    """A row's entries as a list, or None if the row is not a list (a number, a string...)."""
    if isinstance(row, np.ndarray):
        return row.tolist() if row.ndim == 1 else None
    if isinstance(row, (list, tuple)):
        return list(row)
    return None


def _table(v: Any, name: str, what: str, widths: Sequence[int], shape: str, rows_of: str,
           integer: bool = False) -> np.ndarray:
    """Rows of numbers as float64 (rows, width): a list of rows of one of `widths`, or a flat
    list of numbers grouped by widths[0]. Anything else is an InputError naming the entry."""
    w = _where(name)
    kind = "an integer" if integer else "a number"
    if isinstance(v, np.ndarray) and v.dtype.kind != "O":
        if v.dtype.kind not in "iuf":
            got = {"b": "booleans", "U": "strings", "S": "strings"}.get(v.dtype.kind, v.dtype.name)
            raise InputError(f"{w}{what}: expected numbers, got an array of {got}")
        a = _whole(v.astype(np.float64), w, what, integer)
        if a.ndim == 1 and a.size % widths[0] == 0:
            a = a.reshape(-1, widths[0])
        if a.ndim != 2 or a.shape[1] not in widths:
            raise InputError(f"{w}{what}: expected one {shape} per row, got shape {v.shape}")
        return a
    items = _row_items(v)
    if items is None:
        raise InputError(f"{w}{what}: expected a list, got {_scalar_problem(v) or 'a number'}")
    rows = [_row_items(r) for r in items]
    if all(r is None for r in rows):  # flat: every entry a number
        for i, x in enumerate(items):
            bad = _scalar_problem(x)
            if bad:
                raise InputError(f"{w}{what}[{i}]: expected {kind}, got {bad}")
        if len(items) % widths[0]:
            raise InputError(f"{w}{len(items)} {what} is not a whole number of {rows_of}")
        return _whole(_floats(items, w, what), w, what, integer).reshape(-1, widths[0])
    width = None
    for i, r in enumerate(rows):
        if r is None:
            raise InputError(f"{w}{what}[{i}]: expected {shape}, got "
                             f"{_scalar_problem(items[i]) or 'a number'}")
        if len(r) not in widths or (width is not None and len(r) != width):
            raise InputError(f"{w}{what}[{i}]: expected {shape}, got {len(r)} entries")
        width = len(r)
        for j, x in enumerate(r):
            bad = _scalar_problem(x)
            if bad:
                raise InputError(f"{w}{what}[{i}][{j}]: expected {kind}, got {bad}")
    a = _floats(rows, w, what).reshape(len(rows), width or widths[0])
    return _whole(a, w, what, integer)


def _floats(rows: List[Any], w: str, what: str) -> np.ndarray:
    try:
        return np.asarray(rows, dtype=np.float64)
    except OverflowError:  # an integer beyond the double range
        raise InputError(f"{w}{what}: a number is too large (beyond the double range)") from None


def _whole(a: np.ndarray, w: str, what: str, integer: bool) -> np.ndarray:
    """a itself; for integer fields, an InputError naming the first entry that is not a whole
    number (1.5 was refused, but only as "indices must be integers")."""
    if integer:
        bad = ~(np.isfinite(a) & (a == np.floor(a)))
        if bad.any():
            at = tuple(int(k) for k in np.argwhere(bad)[0])
            raise InputError(f"{w}{what}{''.join(f'[{k}]' for k in at)}: expected an integer, "
                             f"got {float(a[at]):g}")
    return a


def _colors(colors: npt.ArrayLike, name: str) -> np.ndarray:
    """Per-vertex [r, g, b] or [r, g, b, a], integers 0..255; a flat list is RGB."""
    a = _table(colors, name, "colours", (3, 4), "[r, g, b] or [r, g, b, a]", "vertices",
               integer=True)
    bad = (a < 0) | (a > 255)
    if bad.any():
        i, j = (int(k) for k in np.argwhere(bad)[0])
        raise InputError(f"{_where(name)}colours[{i}][{j}]: colour components must be 0..255, "
                         f"got {float(a[i, j]):g}")
    if a.shape[1] == 3:
        a = np.concatenate([a, np.full((len(a), 1), 255.0)], axis=1)
    return a.astype(np.uint8)


def with_name(mesh: Mesh, name: str) -> Mesh:
    return replace(mesh, name=name)

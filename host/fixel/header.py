"""`fixel convert MESH -o mesh.h`: a quantized mesh as a C header for meshes built into firmware.

The header declares a `const fxl_mesh_t` (firmware/include/fixel/render.h) named after the
output file; in exactly one C file, define FIXEL_MESH_IMPLEMENTATION before including it to
get the data (const, so it can live in flash), stb style:

    #define FIXEL_MESH_IMPLEMENTATION
    #include "mesh.h"
    fxl_object_t obj = { &mesh_mesh, model, &material };
"""
from __future__ import annotations

import re
import unicodedata
from typing import List, Optional, Sequence, Tuple


from fixel.errors import UsageError
from fixel.mesh import QuantizedMesh

_IDENT = re.compile(r"[^A-Za-z0-9_]")


def _ascii(text: str) -> str:
    """text in ASCII: accents dropped (é -> e), other letters and digits beyond ASCII as their
    code point (я -> u044f), any other character '_'. Names in other scripts would otherwise
    all become 'mesh', with one include guard: of two such headers the second was dropped."""
    plain = "".join(c for c in unicodedata.normalize("NFKD", text) if not unicodedata.combining(c))
    return "".join(c if c.isascii() else f"u{ord(c):04x}" if c.isalnum() else "_" for c in plain)


def c_identifier(text: str) -> str:
    """A C identifier from a file stem or name: non-ASCII characters as _ascii gives them,
    then every character a C identifier cannot hold becomes '_'."""
    s = _IDENT.sub("_", _ascii(text)).strip("_") or "mesh"
    if s[0].isdigit():
        s = "m_" + s
    return s.lower()


def given_identifier(name: str) -> str:
    """--name as a C identifier. A name with no letter or digit to keep is a usage error: it
    became 'mesh' without a word, and --name '' the output file's name."""
    if not _IDENT.sub("_", _ascii(name)).strip("_"):
        raise UsageError(f"--name {name!r}: no letter or digit to make a C name of")
    return c_identifier(name)


#: The Fixel library's own C namespaces (firmware/include: fxl_ renderer and API, FXL_ its
#: macros, q16_ math). A mesh named into them can clash with a declaration there: --name
#: fxl_app made `fxl_app_mesh`, app.h's function, and the firmware failed to compile.
RESERVED_PREFIXES = ("fxl_", "q16_")


def check_identifier(ident: str) -> None:
    """UsageError when the names made from ident (ident_mesh, IDENT_MESH_COUNT) fall in a
    namespace of the library's."""
    for prefix in RESERVED_PREFIXES:
        if (ident + "_").startswith(prefix):
            raise UsageError(f"C name {ident}_mesh: names starting {prefix} belong to the Fixel "
                             f"library (firmware/include/fixel) and may clash with it; give "
                             f"another --name")


def _isqrt(n: int) -> int:
    import math

    return math.isqrt(n)


def bounds(q: QuantizedMesh) -> Tuple[Tuple[int, ...], int]:
    """Bounding sphere exactly as fxl_mesh_compute_bounds (firmware/render/pipeline.c) computes
    it: the box centre (sum / 2 truncated toward zero, as C division), and a radius rounded up
    from the largest squared distance, each square shifted right by 2 before summing."""
    lo = [int(v) for v in q.positions.min(axis=0)]
    hi = [int(v) for v in q.positions.max(axis=0)]
    centre = [(a + b) // 2 if (a + b) >= 0 else -((-(a + b)) // 2) for a, b in zip(lo, hi)]
    best = 0
    for p in q.positions.tolist():
        d2 = sum(((int(p[k]) - centre[k]) ** 2) >> 2 for k in range(3))
        best = max(best, d2)
    r = min(_isqrt(best) * 2 + 2, 2**31 - 1)
    return tuple(centre), r


def _rows(items: Sequence[str], per_line: int, indent: str = "    ") -> str:
    lines = []
    for i in range(0, len(items), per_line):
        lines.append(indent + ", ".join(items[i:i + per_line]) + ",")
    return "\n".join(lines)


def _part(q: QuantizedMesh, name: str) -> str:
    out: List[str] = []
    n, t = q.vertex_count, q.triangle_count
    pos = [f"{{ {x}, {y}, {z} }}" for x, y, z in q.positions.tolist()]
    out.append(f"static const q16_vec3_t {name}_positions[{n}] = {{\n{_rows(pos, 3)}\n}};")
    nrm = [f"{{ {x}, {y}, {z} }}" for x, y, z in q.normals.tolist()]
    out.append(f"static const q16_vec3_t {name}_normals[{n}] = {{\n{_rows(nrm, 3)}\n}};")
    colors = "NULL"
    if q.colors is not None:
        cols = [f"0x{(r << 16) | (g << 8) | b:06X}u" for r, g, b, _a in q.colors.tolist()]
        out.append(f"static const fxl_color_t {name}_colors[{n}] = {{\n{_rows(cols, 8)}\n}};")
        colors = f"{name}_colors"
    uvs = "NULL"
    if q.uvs is not None:
        uv = [f"{{ {u}, {v} }}" for u, v in q.uvs.tolist()]
        out.append(f"static const fxl_uv_t {name}_uvs[{n}] = {{\n{_rows(uv, 4)}\n}};")
        uvs = f"{name}_uvs"
    idx = [f"{a}, {b}, {c}" for a, b, c in q.indices.tolist()]
    out.append(f"static const uint16_t {name}_indices[{3 * t}] = {{\n{_rows(idx, 6)}\n}};")
    (cx, cy, cz), r = bounds(q)
    out.append(
        f"const fxl_mesh_t {name} = {{\n"
        f"    {name}_positions,\n    {colors},\n    {name}_normals,\n    {uvs},\n"
        f"    {name}_indices,\n    {n}u, {t}u,\n"
        f"    {{ {cx}, {cy}, {cz} }},\n    {r}\n}};")
    return "\n\n".join(out)


def render(parts: Sequence[QuantizedMesh], name: str, source: str = "") -> str:
    """The header text. One part gives `<name>_mesh`; several give `<name>_mesh_0..` and an
    array `<name>_meshes[]` with `<NAME>_MESH_COUNT`."""
    if not parts:
        raise ValueError("no mesh parts")
    ident = c_identifier(name)
    guard = f"FIXEL_MESH_{ident.upper()}_H"
    fit = parts[0].fit
    verts = sum(p.vertex_count for p in parts)
    tris = sum(p.triangle_count for p in parts)
    normals = "computed (area-weighted)" if parts[0].normals_computed else "from the file"
    head = [
        f"/* {ident}: generated by `fixel convert`{' from ' + source if source else ''}; do not edit.",
        f" * {verts} vertices, {tris} triangles in {len(parts)} mesh{'es' if len(parts) > 1 else ''}; normals {normals}.",
        f" * Positions are Q16.16 after fitting: {fit.describe()}.",
        " * To place the mesh in its original units, prepend this model matrix (row-major):",
    ]
    mm = fit.model_matrix()
    for row in mm:
        head.append(" *   [ " + "  ".join(f"{v:12.6g}" for v in row) + " ]")
    head.append(" */")
    body = [f"#ifndef {guard}", f"#define {guard}", "", "#include <stddef.h>",
            "#include <stdint.h>", '#include "fixel/render.h"', ""]
    names = [f"{ident}_mesh"] if len(parts) == 1 else [f"{ident}_mesh_{i}" for i in range(len(parts))]
    body += [f"extern const fxl_mesh_t {n};" for n in names]
    if len(parts) > 1:
        body.append(f"#define {ident.upper()}_MESH_COUNT {len(parts)}u")
        body.append(f"extern const fxl_mesh_t *const {ident}_meshes[{len(parts)}];")
    body += ["", "#ifdef FIXEL_MESH_IMPLEMENTATION", ""]
    for p, n in zip(parts, names):
        body.append(_part(p, n))
        body.append("")
    if len(parts) > 1:
        refs = ", ".join(f"&{n}" for n in names)
        body.append(f"const fxl_mesh_t *const {ident}_meshes[{len(parts)}] = {{ {refs} }};")
        body.append("")
    body += ["#endif /* FIXEL_MESH_IMPLEMENTATION */", f"#endif /* {guard} */", ""]
    return "\n".join(head) + "\n" + "\n".join(body)


def write(parts: Sequence[QuantizedMesh], path: str, name: Optional[str] = None,
          source: str = "") -> str:
    """Write the header; returns the C identifier used."""
    from pathlib import Path

    from fixel.outfile import replace_with

    p = Path(path)
    ident = c_identifier(name or p.stem)
    check_identifier(ident)
    text = render(parts, ident, source)
    replace_with(p, text.encode())
    return ident

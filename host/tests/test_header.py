"""`fixel convert`: the C header compiles with the project's flags and holds the quantized mesh."""
from __future__ import annotations

import subprocess
from pathlib import Path
from typing import List

import numpy as np
import pytest

from conftest import REPO, require_tool
from fixel import header, mesh as fm
from meshgen import TETRA_F, TETRA_V, write_obj

CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", f"-I{REPO / 'firmware/include'}"]

DUMP_C = r"""
#include <stdio.h>
#define FIXEL_MESH_IMPLEMENTATION
#include "mesh.h"
static void dump(const fxl_mesh_t *m) {
    unsigned i;
    printf("%u %u\n", (unsigned)m->vertex_count, (unsigned)m->tri_count);
    for (i = 0; i < m->vertex_count; i++)
        printf("%ld %ld %ld %ld %ld %ld %lu\n", (long)m->positions[i].x, (long)m->positions[i].y,
               (long)m->positions[i].z, (long)m->normals[i].x, (long)m->normals[i].y,
               (long)m->normals[i].z, m->colors ? (unsigned long)m->colors[i] : 0ul);
    for (i = 0; i < 3u * m->tri_count; i++) printf("%u\n", (unsigned)m->indices[i]);
    printf("%ld %ld %ld %ld\n", (long)m->bound_center.x, (long)m->bound_center.y,
           (long)m->bound_center.z, (long)m->bound_radius);
}
int main(void) {
#ifdef PARTS
    unsigned k;
    for (k = 0; k < PARTS; k++) dump(big_meshes[k]);
#else
    dump(&mesh_mesh);
#endif
    return 0;
}
"""


def _compile_run(tmp: Path, hdr: str, defines: List[str]) -> str:
    cc = require_tool("cc")
    (tmp / "mesh.h").write_text(hdr)
    (tmp / "dump.c").write_text(DUMP_C)
    exe = tmp / "dump"
    r = subprocess.run([cc, *CFLAGS, *defines, f"-I{tmp}", str(tmp / "dump.c"), "-o", str(exe)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return subprocess.run([str(exe)], capture_output=True, text=True, timeout=10, check=True).stdout


def _expect(q: fm.QuantizedMesh) -> List[str]:
    lines = [f"{q.vertex_count} {q.triangle_count}"]
    cols = q.colors if q.colors is not None else np.zeros((q.vertex_count, 4), dtype=np.uint8)
    for p, n, c in zip(q.positions.tolist(), q.normals.tolist(), cols.tolist()):
        lines.append(" ".join(str(v) for v in p + n) + f" {(c[0] << 16) | (c[1] << 8) | c[2]}")
    lines += [str(i) for i in q.indices.reshape(-1).tolist()]
    return lines


def _check_bounds(q: fm.QuantizedMesh, line: str) -> None:
    cx, cy, cz, r = (int(v) for v in line.split())
    d = q.positions.astype(np.int64) - np.array([cx, cy, cz])
    assert int((d * d).sum(axis=1).max()) <= r * r  # covers every vertex
    lo, hi = q.bounds()
    mid = (lo.astype(np.int64) + hi).tolist()
    assert [cx, cy, cz] == [int(v / 2) for v in mid]  # box centre, C division


BOUNDS_C = r"""
#include <stdio.h>
#define FIXEL_MESH_IMPLEMENTATION
#include "mesh.h"
int main(void) {
    fxl_mesh_t m = mesh_mesh;
    fxl_mesh_compute_bounds(&m);
    printf("%ld %ld %ld %ld\n", (long)m.bound_center.x, (long)m.bound_center.y,
           (long)m.bound_center.z, (long)m.bound_radius);
    printf("%ld %ld %ld %ld\n", (long)mesh_mesh.bound_center.x, (long)mesh_mesh.bound_center.y,
           (long)mesh_mesh.bound_center.z, (long)mesh_mesh.bound_radius);
    return 0;
}
"""


def test_bounds_equal_the_renderers(tmp_path: Path) -> None:
    """The header's bounding sphere is what fxl_mesh_compute_bounds computes on the device."""
    cc = require_tool("cc")
    # Only the file that defines the function, and the math core; unreferenced code is
    # dropped at link time, so the rest of the renderer does not take part in this test.
    srcs = [str(REPO / "firmware/render/pipeline.c")] + \
        sorted(str(p) for p in (REPO / "firmware/core").glob("*.c"))
    # an asymmetric mesh with negative odd box sums, so rounding differences would show
    m = fm.from_arrays([[-1.3, 0.1, -0.7], [0.2, -0.9, 0.33], [0.9, 0.6, -0.1], [-0.2, 0.7, 0.9]],
                       [0, 1, 2, 0, 2, 3], name="m")
    (q,) = fm.prepare(m, fit=False)
    (tmp_path / "mesh.h").write_text(header.render([q], "mesh"))
    (tmp_path / "b.c").write_text(BOUNDS_C)
    objs = []
    for i, src in enumerate([str(tmp_path / "b.c"), *srcs]):
        obj = tmp_path / f"o{i}.o"
        flags = CFLAGS if i == 0 else [f"-I{REPO / 'firmware/include'}", "-std=c99", "-w"]
        r = subprocess.run([cc, *flags, "-O1", "-ffunction-sections", "-fdata-sections",
                            f"-I{tmp_path}", f"-I{REPO / 'firmware/render'}", "-c", src, "-o", str(obj)],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        objs.append(str(obj))
    r = subprocess.run([cc, *objs, "-Wl,--gc-sections", "-lm", "-o", str(tmp_path / "b")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    got = subprocess.run([str(tmp_path / "b")], capture_output=True, text=True, timeout=10,
                         check=True).stdout.splitlines()
    assert got[0] == got[1]


def test_header_round_trip(tmp_path: Path) -> None:
    m = fm.from_arrays(TETRA_V, [i for f in TETRA_F for i in f],
                       colors=[[255, 0, 0], [0, 255, 0], [0, 0, 255], [1, 2, 3]], name="t")
    (q,) = fm.prepare(m)
    text = header.render([q], "mesh", source="t.obj")
    assert "extern const fxl_mesh_t mesh_mesh;" in text
    out = _compile_run(tmp_path, text, []).splitlines()
    assert out[:-1] == _expect(q)
    _check_bounds(q, out[-1])


def test_header_without_implementation_is_declarations_only(tmp_path: Path) -> None:
    cc = require_tool("cc")
    (q,) = fm.prepare(fm.load(write_obj(tmp_path / "t.obj", TETRA_V, TETRA_F)))
    (tmp_path / "mesh.h").write_text(header.render([q], "mesh"))
    (tmp_path / "use.c").write_text('#include "mesh.h"\nconst fxl_mesh_t *get(void) { return &mesh_mesh; }\n')
    r = subprocess.run([cc, *CFLAGS, f"-I{tmp_path}", "-c", str(tmp_path / "use.c"), "-o",
                        str(tmp_path / "use.o")], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    nm = subprocess.run(["nm", str(tmp_path / "use.o")], capture_output=True, text=True).stdout
    assert "U mesh_mesh" in nm  # referenced, not defined


def test_split_header(tmp_path: Path) -> None:
    from meshgen import grid

    verts, faces = grid(6)
    m = fm.from_arrays(verts, [i for f in faces for i in f], name="big")
    parts = [fm.quantize(p, fm.auto_fit(m)) for p in fm.split(m, max_vertices=16)]
    assert len(parts) > 1
    text = header.render(parts, "big")
    assert f"#define BIG_MESH_COUNT {len(parts)}u" in text
    out = _compile_run(tmp_path, text, [f"-DPARTS={len(parts)}"]).splitlines()
    pos = 0
    for q in parts:
        exp = _expect(q)
        assert out[pos:pos + len(exp)] == exp
        _check_bounds(q, out[pos + len(exp)])
        pos += len(exp) + 1
    assert pos == len(out)


@pytest.mark.parametrize("text,ident", [("mesh", "mesh"), ("My-Mesh.v2", "my_mesh_v2"), ("3d", "m_3d"), ("", "mesh"),
                                        ("é", "e"), ("ü-mesh", "u_mesh"), ("куб", "u043au0443u0431"),
                                        ("a\u2013b", "a_b")])
def test_identifiers(text: str, ident: str) -> None:
    assert header.c_identifier(text) == ident


@pytest.mark.parametrize("name", ["fxl_app", "fxl", "FXL_Scene", "q16_table", "fxl-app"])
def test_names_in_the_library_namespaces_refused(name: str, tmp_path: Path,
                                                 capsys: pytest.CaptureFixture) -> None:
    """--name fxl_app wrote `extern const fxl_mesh_t fxl_app_mesh;`, which app.h declares as
    a function: the firmware failed to compile ('redeclared as different kind of symbol')."""
    from fixel.cli import main

    out = tmp_path / "m.h"
    assert main(["convert", str(write_obj(tmp_path / "t.obj", TETRA_V, TETRA_F)), "-o", str(out),
                 "--name", name]) == 2
    assert "belong to the Fixel library" in capsys.readouterr().err
    assert not out.exists()
    assert main(["-q", "convert", str(tmp_path / "t.obj"), "-o", str(tmp_path / f"{name}.h")]) == 2


def test_header_compiles_beside_the_library_headers(tmp_path: Path) -> None:
    cc = require_tool("cc")
    from fixel.cli import main

    assert main(["-q", "convert", str(write_obj(tmp_path / "t.obj", TETRA_V, TETRA_F)),
                 "-o", str(tmp_path / "app.h"), "--name", "app"]) == 0
    (tmp_path / "use.c").write_text('#include "fixel/fixel.h"\n#include "fixel/app.h"\n'
                                    '#define FIXEL_MESH_IMPLEMENTATION\n#include "app.h"\n'
                                    'const fxl_mesh_t *use(void) { return &app_mesh; }\n')
    r = subprocess.run([cc, *CFLAGS, f"-I{tmp_path}", "-c", str(tmp_path / "use.c"),
                        "-o", str(tmp_path / "use.o")], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr


def test_headers_named_in_other_scripts_stay_apart(tmp_path: Path) -> None:
    """Every name without ASCII letters became 'mesh': сфера.h and куб.h both declared
    mesh_mesh under one include guard, so a file including both got only the first."""
    cc = require_tool("cc")
    from fixel.cli import main

    obj = write_obj(tmp_path / "t.obj", TETRA_V, TETRA_F)
    for name in ("сфера", "куб"):
        assert main(["-q", "convert", str(obj), "-o", str(tmp_path / f"{name}.h")]) == 0
    a, b = header.c_identifier("сфера"), header.c_identifier("куб")
    (tmp_path / "use.c").write_text(
        '#define FIXEL_MESH_IMPLEMENTATION\n#include "сфера.h"\n#include "куб.h"\n'
        f"const fxl_mesh_t *const both[2] = {{ &{a}_mesh, &{b}_mesh }};\n")
    r = subprocess.run([cc, *CFLAGS, f"-I{tmp_path}", "-c", str(tmp_path / "use.c"),
                        "-o", str(tmp_path / "use.o")], capture_output=True, text=True, timeout=60)
    assert a != b and r.returncode == 0, r.stderr


@pytest.mark.parametrize("name", ["", " ", "...", "***"])
def test_name_without_a_letter_refused(name: str, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """--name '' took the output file's name and --name ' ' or '...' became 'mesh', without
    a word about the name given."""
    from fixel.cli import main

    out = tmp_path / "m.h"
    assert main(["convert", str(write_obj(tmp_path / "t.obj", TETRA_V, TETRA_F)), "-o", str(out),
                 f"--name={name}"]) == 2
    assert "no letter or digit" in capsys.readouterr().err
    assert not out.exists()

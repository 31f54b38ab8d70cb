#!/usr/bin/env python3
"""Checks the layer table of ARCHITECTURE.md by reading #include lines, and the firmware rules
that can be read off the source: no heap and no floating point in firmware/.

Each firmware file belongs to a layer by its folder; each public header under
firmware/include/fixel/ belongs to a layer by name. A file may include headers of its own
layer and of the layers its layer may use, and only the C library headers listed for it.
Prints one line per violation and "layers: N passed, N failed" (one check per file).
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FW = ROOT / "firmware"

# Who may use whom (the layer table).
USES = {
    "math": set(),
    "render": {"math"},
    "proto": set(),
    "hal": set(),
    "drivers": {"hal", "render", "math"},  # render's pixel formats (and the q16 types they carry)
    "app": {"proto", "render", "hal", "math"},
    "boards": {"hal", "drivers", "app", "render", "proto", "math"},
}
# C library headers each layer may include: freestanding ones for the portable core.
FREESTANDING = {"stdint.h", "stddef.h", "stdbool.h", "limits.h"}
LIBC = {
    "math": FREESTANDING,
    "render": FREESTANDING | {"string.h"},
    "proto": FREESTANDING | {"string.h"},
    "hal": FREESTANDING,
    "drivers": FREESTANDING | {"string.h"},
    "app": FREESTANDING | {"string.h"},
    "boards": FREESTANDING | {"string.h"},
}

# Public headers by layer; a header not named here falls to its name's prefix.
HEADER_LAYER = {
    "fixel_config.h": "math", "q16.h": "math", "vec.h": "math", "mat4.h": "math",
    "quat.h": "math", "ray.h": "math", "skin.h": "math", "anim.h": "math",
    "fixel.h": "render", "render.h": "render", "pick.h": "render",
    "proto.h": "proto", "app.h": "app", "boot.h": "app", "boot_proto.h": "app",
    "app_anim.h": "app",
}


def header_layer(rel: str) -> str | None:
    name = rel.split("/")[-1]
    if rel.startswith("drivers/"):
        return "drivers"
    if name.startswith("hal_"):
        return "hal"
    if name.startswith("proto"):
        return "proto"
    if name.startswith("render") or name.startswith("fxl_"):
        return "render"
    return HEADER_LAYER.get(name)


def file_layer(path: Path) -> str | None:
    rel = path.relative_to(FW).parts
    if rel[0] == "include":
        return header_layer("/".join(rel[2:]))
    return {"core": "math", "render": "render", "proto": "proto", "hal": "hal",
            "drivers": "drivers", "app": "app", "boards": "boards"}.get(rel[0])


INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)
COMMENT = re.compile(r"/\*.*?\*/|//[^\n]*", re.S)
STRING = re.compile(r'"(?:\\.|[^"\\])*"')
FORBIDDEN = re.compile(r"\b(malloc|calloc|realloc|free|float|double)\b")


def check(path: Path) -> list[str]:
    errors = []
    layer = file_layer(path)
    text = path.read_text(errors="replace")
    rel = path.relative_to(ROOT)
    if layer is None:
        return [f"{rel}: not in any layer of the table (add it to tests/harness/layers.py)"]
    allowed = {layer} | USES[layer]
    own_dir = path.parent
    for kind, inc in INCLUDE.findall(text):
        if inc.startswith("fixel/"):
            hl = header_layer(inc[len("fixel/"):])
            if hl is None:
                errors.append(f"{rel}: includes {inc}, a header of no known layer")
            elif hl not in allowed:
                errors.append(f"{rel}: layer {layer} may not include {inc} (layer {hl})")
        elif kind == '"':
            search = [own_dir, FW / "include"]
            if layer == "boards":
                search.append(FW / "boards" / "common")  # the ports' shared Cortex-M helpers
            if not any((d / inc).exists() for d in search):
                errors.append(f"{rel}: includes {inc}, which is not beside it")
        elif inc not in LIBC[layer] and layer != "boards":
            errors.append(f"{rel}: layer {layer} may not include <{inc}>")
    code = STRING.sub('""', COMMENT.sub(" ", text))
    for m in FORBIDDEN.finditer(code):
        line = code[: m.start()].count("\n") + 1
        errors.append(f"{rel}:{line}: '{m.group(1)}' is not allowed in firmware (no heap, no floating point)")
    return errors


def main() -> int:
    files = sorted(p for p in FW.rglob("*") if p.suffix in (".c", ".h") and p.is_file())
    passed = failed = 0
    for f in files:
        errs = check(f)
        if errs:
            failed += 1
            for e in errs:
                print("  " + e)
        else:
            passed += 1
    print(f"layers: {passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Flash and RAM of the renderer configurations and of the board firmware (`make size`).

    size_report.py --build build --configs minimal typical full gray4 \
        --features typical+tex typical+lit minimal+depth --boards ELF... [--json F] [--check]

"Renderer code" is the code that the renderer's entry points need: build/arm/m0-os-<cfg>/
size_entry.elf links the render and core libraries, libgcc and libc with fxl_renderer_init and
fxl_render_frame as the only roots (-e / -u, --gc-sections; no probe, no startup), so it holds
exactly the functions and tables reachable from those two calls. Its flash (text + rodata +
data), split by origin (render library, math core, libgcc helpers, libc), is the renderer
code that the goals count.

build/arm/m0-os-<cfg>/size_probe.elf (tests/emu/size_probe.c: one scene rendered into a
128x64 target in 8-row bands, also --gc-sections) is a whole program: its flash is reported
too, and what it holds beyond the renderer code is listed: the probe's scene setup (camera
projection, model matrix, mesh bounds: code a firmware with a precomputed camera does not
need), main, the flush stub and startup. RAM is the probe's buffers, read from the symbol
table. For each feature (cfg+feature) it compares the render library with the feature
compiled in and out and lists the functions that only exist with it. --check compares with
the goals for Cortex-M0 at -Os and exits non-zero on a miss.
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

GOALS = {
    "minimal_code": 6 * 1024,      # renderer code, minimal configuration
    "typical_code": 14 * 1024,     # renderer code, typical configuration
    "gray4_ram": 8 * 1024,         # 128x64 GRAY4 band + 16-bit depth band + 256 vertices
}
FLASH_SECTIONS = (".text", ".ARM.exidx", ".data")
RAM_SECTIONS = (".data", ".bss")


def run(*cmd: str) -> str:
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def section_sizes(size_tool: str, elf: Path) -> dict[str, int]:
    out = {}
    for line in run(size_tool, "-A", str(elf)).splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            out[parts[0]] = int(parts[1])
    return out


def origin(path: str) -> str:
    if "libfxl_render.a" in path:
        return "render"
    if "libfxl_core.a" in path:
        return "core"
    if "libgcc.a" in path:
        return "libgcc"
    if "libc.a" in path or "libc_nano.a" in path or "libm.a" in path:
        return "libc"
    return "probe"


INPUT = re.compile(r"^\s+(\S+)?\s+0x([0-9a-fA-F]+)\s+0x([0-9a-fA-F]+)\s+(\S+)\s*$")


def flash_by_origin(map_path: Path, by_file: bool = False) -> dict[str, int]:
    """Sums input sections placed in the flash output sections, by where they came from
    (render, core, libgcc, libc, probe), or with by_file by archive member."""
    totals: dict[str, int] = {}
    out_section = None
    pending = None
    in_memory_map = False
    for line in map_path.read_text(errors="replace").splitlines():
        if line.startswith("Linker script and memory map"):
            in_memory_map = True
            continue
        if not in_memory_map:
            continue
        if line and not line[0].isspace():
            out_section = line.split()[0]
            pending = None
            continue
        if out_section not in FLASH_SECTIONS:
            continue
        stripped = line.strip()
        if stripped.startswith(".") and len(stripped.split()) == 1:
            pending = stripped          # long input section name: numbers on the next line
            continue
        m = INPUT.match(line)
        if not m:
            continue
        name = m.group(1) or pending
        pending = None
        if name is None or not name.startswith("."):
            continue
        size = int(m.group(3), 16)
        if size == 0:
            continue
        key = Path(m.group(4)).name if by_file else origin(m.group(4))
        totals[key] = totals.get(key, 0) + size
    return totals


def symbol_sizes(nm: str, elf: Path) -> dict[str, int]:
    out = {}
    for line in run(nm, "-S", "--defined-only", str(elf)).splitlines():
        parts = line.split()
        if len(parts) == 4:
            out[parts[3]] = int(parts[1], 16)
    return out


def code_symbols(nm: str, elf: Path) -> dict[str, int]:
    """Sizes of the functions and read-only objects (tables) of a linked image."""
    out = {}
    for line in run(nm, "-S", "--defined-only", str(elf)).splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[2] in "TtRr":
            out[parts[3]] = int(parts[1], 16)
    return out


def lib_text(size_tool: str, lib: Path) -> int:
    total = 0
    for line in run(size_tool, "-t", str(lib)).splitlines():
        if "(TOTALS)" in line:
            parts = line.split()
            total = int(parts[0]) + int(parts[1])
    return total


def lib_functions(nm: str, lib: Path) -> set[str]:
    names = set()
    for line in run(nm, "--defined-only", str(lib)).splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] in "Tt":
            names.add(parts[2])
    return names


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="arm-none-eabi-size")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--build", default="build")
    ap.add_argument("--configs", nargs="*", default=[])
    ap.add_argument("--features", nargs="*", default=[])
    ap.add_argument("--boards", nargs="*", default=[])
    ap.add_argument("--json")
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--goals-advisory", nargs="*", metavar="GOAL", default=None,
                    help="with --check: print these goals (" + ", ".join(GOALS) + "; all when none "
                         "is named) but do not count them; the others are checked")
    args = ap.parse_args()
    if args.goals_advisory is None:
        advisory: set[str] = set()
    elif not args.goals_advisory:
        advisory = set(GOALS)
    else:
        advisory = set(args.goals_advisory)
        unknown = advisory - set(GOALS)
        if unknown:
            ap.error(f"unknown goal(s) {', '.join(sorted(unknown))}; goals: {', '.join(GOALS)}")
    arm = Path(args.build) / "arm"
    doc: dict[str, Any] = {"cpu": "cortex-m0", "opt": "-Os", "configs": {}, "features": {}, "boards": {}}

    print("Renderer configurations, Cortex-M0 -Os, --gc-sections. Renderer code = what "
          "fxl_renderer_init and")
    print("fxl_render_frame reach: a link with those two as the only roots (size_entry.elf); "
          "probe flash = the")
    print("whole probe program (tests/emu/size_probe.c), whose scene setup, main and startup "
          "are not renderer code.")
    cw = max([9] + [len(c) for c in args.configs])
    print(f"{'config':{cw}} {'render':>7} {'core':>6} {'libgcc':>7} {'libc':>6} {'= code':>7} "
          f"{'setup':>6} {'probe':>6} {'flash':>7} {'RAM':>7}   buffers (bytes)")
    for cfg in args.configs:
        elf = arm / f"m0-os-{cfg}" / "size_probe.elf"
        entry = arm / f"m0-os-{cfg}" / "size_entry.elf"
        secs = section_sizes(args.size, elf)
        by = flash_by_origin(elf.with_suffix(".map"))
        ent = flash_by_origin(entry.with_suffix(".map"))
        syms = symbol_sizes(args.nm, elf)
        code = sum(ent.get(k, 0) for k in ("render", "core", "libgcc", "libc"))
        # Library code in the probe program that the entry points do not reach: scene setup.
        setup = sum(by.get(k, 0) - ent.get(k, 0) for k in ("render", "core", "libgcc", "libc"))
        probe_syms, entry_syms = code_symbols(args.nm, elf), code_symbols(args.nm, entry)
        setup_fns = sorted(((v, k) for k, v in probe_syms.items() if k not in entry_syms), reverse=True)
        flash = sum(secs.get(s, 0) for s in FLASH_SECTIONS)
        ram = sum(secs.get(s, 0) for s in RAM_SECTIONS)
        bufs = {k: syms.get(k, 0) for k in ("size_band_color", "size_band_depth", "size_verts",
                                            "size_tris", "size_renderer")}
        doc["configs"][cfg] = {"code_by_origin": ent, "renderer_code": code,
                               "probe_flash_by_origin": by, "scene_setup_code": setup,
                               "probe_only_symbols": {k: v for v, k in setup_fns},
                               "flash": flash, "ram": ram, "buffers": bufs}
        buf_text = ", ".join(f"{k[5:]} {v}" for k, v in bufs.items() if v)
        print(f"{cfg:{cw}} {ent.get('render', 0):7} {ent.get('core', 0):6} {ent.get('libgcc', 0):7} "
              f"{ent.get('libc', 0):6} {code:7} {setup:6} {by.get('probe', 0):6} {flash:7} {ram:7}"
              f"   {buf_text}")
        files = flash_by_origin(entry.with_suffix(".map"), by_file=True)
        top = sorted(((v, k) for k, v in files.items() if "libfxl_" in k), reverse=True)[:6]
        doc["configs"][cfg]["code_by_object"] = {k: v for v, k in top}
        print(f"{'':{cw}} code, largest: "
              + ", ".join(f"{k.split('(')[-1].rstrip(')')} {v}" for v, k in top))
        big = sorted(((v, k) for k, v in entry_syms.items()), reverse=True)
        doc["configs"][cfg]["code_symbols"] = {k: v for v, k in big}
        print(f"{'':{cw}} code, largest functions and tables: "
              + ", ".join(f"{k} {v}" for v, k in big[:6]))
        print(f"{'':{cw}} in the probe program only: " + ", ".join(f"{k} {v}" for v, k in setup_fns[:8])
              + (" ..." if len(setup_fns) > 8 else ""))

    if args.features:
        print("\nA feature switched off costs no code: render library (text + data) with and "
              "without it")
    for feat in args.features:
        base, name = feat.split("+")
        off_lib = arm / f"m0-os-{base}" / "libfxl_render.a"
        on_lib = arm / f"m0-os-{feat}" / "libfxl_render.a"
        off, on = lib_text(args.size, off_lib), lib_text(args.size, on_lib)
        only_on = sorted(lib_functions(args.nm, on_lib) - lib_functions(args.nm, off_lib))
        doc["features"][feat] = {"without": off, "with": on, "functions_only_with": only_on}
        shown = ", ".join(only_on[:6]) + (" ..." if len(only_on) > 6 else "")
        print(f"  {name:6} over {base:8}: {off:6} -> {on:6} bytes (+{on - off}); "
              f"functions only with it: {shown or '-'}")

    if args.boards:
        print("\nBoard firmware (flash = text + data, RAM = data + bss; stack reserve not included)")
    for elf in args.boards:
        secs = section_sizes(args.size, Path(elf))
        flash = sum(secs.get(s, 0) for s in FLASH_SECTIONS)
        ram = sum(secs.get(s, 0) for s in RAM_SECTIONS)
        doc["boards"][elf] = {"flash": flash, "ram": ram}
        print(f"  {elf:48} flash {flash:7}  RAM {ram:7}")

    failures = []
    cfgs = doc["configs"]
    if "minimal" in cfgs:
        doc["goal_minimal_code"] = cfgs["minimal"]["renderer_code"]
    if "typical" in cfgs:
        doc["goal_typical_code"] = cfgs["typical"]["renderer_code"]
    if "gray4" in cfgs:
        b = cfgs["gray4"]["buffers"]
        doc["goal_gray4_ram"] = b["size_band_color"] + b["size_band_depth"] + b["size_verts"]
    print("\nGoals (Cortex-M0 -Os)")
    for key, limit in GOALS.items():
        value = doc.get(f"goal_{key}")
        if value is None:
            failures.append(f"{key}: not measured")
            continue
        ok = value <= limit
        what = {"minimal_code": "minimal renderer code", "typical_code": "typical renderer code",
                "gray4_ram": "RAM: GRAY4 128x8 band + 16-bit depth band + 256 vertices"}[key]
        print(f"  {'ok  ' if ok else 'MISS'} {what}: {value} <= {limit}"
              + ("  (not counted yet)" if key in advisory else ""))
        if not ok and key not in advisory:
            failures.append(f"{what}: {value} > {limit}")
    # A feature switched off must remove code: each feature adds functions and bytes.
    for feat, f in doc["features"].items():
        if f["with"] <= f["without"] or not f["functions_only_with"]:
            failures.append(f"{feat}: switching it on adds no code, so the switch does nothing")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")
    if args.check:
        n_checks = len([k for k in GOALS if k not in advisory]) + len(doc["features"])
        for f in failures:
            print(f"not ok {f}")
        print(f"size goals: {n_checks - len(failures)} passed, {len(failures)} failed")
        return 1 if failures else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Flash and RAM of the renderer configurations and of the board firmware (`make size`).

    size_report.py --build build --configs minimal typical full gray4 \
        --features typical+tex typical+lit minimal+depth --boards ELF... [--json F] [--check]

For each configuration it reads build/arm/m0-os-<cfg>/size_probe.elf and its linker map
(tests/emu/size_probe.c linked with --gc-sections) and splits the flash by where it came
from: the render library, the math core, libgcc helpers, libc, the probe and startup.
"Renderer code" is render + core + libgcc: what the renderer costs a firmware. RAM is the
probe's buffers, read from the symbol table. For each feature (cfg+feature) it compares the
render library with the feature compiled in and out and lists the functions that only exist
with it. --check compares with the goals for Cortex-M0 at -Os and exits non-zero on a miss.
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from pathlib import Path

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
    ap.add_argument("--goals-advisory", action="store_true",
                    help="with --check: print the size goals but count only the feature checks")
    args = ap.parse_args()
    arm = Path(args.build) / "arm"
    doc: dict = {"cpu": "cortex-m0", "opt": "-Os", "configs": {}, "features": {}, "boards": {}}

    print("Renderer configurations, Cortex-M0 -Os (tests/emu/size_probe.c, --gc-sections)")
    print(f"{'config':9} {'render':>7} {'core':>6} {'libgcc':>7} {'= code':>7} {'libc':>6} "
          f"{'probe':>6} {'flash':>7} {'RAM':>7}   buffers (bytes)")
    for cfg in args.configs:
        elf = arm / f"m0-os-{cfg}" / "size_probe.elf"
        secs = section_sizes(args.size, elf)
        by = flash_by_origin(elf.with_suffix(".map"))
        syms = symbol_sizes(args.nm, elf)
        code = by.get("render", 0) + by.get("core", 0) + by.get("libgcc", 0)
        flash = sum(secs.get(s, 0) for s in FLASH_SECTIONS)
        ram = sum(secs.get(s, 0) for s in RAM_SECTIONS)
        bufs = {k: syms.get(k, 0) for k in ("size_band_color", "size_band_depth", "size_verts",
                                            "size_tris", "size_renderer")}
        doc["configs"][cfg] = {"flash_by_origin": by, "renderer_code": code, "flash": flash,
                               "ram": ram, "buffers": bufs}
        buf_text = ", ".join(f"{k[5:]} {v}" for k, v in bufs.items() if v)
        print(f"{cfg:9} {by.get('render', 0):7} {by.get('core', 0):6} {by.get('libgcc', 0):7} "
              f"{code:7} {by.get('libc', 0):6} {by.get('probe', 0):6} {flash:7} {ram:7}   {buf_text}")
        files = flash_by_origin(elf.with_suffix(".map"), by_file=True)
        top = sorted(((v, k) for k, v in files.items() if "libfxl_" in k), reverse=True)[:6]
        doc["configs"][cfg]["flash_by_object"] = {k: v for v, k in top}
        print(f"{'':9} largest: " + ", ".join(f"{k.split('(')[-1].rstrip(')')} {v}" for v, k in top))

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
        print(f"  {'ok  ' if ok else 'MISS'} {what}: {value} <= {limit}")
        if not ok and not args.goals_advisory:
            failures.append(f"{what}: {value} > {limit}")
    # A feature switched off must remove code: each feature adds functions and bytes.
    for feat, f in doc["features"].items():
        if f["with"] <= f["without"] or not f["functions_only_with"]:
            failures.append(f"{feat}: switching it on adds no code, so the switch does nothing")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")
    if args.check:
        n_checks = (0 if args.goals_advisory else len(GOALS)) + len(doc["features"])
        for f in failures:
            print(f"not ok {f}")
        print(f"size goals: {n_checks - len(failures)} passed, {len(failures)} failed")
        return 1 if failures else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())

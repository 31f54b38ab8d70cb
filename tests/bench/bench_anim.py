#!/usr/bin/env python3
"""Skinning and picking benchmark: instructions per skinned vertex with 1, 2 and 4 bones,
and per pick on a 1000-triangle scene (10 spheres of 100 triangles) with and without
bounding-sphere rejection; on the host (valgrind callgrind, --toggle-collect on the measured
function) and on Cortex-M0 / M3 (unicorn, exact instruction counts, tests/emu/ucount.py).
"skin" is position and normal through the blended matrix as the renderer's vertex stage calls
it (fxl_skin_vertex_raw: the renderer normalizes the normal after its normal matrix);
"skin + unit normal" adds the renormalization (fxl_skin_vertex).

Method: each figure is (count of the measured call over N items - count over 0 items) / N,
so the call and loop setup are left out. A pick is one fxl_pick call as for one touch (ray
from the inverse view-projection, every object's inverse model matrix, sphere tests,
triangles); "prepared" picks share one fxl_pick_prepare. The code is
tests/bench/bench_anim_target.c.

    bench_anim.py --host build/o2/bench_anim_host --json OUT.json --md OUT.md \
        --variant m0-os build/arm/m0-os/bench/bench_anim.elf "-mcpu=cortex-m0 ..." ...
"""
from __future__ import annotations

import argparse
import json
import platform
import re
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "emu"))

N_SKIN = 64
N_PICK = 16
ROWS = [
    ("skin, 1 bone", "bench_skin_raw", "skinr", 1, N_SKIN, "per vertex"),
    ("skin, 2 bones", "bench_skin_raw", "skinr", 2, N_SKIN, "per vertex"),
    ("skin, 4 bones", "bench_skin_raw", "skinr", 4, N_SKIN, "per vertex"),
    ("skin + unit normal, 1 bone", "bench_skin", "skin", 1, N_SKIN, "per vertex"),
    ("skin + unit normal, 2 bones", "bench_skin", "skin", 2, N_SKIN, "per vertex"),
    ("skin + unit normal, 4 bones", "bench_skin", "skin", 4, N_SKIN, "per vertex"),
    ("pick, sphere rejection", "bench_pick", "pick", 0, N_PICK, "per pick"),
    ("pick, no rejection", "bench_pick", "pick", 1, N_PICK, "per pick"),
    ("pick prepared, sphere rejection", "bench_pick_prepared", "pickp", 0, N_PICK, "per pick"),
    ("pick prepared, no rejection", "bench_pick_prepared", "pickp", 1, N_PICK, "per pick"),
]


def callgrind(host: str, fn: str, mode: str, a: int, n: int) -> tuple[int, str]:
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "cg.out"
        r = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                            "--collect-atstart=no", f"--toggle-collect={fn}", host, mode, str(a), str(n)],
                           capture_output=True, text=True, check=True)
        text = out.read_text()
        m = re.search(r"^(?:summary|totals):\s+(\d+)", text, re.M)
        if not m:
            raise RuntimeError(f"no totals in the callgrind output of {fn}")
        return int(m.group(1)), r.stdout.strip()


def host_rows(host: str) -> dict[str, float | str]:
    out: dict[str, float | str] = {}
    for name, fn, mode, a, n, _ in ROWS:
        full, res_full = callgrind(host, fn, mode, a, n)
        base, _ = callgrind(host, fn, mode, a, 0)
        out[name] = round((full - base) / n, 1)
        out[name + " result"] = res_full
    return out


def arm_rows(elf: str, cpu: str) -> dict[str, float | str]:
    from ucount import CortexM

    emu = CortexM(elf, cpu=cpu)
    setup, _ = emu.call("bench_anim_setup", limit=200_000_000)
    if setup != 3 * N_SKIN:
        raise AssertionError(f"{elf}: setup loaded {setup} weight sets, expected {3 * N_SKIN}")
    out: dict[str, float | str] = {}
    for name, fn, _mode, a, n, _ in ROWS:
        r, full = emu.call(fn, a, n, limit=500_000_000)
        _, base = emu.call(fn, a, 0, limit=500_000_000)
        out[name] = round((full - base) / n, 1)
        out[name + " result"] = str(r)
    return out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--host", required=True)
    ap.add_argument("--json", required=True)
    ap.add_argument("--md", required=True)
    ap.add_argument("--cflags", default="")
    ap.add_argument("--arm-cflags", default="")
    ap.add_argument("--variant", nargs=3, action="append", default=[], metavar=("NAME", "ELF", "FLAGS"))
    args = ap.parse_args()

    results: dict[str, dict[str, float | str]] = {"host": host_rows(args.host)}
    for name, elf, _flags in args.variant:
        results[name] = arm_rows(elf, name.split("-")[0])
    # the same scene and data everywhere: the results must agree
    for name, *_ in ROWS:
        got = {k: v[name + " result"] for k, v in results.items()}
        if len(set(got.values())) != 1:
            raise AssertionError(f"{name}: builds disagree on the result: {got}")
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
        cc = subprocess.run(["cc", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        commit, cc = "", ""
    doc = {
        "method": " ".join(__doc__.split("\n\n")[0:2]).replace("\n", " "),
        "machine": platform.platform(), "compiler": cc, "host_cflags": args.cflags,
        "arm_cflags": args.arm_cflags, "variants": {n: f for n, _e, f in args.variant},
        "commit": commit, "n_skin": N_SKIN, "n_pick": N_PICK,
        "instructions": {k: {r[0]: v[r[0]] for r in ROWS} for k, v in results.items()},
    }
    Path(args.json).write_text(json.dumps(doc, indent=2) + "\n")
    cols = list(results)
    lines = ["# Skinning and picking: instructions", "",
             "Generated by `make bench` (tests/bench/bench_anim.py). " + doc["method"], "",
             f"Host: callgrind, `{args.cflags}`; Cortex-M: unicorn, exact counts, "
             f"`{args.arm_cflags}` plus the variant's flags. Commit {commit}.", "",
             "| measure | unit | " + " | ".join(cols) + " |",
             "|---|---|" + "---|" * len(cols)]
    for name, _fn, _m, _a, _n, unit in ROWS:
        lines.append(f"| {name} | {unit} | " + " | ".join(f"{results[c][name]:,.0f}" for c in cols) + " |")
    Path(args.md).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

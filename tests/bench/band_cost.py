#!/usr/bin/env python3
"""The cost of drawing in bands (make test-band-cost): on the Cortex-M0 (-O2, FXL_MUL64=0,
the benchmark's default configuration, counted under unicorn), tris8000 at 320x240 drawn in
8-row bands must cost at most 15 % more instructions than drawn in one band (issue 6), and
both must give the image they gave when the limit was checked (arm_checksum).

    band_cost.py

Builds build/bench/arm/m0/<cfg>/bench.elf and the native block counter as run_bench.py does.
Prints "test-band-cost: N passed, N failed".
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import run_bench as rb  # noqa: E402

LIMIT = 1.15
SCENE = 10                     # tris8000 (render_bench --list order)
# arm_checksum of the two frames: a hash of the band buffer, which holds the whole frame with
# one band and the last band's rows with 8-row bands
CHECKSUM = {0: 1237586718, 8: 1759817157}


def count(elf: Path, fast: str, band: int) -> dict[str, int]:
    opts = [SCENE, 320, 240, 1, band, -1, -1, -1, -1, -1, 0, 0, 0, -1, -1, -1]
    r = subprocess.run([sys.executable, str(Path(rb.__file__)), "--count-worker", str(elf), "m0",
                        json.dumps(opts), "0", "1", "--fast", fast],
                       capture_output=True, text=True, check=False)
    if r.returncode != 0:
        raise SystemExit(f"band_cost: count worker failed: {r.stderr[-2000:]}")
    out = json.loads(r.stdout.strip().splitlines()[-1])
    return {"instr": int(out["instr"]), "checksum": int(out["checksum"])}


def main() -> int:
    knobs = dict(rb.knobs_t())
    failed_builds = rb.build_all(2, [], [(knobs, "m0")])
    if failed_builds:
        print(f"band_cost: build failed: {failed_builds}")
        return 1
    fast = rb.build_ucfast()
    if fast is None:
        print("band_cost: tests/bench/ucfast.c does not build")
        return 1
    elf = rb.arm_cmd(knobs, "m0").out
    res = {b: count(elf, fast, b) for b in (0, 8)}
    passed = failed = 0
    for b in (0, 8):
        ok = res[b]["checksum"] == CHECKSUM[b]
        passed, failed = passed + ok, failed + (not ok)
        if not ok:
            print(f"  FAIL band {b}: checksum {res[b]['checksum']}, expected {CHECKSUM[b]}")
    ratio = res[8]["instr"] / res[0]["instr"]
    ok = ratio <= LIMIT
    passed, failed = passed + ok, failed + (not ok)
    print(f"  tris8000 320x240 Cortex-M0: one band {res[0]['instr']:,}, 8-row bands "
          f"{res[8]['instr']:,} ({(ratio - 1) * 100:+.2f} %, limit {(LIMIT - 1) * 100:+.0f} %)")
    if not ok:
        print("  FAIL the 8-row band overhead is over the limit")
    print(f"test-band-cost: {passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

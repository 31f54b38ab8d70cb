#!/usr/bin/env python3
"""Checks of the benchmark's own machinery (make test-bench), so that a broken benchmark
cannot report numbers: the image metrics and the Pareto test on known inputs, and
render_bench (with the float baseline and the reference) on every scene at 128x64.

    smoke.py RENDER_BENCH

Prints "test-bench: N passed, N failed".
"""
from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from report import dominates, pareto  # noqa: E402
from run_bench import image_error, read_ppm  # noqa: E402

passed = failed = 0


def check(ok: bool, what: str) -> None:
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
        print(f"  FAIL {what}")


def metrics() -> None:
    rng = np.random.default_rng(1)
    ref = np.zeros((40, 60, 3), dtype=np.uint8)
    ref[10:30, 10:50] = rng.integers(0, 255, (20, 40, 3), dtype=np.uint8)
    e = image_error(ref.copy(), ref, np.array([0, 0, 0]))
    check(e["mismatch_pct"] == 0 and e["psnr_db"] == 99.0 and e["covered_px"] == 800,
          f"identical images: {e}")
    shifted = np.roll(ref, 1, axis=1)
    e = image_error(shifted, ref, np.array([0, 0, 0]))
    check(e["mismatch_pct"] > 50 and e["mismatch_edge_pct"] < e["mismatch_pct"],
          f"a 1-px shift is a mismatch that the edge allowance forgives in part: {e}")
    wrong = ref.copy()
    wrong[20, 20] = 255 - wrong[20, 20]
    e = image_error(wrong, ref, np.array([0, 0, 0]))
    check(0 < e["mismatch_edge_pct"] < 1 and e["psnr_db"] < 99, f"one wrong pixel counts: {e}")
    # Pareto: cost first; counts within 0.5% tie.
    pts = [(100.0, 1.0), (90.0, 2.0), (100.2, 0.5), (120.0, 0.5), (95.0, 2.0)]
    check(sorted(pareto(pts)) == [1, 2], f"pareto front {pareto(pts)}")
    check(dominates((100.3, 0.9), (100.0, 1.0)) and not dominates((101.0, 0.9), (100.0, 1.0)),
          "cost tie of 0.5%")


def program(exe: str) -> None:
    scenes = subprocess.run([exe, "--list"], capture_output=True, text=True, check=True).stdout.split()
    check(len(scenes) >= 4, f"scenes: {scenes}")
    with tempfile.TemporaryDirectory() as td:
        for s in scenes:
            ours, ref = Path(td) / "a.ppm", Path(td) / "r.ppm"
            out = run_json(exe, ["--scene", s, "--size", "128x64", "--format", "rgb888", "--ppm", str(ours),
                                 "--ref-ppm", str(ref)] + (["--move"] if s in ("move", "moveclear") else []), s)
            if out is None:
                continue
            c = out["clear_color"]
            e = image_error(read_ppm(ours), read_ppm(ref), np.array([c >> 16, (c >> 8) & 255, c & 255]))
            # The benchmark compares what it should: Fixel's frame is close to the reference's.
            check(e["psnr_db"] > 25 and out["verts_compared"] > 0, f"{s}: Fixel against the reference {e}")
            if s in ("large12", "lit1000", "cube"):
                fl = Path(td) / "f.ppm"
                r = subprocess.run([exe, "--scene", s, "--size", "128x64", "--float", "--ppm", str(fl)],
                                   capture_output=True, text=True)
                check(r.returncode == 0, f"{s}: float baseline exit {r.returncode}")
                if r.returncode == 0:
                    e = image_error(read_ppm(fl), read_ppm(ref), np.array([c >> 16, (c >> 8) & 255, c & 255]))
                    check(e["psnr_db"] > 25, f"{s}: float baseline against the reference {e}")


def run_json(exe: str, args: list[str], what: str) -> dict[str, Any] | None:
    """Runs render_bench with args; its last output line (JSON), or None after a failed check."""
    r = subprocess.run([exe] + args, capture_output=True, text=True)
    check(r.returncode == 0, f"{what}: render_bench exit {r.returncode} {r.stderr[-300:]}")
    if r.returncode != 0:
        return None
    return json.loads(r.stdout.strip().splitlines()[-1])


def move_background(exe: str) -> None:
    """The small-moving-object scene is the issue's case only if its static background covers
    every pixel at 320x240 (no pixel left at the clear colour) and the moving cube is small."""
    with tempfile.TemporaryDirectory() as td:
        img = Path(td) / "m.ppm"
        out = run_json(exe, ["--scene", "move", "--size", "320x240", "--format", "rgb888", "--ppm", str(img)],
                       "move")
        if out is None:
            return
        c = out["clear_color"]
        im = read_ppm(img)
        bare = int((im == np.array([c >> 16, (c >> 8) & 255, c & 255])).all(axis=2).sum())
        check(bare == 0, f"move: the background leaves {bare} pixels at the clear colour")
        moving = run_json(exe, ["--scene", "moveclear", "--size", "320x240", "--move"], "moveclear")
        st = moving.get("stats", {}) if moving else {}
        check(0 < st.get("pixels_written", 0) < 320 * 240 // 100,
              f"move: the moving cube is small (under 1% of the screen): {st.get('pixels_written')}")


def main() -> int:
    metrics()
    program(sys.argv[1])
    move_background(sys.argv[1])
    print(f"test-bench: {passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

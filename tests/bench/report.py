#!/usr/bin/env python3
"""Merges every benchmark's results into tests/bench/results.json and writes
tests/bench/RESULTS.md with the tables and tests/bench/*.png plots (matplotlib).

    report.py [--dir tests/bench]

Inputs (each optional; a missing one is named in RESULTS.md):
  tests/bench/render_results.json   renderer (run_bench.py)
  tests/bench/math_results.json     math micro-benchmark (bench_math.py)
  tests/bench/link_results.json     link throughput (bench_link.py)
  tests/bench/anim_results.json     skinning and picking
  tests/emu/stage_results.json      board firmware per stage under QEMU -icount
  build/stress/stress.json          numerical stress tests (stability summary)
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any, Dict, Optional, Sequence, Tuple


def default_dir(meta: dict[str, Any]) -> str:
    """The build folder of the default configuration, named as run_bench.py names it."""
    k = meta.get("default_knobs", {})
    return (f"d{k.get('FXL_DEPTH_BITS', 16)}-r{k.get('FXL_RECIP_METHOD', 0)}"
            f"-sp{k.get('FXL_SUBPIXEL_BITS', 4)}-t{k.get('FXL_TRIG_TABLE_BITS', 8)}")


ROOT = Path(__file__).resolve().parents[2]

M0_HZ = 48e6
M4_HZ = 168e6
SPI_HZ = 62.5e6


def load(p: Path) -> Optional[Any]:
    """A JSON file, or a file of JSON lines (returned as a list)."""
    try:
        text = p.read_text()
    except OSError:
        return None
    try:
        return json.loads(text)
    except ValueError:
        try:
            return [json.loads(line) for line in text.splitlines() if line.strip()]
        except ValueError:
            return None


def mi(n: Optional[float]) -> str:
    """Instructions in millions, 3 significant digits."""
    if n is None:
        return "-"
    return f"{n / 1e6:.3g} M"


def num(v: Any, nd: int = 2) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return f"{v:,}"
    if isinstance(v, float):
        return f"{v:.{nd}f}"
    return str(v)


def pf(ok: Optional[bool]) -> str:
    return "-" if ok is None else ("**pass**" if ok else "**FAIL**")


def table(head: list[str], rows: list[list[Any]], align: Optional[str] = None) -> str:
    al = align or ("l" + "r" * (len(head) - 1))
    sep = ["---:" if a == "r" else "---" for a in al]
    out = ["| " + " | ".join(head) + " |", "| " + " | ".join(sep) + " |"]
    for r in rows:
        out.append("| " + " | ".join(str(c) for c in r) + " |")
    return "\n".join(out)


def xfer_ms(w: int, h: int, bpp: int = 16, hz: float = SPI_HZ) -> float:
    return w * h * bpp / hz * 1e3


COST_TIE = 0.005   # instruction counts within 0.5% count as equal cost


def dominates(q: tuple[float, ...], p: tuple[float, ...], tie: float = COST_TIE) -> bool:
    """q dominates p (lower is better everywhere; coordinate 0 is the cost, where counts within
    `tie` of each other are equal): q is no worse anywhere and better somewhere."""
    cq, cp = q[0], p[0]
    cost_le = cq <= cp * (1 + tie)
    cost_lt = cq < cp * (1 - tie)
    err_le = all(b <= a for a, b in zip(p[1:], q[1:]))
    err_lt = any(b < a for a, b in zip(p[1:], q[1:]))
    return cost_le and err_le and (cost_lt or err_lt)


def pareto(points: Sequence[tuple[float, ...]], tie: float = COST_TIE) -> list[int]:
    """Indices of the points no other point dominates."""
    return [i for i, p in enumerate(points)
            if not any(dominates(q, p, tie) for j, q in enumerate(points) if j != i)]



def link_goal_cells(goal: str, slow: Dict[str, Any]) -> Tuple[str, str]:
    """The goal and result cells of one link goal of bench_link.py, from its 921600-baud row."""
    if goal.startswith("upload") and "upload_share_of_raw" in slow:
        return ">= 90% of the raw byte rate", f"{100 * float(slow['upload_share_of_raw']):.1f}%"
    if goal.startswith("matrix") and "matrix_updates_per_s" in slow:
        return ">= 500 matrix updates/s", f"{float(slow['matrix_updates_per_s']):,.0f}/s"
    return "", ""

class Report:
    def __init__(self, d: Path) -> None:
        self.dir = d
        self.md: list[str] = []
        self.plots: list[str] = []
        self.render = load(d / "render_results.json")
        self.math = load(d / "math_results.json")
        self.link = load(d / "link_results.json")
        self.anim = load(d / "anim_results.json")
        self.stress = load(ROOT / "build" / "stress" / "stress.json")
        self.stages = load(ROOT / "tests" / "emu" / "stage_results.json")
        self.headline: list[list[Any]] = []
        self.default_front: dict[str, Any] = {}
        self.recommend: list[dict[str, Any]] = []

    def h(self, s: str) -> None:
        self.md.append(s)

    # ------------------------------------------------------------------ renderer parts
    def method(self) -> None:
        m = (self.render or {}).get("meta", {})
        self.h("## How it was measured\n")
        self.h(f"- Commit `{m.get('commit', '?')}`{' (with uncommitted changes)' if m.get('tree_dirty') else ''}, "
               f"{m.get('date_utc', '?')}, on {m.get('machine', {}).get('cpu', '?')} "
               f"({m.get('machine', {}).get('cores', '?')} cores, {m.get('machine', {}).get('system', '?')}).")
        self.h(f"- Host: `{m.get('host_cc', '?')}`, flags `{m.get('host_cflags', '?')}`; "
               f"`{m.get('valgrind', '?')}`.")
        self.h(f"- Cortex-M: `{m.get('arm_cc', '?')}`, flags `{m.get('arm_cflags', '?')}` plus per core: "
               + "; ".join(f"{k} `{v}`" for k, v in m.get("arm_cpu_flags", {}).items())
               + f"; counted with unicorn {m.get('unicorn', '?')} (tests/emu/ucount.py).")
        self.h(f"- Default configuration: " + ", ".join(f"`{k}={v}`" for k, v in m.get("default_knobs", {}).items())
               + ", perspective exact, RGB565 (big-endian, as sent to SPI panels), one full-height band.")
        self.h("- **Host instructions per frame**: callgrind on the frame function "
               f"`{m.get('frame_function', 'fxl_render_frame')}` (the float baseline: `fxf_render_frame`), "
               "with counts zeroed just before the measured frame, so the total is exactly one frame: "
               "clears, all stages and the flush callback (which only counts bytes). To reproduce a row:\n\n"
               "  ```sh\n  make bench-render   # builds build/bench/host/<config>/render_bench\n"
               "  valgrind --tool=callgrind --toggle-collect=fxl_render_frame \\\n"
               f"      build/bench/host/{default_dir(m)}/render_bench --scene large12 --size 320x240\n  ```\n")
        if m.get("build_host_default"):
            self.h(f"- The default host program as one compiler command (run_bench.py builds the same objects "
                   f"once per configuration and links them): `{m['build_host_default']}`; the Cortex-M0 image: "
                   f"`{m.get('build_m0_default', '')}`.")
        if self.render and self.render.get("cpu_seconds"):
            self.h(f"- This run of `run_bench.py` took {self.render.get('seconds')} s wall and "
                   f"{self.render.get('cpu_seconds')} s of CPU (all processes; load average at the end "
                   f"{', '.join(f'{x:.1f}' for x in self.render.get('load_average', []))}).")
        self.h("- **Wall time**: the same program natively (`--wall 15`), median of the frames; the machine "
               "is shared, so wall times are indicative only.")
        self.h("- **Cortex-M0/M3/M4 instructions per frame**: exact counts under unicorn of one `arm_frame()` "
               "call of `build/bench/arm/<cpu>/<config>/bench.elf` (`tests/bench/arm/`), callees and libgcc "
               "helpers included; the image is checked to be the same as on the host (checksum). "
               "Instructions, not cycles: on a Cortex-M0 loads and stores take 2 cycles and taken branches 3.")
        self.h("- **Error**: the frame rendered as RGB888 against the double-precision reference rasterizer "
               "of `tests/ref/` (GL conventions): PSNR over the whole frame; mismatch = covered pixels "
               "differing by more than 2 levels in a channel, raw and after allowing 1-pixel edge shifts "
               "(a pixel is excused when a reference pixel within 1 px matches it); vertex error = distance "
               "between the renderer's screen positions and the exact double projection of the same "
               "Q16.16 inputs (in px).")
        notes = (self.render or {}).get("notes", [])
        if notes:
            self.h("\nNotes from this run:\n")
            for n in notes:
                self.h(f"- {n}")
        self.h("")

    def scenes(self) -> None:
        rows = (self.render or {}).get("scenes")
        if not rows:
            self.h("## Scenes\n\nNot measured in this run.\n")
            return
        self.h("## Scenes at 128x64, 240x240 and 320x240 (default configuration)\n")
        self.h("Measured: host instructions with callgrind on `fxl_render_frame` (`render_bench --scene S "
               "--size WxH`, default build; each row's exact command is in render_results.json, key `cmd`); "
               "wall time natively, median of 15 full redraws; error against the double reference at RGB888 "
               "(see [How it was measured](#how-it-was-measured)). The first nine scenes are the scene set of "
               "`tests/scenes/`, the last three are made for the goals (`tests/bench/bench_scenes.c`).\n")
        self.h(table(["scene", "size", "host instr/frame", "wall ms (median)", "wall ms (min)", "pixels written", "vertex err max px",
                      "vertex err mean px", "mismatch %", "mismatch % (edges allowed)", "PSNR dB"],
                     [[r["scene"], f"{r['w']}x{r['h']}", mi(r["host_instr"]), num(r.get("wall_ms"), 3),
                       num(r.get("wall_min_ms"), 3),
                       num((r.get("stats") or {}).get("pixels_written")),
                       num(r.get("vert_err_max_px"), 4), num(r.get("vert_err_mean_px"), 4),
                       num(r.get("mismatch_pct"), 3), num(r.get("mismatch_edge_pct"), 3), num(r.get("psnr_db"), 1)]
                      for r in rows]))
        self.h("")

    def goals(self) -> None:
        g = (self.render or {}).get("goals")
        if not g:
            return
        self.h("## Speed goals (host instructions per frame, 320x240, depth + Gouraud, clears included)\n")
        self.h("Measured: callgrind on `fxl_render_frame`, one full redraw (clears, every stage, flush), "
               "default build, RGB565. The peer figures are the goals' comparison numbers, not measured here.\n")
        self.h(table(["goal", "limit", "peer", "Fixel", "result"],
                     [[x["goal"], mi(x["limit"]), mi(x["peer"]), mi(x["host_instr"]), pf(x["pass"])] for x in g],
                     "lrrrl"))
        self.h("")
        for x in g:
            self.headline.append([x["goal"], f"<= {mi(x['limit'])} host instr (peer {mi(x['peer'])})",
                                  mi(x["host_instr"]), pf(x["pass"])])

    def grid(self) -> None:
        rows = (self.render or {}).get("grid")
        if not rows:
            self.h("## Run time against error\n\nNot measured in this run.\n")
            return
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        self.h("## Run time against error\n")
        self.h("Every scene at 320x240 with subpixel bits 0/2/4/6/8 x depth 16/32 x perspective exact/span-16/affine, "
               "plus the sin/cos table at 6 and 10 bits and the Newton-Raphson reciprocal (each from the default). "
               "Cortex-M counts are for the points that change one knob from the default. "
               "`*` marks the default; `F` marks points on the Pareto front: no other point has fewer or equal "
               "host instructions (counts within 0.5% are equal), no more depth-buffer memory (2 or 4 bytes "
               "a pixel: 32-bit depth buys precision that these error measures do not see, at twice the "
               "memory) and no worse vertex error (mean and max), mismatch and PSNR, and is better in one of them. The plot shows instructions against one error measure; the dashed line is "
               "the front of that projection.\n")
        has_img = any(r.get("psnr_db") is not None for r in rows)
        err_key = "mismatch_edge_pct" if has_img else "vert_err_mean_px"
        err_name = "mismatch % (edges allowed)" if has_img else "mean vertex error (px)"
        scenes = sorted({r["scene"] for r in rows})
        for s in scenes:
            rs = [r for r in rows if r["scene"] == s]
            pts = [(r["host_instr"], r.get(err_key) or 0.0) for r in rs]
            # On the front: not dominated in (host instructions, every error measure), so a
            # configuration that is cheaper but worse in any error does not push another off.
            # Depth-buffer bytes per pixel are a cost too: 32-bit depth doubles that memory for a
            # precision none of the image measures sees, so it cannot dominate 16-bit depth.
            full = [(r["host_instr"], r.get("vert_err_mean_px") or 0.0, r.get("vert_err_max_px") or 0.0,
                     r.get("mismatch_edge_pct") or 0.0, -(r.get("psnr_db") or 0.0),
                     (r["knobs"].get("FXL_DEPTH_BITS") or 16) / 8.0) for r in rs]
            front = set(pareto(pts))
            front2 = set(pareto(full))
            d = [i for i, r in enumerate(rs) if r.get("default")]
            on = bool(d) and d[0] in front2
            dominators = []
            if d and not on:
                p0 = full[d[0]]
                dominators = [i for i, q in enumerate(full) if i != d[0] and dominates(q, p0)]
            self.default_front[s] = {"on_front": on, "error": "host instructions and depth-buffer bytes vs vertex error "
                                     "(mean, max), mismatch % (edges allowed) and PSNR",
                                     "dominated_by": [{"knobs": rs[i]["knobs"], "persp": rs[i]["persp"]}
                                                      for i in dominators]}
            fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
            panels = [("PSNR dB against the double reference (higher is better)",
                       [r.get("psnr_db") or 0.0 for r in rs], False),
                      ("mean vertex error px (lower is better)", [r.get("vert_err_mean_px") or 0.0 for r in rs], True)]
            for ax, (label, ys, logy) in zip(axes, panels):
                for i, r in enumerate(rs):
                    c = {"exact": "tab:blue", "span-16": "tab:orange", "affine": "tab:green"}[r["persp"]]
                    mk = "o" if r["knobs"].get("FXL_DEPTH_BITS") == 16 else "s"
                    onf = i in front2
                    ax.scatter(r["host_instr"] / 1e6, ys[i], c=c, marker=mk, s=46 if onf else 22,
                               edgecolors="k" if onf else "none", zorder=3)
                    if r.get("default"):
                        ax.scatter(r["host_instr"] / 1e6, ys[i], marker="*", s=220, facecolors="none",
                                   edgecolors="red", zorder=4)
                        ax.annotate("default", (r["host_instr"] / 1e6, ys[i]), textcoords="offset points",
                                    xytext=(8, 6), fontsize=8, color="red")
                    if r["persp"] == "exact" and r["knobs"].get("FXL_DEPTH_BITS") == 16 and r.get("one_knob", True):
                        ax.annotate(f"sp{r['knobs']['FXL_SUBPIXEL_BITS']}", (r["host_instr"] / 1e6, ys[i]),
                                    textcoords="offset points", xytext=(-14, -11), fontsize=6)
                if logy:
                    ax.set_yscale("log")
                ax.set_xlabel("host instructions per frame (M, callgrind)")
                ax.set_ylabel(label)
                ax.grid(alpha=0.3)
            fig.suptitle(f"{s} at 320x240: blue exact, orange span-16, green affine perspective; o depth 16, "
                         f"s depth 32; black edge = Pareto front (all measures); sp = subpixel bits", fontsize=8)
            fig.tight_layout()
            name = f"pareto_{s}.png"
            fig.savefig(self.dir / name, dpi=110)
            plt.close(fig)
            self.plots.append(name)
            self.h(f"### {s}\n\n![{s}]({name})\n")
            self.h(f"Default on the Pareto front (instructions and depth memory against every error measure): **{'yes' if on else 'no'}**"
                   + ("" if on else " — dominated by " + "; ".join(
                       f"subpixel {x['knobs']['FXL_SUBPIXEL_BITS']}, depth {x['knobs']['FXL_DEPTH_BITS']}, "
                       f"{x['persp']}, trig {x['knobs']['FXL_TRIG_TABLE_BITS']}, recip {x['knobs']['FXL_RECIP_METHOD']}"
                       for x in self.default_front[s]["dominated_by"][:4])) + ".\n")
            rs_sorted = sorted(range(len(rs)), key=lambda i: rs[i]["host_instr"])
            self.h(table(["subpixel", "depth", "persp", "trig bits", "recip", "host instr", "M0 instr", "M3 instr",
                          "vertex err mean px", "vertex err max px", "mismatch %", "mismatch % (edges)", "PSNR dB", ""],
                         [[rs[i]["knobs"]["FXL_SUBPIXEL_BITS"], rs[i]["knobs"]["FXL_DEPTH_BITS"], rs[i]["persp"],
                           rs[i]["knobs"]["FXL_TRIG_TABLE_BITS"], ["exact", "NR"][rs[i]["knobs"]["FXL_RECIP_METHOD"]],
                           mi(rs[i]["host_instr"]), mi(rs[i].get("m0_instr")), mi(rs[i].get("m3_instr")),
                           num(rs[i].get("vert_err_mean_px"), 4), num(rs[i].get("vert_err_max_px"), 4),
                           num(rs[i].get("mismatch_pct"), 3), num(rs[i].get("mismatch_edge_pct"), 3),
                           num(rs[i].get("psnr_db"), 1),
                           ("*" if rs[i].get("default") else "") + ("F" if i in front2 else "")]
                          for i in rs_sorted]))
            self.h("")
        # Configurations that dominate the default in every grid scene: the candidates for a new default.
        keyset = None
        for v in self.default_front.values():
            keys = {json.dumps([x["knobs"], x["persp"]], sort_keys=True) for x in v["dominated_by"]}
            keyset = keys if keyset is None else keyset & keys
        cands = [json.loads(k) for k in sorted(keyset or [])]
        by_cost = []
        for k, p in cands:
            tot = sum(r["host_instr"] for r in rows if r["knobs"] == k and r["persp"] == p)
            by_cost.append((tot, k, p))
        by_cost.sort(key=lambda x: x[0])
        self.recommend = [{"knobs": k, "persp": p, "host_instr_sum": t} for t, k, p in by_cost]
        if not all(v["on_front"] for v in self.default_front.values()):
            self.h("### The default and the front\n")
            if by_cost:
                best = by_cost[0]
                self.h("The default is not on the front in every scene. Configurations that dominate it in "
                       "**every** grid scene (host instructions at most 0.5% above the default's, no worse in any "
                       "error measure, better in one), cheapest first:\n")
                self.h(table(["subpixel", "depth", "persp", "trig bits", "recip", "host instr, sum over the grid scenes"],
                             [[k["FXL_SUBPIXEL_BITS"], k["FXL_DEPTH_BITS"], p, k["FXL_TRIG_TABLE_BITS"],
                               ["exact", "NR"][k["FXL_RECIP_METHOD"]], mi(t)] for t, k, p in by_cost]))
                self.h(f"\nRecommended default: subpixel bits {best[1]['FXL_SUBPIXEL_BITS']}, depth "
                       f"{best[1]['FXL_DEPTH_BITS']}, perspective {best[2]} (trig {best[1]['FXL_TRIG_TABLE_BITS']}, "
                       f"reciprocal {['exact', 'Newton-Raphson'][best[1]['FXL_RECIP_METHOD']]}). More subpixel bits "
                       "shrink the guard band (FXL_GUARD_PX = 2^(20 - bits) - FXL_MAX_DIM), so more triangles are "
                       "clipped exactly in clip space; the scenes here include near-plane and off-screen geometry.\n")
            else:
                self.h("The default is not on the front in every scene, and no single configuration dominates "
                       "it in all of them; the per-scene tables name the points that dominate it.\n")
        allon = all(v["on_front"] for v in self.default_front.values())
        self.headline.append(["default configuration on the Pareto front (instructions and depth memory vs error)",
                              "every grid scene", ", ".join(f"{k}: {'yes' if v['on_front'] else 'no'}"
                                                            for k, v in self.default_front.items()),
                              pf(allon)])

    def floats(self) -> None:
        rows = (self.render or {}).get("float")
        if not rows:
            return
        self.h("## Fixed point against float\n")
        self.h("The float baseline is **not** Fixel built with float: it is a float implementation of the "
               "same pipeline stages in `tests/bench/float/` (vertex transform with per-vertex diffuse "
               "lighting, near-plane clipping, perspective division, viewport, backface culling, scanline "
               "setup with the top-left rule, perspective-correct Gouraud spans with a 16-bit depth buffer "
               "into RGB565; no bands, dirty rectangles or textures), timed with `fxf_render_frame`. "
               "Soft-float on the Cortex-M0 (`-mfloat-abi=soft`, libgcc helpers), the FPU on the Cortex-M4F "
               "(`-mfpu=fpv4-sp-d16 -mfloat-abi=hard`); Fixel on the M4 is the same fixed-point code "
               "(it uses no float). 240x240, default configuration. PSNR: each image against the double "
               "reference (the float baseline writes RGB565, so its PSNR includes that quantization; Fixel's is "
               "measured at RGB888).\n")
        self.h(table(["scene", "host fixed", "host float", "M0 fixed", "M0 soft-float", "M0 float/fixed",
                      "M4 fixed", "M4F float", "M4F float/fixed", "wall fixed ms", "wall float ms",
                      "PSNR fixed dB", "PSNR float dB"],
                     [[r["scene"], mi(r["host_fixed"]), mi(r["host_float"]), mi(r["m0_fixed"]), mi(r["m0_float"]),
                       f"{r['m0_float'] / r['m0_fixed']:.2f}x", mi(r["m4_fixed"]), mi(r["m4f_float"]),
                       f"{r['m4f_float'] / r['m4_fixed']:.2f}x", num(r["wall_fixed_ms"], 3), num(r["wall_float_ms"], 3),
                       num(r.get("psnr_fixed"), 1), num(r.get("psnr_float"), 1)]
                      for r in rows]))
        self.h("")
        ratios = [r["m0_float"] / r["m0_fixed"] for r in rows]
        self.headline.append(["Cortex-M0: instructions of the soft-float baseline / Fixel (above 1: Fixel is faster)",
                              ", ".join(r["scene"] for r in rows) + " at 240x240",
                              ", ".join(f"{x:.1f}x" for x in ratios), "-"])
        r4 = [r["m4f_float"] / r["m4_fixed"] for r in rows]
        self.headline.append(["Cortex-M4F: instructions of the FPU float baseline / Fixel (below 1: float is faster)",
                              ", ".join(r["scene"] for r in rows) + " at 240x240",
                              ", ".join(f"{x:.2f}x" for x in r4), "-"])

    def features(self) -> None:
        rows = (self.render or {}).get("features")
        if not rows:
            return
        self.h("## Per-feature cost\n")
        self.h("Measured: callgrind on `fxl_render_frame` and Cortex-M0 counts under unicorn, full redraws. "
               "`build` rows: the default build with the feature compiled in but unused by the scene, against a "
               "build with the switch at 0; the goal is < 1% (host and Cortex-M0). `runtime` rows: the cost of "
               "using the feature (on minus off, relative to off). 320x240.\n")
        self.h(table(["feature", "kind", "scene", "what", "host on", "host off", "host %", "M0 on", "M0 off", "M0 %", "< 1%"],
                     [[r["feature"], r["kind"], r["scene"], r["note"], mi(r["host_on"]), mi(r["host_off"]),
                       f"{r['host_pct']:+.2f}", mi(r["m0_on"]), mi(r["m0_off"]), f"{r['m0_pct']:+.2f}", pf(r["pass"])]
                      for r in rows], "llllrrrrrrl"))
        self.h("")
        self.h("Perspective correction, the kinds of culling (back-face, front-face, object bounding sphere; "
               "triangles outside the frustum are rejected by their outcodes, which the clipper needs anyway) "
               "and the dirty rectangles themselves have no compile-time switch (fixel_config.h), so there is "
               "no build without them to compare with; for them the table shows the run-time cost of using "
               "them (the dirty rectangles' per-object change tracking has one, FXL_TRACK_OBJECTS, and is a "
               "`build` row). The "
               "perspective modes are separate span kernels (`fxl__k<format>_<a|e|s>_...`) chosen once per "
               "triangle, so a scene drawn affine runs no perspective code.\n")
        self.h("How robust the `build` rows are: instruction counts are exact and repeatable (callgrind and "
               "unicorn count executed instructions; the same binary gives the same count every run, and "
               "code placement or alignment does not change it, only cycles). A `build` row compares two "
               "binaries, so a difference is real executed code, but the compiler may inline or schedule "
               "the two differently; where it lands is shown per function (host, exclusive instructions, "
               "with minus without):\n")
        b = [r for r in rows if r["kind"] == "build"]
        if b and any(r.get("host_fn_delta") for r in b):
            self.h(table(["feature", "scene", "host difference", "largest differences per function"],
                         [[r["feature"], r["scene"], f"{r['host_on'] - r['host_off']:+,}",
                           ", ".join(f"`{k}` {v:+,}" for k, v in (r.get("host_fn_delta") or {}).items()) or "-"]
                          for r in b], "llrl"))
            self.h("")
        if b:
            self.headline.append(["disabled feature costs < 1% against a build without it",
                                  ", ".join(dict.fromkeys(r["feature"].split(" (")[0] for r in b)),
                                  "max " + f"{max(max(abs(r['host_pct']), abs(r['m0_pct'])) for r in b):.2f}%",
                                  pf(all(r["pass"] for r in b))])

    def dirty(self) -> None:
        rend = self.render or {}
        rows = rend.get("dirty_rows") or ([rend["dirty"]] if rend.get("dirty") else [])
        if not rows:
            return
        what = {"move": "static background (floor + wall, 384 Gouraud triangles, depth-tested, covering "
                        "the screen) + small cube",
                "moveclear": "the same cube over the cleared background (no background geometry)"}
        self.h("## Small moving object over a static 320x240 background (dirty rectangles)\n")
        self.h("Goal (issue 6): with a small moving object over a static 320x240 background, a frame costs "
               "<= 10% of a full redraw and flushes <= 10% of the bytes. Scene `move` is that case: a floor "
               "and a back wall (240 + 144 Gouraud triangles, depth-tested) cover every pixel, and a cube of "
               "about 16 px moves about 2.5 px per frame in front of them (`tests/bench/bench_scenes.c`). "
               "Scene `moveclear` is the same cube over the cleared background, where a full redraw is "
               "little more than a clear. Measured: the second frame (the cube moved since the first) against "
               "a full redraw of the same frame (`fxl_renderer_invalidate` first), host instructions with "
               "callgrind (`render_bench --scene move --move`, and without `--move` for the full redraw), "
               "Cortex-M0 exact counts under unicorn; bytes are what the flush callback received.\n")
        body = []
        for d in rows:
            sf, sfull = d.get("stats_frame") or {}, d.get("stats_full") or {}
            body.append([f"`{d.get('scene', 'move')}`: {what.get(d.get('scene', 'move'), '')}",
                         mi(d["host_frame"]), mi(d["host_full"]), f"{d['cost_pct']:.1f}%",
                         mi(d["m0_frame"]), mi(d["m0_full"]), f"{d['m0_cost_pct']:.1f}%",
                         num(d["bytes_frame"]), num(d["bytes_full"]), f"{d['bytes_pct']:.1f}%",
                         num(sf.get("pixels_cleared")), num(sf.get("dirty_count")), pf(d["pass"])])
        self.h(table(["scene", "host frame", "host full", "host %", "M0 frame", "M0 full", "M0 %",
                      "bytes frame", "bytes full", "bytes %", "pixels cleared (frame)", "dirty rects",
                      "result (<= 10% each)"], body, "lrrrrrrrrrrrl"))
        self.h("")
        d = rows[0]
        sf, sfull = d.get("stats_frame") or {}, d.get("stats_full") or {}
        m0s, m0full = d.get("m0_stats_frame") or {}, d.get("m0_stats_full") or {}
        stages = ("time_transform", "time_setup", "time_raster", "time_flush")
        names = {"time_transform": "transform (object culling, vertices)", "time_setup":
                 "setup (clipping, culling, binning)", "time_raster": "raster (clears and spans)",
                 "time_flush": "flush callback"}
        if m0s and all(k in m0s for k in stages):
            self.h(f"Where the `{d.get('scene')}` frames go on Cortex-M0 (the renderer's stage clock fed with the "
                   "exact count), share of the full redraw:\n")
            self.h(table(["stage", "moving frame M0", "full redraw M0", "share of the full redraw"],
                         [[names[k], mi(m0s[k]), mi(m0full.get(k)),
                           f"{100.0 * m0s[k] / max(d['m0_full'], 1):.1f}%"] for k in stages]))
            self.h("")
        fns = [("host, moving frame", d.get("host_functions_frame") or {}),
               ("Cortex-M0, moving frame", d.get("m0_functions_frame") or {})]
        for label, f in fns:
            if f:
                top = list(f.items())[:10]
                self.h(f"Per function ({label}, exclusive instructions, top {len(top)}): "
                       + ", ".join(f"`{k}` {v:,}" for k, v in top) + ".\n")
        full_px = sfull.get("pixels_cleared") or 0
        if sf and full_px and d["cost_pct"] > 10:
            clear_row = next((r for r in rows if r.get("scene") == "moveclear"), None)
            tr = (m0s.get("time_transform", 0) + m0s.get("time_setup", 0)) if m0s else None
            if sf.get("pixels_cleared", 0) >= full_px:
                self.h(f"What the moving frame still pays for: everything. Its dirty rectangles cover the whole "
                       f"screen ({num(sf.get('pixels_cleared'))} of {num(full_px)} pixels cleared, "
                       f"{num(sf.get('pixels_written'))} written), because the renderer marks every drawn "
                       "object's screen rectangle dirty in every frame (this frame's and the last frame's), "
                       "whether the object changed or not, and the static floor and wall cover the screen. "
                       "So the frame is a full redraw, and the raster of the background dominates it.\n")
            else:
                share = (f" (transform and setup {mi(tr)}, {100.0 * tr / max(d['m0_full'], 1):.1f}% of the full "
                         "redraw on Cortex-M0; raster "
                         f"{mi(m0s.get('time_raster'))}, {100.0 * m0s.get('time_raster', 0) / max(d['m0_full'], 1):.1f}%)"
                         if tr is not None else "")
                self.h(f"What the moving frame still pays for: it clears {num(sf.get('pixels_cleared'))} of "
                       f"{num(full_px)} pixels; the rest is transforming and setting up every object and "
                       f"drawing the dirty rectangles{share}. Reusing the transformed vertices and triangle "
                       "records of unchanged objects would remove the fixed part.\n")
            est = ""
            full_dirty = sf.get("pixels_cleared", 0) >= full_px
            if tr is not None and d["m0_full"] and full_dirty:
                est = (f" With that change the frame would still transform, clip and bin every object "
                       f"(measured above: {mi(tr)} on Cortex-M0, {100.0 * tr / d['m0_full']:.1f}% of the full "
                       "redraw)")
                cm = (clear_row or {}).get("m0_stats_frame") or {}
                if clear_row and cm.get("time_raster") is not None and m0full.get("time_raster"):
                    cf = clear_row.get("stats_frame") or {}
                    frac = (cf.get("pixels_cleared") or 0) / full_px
                    bg = m0full["time_raster"] * frac
                    total = tr + cm["time_raster"] + bg
                    est += (f" and draw only the cube's old and new rectangles ({num(cf.get('pixels_cleared'))} "
                            f"pixels in `moveclear`, {100.0 * frac:.2f}% of the screen, "
                            f"{num(clear_row.get('bytes_frame'))} bytes flushed, "
                            f"{100.0 * (clear_row.get('bytes_frame') or 0) / max(d['bytes_full'], 1):.1f}% of the "
                            "bytes). Estimate, not a measurement: transform and setup as measured + the cube's "
                            f"raster in `moveclear` ({mi(cm['time_raster'])}) + the background's share of the full "
                            f"raster for that area ({mi(bg)}) = {mi(total)}, about "
                            f"{100.0 * total / d['m0_full']:.0f}% of the full redraw on Cortex-M0, under the goal")
                est += (". Reusing the transformed vertices and triangle records of unchanged objects "
                        "(skipping their transform and setup) would remove most of the remaining fixed part.")
            if full_dirty:
                self.h("What the renderer needs for the goal (fxl_render_frame, pipeline.c): per-object change "
                       "tracking. It must remember, per object, last frame's screen rectangle and what it was "
                       "drawn from (mesh, material and skin pointers, model matrix), and build the dirty set from "
                       "the old and new rectangles of the objects that changed, appeared or disappeared only; "
                       "a change of the camera, lights, ambient, clear colour or object count still redraws "
                       "everything. Triangles of unchanged objects that overlap a dirty rectangle are still "
                       "drawn clipped to it (as now), so the image stays the same as a full redraw." + est + "\n")
        if sf and full_px and d["cost_pct"] <= 10 and m0s and all(k in m0s for k in stages):
            tr = m0s["time_transform"] + m0s["time_setup"]
            self.h(f"What the moving frame pays for: only the cube's old and new pixels are cleared, drawn and "
                   f"flushed ({num(sf.get('pixels_cleared'))} of {num(full_px)} pixels cleared, "
                   f"{num(d['bytes_frame'])} bytes); every object is still transformed, clipped and binned "
                   f"({mi(tr)} on Cortex-M0, {100.0 * tr / max(d['m0_full'], 1):.1f}% of the full redraw), and the "
                   f"raster of the dirty rectangles is {mi(m0s['time_raster'])} "
                   f"({100.0 * m0s['time_raster'] / max(d['m0_full'], 1):.1f}%). Reusing the transformed vertices "
                   "and triangle records of unchanged objects would remove most of the fixed part.\n")
        mc = next((r for r in rows if r.get("scene") == "moveclear"), None)
        if mc:
            self.h(f"`moveclear` ({mc['cost_pct']:.0f}% host, {mc['m0_cost_pct']:.0f}% M0) is not the goal's case: "
                   "its full redraw is a clear of the screen plus the cube, and its moving frame still draws the "
                   "cube and clears its old and new rectangles, so the ratio compares the cube's own cost with a "
                   "clear. Its byte count shows what the dirty rectangles flush when nothing else is dirty.\n")
        self.headline.append(["small moving object over a static 320x240 background (move): frame cost and "
                              "bytes vs full redraw", "<= 10% each",
                              f"{d['cost_pct']:.1f}% host, {d['m0_cost_pct']:.1f}% M0, {d['bytes_pct']:.1f}% bytes",
                              pf(d["pass"])])

    def bands(self) -> None:
        rows = (self.render or {}).get("bands")
        if not rows:
            return
        self.h("## Bands\n")
        self.h("Band heights 1, 8, 16, 32 rows against one full-height band (320x240); goal: 8-row bands add <= 15%. "
               "Measured: callgrind (`render_bench --band N`) and Cortex-M0 counts under unicorn; the image "
               "column compares the frame the flush callback delivered with the full-frame one, pixel for pixel.\n")
        self.h(table(["scene", "band rows", "bands", "host instr", "host +%", "M0 instr", "M0 +%",
                      "image equals the full-frame one"],
                     [[r["scene"], r["band"], num(r.get("bands_drawn")), mi(r["host_instr"]), f"{r['host_pct']:+.1f}",
                       mi(r["m0_instr"]), f"{r['m0_pct']:+.1f}", num(r.get("same_image"))] for r in rows]))
        self.h("")
        b8 = [r for r in rows if r["band"] == 8]
        if b8:
            worst = max(max(r["host_pct"], r["m0_pct"]) for r in b8)
            self.headline.append(["8-row bands against the full frame", "<= +15%", f"{worst:+.1f}% (worst)",
                                  pf(worst <= 15)])

    def fps(self) -> None:
        rows = (self.render or {}).get("fps")
        if not rows:
            return
        xm = xfer_ms(240, 240)
        self.h("## Frames per second on real chips (estimate)\n")
        self.h(f"From exact instruction counts at 240x240, assuming one instruction per cycle (an upper bound: "
               f"loads, stores and taken branches take more on a Cortex-M0). Panel transfer: 240x240 RGB565 at "
               f"62.5 MHz SPI = {xm:.1f} ms per full frame ({1e3 / xm:.0f} FPS at most). "
               "'serial' adds the transfer to the render time; 'overlapped' assumes DMA sends one band "
               "while the next is drawn (FPS = min of the two rates).\n")
        out = []
        for r in rows:
            t0 = r["m0_instr"] / M0_HZ * 1e3
            t4 = r["m4_instr"] / M4_HZ * 1e3
            out.append([r["scene"], mi(r["m0_instr"]), f"{t0:.1f}", f"{1e3 / t0:.1f}", f"{1e3 / (t0 + xm):.1f}",
                        f"{min(1e3 / t0, 1e3 / xm):.1f}",
                        mi(r["m4_instr"]), f"{t4:.2f}", f"{1e3 / t4:.1f}", f"{1e3 / (t4 + xm):.1f}",
                        f"{min(1e3 / t4, 1e3 / xm):.1f}"])
        self.h(table(["scene", "M0 instr", "M0 48 MHz ms", "FPS", "FPS serial", "FPS overlapped",
                      "M4 instr", "M4 168 MHz ms", "FPS", "FPS serial", "FPS overlapped"], out))
        self.h("")

    def goal1000(self) -> None:
        g = (self.render or {}).get("goal1000")
        if not g:
            return
        self.h("## Goal: a lit, Gouraud-shaded, depth-tested 1,000-triangle scene at 240x240 in <= 1.6 M Cortex-M0 instructions\n")
        self.h(f"Scene `lit1000` (four overlapping spheres of 250 triangles, one directional light plus ambient, "
               f"back-face culling): **{mi(g['m0_instr'])}** Cortex-M0 instructions per frame, "
               f"{pf(g['pass'])} ({g['m0_instr'] / g['limit'] * 100:.0f}% of the budget; "
               f"{M0_HZ / g['m0_instr']:.1f} FPS at 48 MHz and 1 instruction per cycle). Cortex-M3: {mi(g['m3_instr'])}.\n")
        st = g["m0_stages"]
        tot = sum(st.values()) or 1
        names = {"time_transform": "object culling, vertex transform, lighting",
                 "time_setup": "clipping, triangle culling, binning",
                 "time_raster": "clears and spans", "time_flush": "flush callback"}
        self.h("Per stage (the renderer's stage clock fed with the exact instruction count):\n")
        self.h(table(["stage", "what", "M0 instr", "share", "M3 instr"],
                     [[k.replace("time_", ""), names[k], mi(v), f"{100.0 * v / tot:.0f}%", mi(g["m3_stages"][k])]
                      for k, v in st.items()]))
        s = g.get("stats", {})
        self.h(f"\nWork: {num(s.get('vertices_transformed'))} vertices, {num(s.get('tris_in'))} triangles in, "
               f"{num(s.get('tris_culled_backface'))} back faces culled, {num(s.get('tris_binned'))} binned, "
               f"{num(s.get('pixels_tested'))} pixels tested, {num(s.get('pixels_written'))} written, "
               f"{num(s.get('pixels_cleared'))} cleared.\n")
        mf = g.get("m0_functions", {})
        if mf:
            helpers = {k: v for k, v in mf.items() if k.startswith("__")}
            self.h("Where the Cortex-M0 instructions go (exclusive instructions per function in the measured "
                   "frame, top 25; names starting with `__` are libgcc helpers: 64-bit multiply `__muldi3`, "
                   "64-bit divide `__udivmoddi4`/`__divdi3`, ...):\n")
            self.h(table(["function", "M0 instr", "share"],
                         [[f"`{k}`", num(v), f"{100.0 * v / g['m0_instr']:.1f}%"] for k, v in mf.items()]))
            self.h(f"\nlibgcc helpers among these: {mi(sum(helpers.values()))} "
                   f"({100.0 * sum(helpers.values()) / g['m0_instr']:.0f}% of the frame).\n")
            if not g["pass"]:
                big = max(st, key=lambda k: st[k])
                self.h(f"Where the rest goes: the goal is missed by {mi(g['m0_instr'] - g['limit'])}. The largest "
                       f"stage is {big.replace('time_', '')} ({100.0 * st[big] / tot:.0f}%); "
                       f"{100.0 * sum(helpers.values()) / g['m0_instr']:.0f}% of all instructions are libgcc's 64-bit "
                       "multiply and divide helpers, which the Cortex-M0 needs for every 64-bit product and "
                       "quotient (it has no SMULL and no divide instruction). The per-feature table shows the "
                       "perspective-correct interpolation (a division per pixel) as the largest single cost.\n")
        prof = g.get("host_profile", {}).get("functions", {})
        if prof:
            self.h("Host profile (callgrind, exclusive instructions per function, top 15):\n")
            self.h(table(["function", "host instr"], [[f"`{k}`", num(v)] for k, v in prof.items()]))
            self.h("")
        self.headline.append(["lit Gouraud depth-tested 1,000 triangles at 240x240 on Cortex-M0", "<= 1.6 M instr",
                              mi(g["m0_instr"]), pf(g["pass"])])

    def same(self) -> None:
        s = (self.render or {}).get("arm_matches_host")
        if s:
            self.h(f"Cortex-M images equal the host image (lit1000, 240x240, checksum of the colour buffer): "
                   f"**{'yes' if s['same'] else 'NO'}**.\n")

    # ------------------------------------------------------------------ other benchmarks
    def math_part(self) -> None:
        self.h("## Math micro-benchmark\n")
        if not self.math:
            self.h("`tests/bench/math_results.json` is missing.\n")
            return
        self.h("From `tests/bench/math_results.json` (tests/bench/bench_math.py; details in [MATH.md](MATH.md)); "
               f"{self.math.get('method', '')}. Mean instructions per call at -O2.\n")
        res = self.math.get("results", {})
        ops = sorted({op for v in res.values() for op in v})
        cols = [v for v in ("m0-o2", "m3-o2") if v in res]
        rows = []
        for op in ops:
            row = [op]
            for v in cols:
                e = res[v].get(op, {})
                row += [num(e.get("q16", {}).get("mean"), 1), num(e.get("float", {}).get("mean"), 1)]
            rows.append(row)
        head = ["operation"] + [f"{v} {k}" for v in cols for k in ("Q16.16", "soft-float")]
        self.h(table(head, rows))
        self.h("")

    def stages_part(self) -> None:
        d = self.stages
        if not isinstance(d, dict) or not isinstance(d.get("boards"), dict):
            self.generic("Board firmware per stage under QEMU", d, "tests/emu/stage_results.json")
            return
        self.h("## Board firmware per stage under QEMU\n")
        self.h("From `tests/emu/stage_results.json` (tests/emu/bench_stages.py, details in "
               "[STAGES.md](../emu/STAGES.md)): the unchanged board firmware under "
               f"`qemu-system-arm -icount`, {d.get('method', '')}; instructions per frame after the first "
               f"(mean of {d.get('frames', '?')} dirty-rectangle frames of a small moving scene).\n")
        rows = []
        for name, b in d["boards"].items():
            pf_ = b.get("per_frame", {})
            rows.append([name, b.get("panel", ""), num(pf_.get("t_transform")), num(pf_.get("t_setup")),
                         num(pf_.get("t_raster")), num(pf_.get("t_flush")), num(sum(pf_.values())),
                         num(b.get("pixels_written_per_frame")), num(b.get("bytes_flushed_per_frame"))])
        self.h(table(["board", "panel", "transform", "setup", "raster", "flush", "total", "pixels written",
                      "bytes flushed"], rows))
        self.h("")

    def link_part(self) -> None:
        d = self.link
        if not isinstance(d, dict) or not isinstance(d.get("results"), dict):
            self.generic("Link throughput", d, "tests/bench/link_results.json")
            return
        self.h("## Link throughput\n")
        self.h(f"From `tests/bench/link_results.json` (tests/bench/bench_link.py). {d.get('method', '')}\n")
        self.h(table(["link", "mesh upload bytes/s", "share of the raw rate", "matrix updates/s", "retransmits",
                      "device overruns"],
                     [[k, num(v.get("upload_bytes_per_s"), 0), f"{100 * v.get('upload_share_of_raw', 0):.1f}%"
                       if v.get("rate_bytes_per_s") else "-", num(v.get("matrix_updates_per_s"), 0),
                       num(v.get("retransmits"), 0), num(v.get("device_overruns"), 0)]
                      for k, v in d["results"].items()]))
        self.h("")
        slow = d["results"].get("921600 baud") or {}
        for k, v in (d.get("goals") or {}).items():
            goal, measured = link_goal_cells(k, slow)
            self.headline.append([f"link: {k}", goal, measured, pf(bool(v))])

    def anim_part(self) -> None:
        d = self.anim
        if not isinstance(d, dict) or not isinstance(d.get("instructions"), dict):
            self.generic("Skinning and picking", d, "tests/bench/anim_results.json")
            return
        self.h("## Skinning and picking\n")
        self.h("From `tests/bench/anim_results.json` (tests/bench/bench_anim.py; details in [ANIM.md](ANIM.md)), "
               "instructions per call. " + str(d.get("method", "")).replace("Method: ", "") + "\n")
        cols = list(d["instructions"].keys())
        ops = list(next(iter(d["instructions"].values())).keys())
        self.h(table(["operation"] + cols, [[op] + [num(d["instructions"][c].get(op), 0) for c in cols] for op in ops]))
        self.h("")

    def generic(self, title: str, data: Optional[Any], src: str) -> None:
        self.h(f"## {title}\n")
        if data is None:
            self.h(f"`{src}` is missing: not measured in this run.\n")
            return
        self.h(f"From `{src}`.\n")
        rows: list[list[Any]] = []

        def walk(o: Any, path: str) -> None:
            if len(rows) >= 60:
                return
            if isinstance(o, dict):
                for k, v in o.items():
                    walk(v, f"{path}.{k}" if path else str(k))
            elif isinstance(o, list):
                if o and all(not isinstance(x, (dict, list)) for x in o) and len(o) <= 8:
                    rows.append([path, ", ".join(num(x, 4) for x in o)])
                else:
                    for i, v in enumerate(o[:20]):
                        walk(v, f"{path}[{i}]")
            else:
                rows.append([path, num(o, 4)])
        walk(data, "")
        self.h(table(["measure", "value"], rows, "ll"))
        self.h("")

    # ------------------------------------------------------------------ output
    def write(self) -> None:
        body = self.md
        self.md = []
        self.h("# Fixel benchmark results\n")
        self.h("Generated by `make bench` (tests/bench/report.py) from the results files; all figures are "
               "also in [results.json](results.json). How each table was measured is in "
               "[How it was measured](#how-it-was-measured).\n")
        self.h("## Headline\n")
        self.h(table(["measure", "goal", "Fixel", "result"], self.headline, "llll"))
        self.h("")
        self.md += body
        (self.dir / "RESULTS.md").write_text("\n".join(self.md) + "\n")
        merged = {"generated_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                  "meta": (self.render or {}).get("meta"),
                  "render": self.render, "math": self.math, "link": self.link, "anim": self.anim,
                  "board_stages": self.stages,
                  "stress": self.stress, "default_on_pareto_front": self.default_front,
                  "default_candidates": self.recommend,
                  "headline": self.headline, "plots": self.plots}
        (self.dir / "results.json").write_text(json.dumps(merged, indent=1) + "\n")

    def run(self) -> None:
        if self.render is None:
            self.h("`tests/bench/render_results.json` is missing: run `make bench-render`.\n")
        self.goals()
        self.goal1000()
        self.scenes()
        self.grid()
        self.floats()
        self.features()
        self.dirty()
        self.bands()
        self.fps()
        self.same()
        self.math_part()
        self.stages_part()
        self.link_part()
        self.anim_part()
        self.stability()
        self.method()
        self.write()

    def stability(self) -> None:
        self.h("## Stability (numerical stress tests)\n")
        st = self.stress if isinstance(self.stress, list) else None
        if not st:
            self.h("`build/stress/stress.json` is missing (`make bench` runs tests/stress/stress_math "
                   "to write it).\n")
        else:
            self.h("From `build/stress/stress.json`, written by `build/o2/stress_math` "
                   "(tests/stress/stress_math.c, the math core's stress test).\n")
            rot = [r for r in st if r.get("test") in ("matrix_rotations", "quat_rotations")]
            if rot:
                self.h("**Drift against re-normalization** (incremental rotations by a small angle):\n")
                rows = []
                for r in rot:
                    if r["test"] == "matrix_rotations":
                        rows.append(["matrix, orthonormality error", num(r.get("steps")), num(r.get("angle_deg"), 2),
                                     f"{r.get('orth_err_plain', 0):.3g}", f"{r.get('orth_err_renorm', 0):.3g} "
                                     f"(peak {r.get('orth_err_renorm_peak', 0):.3g})", num(r.get("renorm_every")),
                                     f"{r.get('bound', 0):.3g}"])
                    else:
                        rows.append(["quaternion, norm error", num(r.get("steps")), num(r.get("angle_deg"), 2),
                                     f"{r.get('norm_err_plain', 0):.3g}", f"{r.get('norm_err_renorm', 0):.3g} "
                                     f"(worst {r.get('norm_err_renorm_worst', 0):.3g})", num(r.get("renorm_every")),
                                     f"{r.get('bound', 0):.3g}"])
                self.h(table(["quantity", "steps", "step deg", "without renormalization", "with renormalization",
                              "renormalized every", "bound"], rows))
                self.h("")
            nm = [r for r in st if r.get("test") == "normals_nonuniform_scale"]
            for r in nm:
                self.h(f"**Normal-matrix error** under scale {r.get('scale')}: over {num(r.get('pairs'))} "
                       f"tangent/normal pairs, max |n'.t'| = {r.get('max_dot_inverse_transpose', 0):.3g} with the "
                       f"inverse transpose (bound {r.get('bound', 0):.3g}) against "
                       f"{r.get('max_dot_naive', 0):.3g} when normals are transformed by the model matrix "
                       f"({100 * r.get('naive_fraction_beyond_bound', 0):.2f}% beyond the bound).\n")
            pr = [r for r in st if r.get("test") == "perspective_range"]
            if pr:
                self.h("**Projection over near:far ratios** (error of z_ndc at the near and far planes, "
                       "Q16.16 matrix against double):\n")
                self.h(table(["near", "far", "ratio", "z_ndc error at near", "at far", "bound"],
                             [[num(r.get("near"), 3), num(r.get("far"), 1), f"1:{r.get('ratio'):g}",
                               f"{r.get('ndc_near_err', 0):.3g}", f"{r.get('ndc_far_err', 0):.3g}",
                               f"{r.get('bound', 0):.3g}"] for r in pr]))
                self.h("")
            sat = [r for r in st if r.get("test") == "saturation"]
            if sat:
                self.h("Saturation near the range limit: " + ", ".join(
                    f"`{r.get('function')}` {num(r.get('wrong_or_wrapped'))} wrong of {num(r.get('inputs'))}"
                    for r in sat) + ".\n")
        self.h("**Depth-buffer resolution** (computed, not measured): the buffer stores z_ndc, linear in "
               "screen space, in 2^16 steps (16-bit) or 2^30 steps (32-bit: the full interpolated value). "
               "A step at eye distance z is dz = (f - n) z^2 / (2^bits f n) (with z_ndc spanning 2); "
               "relative to the distance at the far plane that is (f - n) / (2^bits n).\n")
        rows = []
        for ratio in (10, 100, 1000, 10000, 100000):
            n, f = 1.0, float(ratio)
            row = [f"1:{ratio}"]
            for bits in (16, 30):
                mid = 2 * n * f / (n + f)   # where z_ndc = 0, half of the depth steps lie nearer
                row += [f"{(f - n) * mid * mid / (2 ** bits * f * n) / mid:.2e}", f"{(f - n) / (2 ** bits * n):.2e}"]
            rows.append(row)
        self.h(table(["near:far", "16-bit dz/z at z_ndc=0", "16-bit dz/z at far", "32-bit dz/z at z_ndc=0",
                      "32-bit dz/z at far"], rows))
        self.h("")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", default=str(ROOT / "tests" / "bench"))
    a = ap.parse_args()
    r = Report(Path(a.dir))
    r.run()
    print(f"report: wrote {Path(a.dir) / 'RESULTS.md'}, results.json and {len(r.plots)} plots")
    return 0


if __name__ == "__main__":
    sys.exit(main())

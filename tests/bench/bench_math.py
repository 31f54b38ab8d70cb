#!/usr/bin/env python3
"""The math benchmark: instructions per call of the Q16.16 math on Cortex-M0 and Cortex-M3,
beside the same operations in soft-float float, counted exactly under unicorn.

    bench_math.py --build build --json tests/bench/math_results.json --md tests/bench/MATH.md \
        --cflags "..." --variant m0-o2 "-mcpu=cortex-m0 ..." [--variant ...]

Each variant's image is build/arm/<variant>/bench/bench_math.elf (tests/bench/bench_math.mk).
Every operation is called on the same seeded random inputs in each build; results are
checked against a Python reference so that a miscounted call cannot go unnoticed.
"""
from __future__ import annotations

import argparse
import json
import math
import random
import struct
import subprocess
import sys
from pathlib import Path
from typing import Any, Callable

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "emu"))
from ucount import CortexM  # noqa: E402

ONE = 1 << 16
N_SCALAR = 200
N_MATRIX = 24


def f2u(x: float) -> int:
    return struct.unpack("<I", struct.pack("<f", x))[0]


def u2f(u: int) -> float:
    return struct.unpack("<f", struct.pack("<I", u & 0xFFFFFFFF))[0]


def s32(u: int) -> int:
    u &= 0xFFFFFFFF
    return u - (1 << 32) if u & 0x80000000 else u


def log_uniform(rng: random.Random, lo: float, hi: float, signed: bool = True) -> int:
    """A Q16.16 value whose magnitude is 2^uniform(lo, hi): small and large alike."""
    v = int(round(2.0 ** rng.uniform(lo, hi) * ONE))
    v = max(v, 1)
    return -v if signed and rng.random() < 0.5 else v


def make_inputs(seed: int = 1) -> dict[str, list[Any]]:
    rng = random.Random(seed)
    mul = [(log_uniform(rng, -8, 7), log_uniform(rng, -8, 7)) for _ in range(N_SCALAR)]
    div: list[tuple[int, int]] = []
    while len(div) < N_SCALAR:
        a, b = log_uniform(rng, -8, 7), log_uniform(rng, -4, 7)
        if abs(a / b) < 16384:
            div.append((a, b))
    sqrt = [log_uniform(rng, -8, 14, signed=False) for _ in range(N_SCALAR)]
    sin = [rng.getrandbits(32) for _ in range(N_SCALAR)]
    m4v = [([rng.randint(-4 * ONE, 4 * ONE) for _ in range(16)],
            [rng.randint(-4 * ONE, 4 * ONE) for _ in range(3)] + [ONE]) for _ in range(N_MATRIX)]
    m4m = [([rng.randint(-2 * ONE, 2 * ONE) for _ in range(16)],
            [rng.randint(-2 * ONE, 2 * ONE) for _ in range(16)]) for _ in range(N_MATRIX)]
    return {"mul": mul, "div": div, "sqrt": sqrt, "sin": sin, "mat4_vec4": m4v, "mat4_mul": m4m}


def stats(counts: list[int]) -> dict[str, float]:
    return {"mean": round(sum(counts) / len(counts), 1), "min": min(counts), "max": max(counts),
            "calls": len(counts)}


def check(ok: bool, what: str) -> None:
    if not ok:
        raise AssertionError(f"wrong result: {what}")


def bench_variant(elf: str, cpu: str, inputs: dict[str, list[Any]]) -> dict[str, dict[str, Any]]:
    emu = CortexM(elf, cpu=cpu)
    out: dict[str, dict[str, Any]] = {}

    def scalar(name: str, fixed: Callable[..., tuple[int, int]], flt: Callable[..., tuple[int, int]]) -> None:
        q, f = [], []
        for args in inputs[name]:
            args = args if isinstance(args, tuple) else (args,)
            r, n = fixed(*args)
            q.append(n)
            r2, n2 = flt(*args)
            f.append(n2)
        out[name] = {"q16": stats(q), "float": stats(f)}

    def q_mul(a: int, b: int) -> tuple[int, int]:
        r, n = emu.call("q16_mul", a, b)
        check(abs(s32(r) - a * b / ONE) <= 0.5, f"q16_mul({a}, {b}) = {s32(r)}")
        return r, n

    def f_mul(a: int, b: int) -> tuple[int, int]:
        x, y = u2f(f2u(a / ONE)), u2f(f2u(b / ONE))
        r, n = emu.call("bench_f_mul", f2u(x), f2u(y))
        check(math.isclose(u2f(r), x * y, rel_tol=1e-6), "bench_f_mul")
        return r, n

    def q_div(a: int, b: int) -> tuple[int, int]:
        r, n = emu.call("q16_div", a, b)
        check(abs(s32(r) - a * ONE / b) <= 0.5, f"q16_div({a}, {b}) = {s32(r)}")
        return r, n

    def f_div(a: int, b: int) -> tuple[int, int]:
        x, y = u2f(f2u(a / ONE)), u2f(f2u(b / ONE))
        r, n = emu.call("bench_f_div", f2u(x), f2u(y))
        check(math.isclose(u2f(r), x / y, rel_tol=1e-6), "bench_f_div")
        return r, n

    def q_sqrt(a: int) -> tuple[int, int]:
        r, n = emu.call("q16_sqrt", a)
        check(abs(s32(r) - math.sqrt(a / ONE) * ONE) <= 0.5, f"q16_sqrt({a}) = {s32(r)}")
        return r, n

    def f_sqrt(a: int) -> tuple[int, int]:
        x = u2f(f2u(a / ONE))
        r, n = emu.call("bench_f_sqrt", f2u(x))
        check(math.isclose(u2f(r), math.sqrt(x), rel_tol=1e-6), "bench_f_sqrt")
        return r, n

    def q_sin(a: int) -> tuple[int, int]:
        r, n = emu.call("q16_sin", a)
        check(abs(s32(r) - math.sin(a / 2**32 * 2 * math.pi) * ONE) <= 2.5, f"q16_sin({a})")
        return r, n

    def f_sin(a: int) -> tuple[int, int]:
        x = u2f(f2u(a / 2**32 * 2 * math.pi))
        r, n = emu.call("bench_f_sin", f2u(x))
        check(abs(u2f(r) - math.sin(x)) <= 1e-6, f"bench_f_sin({x})")
        return r, n

    scalar("mul", q_mul, f_mul)
    scalar("div", q_div, f_div)
    scalar("sqrt", q_sqrt, f_sqrt)
    scalar("sin", q_sin, f_sin)

    # mat4 * vec4
    q, f = [], []
    for m, v in inputs["mat4_vec4"]:
        emu.reset_scratch()
        pm, pv, po = emu.alloc(64), emu.alloc(16), emu.alloc(16)
        emu.write_i32(pm, m)
        emu.write_i32(pv, v)
        _, n = emu.call("bench_q16_mat4_vec4", pm, pv, po, measure="q16_mat4_transform_vec4")
        got = emu.read_i32(po, 4)
        want = [sum(m[c * 4 + r] * v[c] for c in range(4)) / ONE for r in range(4)]
        check(all(abs(g - w) <= 1 for g, w in zip(got, want)), "q16_mat4_transform_vec4")
        q.append(n)
        fm, fv = [x / ONE for x in m], [x / ONE for x in v]
        emu.write_f32(pm, fm)
        emu.write_f32(pv, fv)
        _, n = emu.call("bench_f_mat4_vec4", pm, pv, po)
        got_f = emu.read_f32(po, 4)
        check(all(abs(g - w / ONE) <= 1e-4 for g, w in zip(got_f, want)), "bench_f_mat4_vec4")
        f.append(n)
    out["mat4_vec4"] = {"q16": stats(q), "float": stats(f)}

    # mat4 * mat4
    q, f = [], []
    for a, b in inputs["mat4_mul"]:
        emu.reset_scratch()
        pa, pb, po = emu.alloc(64), emu.alloc(64), emu.alloc(64)
        emu.write_i32(pa, a)
        emu.write_i32(pb, b)
        _, n = emu.call("q16_mat4_mul", po, pa, pb)
        got = emu.read_i32(po, 16)
        want = [sum(a[k * 4 + r] * b[c * 4 + k] for k in range(4)) / ONE
                for c in range(4) for r in range(4)]
        check(all(abs(g - w) <= 1 for g, w in zip(got, want)), "q16_mat4_mul")
        q.append(n)
        emu.write_f32(pa, [x / ONE for x in a])
        emu.write_f32(pb, [x / ONE for x in b])
        _, n = emu.call("bench_f_mat4_mul", po, pa, pb)
        got_f = emu.read_f32(po, 16)
        check(all(abs(g - w / ONE) <= 1e-4 for g, w in zip(got_f, want)), "bench_f_mat4_mul")
        f.append(n)
    out["mat4_mul"] = {"q16": stats(q), "float": stats(f)}
    return out


OPS = [("mul", "mul", "`q16_mul` / `a * b`"),
       ("div", "div", "`q16_div` / `a / b`"),
       ("sqrt", "sqrt", "`q16_sqrt` / `sqrtf`"),
       ("sin", "sin", "`q16_sin` / `sinf`"),
       ("mat4_vec4", "mat4·vec4", "`q16_mat4_transform_vec4` / 16 mul + 12 add"),
       ("mat4_mul", "mat4·mat4", "`q16_mat4_mul` / 64 mul + 48 add")]


def markdown(doc: dict[str, Any]) -> str:
    res = doc["results"]
    lines = ["# Math benchmark: instructions per call on Cortex-M", "",
             "Generated by `make bench` (tests/bench/bench_math.py); figures also in "
             "`tests/bench/math_results.json`.", ""]
    for opt, label in (("o2", "-O2"), ("os", "-Os")):
        m0, m3 = res.get(f"m0-{opt}"), res.get(f"m3-{opt}")
        if not m0 or not m3:
            continue
        lines += [f"## {label}", "",
                  "| operation | Q16.16 on M0 | Q16.16 on M3 | float on M0 (soft) | float on M3 (soft) "
                  "| M0: float / Q16.16 |",
                  "|---|---:|---:|---:|---:|---:|"]
        for key, name, _ in OPS:
            q0, q3 = m0[key]["q16"]["mean"], m3[key]["q16"]["mean"]
            f0, f3 = m0[key]["float"]["mean"], m3[key]["float"]["mean"]
            lines.append(f"| {name} | {q0:g} | {q3:g} | {f0:g} | {f3:g} | {f0 / q0:.1f}x |")
        lines.append("")
    lines += ["Mean instructions per call over the same seeded random inputs in every build "
              f"({N_SCALAR} per scalar operation, {N_MATRIX} per matrix operation; min and max "
              "are in the JSON).", "",
              "## How it was measured", "",
              f"- Compiler: {doc['compiler']}.",
              f"- Common flags: `{doc['cflags']}`.",
              ]
    for v, flags in doc["variants"].items():
        lines.append(f"- `{v}`: `{flags}`")
    lines += ["- Soft float: `-mfloat-abi=soft`, so float operations are libgcc calls "
              "(`__aeabi_fmul`, `__aeabi_fdiv`, ...) and `sqrtf`/`sinf` come from newlib's libm "
              "(built with `-fno-math-errno`). Q16.16 on M0 uses `FXL_MUL64=0` (no 64-bit "
              "multiply instruction there).",
              "- Method: each image is loaded into unicorn (the QEMU CPU core) as a Cortex-M0 or "
              "Cortex-M3 and each function is called directly with its arguments; a basic-block "
              "hook counts every executed Thumb instruction, callees and libgcc helpers "
              "included. `q16_mat4_transform_vec4` takes structs by value and is counted "
              "inside a pointer wrapper (only its own instructions). The float functions are in "
              "`tests/bench/bench_math_float.c`.",
              "- Every result is checked against a Python reference while it is counted.",
              "- Instructions, not cycles: on a Cortex-M0 most instructions take 1 cycle, loads "
              "and stores 2, taken branches 3; the ratio between columns is a fair guide.",
              ""]
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--json", required=True)
    ap.add_argument("--md", required=True)
    ap.add_argument("--cflags", default="")
    ap.add_argument("--variant", nargs=2, action="append", metavar=("NAME", "FLAGS"), default=[])
    ap.add_argument("--cc", default="arm-none-eabi-gcc")
    args = ap.parse_args()
    variants = dict(args.variant) or {v: "" for v in ("m0-os", "m0-o2", "m3-os", "m3-o2")}
    compiler = subprocess.run([args.cc, "--version"], capture_output=True, text=True,
                              check=True).stdout.splitlines()[0]
    inputs = make_inputs()
    results = {}
    for v in variants:
        elf = Path(args.build) / "arm" / v / "bench" / "bench_math.elf"
        results[v] = bench_variant(str(elf), v.split("-")[0], inputs)
    doc = {"compiler": compiler, "cflags": args.cflags, "variants": variants,
           "method": "unicorn block-hook instruction count per call, same seeded inputs",
           "unit": "instructions per call", "results": results}
    Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")
    md = markdown(doc)
    Path(args.md).write_text(md)
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())

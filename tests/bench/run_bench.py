#!/usr/bin/env python3
"""The renderer benchmark driver: builds each configuration, measures it and writes
tests/bench/render_results.json (report.py turns it into RESULTS.md and the plots).

    run_bench.py [--out tests/bench/render_results.json] [--jobs 2] [--quick]

What it measures, and how (every row of RESULTS.md names its method):
  host instructions  valgrind --tool=callgrind --toggle-collect=fxl_render_frame on
                     build/bench/host/<cfg>/render_bench (counts zeroed just before the
                     measured frame, so the total is one frame: clears and flush included)
  wall time          the same program natively, median of N frames (--wall N)
  Cortex-M counts    build/bench/arm/<cpu>/<cfg>/bench.elf under unicorn (tests/emu/ucount.py):
                     every instruction of one arm_frame() call, callees and libgcc included
  error              render_bench --format rgb888 --ppm against the double reference
                     rasterizer (tests/ref/) on the same scene: PSNR, mismatch % (> 2 levels
                     in a channel) of covered pixels raw and after allowing 1-pixel edge
                     shifts; vertex error = distance of the renderer's screen positions
                     from the exact double projection of the same Q16.16 inputs
Compile-time knobs are -D flags (fixel_config.h); runtime knobs (perspective mode, culling,
shading, depth on/off, bands) are render_bench options.
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import hashlib
import json
import os
import platform
import re
import struct
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "tests" / "bench"
sys.path.insert(0, str(ROOT / "tests" / "emu"))

CC = os.environ.get("CC", "cc")
ARM_CC = "arm-none-eabi-gcc"
CSTD = "-std=c99 -Wall -Wextra -Werror -pedantic"
HOST_FLAGS = f"{CSTD} -O2"
ARM_FLAGS = f"{CSTD} -O2 -ffunction-sections -fdata-sections -fno-common -fno-math-errno"
ARM_CPU_FLAGS = {
    "m0": "-mcpu=cortex-m0 -mthumb -mfloat-abi=soft -DFXL_MUL64=0",
    "m3": "-mcpu=cortex-m3 -mthumb -mfloat-abi=soft",
    "m4": "-mcpu=cortex-m4 -mthumb -mfloat-abi=soft",
    "m4f": "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard",
}
UC_CPU = {"m0": "m0", "m3": "m3", "m4": "m4", "m4f": "m4"}
FRAME_FN = "fxl_render_frame"
FLOAT_FN = "fxf_render_frame"

def config_defaults(names: tuple[str, ...]) -> dict[str, int]:
    """The defaults of fixel_config.h, so the grid's default point is the shipped one."""
    text = (ROOT / "firmware/include/fixel/fixel_config.h").read_text()
    out = {}
    for name in names:
        m = re.search(rf"^#define {name} (\d+)\s*$", text, re.M)
        if not m:
            raise SystemExit(f"run_bench: no default for {name} in fixel_config.h")
        out[name] = int(m.group(1))
    return out


DEFAULT_KNOBS = config_defaults(("FXL_SUBPIXEL_BITS", "FXL_DEPTH_BITS", "FXL_TRIG_TABLE_BITS",
                                 "FXL_RECIP_METHOD"))
# A build configuration: the knobs of fixel_config.h, (name, value) sorted by name (hashable).
Knobs = tuple[tuple[str, int], ...]
PERSP = ["exact", "subdiv", "affine"]
PERSP_LABEL = {"exact": "exact", "subdiv": "span-16", "affine": "affine"}
FMT = {"rgb565le": 0, "rgb565": 1, "rgb888": 2}
CULL = {"none": 0, "back": 1, "front": 2}
SHADE = {"flat": 0, "gouraud": 1, "lit": 2}
RES = [(128, 64), (240, 240), (320, 240)]

# Option indices of bench_common.h (BO_*).
BO = {"scene": 0, "w": 1, "h": 2, "format": 3, "band": 4, "persp": 5, "cull": 6, "shade": 7,
      "depth": 8, "texture": 9, "move": 10, "float": 11, "ghosts": 12}


def log(msg: str) -> None:
    print(f"[bench {time.strftime('%H:%M:%S')}] {msg}", flush=True)


def sh(cmd: list[str], **kw: Any) -> subprocess.CompletedProcess[str]:
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, **kw)


# ------------------------------------------------------------------------- sources, builds
# Firmware, scene and reference sources come from SRC: the working tree (default) or, with
# --src head, a copy of the last commit (build/bench/src), so that work in progress in the
# tree cannot break a run and the results belong to the recorded commit. The benchmark's own
# files (tests/bench) always come from the working tree.
SRC = ROOT


def wild(pattern: str) -> list[str]:
    return sorted(str(p.relative_to(ROOT)) for p in SRC.glob(pattern))


def use_head() -> None:
    global SRC
    dst = ROOT / "build" / "bench" / "src"
    if dst.exists():
        subprocess.run(["rm", "-rf", str(dst)], check=True)
    dst.mkdir(parents=True)
    arch = subprocess.run(["git", "archive", "HEAD", "firmware", "tests"], cwd=ROOT, check=True,
                          capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dst)], input=arch, check=True)
    SRC = dst


def inc() -> list[str]:
    return [f"-I{(SRC / 'firmware' / 'include').relative_to(ROOT)}", "-Itests/bench",
            f"-I{(SRC / 'tests').relative_to(ROOT)}"]


def lib_sources() -> list[str]:
    return wild("firmware/core/*.c") + wild("firmware/render/*.c")


def bench_sources() -> list[str]:
    return ["tests/bench/bench_common.c", "tests/bench/bench_scenes.c", "tests/bench/float/fxf.c"] \
        + wild("tests/scenes/*.c")


def knob_flags(knobs: dict[str, int]) -> list[str]:
    return [f"-D{k}={v}" for k, v in sorted(knobs.items())]


def cfg_name(knobs: dict[str, int]) -> str:
    short = {"FXL_SUBPIXEL_BITS": "sp", "FXL_DEPTH_BITS": "d", "FXL_TRIG_TABLE_BITS": "t",
             "FXL_RECIP_METHOD": "r"}
    parts = []
    for k, v in sorted(knobs.items()):
        parts.append(f"{short.get(k, k.replace('FXL_', '').lower())}{v}")
    return "-".join(parts)


_HDR_DIGEST: Optional[str] = None


def _headers_digest() -> str:
    global _HDR_DIGEST
    if _HDR_DIGEST is None:
        h = hashlib.sha256()
        files = set(wild("firmware/include/fixel/*.h")) | set(wild("firmware/render/*.h")) \
            | set(wild("firmware/core/*.h")) | set(wild("tests/ref/*.h")) | set(wild("tests/scenes/*.h")) \
            | {"tests/bench/bench_common.h", "tests/bench/bench_scenes.h", "tests/bench/float/fxf.h"}
        for f in sorted(files):
            h.update(f.encode())
            h.update((ROOT / f).read_bytes())
        _HDR_DIGEST = h.hexdigest()
    return _HDR_DIGEST


# Which knobs a source file depends on: the math core only on its own, the scene set, the
# reference and the float baseline on none, so their objects are shared between configurations.
CORE_KNOBS = {"FXL_MUL64", "FXL_RECIP_METHOD", "FXL_TRIG_TABLE_BITS"}


def file_knobs(src: str, knobs: dict[str, int]) -> dict[str, int]:
    if any(x in src for x in ("tests/scenes/", "tests/ref/", "tests/bench/float/")):
        return {}
    if "firmware/core/" in src:
        return {k: v for k, v in knobs.items() if k in CORE_KNOBS}
    return knobs


@dataclass
class Target:
    out: Path
    objs: list[tuple[Path, list[str]]]      # (object, compile command)
    link: list[str]
    equivalent: list[str]                   # the same program as one compiler command


def _target(kind: str, knobs: dict[str, int], cpu: str = "host") -> Target:
    if kind == "host":
        out = ROOT / "build" / "bench" / "host" / cfg_name(knobs) / "render_bench"
        srcs = lib_sources() + bench_sources() + wild("tests/ref/*.c") + ["tests/bench/render_bench.c"]
        cc, flags, libs = CC, HOST_FLAGS.split(), ["-lm"]
    else:
        out = ROOT / "build" / "bench" / "arm" / cpu / cfg_name(knobs) / "bench.elf"
        srcs = lib_sources() + bench_sources() + ["tests/bench/arm/arm_bench.c"]
        cc, flags = ARM_CC, ARM_FLAGS.split() + ARM_CPU_FLAGS[cpu].split()
        libs = ["-nostartfiles", "-Ttests/bench/arm/bench.ld", "-Wl,--gc-sections",
                "-Wl,--no-warn-rwx-segments", "--specs=nosys.specs", "-lm", "-lc", "-lgcc"]
    objs = []
    for src in srcs:
        cmd = [cc] + flags + inc() + knob_flags(file_knobs(src, knobs))
        h = hashlib.sha256((" ".join(cmd) + src + _headers_digest()).encode())
        h.update((ROOT / src).read_bytes())
        obj = ROOT / "build" / "bench" / "obj" / (kind if kind == "host" else cpu) / (h.hexdigest()[:24] + ".o")
        objs.append((obj, cmd + ["-c", src, "-o", str(obj)]))
    link = [cc] + flags + [str(o) for o, _ in objs] + libs + ["-o", str(out)]
    equivalent = [cc] + flags + inc() + knob_flags(knobs) + srcs + libs + ["-o", str(out.relative_to(ROOT))]
    return Target(out, objs, link, equivalent)


def host_cmd(knobs: dict[str, int]) -> Target:
    return _target("host", knobs)


def arm_cmd(knobs: dict[str, int], cpu: str) -> Target:
    return _target("arm", knobs, cpu)


def _compile(obj: Path, cmd: list[str]) -> None:
    if obj.exists():
        return
    obj.parent.mkdir(parents=True, exist_ok=True)
    tmp = obj.with_suffix(".tmp.o")
    r = sh(cmd[:-1] + [str(tmp)])
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}\n{r.stderr[-2000:]}")
    tmp.rename(obj)


def build_all(jobs: int, host: list[dict[str, int]], arm: list[tuple[dict[str, int], str]]) -> list[str]:
    """Builds every configuration: each distinct object once (objects are keyed by their
    source, flags and headers), then the links. Returns the failures; the runs that need a
    failed program fail too and are noted."""
    targets = {t.out: t for t in [host_cmd(k) for k in host] + [arm_cmd(k, c) for k, c in arm]}
    objs: dict[Path, list[str]] = {}
    for t in targets.values():
        for o, c in t.objs:
            objs.setdefault(o, c)
    failed_objs: dict[Path, str] = {}
    with cf.ThreadPoolExecutor(jobs) as ex:
        futs = {ex.submit(_compile, o, c): o for o, c in objs.items()}
        for f in cf.as_completed(futs):
            try:
                f.result()
            except RuntimeError as e:
                failed_objs[futs[f]] = str(e)[-700:]
    failed = []
    for t in targets.values():
        t.out.unlink(missing_ok=True)     # never measure a program left from an earlier run
        bad = [failed_objs[o] for o, _ in t.objs if o in failed_objs]
        if bad:
            failed.append(f"{t.out.relative_to(ROOT)}: {bad[0]}")
            continue
        t.out.parent.mkdir(parents=True, exist_ok=True)
        r = sh(t.link)
        if r.returncode != 0:
            failed.append(f"{t.out.relative_to(ROOT)}: link: {r.stderr[-700:]}")
    return failed


# ------------------------------------------------------------------------- runs
@dataclass(frozen=True)
class Run:
    scene: str
    w: int = 320
    h: int = 240
    knobs: Knobs = tuple(sorted(DEFAULT_KNOBS.items()))
    fmt: str = "rgb565"
    band: int = 0
    persp: Optional[str] = None
    cull: Optional[str] = None
    shade: Optional[str] = None
    depth: Optional[int] = None
    texture: Optional[int] = None
    move: bool = False
    flt: bool = False
    ghosts: bool = False

    def kd(self) -> dict[str, int]:
        return dict(self.knobs)

    def args(self) -> list[str]:
        a = ["--scene", self.scene, "--size", f"{self.w}x{self.h}", "--format", self.fmt]
        if self.band:
            a += ["--band", str(self.band)]
        for k in ("persp", "cull", "shade"):
            v = getattr(self, k)
            if v is not None:
                a += [f"--{k}", v]
        if self.depth is not None:
            a += ["--depth", str(self.depth)]
        if self.texture is not None:
            a += ["--texture", str(self.texture)]
        if self.move:
            a.append("--move")
        if self.flt:
            a.append("--float")
        if self.ghosts:
            a.append("--ghosts")
        return a

    def opts(self) -> list[int]:
        o = [-1] * 16
        o[BO["scene"]] = SCENES.index(self.scene)
        o[BO["w"]], o[BO["h"]] = self.w, self.h
        o[BO["format"]] = FMT[self.fmt]
        o[BO["band"]] = self.band
        o[BO["persp"]] = PERSP.index(self.persp) if self.persp else -1
        o[BO["cull"]] = CULL[self.cull] if self.cull else -1
        o[BO["shade"]] = SHADE[self.shade] if self.shade else -1
        o[BO["depth"]] = -1 if self.depth is None else self.depth
        o[BO["texture"]] = -1 if self.texture is None else self.texture
        o[BO["move"]] = int(self.move)
        o[BO["float"]] = int(self.flt)
        o[BO["ghosts"]] = int(self.ghosts)
        return o

    def with_(self, **kw: Any) -> "Run":
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        d.update(kw)
        return Run(**d)


SCENES: list[str] = []


def knobs_t(**over: int) -> Knobs:
    k = dict(DEFAULT_KNOBS)
    k.update(over)
    return tuple(sorted(k.items()))


def need(p: Path) -> Path:
    if not p.exists():
        raise RuntimeError(f"{p.relative_to(ROOT)} was not built (see the build failures)")
    return p


def callgrind(run: Run) -> dict[str, Any]:
    exe = need(host_cmd(run.kd()).out)
    fn = FLOAT_FN if run.flt else FRAME_FN
    with tempfile.TemporaryDirectory() as td:
        cg = Path(td) / "cg.out"
        cmd = ["valgrind", "--tool=callgrind", f"--toggle-collect={fn}",
               f"--callgrind-out-file={cg}", str(exe)] + run.args()
        r = sh(cmd)
        if r.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed:\n{r.stdout}\n{r.stderr[-2000:]}")
        total = None
        for line in cg.read_text().splitlines():
            if line.startswith("summary:") or line.startswith("totals:"):
                total = int(line.split()[1])
        out = json.loads(r.stdout.strip().splitlines()[-1])
        out["host_instr"] = total
        out["callgrind_cmd"] = "valgrind --tool=callgrind --toggle-collect=%s %s %s" % (
            fn, exe.relative_to(ROOT), " ".join(run.args()))
        return out


def callgrind_profile(run: Run, top: int = 15) -> dict[str, Any]:
    """Exclusive instructions per source file and per function (the top ones) inside the frame
    function."""
    exe = host_cmd(run.kd()).out
    with tempfile.TemporaryDirectory() as td:
        cg = Path(td) / "cg.out"
        sh(["valgrind", "--tool=callgrind", f"--toggle-collect={FRAME_FN}",
            f"--callgrind-out-file={cg}", str(exe)] + run.args())
        r = sh(["callgrind_annotate", "--inclusive=no", "--threshold=100", str(cg)])
    per_file: dict[str, int] = {}
    per_fn: dict[str, int] = {}
    for line in r.stdout.splitlines():
        parts = line.split()
        if len(parts) < 2 or not parts[0].replace(",", "").isdigit() or ":" not in line:
            continue
        n = int(parts[0].replace(",", ""))
        loc = [p for p in parts[1:] if ":" in p]
        if not loc:
            continue
        fname, _, func = loc[0].rpartition(":")
        fname = fname.replace(str(ROOT) + "/", "")
        # Frames outside the measured call (the toggle leaves their totals wrapped): not part
        # of the frame, so not part of its profile.
        if func in ("main", "bench_frame") or func.startswith(("(below", "__libc_start", "0x")):
            continue
        per_file[fname] = per_file.get(fname, 0) + n
        per_fn[func] = per_fn.get(func, 0) + n
    return {"files": per_file, "functions": dict(sorted(per_fn.items(), key=lambda x: -x[1])[:top])}


def native(run: Run, extra: list[str]) -> dict[str, Any]:
    exe = need(host_cmd(run.kd()).out)
    r = sh(["nice", str(exe)] + run.args() + extra)
    if r.returncode != 0:
        raise RuntimeError(f"{exe} {' '.join(run.args() + extra)} failed: {r.stdout} {r.stderr}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def arm_count(run: Run, cpu: str, profile: bool = False, frames: int = 1) -> dict[str, Any]:
    """Runs in a worker process (unicorn holds the GIL in its hooks)."""
    elf = need(arm_cmd(run.kd(), cpu).out)
    cmd = [sys.executable, str(Path(__file__)), "--count-worker", str(elf), UC_CPU[cpu],
           json.dumps(run.opts()), str(int(profile)), str(frames)] + (["--fast", FAST[0]] if FAST else [])
    r = sh(cmd)
    if r.returncode != 0:
        raise RuntimeError(f"count worker failed: {r.stderr[-2000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


STATS_FIELDS = ["objects_drawn", "objects_culled", "vertices_transformed", "tris_in",
                "tris_culled_backface", "tris_culled_zero_area", "tris_culled_frustum",
                "tris_clipped", "tris_dropped", "tris_binned", "tris_drawn", "pixels_tested",
                "pixels_written", "pixels_cleared", "bytes_flushed", "flush_calls", "bands",
                "time_transform", "time_setup", "time_raster", "time_flush"]


UCFAST_SO = ROOT / "build" / "bench" / "ucfast.so"
FAST: list[str] = []          # the native counter's path once it is checked


def build_ucfast() -> Optional[str]:
    """The native block counter (tests/bench/ucfast.c); None when it does not build."""
    r = sh([CC, "-O2", "-shared", "-fPIC", "tests/bench/ucfast.c", "-o", str(UCFAST_SO)])
    return None if r.returncode else str(UCFAST_SO)


class FastCount:
    """Counts with ucfast_block instead of ucount.py's Python hook (same decoding)."""

    def __init__(self, emu: Any, so: str) -> None:
        import ctypes
        from unicorn import UC_HOOK_BLOCK
        from unicorn.unicorn_py3.unicorn import uclib
        from unicorn.unicorn_py3.arch.types import uc_hook_h
        self.lib = ctypes.CDLL(so)
        self.lib.ucfast_init.restype = ctypes.c_void_p
        self.lib.ucfast_init.argtypes = [ctypes.c_void_p]
        self.lib.ucfast_count.restype = ctypes.c_uint64
        ctx = self.lib.ucfast_init(ctypes.cast(uclib.uc_mem_read, ctypes.c_void_p))
        self.h = uc_hook_h()
        fn = ctypes.cast(self.lib.ucfast_block, ctypes.c_void_p)
        if uclib.uc_hook_add(emu.uc._uch, ctypes.byref(self.h), UC_HOOK_BLOCK, fn,
                             ctypes.c_void_p(ctx), 1, 0) != 0:
            raise RuntimeError("uc_hook_add failed")
        self.emu = emu

    def call(self, name: str, *args: int, limit: int = 50_000_000) -> tuple[int, int]:
        self.lib.ucfast_reset()
        rc, _ = self.emu.call(name, *args, limit=limit)
        return rc, int(self.lib.ucfast_count())


def make_emu(elf: str, cpu: str, fast: Optional[str]) -> tuple[Any, Any]:
    """tests/emu/ucount.py's CortexM for the flat benchmark image; with fast, its Python block
    hook is left out and the native counter does the counting."""
    from ucount import CortexM
    from unicorn import Uc
    mem = {"flash": (0x10000000, 0x1000000), "ram": (0x20000000, 0x100000)}
    if not fast:
        emu = CortexM(elf, cpu=cpu, **mem)
        return emu, emu
    orig = Uc.hook_add
    Uc.hook_add = lambda self, *a, **k: 0          # type: ignore[method-assign]
    try:
        emu = CortexM(elf, cpu=cpu, **mem)
    finally:
        Uc.hook_add = orig                          # type: ignore[method-assign]
    return emu, FastCount(emu, fast)


def count_worker(elf: str, cpu: str, opts: list[int], profile: int, frames: int,
                 fast: Optional[str] = None) -> None:
    """Counts frames of one configuration; with profile, also the instructions per function
    (exclusive) of the measured frame and the renderer's stage clock (stats.time)."""
    import bisect
    from elftools.elf.elffile import ELFFile
    from ucount import thumb_instruction_count
    from unicorn import UC_HOOK_BLOCK
    emu, counter = make_emu(elf, cpu, None if profile else fast)
    emu.uc.mem_write(emu.symbols["bench_args"], struct.pack("<16i", *opts))
    emu.uc.mem_write(emu.symbols["bench_profile"], struct.pack("<i", profile))
    per_fn: dict[str, int] = {}
    state = {"on": False}
    if profile:
        ticks = emu.symbols["bench_ticks"]
        clk = emu.symbols["arm_clock"]
        syms = []
        with open(elf, "rb") as fh:
            for sym in ELFFile(fh).get_section_by_name(".symtab").iter_symbols():
                if sym["st_info"]["type"] == "STT_FUNC" and sym["st_value"]:
                    syms.append((sym["st_value"] & ~1, sym.name))
        syms.sort()
        starts = [x[0] for x in syms]
        blocks: dict[tuple[int, int], tuple[str, int]] = {}

        def on_block(uc: Any, addr: int, size: int, _u: Any) -> None:
            if addr == clk:   # the stage clock reads the running count
                uc.mem_write(ticks, struct.pack("<I", emu._count & 0xFFFFFFFF))
            if not state["on"]:
                return
            b = blocks.get((addr, size))
            if b is None:
                i = bisect.bisect_right(starts, addr) - 1
                b = (syms[i][1] if i >= 0 else "?", thumb_instruction_count(bytes(uc.mem_read(addr, size))))
                blocks[(addr, size)] = b
            per_fn[b[0]] = per_fn.get(b[0], 0) + b[1]
        # Hooks must exist before the first block is translated (unicorn caches blocks).
        emu.uc.hook_add(UC_HOOK_BLOCK, on_block)
    rc, _ = counter.call("arm_setup", limit=2_000_000_000)
    if rc != 0:
        raise SystemExit(f"arm_setup returned {rc - (1 << 32) if rc & 0x80000000 else rc}")
    counts = []
    for n in range(frames):
        if n == frames - 1 and not opts[BO["move"]] and not opts[BO["float"]]:
            counter.call("arm_invalidate")   # the measured frame is a full redraw, as on the host
        if profile and n == frames - 1:
            state["on"] = True
        rc, cnt = counter.call("arm_frame", n, limit=4_000_000_000)
        state["on"] = False
        counts.append(cnt)
    ck, _ = emu.call("arm_checksum")
    st = struct.unpack("<%dI" % len(STATS_FIELDS),
                       bytes(emu.uc.mem_read(emu.symbols["bench_stats"], 4 * len(STATS_FIELDS))))
    out = {"status": rc - (1 << 32) if rc & 0x80000000 else rc, "instr": counts[-1],
           "frames": counts, "checksum": ck, "stats": dict(zip(STATS_FIELDS, st))}
    if profile:
        out["functions"] = dict(sorted(per_fn.items(), key=lambda x: -x[1])[:25])
    print(json.dumps(out))


# ------------------------------------------------------------------------- error
def read_ppm(path: Path) -> np.ndarray:
    data = path.read_bytes()
    fields: list[bytes] = []
    i = 0
    while len(fields) < 4:          # P6, width, height, maxval; one whitespace byte follows
        while data[i:i + 1].isspace():
            i += 1
        j = i
        while not data[j:j + 1].isspace():
            j += 1
        fields.append(data[i:j])
        i = j
    w, h = int(fields[1]), int(fields[2])
    return np.frombuffer(data[i + 1:i + 1 + w * h * 3], dtype=np.uint8).reshape(h, w, 3)


def image_error(ours: np.ndarray, ref: np.ndarray, clear: Optional[np.ndarray] = None) -> dict[str, float]:
    a: np.ndarray = ours.astype(np.int32)
    b: np.ndarray = ref.astype(np.int32)
    diff = np.abs(a - b).max(axis=2)
    bg = b[0, 0] if clear is None else clear
    covered = (np.abs(b - bg).max(axis=2) > 0) | (np.abs(a - bg).max(axis=2) > 0)
    bad = diff > 2
    # 1-pixel edge allowance: a pixel is excused when a reference pixel within 1 px matches it.
    h, w = diff.shape
    pad = np.pad(b, ((1, 1), (1, 1), (0, 0)), mode="edge")
    excused = np.zeros_like(bad)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            nb = pad[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
            excused |= np.abs(a - nb).max(axis=2) <= 2
    ncov = int(covered.sum())
    mse = float(((a - b) ** 2).mean())
    psnr = 99.0 if mse == 0 else 10 * np.log10(255.0 ** 2 / mse)
    return {"covered_px": ncov,
            "mismatch_pct": 100.0 * float((bad & covered).sum()) / max(ncov, 1),
            "mismatch_edge_pct": 100.0 * float((bad & covered & ~excused).sum()) / max(ncov, 1),
            "psnr_db": round(float(psnr), 2)}


class Reference:
    """Reference images from the double rasterizer of tests/ref/ (render_bench --ref-ppm of
    the default build: the reference does not depend on the renderer's knobs)."""

    def __init__(self) -> None:
        self.cache: dict[tuple[str, int, int, Optional[str], Optional[str], Optional[int], Optional[int]],
                         tuple[np.ndarray, np.ndarray]] = {}

    def image(self, run: Run) -> tuple[np.ndarray, np.ndarray]:
        key = (run.scene, run.w, run.h, run.cull, run.shade, run.depth, run.texture)
        if key not in self.cache:
            with tempfile.TemporaryDirectory() as td:
                p = Path(td) / "ref.ppm"
                base = Run(run.scene, run.w, run.h, fmt="rgb888", cull=run.cull, shade=run.shade,
                           depth=run.depth, texture=run.texture)
                out = native(base, ["--ref-ppm", str(p)])
                c = int(out["clear_color"])
                self.cache[key] = (read_ppm(p), np.array([c >> 16, (c >> 8) & 255, c & 255]))
        return self.cache[key]


def image_of(run: Run) -> np.ndarray:
    """The frame as the flush callback delivered it (read back through fxl_get_pixel)."""
    with tempfile.TemporaryDirectory() as td:
        p = Path(td) / "img.ppm"
        native(run, ["--ppm", str(p)])
        return read_ppm(p)


def error_of(run: Run, ref: Reference) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as td:
        p = Path(td) / "img.ppm"
        out = native(run.with_(fmt="rgb888"), ["--ppm", str(p)])
        ours = read_ppm(p)
    e: dict[str, Any] = {"vert_err_max_px": out.get("vert_err_max_px"),
                         "vert_err_mean_px": out.get("vert_err_mean_px")}
    r, clear = ref.image(run)
    e.update(image_error(ours, r, clear))
    return e


# ------------------------------------------------------------------------- meta
def meta() -> dict[str, Any]:
    def first(cmd: list[str]) -> str:
        try:
            return sh(cmd).stdout.splitlines()[0].strip()
        except Exception:
            return "unavailable"
    commit = first(["git", "rev-parse", "HEAD"])
    dirty = bool(sh(["git", "status", "--porcelain", "--", "firmware", "tests/bench"]).stdout.strip())
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import unicorn
    return {
        "commit": commit, "tree_dirty": dirty,
        "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "host_cc": first([CC, "--version"]), "host_cflags": HOST_FLAGS,
        "arm_cc": first([ARM_CC, "--version"]), "arm_cflags": ARM_FLAGS,
        "arm_cpu_flags": ARM_CPU_FLAGS,
        "valgrind": first(["valgrind", "--version"]), "unicorn": unicorn.__version__,
        "machine": {"cpu": cpu, "cores": os.cpu_count(), "system": platform.platform()},
        "frame_function": FRAME_FN, "float_frame_function": FLOAT_FN,
        "default_knobs": DEFAULT_KNOBS,
    }


# ------------------------------------------------------------------------- the suite
class Suite:
    def __init__(self, jobs: int, quick: bool) -> None:
        self.jobs = jobs
        self.quick = quick
        self.ref = Reference()
        self.res: dict[str, Any] = {"meta": meta(), "notes": []}
        self.pool = cf.ThreadPoolExecutor(jobs)

    def note(self, s: str) -> None:
        if s not in self.res["notes"]:
            log(s)
            self.res["notes"].append(s)

    def par(self, fn: Any, items: list[Any]) -> list[Any]:
        """fn over items on the pool; a failing item gives None and a note."""
        def safe(x: Any) -> Any:
            try:
                return fn(x)
            except Exception as e:
                self.note(f"a measurement failed ({type(e).__name__}): {str(e)[-400:]}")
                return None
        return list(self.pool.map(safe, items))

    # -- scene table: every scene at every resolution, default configuration
    def scene_table(self, scenes: list[str]) -> None:
        runs = [Run(s, w, h) for s in scenes for (w, h) in RES]

        def one(run: Run) -> dict[str, Any]:
            cg = callgrind(run)
            wt = native(run, ["--wall", "15" if not self.quick else "3"])
            row = {"scene": run.scene, "w": run.w, "h": run.h, "host_instr": cg["host_instr"],
                   "wall_ms": wt["wall_ns_median"] / 1e6, "wall_min_ms": wt.get("wall_ns_min", 0) / 1e6,
                   "stats": cg.get("stats"),
                   "checksum": cg.get("checksum"), "cmd": cg["callgrind_cmd"]}
            row.update(error_of(run, self.ref))
            return row
        self.res["scenes"] = self.par(one, runs)

    # -- the speed goals of the renderer issue
    def goals(self) -> None:
        rows = {(r["scene"], r["w"], r["h"]): r for r in self.res.get("scenes", [])}
        g = []
        for scene, limit, peer, what in [
                ("large12", 1.0e6, 3.4e6, "12 large triangles covering half of 320x240, depth + Gouraud (large12)"),
                ("big12", 1.0e6, 3.4e6, "12 large triangles covering about half of 320x240, depth + Gouraud (scene set: big12)"),
                ("tris8000", 4.0e6, 15e6, "8,000 triangles at 320x240, depth + Gouraud (tris8000)"),
                ("spheres", 4.0e6, 15e6, "8,000 triangles at 320x240, depth + lit (scene set: spheres, more work than the goal asks)")]:
            r = rows.get((scene, 320, 240))
            if r:
                g.append({"goal": what, "scene": scene, "limit": limit, "peer": peer,
                          "host_instr": r["host_instr"], "pass": r["host_instr"] <= limit,
                          "covered_px": (r.get("stats") or {}).get("pixels_written")})
        self.res["goals"] = g

    # -- run time against error
    def grid(self, scenes: list[str], mcu_scenes: list[str]) -> None:
        pts = []
        for sp in [0, 2, 4, 6, 8]:
            for d in [16, 32]:
                for p in PERSP:
                    pts.append((knobs_t(FXL_SUBPIXEL_BITS=sp, FXL_DEPTH_BITS=d), p))
        for t in [6, 10]:
            pts.append((knobs_t(FXL_TRIG_TABLE_BITS=t), "exact"))
        pts.append((knobs_t(FXL_RECIP_METHOD=1), "exact"))
        default = (knobs_t(), "exact")

        def one_knob(pt: tuple[Knobs, str]) -> bool:
            k, p = dict(pt[0]), pt[1]
            diff = sum(1 for kk in DEFAULT_KNOBS if k[kk] != DEFAULT_KNOBS[kk]) + (p != "exact")
            return diff <= 1
        runs = [(pt, Run(s, knobs=pt[0], persp=pt[1])) for pt in pts for s in scenes]

        def one(item: tuple[tuple[Knobs, str], Run]) -> dict[str, Any]:
            pt, run = item
            cg = callgrind(run)
            row = {"knobs": dict(pt[0]), "persp": PERSP_LABEL[pt[1]], "scene": run.scene,
                   "w": run.w, "h": run.h, "host_instr": cg["host_instr"],
                   "default": pt == default, "one_knob": one_knob(pt)}
            row.update(error_of(run, self.ref))
            return row
        rows = self.par(one, runs)
        # Cortex-M exact counts for the points that move one knob from the default.
        mrun = [(i, cpu) for i, (pt, run) in enumerate(runs) if one_knob(pt) and run.scene in mcu_scenes
                for cpu in ("m0", "m3")]
        counts = self.par(lambda ic: arm_count(runs[ic[0]][1], ic[1]), mrun)
        for (i, cpu), c in zip(mrun, counts):
            rows[i][f"{cpu}_instr"] = c["instr"]
        self.res["grid"] = rows

    # -- fixed against float
    def float_vs_fixed(self, scenes: list[str]) -> None:
        out = []
        for s in scenes:
            fx = Run(s, 240, 240)
            fl = fx.with_(flt=True)
            jobs = [("host_fixed", lambda: callgrind(fx)["host_instr"]),
                    ("host_float", lambda: callgrind(fl)["host_instr"]),
                    ("m0_fixed", lambda: arm_count(fx, "m0")["instr"]),
                    ("m0_float", lambda: arm_count(fl, "m0")["instr"]),
                    ("m4_fixed", lambda: arm_count(fx, "m4")["instr"]),
                    ("m4f_float", lambda: arm_count(fl, "m4f")["instr"])]
            vals = self.par(lambda j: j[1](), jobs)
            row = {"scene": s, "w": 240, "h": 240}
            row.update({j[0]: v for j, v in zip(jobs, vals)})
            row["wall_fixed_ms"] = native(fx, ["--wall", "9"])["wall_ns_median"] / 1e6
            row["wall_float_ms"] = native(fl, ["--wall", "9"])["wall_ns_median"] / 1e6
            # Both against the double reference, so the baseline is seen to draw the same scene.
            ref, clear = self.ref.image(fx)
            row["psnr_fixed"] = image_error(image_of(fx.with_(fmt="rgb888")), ref, clear)["psnr_db"]
            row["psnr_float"] = image_error(image_of(fl), ref, clear)["psnr_db"]
            out.append(row)
        self.res["float"] = out

    # -- per-feature cost
    def features(self) -> None:
        rows = []
        base = knobs_t()

        def pair(name: str, scene: str, on: Run, off: Run, kind: str, note: str) -> None:
            rows.append({"feature": name, "scene": scene, "kind": kind, "on": on, "off": off, "note": note})
        # Compile-time switches: a build with the feature vs one without, on a scene that does
        # not use it (the "disabled feature costs < 1%" check).
        pair("depth (FXL_DEPTH_BITS=0)", "large12", Run("large12", depth=0),
             Run("large12", knobs=knobs_t(FXL_DEPTH_BITS=0), depth=0), "build",
             "depth test off at run time vs compiled out")
        pair("depth (FXL_DEPTH_BITS=0)", "tris8000", Run("tris8000", depth=0),
             Run("tris8000", knobs=knobs_t(FXL_DEPTH_BITS=0), depth=0), "build",
             "depth test off at run time vs compiled out")
        for scene in ("tris8000", "large12"):
            pair("lighting (FXL_LIGHTING=0)", scene, Run(scene),
                 Run(scene, knobs=base + (("FXL_LIGHTING", 0),)), "build",
                 "Gouraud scene, lighting compiled in vs out")
        pair("specular (FXL_SPECULAR=0)", "lit1000", Run("lit1000"),
             Run("lit1000", knobs=base + (("FXL_SPECULAR", 0),)), "build",
             "diffuse-only lit scene, specular compiled in vs out")
        for scene in ("tris8000", "large12", "lit1000"):
            pair("texture (FXL_TEXTURE=0)", scene, Run(scene),
                 Run(scene, knobs=base + (("FXL_TEXTURE", 0),)), "build",
                 "untextured scene, texturing compiled in vs out")
        for scene in ("tris8000", "large12"):
            pair("bands (FXL_BANDS=0)", scene, Run(scene),
                 Run(scene, knobs=base + (("FXL_BANDS", 0),)), "build",
                 "full-height band, banding compiled in vs out")
        for scene in ("lit1000", "tris8000"):
            pair("change tracking (FXL_TRACK_OBJECTS=0)", scene, Run(scene),
                 Run(scene, knobs=base + (("FXL_TRACK_OBJECTS", 0),)), "build",
                 "full redraw, per-object change tracking of the dirty rectangles compiled in vs out")
        # Run-time costs of each feature when used.
        pair("depth test", "large12", Run("large12"), Run("large12", depth=0), "runtime", "on vs off")
        pair("lighting", "lit1000", Run("lit1000"), Run("lit1000", shade="gouraud"), "runtime",
             "lit vs Gouraud")
        pair("perspective correction", "large12", Run("large12"), Run("large12", persp="affine"),
             "runtime", "exact vs affine")
        pair("perspective span-16", "large12", Run("large12", persp="subdiv"),
             Run("large12", persp="affine"), "runtime", "span-16 vs affine")
        pair("backface culling", "lit1000", Run("lit1000"), Run("lit1000", cull="none"), "runtime",
             "cull back vs none (negative: culling saves work)")
        pair("front-face culling", "lit1000", Run("lit1000", cull="front"), Run("lit1000", cull="none"),
             "runtime", "cull front vs none (negative: culling saves work)")
        pair("object culling (bounding sphere)", "lit1000", Run("lit1000", ghosts=True), Run("lit1000"),
             "runtime", "4 more spheres (1,000 triangles) behind the camera vs without them")
        pair("dirty rectangles", "move", Run("move", move=True), Run("move"), "runtime",
             "moving frame (only the cube's old and new pixels redrawn) vs full redraw (negative: saves work)")
        flat = list(dict.fromkeys([r["on"] for r in rows] + [r["off"] for r in rows]))
        cg = dict(zip(flat, self.par(lambda r: callgrind(r)["host_instr"], flat)))
        m0 = dict(zip(flat, self.par(lambda r: arm_count(r, "m0", frames=2 if r.move else 1)["instr"], flat)))
        # For the build rows: where the difference is, per function (host, exclusive).
        bflat = list(dict.fromkeys([r["on"] for r in rows if r["kind"] == "build"]
                                   + [r["off"] for r in rows if r["kind"] == "build"]))
        prof = dict(zip(bflat, self.par(lambda r: callgrind_profile(r, top=10000)["functions"], bflat)))
        out = []
        for r in rows:
            on_h, off_h = cg[r["on"]], cg[r["off"]]
            on_m, off_m = m0[r["on"]], m0[r["off"]]
            row = {"feature": r["feature"], "scene": r["scene"], "kind": r["kind"], "note": r["note"],
                   "host_on": on_h, "host_off": off_h, "host_pct": 100.0 * (on_h - off_h) / off_h,
                   "m0_on": on_m, "m0_off": off_m, "m0_pct": 100.0 * (on_m - off_m) / off_m,
                   "pass": (abs(100.0 * (on_h - off_h) / off_h) < 1.0 and abs(100.0 * (on_m - off_m) / off_m) < 1.0)
                   if r["kind"] == "build" else None}
            if r["kind"] == "build":
                a, b = prof.get(r["on"]) or {}, prof.get(r["off"]) or {}
                deltas = sorted(((a.get(k, 0) - b.get(k, 0), k) for k in set(a) | set(b)),
                                key=lambda x: -abs(x[0]))
                row["host_fn_delta"] = {k: v for v, k in deltas[:4] if v}
            out.append(row)
        self.res["features"] = out

    # -- small moving object: dirty rectangles
    def dirty(self) -> None:
        """The moving frame (frame 1: the cube moved from where frame 0 drew it) against a full
        redraw of the same frame (fxl_renderer_invalidate first), for "move" (a static
        background of real geometry covering the screen, the issue's case) and "moveclear"
        (the cube over the cleared background). Cortex-M0 with the stage clock and the
        instructions per function; host with callgrind, per function too."""
        rows = []
        for scene in ("move", "moveclear"):
            if scene not in SCENES:
                continue
            mv, full = Run(scene, move=True), Run(scene)
            cg_mv, cg_full = self.par(callgrind, [mv, full])
            m0_mv, m0_full = self.par(lambda r: arm_count(r, "m0", profile=True, frames=2), [mv, full])
            prof_mv, prof_full = self.par(callgrind_profile, [mv, full])
            res = {"scene": scene, "w": 320, "h": 240,
                   "host_frame": cg_mv["host_instr"], "host_full": cg_full["host_instr"],
                   "m0_frame": m0_mv["instr"], "m0_full": m0_full["instr"],
                   "bytes_frame": cg_mv["flushed_bytes"], "bytes_full": cg_full["flushed_bytes"],
                   "dirty_rects": (cg_mv.get("stats") or {}).get("dirty_count"),
                   "stats_frame": cg_mv.get("stats"), "stats_full": cg_full.get("stats"),
                   "m0_stats_frame": m0_mv.get("stats"), "m0_stats_full": m0_full.get("stats"),
                   "m0_functions_frame": m0_mv.get("functions"), "m0_functions_full": m0_full.get("functions"),
                   "host_functions_frame": prof_mv.get("functions"),
                   "host_functions_full": prof_full.get("functions"),
                   "callgrind_cmd": cg_mv.get("callgrind_cmd"), "callgrind_cmd_full": cg_full.get("callgrind_cmd")}
            res["cost_pct"] = 100.0 * res["host_frame"] / res["host_full"]
            res["m0_cost_pct"] = 100.0 * res["m0_frame"] / res["m0_full"]
            res["bytes_pct"] = 100.0 * res["bytes_frame"] / max(res["bytes_full"], 1)
            res["pass"] = res["cost_pct"] <= 10 and res["bytes_pct"] <= 10 and res["m0_cost_pct"] <= 10
            rows.append(res)
        self.res["dirty_rows"] = rows
        if rows:
            self.res["dirty"] = rows[0]     # the case ("move")

    # -- bands
    def bands(self, scenes: list[str]) -> None:
        rows = []
        for s in scenes:
            bands = (0, 1, 8, 16, 32)
            runs = [Run(s, band=b) for b in bands]
            cg = self.par(callgrind, runs)
            m0 = self.par(lambda r: arm_count(r, "m0")["instr"], runs)
            imgs = self.par(image_of, runs)
            if cg[0] is None or m0[0] is None:
                continue
            for b, c, m, im in zip(bands, cg, m0, imgs):
                if c is None or m is None:
                    continue
                rows.append({"scene": s, "band": b or 240, "host_instr": c["host_instr"], "m0_instr": m,
                             "host_pct": 100.0 * (c["host_instr"] - cg[0]["host_instr"]) / cg[0]["host_instr"],
                             "m0_pct": 100.0 * (m - m0[0]) / m0[0],
                             "bands_drawn": (c.get("stats") or {}).get("bands"),
                             "same_image": None if im is None or imgs[0] is None else bool((im == imgs[0]).all())})
        self.res["bands"] = rows

    # -- FPS table: Cortex-M0 and M4 counts at 240x240
    def fps(self, scenes: list[str]) -> None:
        runs = [Run(s, 240, 240) for s in scenes]
        m0 = self.par(lambda r: arm_count(r, "m0")["instr"], runs)
        m4 = self.par(lambda r: arm_count(r, "m4")["instr"], runs)
        self.res["fps"] = [{"scene": s, "w": 240, "h": 240, "m0_instr": a, "m4_instr": b}
                           for s, a, b in zip(scenes, m0, m4)]

    # -- the 1,000-triangle goal with a per-stage profile
    def goal_1000(self) -> None:
        run = Run("lit1000", 240, 240)
        c = arm_count(run, "m0", profile=True)
        m3 = arm_count(run, "m3", profile=True)
        prof = callgrind_profile(run)
        self.res["goal1000"] = {"scene": "lit1000", "w": 240, "h": 240, "m0_instr": c["instr"],
                                "limit": 1.6e6, "pass": c["instr"] <= 1.6e6,
                                "m0_stages": {k: c["stats"][k] for k in ("time_transform", "time_setup", "time_raster", "time_flush")},
                                "m3_instr": m3["instr"],
                                "m3_stages": {k: m3["stats"][k] for k in ("time_transform", "time_setup", "time_raster", "time_flush")},
                                "stats": c["stats"], "host_profile": prof,
                                "m0_functions": c.get("functions", {})}

    def check_counter(self) -> None:
        """Uses the native block counter only if it counts exactly what ucount.py counts."""
        so = build_ucfast()
        if not so:
            self.note("native block counter did not build: Cortex-M counts use ucount.py's Python hook")
            return
        run = Run("large12", 128, 64)
        try:
            slow = arm_count(run, "m0")
            FAST[:] = [so]
            fast = arm_count(run, "m0")
        except Exception as e:
            FAST.clear()
            self.note(f"native block counter failed ({e}); using ucount.py's Python hook")
            return
        if slow["frames"] != fast["frames"] or slow["checksum"] != fast["checksum"]:
            FAST.clear()
            self.note(f"native block counter disagrees with ucount.py ({fast['frames']} vs {slow['frames']}); "
                      "using ucount.py's Python hook")
        else:
            self.res["meta"]["counter"] = (f"tests/bench/ucfast.c native block hook, checked equal to "
                                           f"tests/emu/ucount.py on large12 128x64 M0 ({slow['instr']} instructions)")

    def check_same_image(self) -> None:
        """The Cortex-M image must render what the host renders (same checksum)."""
        run = Run("lit1000", 240, 240)
        host = native(run, [])
        m0 = arm_count(run, "m0")
        m3 = arm_count(run, "m3")
        ok = host.get("checksum") == m0["checksum"] == m3["checksum"]
        self.res["arm_matches_host"] = {"scene": "lit1000", "host": host.get("checksum"),
                                        "m0": m0["checksum"], "m3": m3["checksum"], "same": ok}
        if not ok:
            self.note("WARNING: the Cortex-M image differs from the host image for lit1000")


def main() -> int:
    ap = argparse.ArgumentParser(description="Fixel renderer benchmarks")
    ap.add_argument("--out", default=str(BENCH / "render_results.json"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--quick", action="store_true", help="fewer scenes and repetitions")
    ap.add_argument("--count-worker", nargs=5, metavar=("ELF", "CPU", "OPTS", "PROFILE", "FRAMES"))
    ap.add_argument("--fast", help="native block counter (with --count-worker)")
    ap.add_argument("--only", default="", help="comma list of parts to run")
    ap.add_argument("--src", choices=("tree", "head"), default="tree",
                    help="firmware and reference sources: the working tree or the last commit")
    a = ap.parse_args()
    if a.count_worker:
        elf, cpu, opts, prof, frames = a.count_worker
        count_worker(elf, cpu, json.loads(opts), int(prof), int(frames), a.fast)
        return 0
    t0 = time.time()
    if a.src == "head":
        use_head()
    s = Suite(a.jobs, a.quick)
    s.res["meta"]["sources"] = "last commit (git archive HEAD)" if a.src == "head" else "working tree"
    extra = [k for k in ("FXL_LIGHTING", "FXL_SPECULAR", "FXL_TEXTURE", "FXL_BANDS", "FXL_TRACK_OBJECTS")]
    host_cfgs = [dict(knobs_t(FXL_SUBPIXEL_BITS=sp, FXL_DEPTH_BITS=d)) for sp in (0, 2, 4, 6, 8) for d in (16, 32)]
    host_cfgs += [dict(knobs_t(FXL_TRIG_TABLE_BITS=6)), dict(knobs_t(FXL_TRIG_TABLE_BITS=10)),
                  dict(knobs_t(FXL_RECIP_METHOD=1)), dict(knobs_t(FXL_DEPTH_BITS=0))]
    host_cfgs += [dict(knobs_t() + ((k, 0),)) for k in extra]
    arm_cfgs = [(dict(knobs_t()), c) for c in ("m0", "m3", "m4", "m4f")]
    arm_cfgs += [(dict(knobs_t(FXL_SUBPIXEL_BITS=sp)), c) for sp in (0, 2, 4, 6, 8)
                 if sp != DEFAULT_KNOBS["FXL_SUBPIXEL_BITS"] for c in ("m0", "m3")]
    arm_cfgs += [(dict(knobs_t(FXL_DEPTH_BITS=32)), c) for c in ("m0", "m3")]
    arm_cfgs += [(dict(knobs_t(FXL_TRIG_TABLE_BITS=t)), c) for t in (6, 10) for c in ("m0", "m3")]
    arm_cfgs += [(dict(knobs_t(FXL_RECIP_METHOD=1)), c) for c in ("m0", "m3")]
    arm_cfgs += [(dict(knobs_t(FXL_DEPTH_BITS=0)), "m0")] + [(dict(knobs_t() + ((k, 0),)), "m0") for k in extra]
    log(f"building {len(host_cfgs)} host and {len(arm_cfgs)} Cortex-M configurations")
    for f in build_all(a.jobs, host_cfgs, arm_cfgs):
        s.note(f"build failed: {f}")
    exe = host_cmd(dict(knobs_t())).out
    s.res["meta"]["build_host_default"] = " ".join(host_cmd(dict(knobs_t())).equivalent)
    s.res["meta"]["build_m0_default"] = " ".join(arm_cmd(dict(knobs_t()), "m0").equivalent)
    SCENES[:] = sh([str(exe), "--list"]).stdout.split()
    s.check_counter()
    table_scenes = [x for x in SCENES if x not in ("move", "moveclear")]
    grid_scenes = [x for x in ("large12", "lit1000", "tris8000", "textured", "heightfield") if x in SCENES]
    if a.quick:
        grid_scenes = grid_scenes[:2]
        table_scenes = [x for x in ("cube", "big12", "large12", "lit1000") if x in SCENES]
    parts = a.only.split(",") if a.only else ["scenes", "grid", "float", "features", "dirty", "bands",
                                              "fps", "goal1000", "same"]

    def scenes_part() -> None:
        s.scene_table(table_scenes)
        s.goals()
    steps: list[tuple[str, Callable[[], object]]] = [
        ("scenes", scenes_part),
        ("grid", lambda: s.grid(grid_scenes, [x for x in grid_scenes if x != "tris8000"])),
        ("float", lambda: s.float_vs_fixed([x for x in ("large12", "lit1000", "move") if x in SCENES])),
        ("features", s.features),
        ("dirty", s.dirty),
        ("bands", lambda: s.bands(["large12", "tris8000"])),
        ("fps", lambda: s.fps(table_scenes)),
        ("goal1000", s.goal_1000),
        ("same", s.check_same_image)]
    for name, fn in steps:
        if name not in parts:
            continue
        t = time.time()
        log(f"{name} ...")
        try:
            fn()
        except Exception as e:   # one failing part must not lose the others
            s.note(f"part {name} failed: {type(e).__name__}: {str(e)[-800:]}")
        log(f"{name} done in {time.time() - t:.0f} s")
    s.res["seconds"] = round(time.time() - t0, 1)
    import resource
    ru_self, ru_ch = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    s.res["cpu_seconds"] = round(ru_self.ru_utime + ru_self.ru_stime + ru_ch.ru_utime + ru_ch.ru_stime, 1)
    try:
        s.res["load_average"] = os.getloadavg()
    except OSError:
        pass
    s.pool.shutdown()

    def enc(o: Any) -> Any:
        if isinstance(o, (np.integer,)):
            return int(o)
        if isinstance(o, (np.floating,)):
            return float(o)
        raise TypeError(type(o))
    Path(a.out).write_text(json.dumps(s.res, indent=1, default=enc) + "\n")
    log(f"wrote {a.out} in {s.res['seconds']} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Commands that talk to a board or the simulator: info, fault, render, stream, capture, stats."""
from __future__ import annotations

import argparse
import io
import json
import os
import sys
import time
from fractions import Fraction
from pathlib import Path
from typing import IO, Any, Dict, List, Optional, Union

import numpy as np

from fixel import fault as ffault
from fixel import matrix as mx
from fixel import mesh as fmesh
from fixel import ports
from fixel import protocol as P
from fixel import scene as fscene
from fixel.cli import command, count, note, number
from fixel.cli.files import _mesh_args, check_output_path, load_mesh
from fixel.cli.progress import progress
from fixel.errors import FixelError, UsageError
from fixel.outfile import Replacing, named, replace_with

PIXEL_FORMATS = ["RGB565_LE", "RGB565_BE", "RGB888", "GRAY8", "GRAY4", "MONO1"]
FEATURES = list(P.FEATURE_NAMES)
IMAGE_TYPES = (".png", ".ppm")


def connect(args: argparse.Namespace, url: Optional[str] = None,
            on_send: Optional[Any] = None) -> Any:
    """Open the device the arguments name (--port, FIXEL_PORT, or auto-detection)."""
    from fixel.api import Device

    target = url or ports.choose(getattr(args, "port", None))
    return Device.connect(target, connect_timeout=max(0.5, float(getattr(args, "timeout", 2.0))),
                          on_send=on_send)


def check_image_path(path: str) -> None:
    if Path(path).suffix.lower() not in IMAGE_TYPES:
        raise UsageError(f"-o {path}: write a .png or a .ppm file")
    check_output_path(path)


def save_image(path: str, image: np.ndarray) -> None:
    """Writes a new file beside PATH and renames it over PATH (fixel.outfile): a write that
    fails part way (a full disk) leaves an older image whole, not truncated."""
    from fixel.api import ppm_bytes

    if path.lower().endswith(".ppm"):
        data = ppm_bytes(image)
    else:
        from PIL import Image

        buf = io.BytesIO()
        Image.fromarray(np.ascontiguousarray(image, dtype=np.uint8), "RGB").save(buf, format="PNG")
        data = buf.getvalue()
    replace_with(path, data)


# ------------------------------------------------------------------------------ info

def _json_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print JSON")


def describe_info(info: Any) -> List[str]:
    fmt = PIXEL_FORMATS[info.pixel_format] if info.pixel_format < len(PIXEL_FORMATS) else str(info.pixel_format)
    feats = [n for i, n in enumerate(FEATURES) if info.features & (1 << i)] or ["none"]
    fw = info.fw_version
    return [
        f"display      {info.width}x{info.height} {fmt}"
        + (f", {info.band_rows}-row bands" if info.band_rows and info.band_rows < info.height else ""),
        f"firmware     {fw >> 16}.{(fw >> 8) & 255}.{fw & 255}, protocol {info.proto_version}",
        f"features     {', '.join(feats)}",
        f"link         payload {info.max_payload} B, receive window {info.rx_window} B, "
        f"session {info.session:04x}",
        f"mesh memory  {info.mesh_memory} B ({info.mesh_free} B free)",
        f"limits       {info.max_meshes} meshes, {info.max_objects} objects, {info.max_vertices} "
        f"vertices per mesh, {info.max_lights} lights",
        f"clock        {info.clock_hz} Hz (unit of stage times)",
    ]


@command("info", help="show what the board reports about itself (HELLO)", args=_json_arg,
         device=True)
def cmd_info(args: argparse.Namespace) -> int:
    """Connect and print the board's HELLO_INFO: display, pixel format, memory, limits,
    features and firmware version; and, on a board with a fault record (feature "fault")
    whose count is not 0, that runs in safe mode or whose panel failed to initialise, the
    record as `fixel fault` shows it.
    A board with feature "fault_streak" says whether it runs in safe mode (--json:
    "safe_mode"). A FAULT_RECORD that fails (refused, a reply that does not decode, no
    answer) is said to be unavailable, and why, after the rest (--json: "fault_unavailable").
    STATS' panel_errors, when not 0, says the panel failed while the board ran (--json:
    "panel_errors"); a STATS that fails leaves it out, as does firmware before that counter."""
    rec: Optional[P.FaultRecord] = None
    unavailable = ""
    with connect(args) as dev:
        info = dev.info
        if info.features & P.FEAT_FAULT:
            try:
                rec = dev.fault_record()
            except FixelError as e:  # DeviceError, VerifyError, LinkIOError
                unavailable = str(e) or type(e).__name__
        panel_errors = _panel_errors(dev)
    safe = rec.safe_mode if rec is not None else None
    if rec is not None and not rec.count and not rec.mode:
        rec = None
    if args.json:
        from dataclasses import asdict

        out: Dict[str, Any] = asdict(info)
        if safe is not None:
            out["safe_mode"] = safe
        if rec is not None:
            out["fault"] = ffault.to_json(rec)
        if unavailable:
            out["fault_unavailable"] = unavailable
        if panel_errors:
            out["panel_errors"] = panel_errors
        print(json.dumps(out, indent=2))
    else:
        lines = describe_info(info) + (ffault.describe(rec) if rec is not None else [])
        if panel_errors:
            lines.append(f"panel errors {panel_errors} flushes the panel's driver could not "
                         f"complete (fixel stats: panel_errors)")
        print("\n".join(lines + ([f"fault        unavailable: {unavailable}"] if unavailable else [])))
    return 0


def _panel_errors(dev: Any) -> int:
    """STATS' panel_errors: one request more than HELLO; 0 when the STATS fails or the
    firmware predates the counter, since the rest of `info` does not depend on it."""
    try:
        return int(dev.stats().get("panel_errors", 0))
    except FixelError:  # DeviceError, VerifyError, LinkIOError
        return 0


def _fault_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--clear", action="store_true",
                   help="clear the record once read, so the next count starts from 0")
    _json_arg(p)


@command("fault", help="the board's last HardFault (FAULT_RECORD): pc, lr, xpsr, CFSR, HFSR; "
                        "faults in a row and safe mode",
         args=_fault_args, device=True)
def cmd_fault(args: argparse.Namespace) -> int:
    """FAULT_RECORD: how many HardFaults the board took since power-up or the last clear, and
    for the last one pc, lr and xpsr from its exception frame, and CFSR and HFSR (ARMv7-M;
    0 on ARMv6-M) with their bits by name. The board resets itself after a fault; this says
    why it did. A board with feature "fault_streak" also gives the faults in a row and
    whether it started in safe mode (without its panel, after faulting on every start).
    A device without the record (the simulator) is a usage error (exit 2)."""
    with connect(args) as dev:
        rec = dev.fault_record(clear=args.clear)
    if args.json:
        print(json.dumps(ffault.to_json(rec), indent=2))
    else:
        print("\n".join(ffault.describe(rec)))
    if args.clear and rec.count:
        note(args, "fault record cleared" + ("; the board stays in safe mode until it resets"
                                             if rec.safe_mode else ""))
    return 0


# ------------------------------------------------------------------------------ render

def _render_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="scene file (JSON, see host/SCENE.md)")
    p.add_argument("-o", "--output", required=True, help="image to write: .png or .ppm")
    p.add_argument("--sim", action="store_true",
                   help="start a simulator with the scene's display size instead of using a board")
    p.add_argument("--record", metavar="FILE",
                   help="also write every byte sent to the device: `fixel-sim play FILE -o out.ppm "
                        "--width W --height H --format F` renders the same frame again given the "
                        "device's panel size and format (`fixel info`); FILE - is standard output, "
                        "for `fixel-sim play -` at the other end of a pipe")


def sim_url(sc: fscene.Scene) -> str:
    q = []
    if sc.width:
        q.append(f"width={sc.width}")
    if sc.height:
        q.append(f"height={sc.height}")
    return "sim://" + ("?" + "&".join(q) if q else "")


def send_scene(args: argparse.Namespace, dev: Any, sc: fscene.Scene, label: str) -> None:
    fscene.check_limits(sc, dev.info, label)
    total = sum(fscene.blob_sizes(sc))
    with progress(args, total, "meshes" + (" and textures" if sc.device_textures() else "")) as bar:
        fscene.send(sc, dev, progress=bar.update)


class _Stdout:
    """--record -: the bytes go to standard output as they are sent, flushed at once, so a
    reader at the other end of a pipe (`fixel-sim play -`) has each request when the device
    does. Nothing else of render's goes to stdout: notes, progress and errors are on stderr."""

    NAME = "standard output"

    def __init__(self) -> None:
        self.file: IO[bytes] = sys.stdout.buffer

    def write(self, data: bytes) -> None:
        try:
            self.file.write(data)
            self.file.flush()
        except OSError as e:  # the reader went away (EPIPE), or a full disk behind `>`
            raise named(self.NAME, e) from None

    def commit(self) -> None:
        self.write(b"")

    def discard(self) -> None:
        pass


class Record:
    """--record FILE: written to a new file beside FILE, renamed over it once the frame is
    drawn (fixel.outfile), so a render that fails (no device, a scene too large for it) keeps
    an older recording and leaves no partial one. FILE "-" is standard output, and a FILE
    that is not a regular file (a pipe, a FIFO, /dev/stdout) is written in place, as the
    bytes are sent: a reader gets what was sent before a failure. "-" with standard output
    a terminal is a usage error, as gzip refuses it: the frames are binary and would garble
    the screen (a FILE such as /dev/tty is taken as asked)."""

    def __init__(self, path: str) -> None:
        self.out: Union[Replacing, _Stdout]
        if path == "-":
            if sys.stdout is not None and sys.stdout.isatty():
                raise UsageError("--record -: standard output is a terminal, and the recording is "
                                 "binary: redirect it to a file or a pipe (`| fixel-sim play -`), "
                                 "or give --record a file name")
            self.out = _Stdout()
            return
        if os.path.isdir(path):
            raise UsageError(f"--record {path}: is a directory")
        try:
            self.out = Replacing(path)
        except OSError as e:
            raise UsageError(f"--record {path}: {e.strerror or e}") from None

    def write(self, data: bytes) -> None:
        self.out.write(data)

    def commit(self) -> None:
        self.out.commit()

    def discard(self) -> None:
        self.out.discard()


@command("render", help="stream a scene to the board or the simulator and capture the frame",
         args=_render_args, device=True)
def cmd_render(args: argparse.Namespace) -> int:
    """Load and validate SCENE, send it (meshes, objects, camera, lights, state), draw one
    frame and write what the device shows to OUTPUT (PNG or PPM). Nothing is sent unless the
    whole scene is valid and fits the device."""
    check_image_path(args.output)
    sc = fscene.load(args.scene)  # every error is found here, before a device is opened
    if args.sim and args.port:
        raise UsageError("--sim and --port exclude each other")
    note(args, f"{args.scene}: {sc.summary()}")
    for name, entry in sc.meshes.items():
        part = entry.parts[0]
        if part.fit != fmesh.IDENTITY_FIT:
            note(args, f"  mesh {name}: {part.fit.describe()}")
        if part.normals_computed:
            note(args, f"  mesh {name}: normals computed (the mesh has none)")
    record = Record(args.record) if args.record else None
    try:
        with connect(args, sim_url(sc) if args.sim else None,
                     on_send=record.write if record else None) as dev:
            send_scene(args, dev, sc, args.scene)
            dev.draw()
            image = dev.capture()
        if record:
            record.commit()
    finally:
        if record:
            record.discard()
    save_image(args.output, image)
    note(args, f"wrote {args.output} ({image.shape[1]}x{image.shape[0]})")
    return 0


# ------------------------------------------------------------------------------ stream

def _stream_args(p: argparse.ArgumentParser) -> None:
    _mesh_args(p)
    p.add_argument("--spin", action="store_true", help="rotate the mesh about the y axis")
    p.add_argument("--rate", type=number(), default=60.0, help="target frames per second (default 60; 0: as fast as the link allows)")
    p.add_argument("--speed", type=number(finite=True), default=90.0, help="spin speed in degrees per second (default 90)")
    p.add_argument("--seconds", type=number(minimum=0.0), default=None, help="stop after this long (default: until Ctrl-C)")
    p.add_argument("--frames", type=count, default=None, help="stop after this many frames")
    p.add_argument("--no-draw", action="store_true", help="stream matrices only, without DRAW_FRAME")
    p.add_argument("--color", default="#ffc060", help="object colour (#rrggbb) when the mesh has none")
    p.add_argument("--sim", action="store_true", help="start a simulator instead of using a board")
    p.add_argument("--anim", action="store_true",
                   help="MESH is a rig (glTF with a skin and an animation, or animation JSON): "
                        "play its animation with SET_BONES (fixel.cli.anim)")
    p.add_argument("--anim-speed", type=number(finite=True), default=1.0,
                   help="animation time scale (default 1)")


def _parse_color(text: str) -> int:
    s = text.lstrip("#")
    try:
        if len(s) != 6:
            raise ValueError
        return int(s, 16)
    except ValueError:
        raise UsageError(f"--color {text}: expected #rrggbb") from None


class RateLine:
    """The live 'fps / matrices per second / throughput' line on stderr."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.t0 = self.t_last = time.monotonic()
        self.frames_last = 0
        self.bytes_last = 0
        self.text = ""

    def update(self, frames: int, matrices: int, link_bytes: int, final: bool = False,
               force: bool = False) -> None:
        """Every half second: rates over the last interval; final (or force): averages over
        the run, printed at once."""
        final = final or force
        now = time.monotonic()
        if not final and now - self.t_last < 0.5:
            return
        if final:
            dt, df, db = max(1e-9, now - self.t0), frames, link_bytes
        else:
            dt, df, db = max(1e-9, now - self.t_last), frames - self.frames_last, link_bytes - self.bytes_last
        self.text = (f"frames {frames}  {df / dt:7.1f} fps  {matrices / max(1e-9, now - self.t0):7.1f} "
                     f"matrices/s  {db / dt / 1024.0:8.1f} KiB/s to the device"
                     f"{'  (average)' if final else ''}")
        if self.enabled:
            sys.stderr.write("\r" + self.text)
            sys.stderr.flush()
        self.t_last, self.frames_last, self.bytes_last = now, frames, link_bytes

    def close(self) -> None:
        if self.enabled and self.text:
            sys.stderr.write("\n")


def spin_angle(speed: float, t: float) -> float:
    """speed * t degrees, taken modulo 360 exactly (as fractions): the product of a large
    finite --speed and the run time overflows to inf (--speed 1e308 after 1.8 s), and a
    rotation by inf is not a number."""
    return float(Fraction(speed) * Fraction(t) % 360)


def wait_for_frame(t0: float, frame: int, period: float, seconds: Optional[float]) -> None:
    """Sleeps until frame number `frame` is due, at t0 + frame * period (period 0: at once),
    or until --seconds ends the run, if that comes first: a rate below one frame in the run
    (--rate 0.2 --seconds 1) stops on time. The sleep goes in steps of at most a minute, as
    time.sleep overflows the platform's time_t for the wait of a tiny rate (--rate 1e-300)."""
    if not period:
        return
    due = t0 + frame * period
    if seconds is not None:
        due = min(due, t0 + seconds)
    while True:
        delay = due - time.monotonic()
        if delay <= 0:
            return
        time.sleep(min(delay, 60.0))


@command("stream", help="upload a mesh once, then stream matrices at a target rate (--spin)",
         args=_stream_args, device=True)
def cmd_stream(args: argparse.Namespace) -> int:
    """Upload MESH once, then send its model matrix (and DRAW_FRAME) at --rate frames per
    second, showing frames per second, matrix updates per second and link throughput."""
    if getattr(args, "anim", False):
        from fixel.cli.anim import stream_anim
        return stream_anim(args)
    parts = load_mesh(args)  # validated in full before the device is opened
    color = _parse_color(args.color)
    if args.rate < 0:
        raise UsageError("--rate must be >= 0")
    if args.sim and args.port:
        raise UsageError("--sim and --port exclude each other")
    with connect(args, "sim://" if args.sim else None) as dev:
        info = dev.info
        if len(parts) > max(1, info.max_meshes) or any(p.vertex_count > info.max_vertices > 0 for p in parts):
            raise UsageError(f"{args.mesh}: {len(parts)} meshes of up to "
                             f"{max(p.vertex_count for p in parts)} vertices do not fit this device "
                             f"({info.max_meshes} meshes, {info.max_vertices} vertices each)")
        total = sum(fscene.blob_size(p) for p in parts)
        if total > info.mesh_memory:  # checked before the RESET, which clears the device's scene
            raise UsageError(f"{args.mesh}: {total} bytes of mesh data, the device has "
                             f"{info.mesh_memory} bytes of mesh memory")
        lit = bool(info.features & 2)
        dev.reset()
        with progress(args, total, "upload") as bar:
            for k, q in enumerate(parts):
                dev.upload_mesh(k, q, progress=fscene.stepper(bar.update))
        for k, q in enumerate(parts):
            shade = fscene.SHADE["lit"] if lit else (fscene.SHADE["gouraud"] if q.colors is not None
                                                     else fscene.SHADE["flat"])
            dev.set_object(k, k, color=color, shade=shade)
        dev.set_camera(mx.look_at((0, 0.6, 3.2), (0, 0, 0), (0, 1, 0)),
                       mx.perspective(45.0, dev.width / float(dev.height), 0.5, 20.0))
        if lit:
            dev.set_light(0, (0.4, 0.6, 1.0), 0xFFFFFF)
            dev.set_state(clear_color=0x101018, ambient=0x303030, full_redraw=True)
        else:
            dev.set_state(clear_color=0x101018, full_redraw=True)
        line = RateLine(enabled=not args.quiet)
        frames = matrices = 0
        t0 = time.monotonic()
        period = 1.0 / args.rate if args.rate > 0 else 0.0
        bytes0 = dev.link.stats.bytes_sent
        try:
            while True:
                now = time.monotonic() - t0
                if args.seconds is not None and now >= args.seconds:
                    break
                if args.frames is not None and frames >= args.frames:
                    break
                angle = spin_angle(args.speed, now) if args.spin else 0.0
                model = mx.rotate(angle, (0, 1, 0)) @ mx.rotate(15.0, (1, 0, 0))
                for k in range(len(parts)):
                    dev.set_matrix(k, model)
                    matrices += 1
                if not args.no_draw:
                    dev.draw(wait=False)
                frames += 1
                line.update(frames, matrices, dev.link.stats.bytes_sent - bytes0)
                wait_for_frame(t0, frames, period, args.seconds)
        except KeyboardInterrupt:
            pass
        dev.sync()
        line.update(frames, matrices, dev.link.stats.bytes_sent - bytes0, final=True)
        line.close()
        elapsed = time.monotonic() - t0
    note(args, f"streamed {frames} frames, {matrices} matrices in {elapsed:.2f} s "
               f"({frames / max(elapsed, 1e-9):.1f} fps)")
    return 0


# ------------------------------------------------------------------------------ capture, stats

def _capture_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("-o", "--output", required=True, help="image to write: .png or .ppm")
    p.add_argument("--rect", help="X,Y,W,H: only this rectangle")


@command("capture", help="read the framebuffer back to a PNG or PPM", args=_capture_args,
         device=True)
def cmd_capture(args: argparse.Namespace) -> int:
    """READBACK the board's current frame (or --rect) into OUTPUT."""
    check_image_path(args.output)
    rect = None
    if args.rect:
        try:
            rect = [int(v) for v in args.rect.split(",")]
            if len(rect) != 4:
                raise ValueError
        except ValueError:
            raise UsageError(f"--rect {args.rect}: expected X,Y,W,H") from None
    with connect(args) as dev:
        if rect is not None:
            x, y, w, h = rect
            if w <= 0 or h <= 0 or x < 0 or y < 0 or x + w > dev.width or y + h > dev.height:
                raise UsageError(f"--rect {args.rect}: outside the {dev.width}x{dev.height} panel")
            image = dev.readback(x, y, w, h)
        else:
            image = dev.capture()
    save_image(args.output, image)
    note(args, f"wrote {args.output} ({image.shape[1]}x{image.shape[0]})")
    return 0


STAGES = ("t_transform", "t_setup", "t_raster", "t_flush")


@command("stats", help="per-stage counters and times of the board", args=_json_arg, device=True)
def cmd_stats(args: argparse.Namespace) -> int:
    """STATS: totals since boot or RESET: objects and triangles per culling reason, pixels,
    bytes flushed, link counters, and stage times in the board's clock. --json adds "bits":
    each counter's width (32, or 64 for a stage time with its high word), the modulo of the
    difference of two replies; the counters stay plain numbers beside clock_hz."""
    with connect(args) as dev:
        stats = dev.stats()
        hz = dev.info.clock_hz
    if args.json:
        bits = {k: stats.bits(k) for k in stats}
        print(json.dumps({"clock_hz": hz, **stats, "bits": bits}, indent=2))
        return 0
    if not stats:  # a STATS reply of 0 counters: nothing to line up (max() of none fails)
        note(args, "the device reports no counters")
        return 0
    frames = stats.get("frames", 0)
    width = max(len(k) for k in stats)
    for k, v in stats.items():
        extra = ""
        if k in STAGES and hz:
            extra = "  (" + _stage_time(v, hz, frames, stats.bits(k)) + ")"
        print(f"{k:<{width}}  {v:>12}{extra}")
    return 0


def _stage_time(ticks: int, hz: int, frames: int, bits: int) -> str:
    """A stage's total as ms (and per frame); a 32-bit total (a device that sends no high
    words) is modulo 2^32 ticks, which the line says with the time that is at this clock."""
    ms = ticks * 1000.0 / hz
    text = f"{ms:.3f} ms" + (f", {ms / frames:.3f} ms/frame" if frames else "")
    if bits == 32:
        text += f"; modulo 2^32 ticks = {(1 << 32) / hz:.3f} s"
    return text



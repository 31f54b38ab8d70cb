"""Commands for picking and skeletal animation: `fixel pick X Y`, and the player behind
`fixel stream --anim RIG` (a glTF file with a skin and an animation, or an animation JSON)."""
from __future__ import annotations

import argparse
import json
import time

import numpy as np

from fixel import anim as fanim
from fixel import matrix as mx
from fixel import mesh as fmesh
from fixel import pick as fpick
from fixel import scene as fscene
from fixel.cli import command, note
from fixel.errors import UsageError


def _pick_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("x", type=int, help="pixel column (0 = left)")
    p.add_argument("y", type=int, help="pixel row (0 = top)")
    p.add_argument("--no-sphere", action="store_true",
                   help="test every triangle (no bounding-sphere rejection)")
    p.add_argument("--json", action="store_true", help="print the hit as JSON")


@command("pick", help="which object, triangle and point are under pixel X, Y", args=_pick_args,
         device=True)
def cmd_pick(args: argparse.Namespace) -> int:
    """Ask the board which object of its current scene is drawn at pixel (X, Y): the object
    id, the triangle, the barycentric coordinates, the depth and the world point of the
    nearest hit (or nothing)."""
    from fixel.cli.device import connect

    if args.x < 0 or args.y < 0:
        raise UsageError(f"pixel ({args.x}, {args.y}): coordinates must be >= 0")
    with connect(args) as dev:
        hit = fpick.pick(dev, args.x, args.y, no_sphere=args.no_sphere)
    if args.json:
        print(json.dumps({"x": args.x, "y": args.y, "object": hit.object_id,
                          "triangle": hit.triangle if hit.hit else None,
                          "barycentric": list(hit.barycentric) if hit.hit else None,
                          "depth": hit.depth if hit.hit else None,
                          "point": list(hit.point) if hit.hit else None}))
    else:
        print(hit.describe(args.x, args.y))
    return 0


def stream_anim(args: argparse.Namespace) -> int:
    """`fixel stream --anim RIG`: upload the rig's mesh, skeleton and weights once, then send
    the bone poses of its animation (looping) and DRAW_FRAME at --rate frames per second."""
    from fixel.cli.device import RateLine, _parse_color, connect, wait_for_frame

    given = [opt for opt, on in (("--spin", args.spin), ("--format", args.format is not None),
                                 ("--no-fit", args.no_fit), ("--split", args.split)) if on]
    if given:
        raise UsageError(f"--anim plays the rig as its file defines it: {', '.join(given)} "
                         f"{'does' if len(given) == 1 else 'do'} not apply")
    rig = fanim.load(args.mesh)   # validated in full before the device is opened
    if rig.animation is None:
        raise UsageError(f"{args.mesh}: the rig has no animation to play")
    color = _parse_color(args.color)
    if args.rate < 0:
        raise UsageError("--rate must be >= 0")
    if args.sim and args.port:
        raise UsageError("--sim and --port exclude each other")
    q = fmesh.quantize(rig.mesh, fmesh.IDENTITY_FIT)
    lo, hi = rig.mesh.positions.min(axis=0), rig.mesh.positions.max(axis=0)
    centre, radius = (lo + hi) / 2, float(np.linalg.norm(hi - lo)) / 2 or 1.0
    note(args, f"{args.mesh}: {rig.mesh.vertex_count} vertices, {rig.skeleton.bone_count} bones, "
               f"{rig.animation.describe()}")
    with connect(args, "sim://" if args.sim else None) as dev:
        info = dev.info
        if not info.features & (1 << 5):
            raise UsageError("this device does not handle animation messages (feature 'anim')")
        size = fscene.blob_size(q)  # checked before the RESET, which clears the device's scene
        if size > info.mesh_memory or q.vertex_count > info.max_vertices > 0:
            raise UsageError(f"{args.mesh}: the rig's mesh of {q.vertex_count} vertices, {size} "
                             f"bytes, does not fit this device ({info.max_vertices} vertices, "
                             f"{info.mesh_memory} bytes of mesh memory)")
        dev.reset()
        dev.upload_mesh(0, q)
        lit = bool(info.features & 2)
        shade = fscene.SHADE["lit"] if lit else fscene.SHADE["flat"]
        dev.set_object(0, 0, color=color, shade=shade)
        eye = centre + np.array([0.0, 0.3, 2.6]) * radius
        dev.set_camera(mx.look_at(tuple(eye), tuple(centre), (0, 1, 0)),
                       mx.perspective(45.0, dev.width / float(dev.height), 0.1 * radius, 10.0 * radius))
        if lit:
            dev.set_light(0, (0.4, 0.6, 1.0), 0xFFFFFF)
            dev.set_state(clear_color=0x101018, ambient=0x303030, full_redraw=True)
        else:
            dev.set_state(clear_color=0x101018, full_redraw=True)
        dev.sync()
        fanim.upload(dev, 0, rig)
        line = RateLine(enabled=not args.quiet)
        frames = 0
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
                # with a fixed rate, the animation clock is the frame count: no drift
                t = frames * period if period else now
                fanim.send_pose(dev, 0, rig.animation.sample(t * args.anim_speed))
                if not args.no_draw:
                    dev.draw(wait=False)
                frames += 1
                line.update(frames, frames * rig.skeleton.bone_count, dev.link.stats.bytes_sent - bytes0)
                wait_for_frame(t0, frames, period, args.seconds)
        except KeyboardInterrupt:
            pass
        dev.sync()
        line.update(frames, frames * rig.skeleton.bone_count, dev.link.stats.bytes_sent - bytes0, force=True)
        line.close()
        elapsed = time.monotonic() - t0
    note(args, f"played {frames} frames of {args.mesh} in {elapsed:.2f} s "
               f"({frames / max(elapsed, 1e-9):.1f} fps)")
    return 0

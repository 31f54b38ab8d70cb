"""Commands that work on files and the host only: ports, convert, uf2."""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import List, Optional

from fixel import header, mesh, ports, uf2
from fixel.cli import command, note
from fixel.errors import InputError, UsageError


def check_output_path(path: str) -> None:
    """-o PATH must name a file in a directory that exists; checked before any work, so the
    mistake is a usage error (exit 2) and not an OSError (exit 4) once the output is ready."""
    target = Path(path)
    if path.endswith(("/", "\\")) or target.is_dir():
        raise UsageError(f"-o {path}: is a directory; name the file to write")
    parent = target.resolve().parent
    if not parent.is_dir():
        raise UsageError(f"-o {path}: directory {parent} does not exist")


def _ports_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--all", action="store_true", help="also ports without a USB id")


@command("ports", help="list serial ports with their USB VID:PID", args=_ports_args)
def cmd_ports(args: argparse.Namespace) -> int:
    """List serial ports with VID:PID, marking Fixel boards and known USB-serial bridges.
    The port that `--port` auto-detection would pick is marked with '*'."""
    found = ports.list_ports()
    ids = ports.fixel_ids()
    try:
        chosen = ports.choose(None, {}, found)
    except Exception:
        chosen = None
    shown = [p for p in found if args.all or p.vid is not None]
    hids = ports.list_hid(ids)
    if not shown and not hids:
        note(args, "no serial ports with a USB id found" + ("" if args.all else " (--all lists every port)"))
        return 0
    for p in shown:
        mark = "*" if p.device == chosen else " "
        kind = p.kind(ids)
        extra = f"  serial={p.serial_number}" if p.serial_number else ""
        print(f"{mark} {p.device:<20} {p.vid_pid:<10} {kind or '-':<18} {p.description}{extra}")
    for url, desc in hids:
        print(f"  {url:<31} {desc}  (use --port {url})")
    return 0


def _mesh_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("mesh", help="OBJ, STL or PLY file")
    p.add_argument("--format", choices=mesh.FORMATS, help="file format (default: from the extension)")
    p.add_argument("--no-fit", action="store_true",
                   help="keep the file's units (default: centre the mesh and scale it to [-1, 1])")
    p.add_argument("--split", action="store_true",
                   help="split a mesh over 65535 vertices or triangles into parts instead of refusing it")


def _counted(n: int, one: str, many: str) -> str:
    return f"{n} {one if n == 1 else many}"


def load_mesh(args: argparse.Namespace) -> List[mesh.QuantizedMesh]:
    """Read, validate, fit and quantize the mesh argument; reports what was done."""
    m = mesh.load(args.mesh, args.format)
    parts = mesh.prepare(m, fit=not args.no_fit, allow_split=args.split)
    note(args, f"{args.mesh}: {_counted(m.vertex_count, 'vertex', 'vertices')}, "
               f"{_counted(m.triangle_count, 'triangle', 'triangles')}"
               f"{f' in {len(parts)} parts' if len(parts) > 1 else ''}; "
               f"normals {'computed' if parts[0].normals_computed else 'from the file'}")
    note(args, f"{args.mesh}: {parts[0].fit.describe()}")
    return parts


def _convert_args(p: argparse.ArgumentParser) -> None:
    _mesh_args(p)
    p.add_argument("-o", "--output", required=True, help="C header to write (mesh.h)")
    p.add_argument("--name", help="C identifier prefix (default: from the output file name); "
                                  "not one starting fxl_ or q16_, the library's own")


@command("convert", help="write a mesh as a C header (fxl_mesh_t) for firmware", args=_convert_args)
def cmd_convert(args: argparse.Namespace) -> int:
    """Quantize a mesh to Q16.16 and write it as a C header holding an fxl_mesh_t
    (firmware/include/fixel/render.h). Define FIXEL_MESH_IMPLEMENTATION in one C file before
    including it."""
    if not args.output.endswith(".h"):
        raise UsageError(f"-o {args.output}: the output is a C header; name it *.h")
    check_output_path(args.output)
    header.check_identifier(header.given_identifier(args.name) if args.name is not None
                            else header.c_identifier(Path(args.output).stem))
    parts = load_mesh(args)
    ident = header.write(parts, args.output, args.name, source=Path(args.mesh).name)
    note(args, f"wrote {args.output}: {ident}_mesh{'es' if len(parts) > 1 else ''}")
    return 0


def _uf2_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("image", help="raw firmware image (.bin), or a .uf2 with --info")
    p.add_argument("--family", default=None,
                   help=f"UF2 family: {', '.join(uf2.FAMILIES)} or a number (default rp2040; "
                        "with --info, each family in the file is described unless it is given)")
    p.add_argument("--base", type=lambda s: int(s, 0), default=None,
                   help="flash address of the image (default: the family's usual start, "
                        "rp2040 0x10000000)")
    p.add_argument("-o", "--output", help="UF2 file to write")
    p.add_argument("--info", action="store_true", help="describe a UF2 file instead")


def _uf2_listing(name: str, data: bytes, fam: Optional[int], indent: str) -> None:
    """The segments of one family's image (fam None: every block) and what was skipped."""
    try:
        img = uf2.decode(data, fam)
    except InputError as e:
        where = f" (family {uf2.family_name(fam)})" if fam is not None and indent else ""
        raise InputError(f"{name}: {e}{where}") from None
    for addr, seg in img.segments:
        print(f"{indent}{addr:#010x}..{addr + len(seg):#010x}  {len(seg)} bytes")
    print(f"{indent}{img.blocks} blocks, {img.duplicates} repeated, {img.foreign} of other "
          f"families, {img.invalid} invalid, {img.missing_count} missing")


@command("uf2", help="convert a firmware image to UF2 (256-byte payloads)", args=_uf2_args)
def cmd_uf2(args: argparse.Namespace) -> int:
    """Write IMAGE as UF2 blocks with the family id flag set, for drag-and-drop flashing."""
    if args.info:
        try:
            data = Path(args.image).read_bytes()
        except OSError as e:
            raise InputError(f"{args.image}: cannot read: {e.strerror}") from None
        if args.family:
            _uf2_listing(args.image, data, uf2.family_id(args.family), "")
            return 0
        fams = uf2.main_families(data)
        if not fams:
            _uf2_listing(args.image, data, None, "")
        for fam in fams:  # each family is an image of its own; their addresses may coincide
            print(f"family {uf2.family_name(fam)}")
            _uf2_listing(args.image, data, fam, "  ")
        return 0
    if not args.output:
        raise UsageError("give -o FILE.uf2")
    check_output_path(args.output)
    n, fam = uf2.convert_file(args.image, args.output, args.family or "rp2040", args.base)
    note(args, f"wrote {args.output}: {n} blocks, family {fam:#010x}")
    return 0


def _check_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="a scene (.json), a mesh (OBJ, STL, PLY), or with --anim a rig "
                                "(glTF or animation JSON)")
    p.add_argument("--split", action="store_true", help="meshes: accept one that needs splitting")
    p.add_argument("--anim", action="store_true",
                   help="FILE is a rig, as for `fixel stream --anim` (host/ANIM.md)")


def _check_rig(path: str) -> int:
    """What `stream --anim` checks before it opens a device."""
    from fixel import anim as fanim

    rig = fanim.load(path)
    if rig.animation is None:
        raise UsageError(f"{path}: the rig has no animation to play")
    mesh.quantize(rig.mesh, mesh.IDENTITY_FIT)
    print(f"{path}: ok: {_counted(rig.mesh.vertex_count, 'vertex', 'vertices')}, "
          f"{_counted(rig.skeleton.bone_count, 'bone', 'bones')}, "
          f"{rig.animation.describe()}")
    return 0


@command("check", help="validate a scene, mesh or rig file without a device", args=_check_args)
def cmd_check(args: argparse.Namespace) -> int:
    """Read and validate FILE exactly as render, stream (--anim: stream --anim) and convert
    would (exit 2 with the reason when it is not usable), and summarize it."""
    from fixel import scene as fscene

    if args.anim:
        return _check_rig(args.file)
    if args.file.lower().endswith(".json"):
        sc = fscene.load(args.file)
        what = "mesh and texture data" if sc.device_textures() else "mesh data"
        print(f"{args.file}: ok: {sc.summary()}, {sum(fscene.blob_sizes(sc))} bytes of {what}")
        return 0
    m = mesh.load(args.file)
    parts = mesh.prepare(m, allow_split=args.split)
    print(f"{args.file}: ok: {_counted(m.vertex_count, 'vertex', 'vertices')}, "
          f"{_counted(m.triangle_count, 'triangle', 'triangles')}"
          f"{f' in {len(parts)} parts' if len(parts) > 1 else ''}; {parts[0].fit.describe()}")
    return 0

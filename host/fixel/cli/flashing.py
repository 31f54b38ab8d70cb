"""`fixel flash`: over USB DFU 1.1 (--dfu VID:PID), onto a UF2 bootloader drive (--uf2), or over
the Fixel protocol's bootloader."""
from __future__ import annotations

import argparse
import importlib
from pathlib import Path

from fixel import dfu, uf2
from fixel.cli import command, note
from fixel.cli.progress import progress
from fixel.errors import InputError, UsageError
from fixel.usbutil import parse_vid_pid


def _flash_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("image", help="firmware image (.bin; with --uf2 also a .uf2 file)")
    p.add_argument("--dfu", metavar="VID:PID", help="flash a USB DFU 1.1 device (hex ids)")
    p.add_argument("--no-verify", action="store_true",
                   help="skip reading the image back (DFU devices that can upload)")
    p.add_argument("--uf2", action="store_true",
                   help="copy the image as UF2 onto the mounted UF2 bootloader drive (the one "
                        "with INFO_UF2.TXT, or --volume)")
    p.add_argument("--volume", metavar="DIR", help="--uf2: the bootloader drive's mount point")
    p.add_argument("--family", default="rp2040",
                   help="--uf2 with a .bin image: UF2 family (default rp2040)")
    p.add_argument("--base", type=lambda s: int(s, 0), default=None,
                   help="--uf2 with a .bin image: flash address (default: the family's start)")
    p.add_argument("--dfu-pid", type=lambda s: int(s, 16), metavar="PID",
                   help="product id (hex) the DFU bootloader enumerates with after DETACH, when "
                        "it differs from the application's")
    p.add_argument("--hash", choices=["sha256", "crc32"], default="sha256",
                   help="hash the bootloader verifies the image by (default sha256)")
    p.add_argument("--no-reboot", action="store_true",
                   help="leave the bootloader running after the commit (no REBOOT)")


def read_image(path: str) -> bytes:
    try:
        data = Path(path).read_bytes()
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror or e}") from None
    if not data:
        raise InputError(f"{path}: the image is empty")
    return data


@command("flash", help="flash firmware over the Fixel bootloader, USB DFU (--dfu) or a UF2 "
                       "drive (--uf2)",
         args=_flash_args, device=True)
def cmd_flash(args: argparse.Namespace) -> int:
    """Flash IMAGE. With --dfu VID:PID, through USB DFU 1.1 (pyusb and libusb; a device still
    running its application is sent DETACH and reset into its bootloader; the image is read
    back when the device supports upload). With --uf2, copied onto the mounted UF2
    bootloader drive (a .bin converted with --family and --base; a .uf2 checked whole).
    Otherwise through the Fixel protocol's bootloader on --port, verified by hash on the
    device."""
    image = read_image(args.image)
    if args.uf2 or args.volume:
        if args.dfu or args.port:
            raise UsageError("--uf2 excludes --dfu and --port")
        return flash_uf2(args, image)
    if uf2.image_kind(image) == "a UF2 file":
        raise InputError(f"{args.image}: a UF2 file: copy it onto the bootloader drive with "
                         f"--uf2, or give the raw .bin")
    uf2.require_raw(image, args.image)
    if args.dfu:
        vid, pid = parse_vid_pid(args.dfu)
        if args.port:
            raise UsageError("--dfu and --port exclude each other")
        with progress(args, len(image), "dfu") as bar:
            blocks = dfu.flash(vid, pid, image, verify=not args.no_verify, progress=bar.update,
                               dfu_pid=args.dfu_pid)
        note(args, f"flashed {len(image)} bytes in {blocks} blocks to {vid:04x}:{pid:04x}")
        return 0
    return flash_protocol(args, image)


def flash_uf2(args: argparse.Namespace, image: bytes) -> int:
    """Copy a UF2 file (or a .bin converted on the way) onto the bootloader's drive."""
    if uf2.image_kind(image) == "a UF2 file":
        try:
            uf2.check_whole(image)
        except InputError as e:
            raise InputError(f"{args.image}: {e}; nothing was copied") from None
        data = image
    else:
        fam = uf2.family_id(args.family)
        base = args.base
        if base is None:
            base = uf2.DEFAULT_BASE.get(args.family.strip().lower())
            if base is None:
                raise UsageError(f"give --base for family {args.family}")
        data = uf2.encode(uf2.require_raw(image, args.image), base, fam)
    dst = uf2.deploy(data, args.volume)
    note(args, f"copied {len(data) // uf2.BLOCK_SIZE} UF2 blocks to {dst}")
    return 0


def flash_protocol(args: argparse.Namespace, image: bytes) -> int:
    """The protocol path lives in fixel.flash (the bootloader's host side)."""
    try:
        mod = importlib.import_module("fixel.flash")
    except ImportError:
        raise UsageError("flashing over the Fixel protocol is not available in this build "
                         "(no fixel.flash); use --dfu VID:PID for DFU devices") from None
    run = getattr(mod, "cli_flash", None)
    if run is None:
        raise UsageError("fixel.flash has no cli_flash(args, image) entry point")
    return int(run(args, image) or 0)

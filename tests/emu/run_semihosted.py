#!/usr/bin/env python3
"""Runs one semihosted test program under QEMU and passes on its output and exit status.

    run_semihosted.py [--machine lm3s6965evb] [--cpu cortex-m3] [--timeout S] [--icount] ELF

The program prints through semihosting and ends with SYS_EXIT_EXTENDED, so QEMU exits with
the program's status. A program that hangs is killed after the timeout (status 124). When
qemu-system-arm is missing the run is a skip, or a failure under FIXEL_REQUIRE_ALL=1.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from qemu import QemuMissing, run_semihosted  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--machine", default="lm3s6965evb")
    ap.add_argument("--cpu", default=None)
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--icount", action="store_true")
    ap.add_argument("--name", default=None, help="suite name for the skip line")
    ap.add_argument("--out", default=None, help="also write the program's output to this file")
    ap.add_argument("elf")
    args = ap.parse_args()
    name = args.name or Path(args.elf).stem
    if args.out:
        Path(args.out).unlink(missing_ok=True)   # never leave a previous run's output behind
    try:
        rc, out = run_semihosted(args.elf, machine=args.machine, cpu=args.cpu,
                                 timeout=args.timeout, icount=args.icount)
    except QemuMissing as e:
        if os.environ.get("FIXEL_REQUIRE_ALL") == "1":
            print(f"{name}: 0 passed, 1 failed ({e}; required by FIXEL_REQUIRE_ALL=1)")
            return 1
        print(f"  SKIP {name}: {e}")
        print(f"{name}: 0 passed, 0 failed, 1 skipped")
        return 0
    sys.stdout.write(out)
    if args.out:
        Path(args.out).write_text(out)
    if rc == 124:
        print(f"{name}: timed out after {args.timeout:.0f} s under QEMU")
    elif rc != 0:
        print(f"{name}: QEMU exit status {rc}")
    return rc


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""The math gives the same answers on Cortex-M as on the host, bit for bit.

    digest_check.py --out DIR_m3 DIR_m0 --cpus m3 m0 --host PROG...

Each math test prints "digest HEX", a hash of every result it computed. For each host
program (built with the same input count as the target builds) this runs it, then reads the
digest the same test printed under QEMU from OUTDIR/NAME.out (run_semihosted.py --out; one
directory per cpu, in the order of --cpus), and compares them. Tests given with --cross have
no host reference; their digests on the cpus must agree with each other.
"""
from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

DIGEST = re.compile(r"^digest ([0-9a-f]+)\s*$", re.M)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", nargs="+", required=True)
    ap.add_argument("--cpus", nargs="+", required=True)
    ap.add_argument("--host", nargs="*", default=[])
    ap.add_argument("--cross", nargs="*", default=[],
                    help="tests without a host reference: the cpus must agree with each other")
    args = ap.parse_args()
    passed = failed = 0
    for name in args.cross:
        got = {}
        for cpu, outdir in zip(args.cpus, args.out):
            log = Path(outdir) / f"{name}.out"
            m = DIGEST.search(log.read_text(errors="replace")) if log.exists() else None
            got[cpu] = m.group(1) if m else None
        values = set(got.values())
        if None not in values and len(values) == 1:
            print(f"ok {name}: digest {values.pop()} on {', '.join(got)}")
            passed += 1
        else:
            print(f"not ok {name}: digests differ between cpus: {got}")
            failed += 1
    if not args.host:
        print("not ok: no host reference programs")
        failed += 1
    for prog in args.host:
        name = Path(prog).name
        out = subprocess.run([prog], capture_output=True, text=True, timeout=300).stdout
        m = DIGEST.search(out)
        if not m:
            print(f"not ok {name}: the host build printed no digest")
            failed += 1
            continue
        want = m.group(1)
        for cpu, outdir in zip(args.cpus, args.out):
            log = Path(outdir) / f"{name}.out"
            got_m = DIGEST.search(log.read_text(errors="replace")) if log.exists() else None
            if got_m and got_m.group(1) == want:
                print(f"ok {name} on {cpu}: digest {want} equals the host's")
                passed += 1
            else:
                shown = got_m.group(1) if got_m else "none (run failed?)"
                print(f"not ok {name} on {cpu}: digest {shown}, host {want}")
                failed += 1
    print(f"digest-check: {passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

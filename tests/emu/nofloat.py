#!/usr/bin/env python3
"""Checks that no floating-point helper is referenced or linked in firmware files.

    nofloat.py --nm arm-none-eabi-nm [--canary OBJ] FILE...

Reads each file's symbol table (archives, objects, ELFs) with nm and looks for the ARM RTABI
soft-float helpers (__aeabi_fadd, __aeabi_dmul, __aeabi_i2f, __aeabi_f2d, ...), their libgcc
names (__addsf3, __muldf3, __floatsisf, __fixdfsi, ...) and the usual libm functions
(sinf, sqrt, ...), defined or undefined. With --canary it first checks an object that does
use float and fails unless that object is flagged, so the check is known to work.
Prints one line per file and "nofloat: N passed, N failed".
"""
from __future__ import annotations

import argparse
import re
import subprocess
import sys

FLOAT_SYMBOL = re.compile(
    r"^(?:"
    r"__aeabi_(?:c?[fd](?:add|sub|rsub|mul|div|neg|cmp\w*|rcmp\w*|2\w+)|[fd]cmp\w+"
    r"|u?[il]2[fd]|ul2[fd]|h2f\w*|f2h\w*|d2h\w*)"
    r"|__(?:add|sub|mul|div|neg)[sdtx]f3"
    r"|__float(?:un)?[sdt]i[sdtx]f|__fix(?:uns)?[sdtx]f[sdt]i"
    r"|__(?:extend|trunc)[sdtxh]f[sdtxh]f2"
    r"|__(?:eq|ne|lt|le|gt|ge|un|cmp)[sdt]f2"
    r"|(?:sin|cos|tan|asin|acos|atan2?|sqrt|pow|exp|log|log10|floor|ceil|fabs|round|fmod)f?"
    r")$"
)


def float_symbols(nm: str, path: str) -> list[str]:
    out = subprocess.run([nm, "-A", path], check=True, capture_output=True, text=True).stdout
    found = []
    for line in out.splitlines():
        name = line.split()[-1] if line.split() else ""
        if FLOAT_SYMBOL.match(name):
            found.append(f"{line.split(':')[-2] if line.count(':') > 1 else path}: {name}")
    return sorted(set(found))


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--canary")
    ap.add_argument("files", nargs="*")
    args = ap.parse_args()
    passed = failed = 0
    if args.canary:
        hits = float_symbols(args.nm, args.canary)
        if hits:
            print(f"ok canary {args.canary} flagged: {', '.join(h.split(': ')[-1] for h in hits)}")
            passed += 1
        else:
            print(f"not ok canary {args.canary}: uses float but nothing was flagged")
            failed += 1
    if not args.files:
        print("not ok: no firmware files to check")
        failed += 1
    for path in args.files:
        hits = float_symbols(args.nm, path)
        if hits:
            print(f"not ok {path}: float helpers present")
            for h in hits[:20]:
                print(f"    {h}")
            failed += 1
        else:
            print(f"ok {path}")
            passed += 1
    print(f"nofloat: {passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

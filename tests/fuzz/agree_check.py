#!/usr/bin/env python3
"""Every build of agree_render printed the same per-case hashes as the reference build.

    agree_check.py REF_OUT OTHER_OUT...

Each file is one build's output ("c INDEX HASH" per case). The first is the reference (the
host -O2 build); every other build must have printed the same hash for each case it ran (a
board runs fewer cases than the host: the first ones of the same sequence). A build that ran
no case, or printed fewer cases than its count line's scenes (it stopped early, or a scene
failed inside it), fails. Prints one line per
build and the suite line "agree-check: N passed, N failed".
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

CASE = re.compile(r"^c (\d+) ([0-9a-f]+)\s*$", re.M)
COUNT = re.compile(r"^agree-render: \d+ passed, \d+ failed \((\d+) scenes", re.M)


def cases(path: Path) -> tuple[dict[int, str], int | None]:
    text = path.read_text(errors="replace") if path.exists() else ""
    got = {int(m.group(1)): m.group(2) for m in CASE.finditer(text)}
    m = COUNT.search(text)
    total = int(m.group(1)) if m else None
    return got, total


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print(__doc__)
        return 2
    ref_path, others = Path(argv[0]), [Path(a) for a in argv[1:]]
    ref, _ = cases(ref_path)
    passed = failed = 0
    if not ref:
        print(f"not ok: the reference {ref_path} has no case")
        print("agree-check: 0 passed, 1 failed")
        return 1
    for path in others:
        got, total = cases(path)
        if not got or total is None or len(got) != total:
            print(f"not ok {path}: {len(got)} cases printed, count line says {total}"
                  " (did it run to the end?)")
            failed += 1
            continue
        missing = [c for c in got if c not in ref]
        differ = sorted(c for c in got if c in ref and got[c] != ref[c])
        if missing:
            print(f"not ok {path}: cases {missing[:5]} are not in the reference")
            failed += 1
        elif differ:
            print(f"not ok {path}: {len(differ)} of {len(got)} cases differ from {ref_path.name}; "
                  f"first: case {differ[0]} ({got[differ[0]]} vs {ref[differ[0]]})")
            failed += 1
        else:
            print(f"ok {path}: {len(got)} cases equal to {ref_path.name}")
            passed += 1
    print(f"agree-check: {passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

#!/usr/bin/env python3
"""Copies the benchmark tables into README.md (run after `make bench`):

    tests/bench/fill_readme.py [--check]

  <!-- bench-table --> ... <!-- /bench-table -->  the "## Headline" table of tests/bench/RESULTS.md
  <!-- math-table -->  ... <!-- /math-table -->   the "## -O2" table of tests/bench/MATH.md

Only the lines between each pair of markers are replaced. --check changes nothing and exits 1
when README.md differs from what it would write.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def table_after(path: Path, heading: str) -> list[str]:
    """The first Markdown table (consecutive lines starting with '|') after the heading."""
    lines = path.read_text().splitlines()
    try:
        start = lines.index(heading)
    except ValueError:
        raise SystemExit(f"fill_readme: no '{heading}' in {path}")
    out: list[str] = []
    for line in lines[start + 1:]:
        if line.startswith("#"):
            break
        if line.startswith("|"):
            out.append(line)
        elif out:
            break
    if len(out) < 3:
        raise SystemExit(f"fill_readme: no table under '{heading}' in {path}")
    return out


def replace_between(text: str, name: str, table: list[str]) -> str:
    begin, end = f"<!-- {name} -->", f"<!-- /{name} -->"
    lines = text.split("\n")
    try:
        i, j = lines.index(begin), lines.index(end)
    except ValueError:
        raise SystemExit(f"fill_readme: README.md lacks the {begin} / {end} markers")
    if j < i:
        raise SystemExit(f"fill_readme: {end} comes before {begin} in README.md")
    return "\n".join(lines[:i + 1] + table + lines[j:])


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    readme = ROOT / "README.md"
    old = readme.read_text()
    new = replace_between(old, "bench-table", table_after(ROOT / "tests/bench/RESULTS.md", "## Headline"))
    new = replace_between(new, "math-table", table_after(ROOT / "tests/bench/MATH.md", "## -O2"))
    if a.check:
        if new != old:
            print("README.md tables differ from RESULTS.md / MATH.md (run tests/bench/fill_readme.py)")
            return 1
        print("README.md tables are up to date")
        return 0
    if new != old:
        readme.write_text(new)
        print("README.md: tables refreshed")
    else:
        print("README.md: tables already up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())

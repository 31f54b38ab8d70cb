#!/usr/bin/env python3
"""Sums the suites of one `make test` run and prints the closing line "N passed, N failed".

Each suite's log is read for its own closing counts: the C harness prints
"NAME: N passed, N failed[, N skipped]" and pytest prints "N passed, N failed, N skipped in Ts".
A suite that exited non-zero counts at least one failure; an expected test target with no
suite log at all (it failed to build) counts one failure. With FIXEL_REQUIRE_ALL=1 a skipped
test counts as a failure.
"""
from __future__ import annotations

import os
import re
import sys
from pathlib import Path

COUNT = re.compile(r"(\d+) (passed|failed|skipped|errors?|xfailed|xpassed)")
# The lines that name a failed test: pytest's short summary and the C harness's FAIL line.
FAILED_LINE = re.compile(r"^(FAILED |ERROR |\s*FAIL )")


def suite_counts(log: Path) -> dict[str, int]:
    counts = {"passed": 0, "failed": 0, "skipped": 0}
    for line in reversed(log.read_text(errors="replace").splitlines()):
        found = COUNT.findall(line)
        kinds = {k for _, k in found}
        if "passed" in kinds or "failed" in kinds:
            for n, kind in found:
                key = "failed" if kind.startswith("error") else kind
                if key in counts:
                    counts[key] += int(n)
            break
    return counts


def failed_lines(log: Path, limit: int = 8) -> list[str]:
    """The first lines of a log that name a failed test, cut to 160 characters each."""
    found = []
    for line in log.read_text(errors="replace").splitlines():
        if FAILED_LINE.match(line):
            found.append(line.strip()[:160])
            if len(found) == limit:
                break
    return found


def main() -> int:
    logdir = Path(sys.argv[1])
    expected = sys.argv[2:]
    require_all = os.environ.get("FIXEL_REQUIRE_ALL") == "1"
    total = {"passed": 0, "failed": 0, "skipped": 0}
    rows = []
    for log in sorted(logdir.glob("*.log")):
        name = log.stem
        counts = suite_counts(log)
        rc_file = log.with_suffix(".rc")
        rc = int(rc_file.read_text().strip() or 1) if rc_file.exists() else 1
        if rc != 0 and counts["failed"] == 0:
            counts["failed"] = 1
        if counts["passed"] + counts["failed"] == 0:
            counts["failed"] = 1  # a suite that ran nothing proves nothing
        if require_all and counts["skipped"]:
            counts["failed"] += counts["skipped"]
        rows.append((name, counts, rc))
        for k in total:
            total[k] += counts[k]
    for target in expected:
        if not any(r[0] == target or r[0].startswith(target + ".") for r in rows):
            rows.append((target, {"passed": 0, "failed": 1, "skipped": 0}, -1))
            total["failed"] += 1
    print("\n=== summary")
    for name, c, rc in rows:
        state = "ok" if c["failed"] == 0 else ("NOT RUN (build failed?)" if rc == -1 else "FAILED")
        print(f"  {name:32s} {c['passed']:6d} passed {c['failed']:4d} failed {c['skipped']:4d} skipped  {state}")
    # which tests failed, last but one, so that the tail of a CI log names them
    for name, c, rc in rows:
        if c["failed"]:
            log = logdir / f"{name}.log"
            detail = failed_lines(log) if log.exists() else []
            print(f"failed in {name}:" + ("" if detail else " (no test named; see its log)"))
            for d in detail:
                print(f"    {d}")
    line = f"{total['passed']} passed, {total['failed']} failed"
    if total["skipped"]:
        line += f", {total['skipped']} skipped"
    print(line)
    return 1 if total["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env bash
# Runs one test command as a named suite for `make test`.
#   suite.sh LOGDIR NAME -- CMD [ARGS...]
# Output goes to the terminal and to LOGDIR/NAME.log; the exit code to LOGDIR/NAME.rc.
# It always exits 0 so that `make -k test` runs every suite; summary.py judges them.
set -u
logdir=$1; name=$2; shift 2
[ "${1:-}" = "--" ] && shift
mkdir -p "$logdir"
echo "=== suite $name: $*"
set -o pipefail
"$@" 2>&1 | tee "$logdir/$name.log"
rc=$?
echo "$rc" > "$logdir/$name.rc"
[ "$rc" -eq 0 ] || echo "=== suite $name FAILED (exit $rc)"
exit 0

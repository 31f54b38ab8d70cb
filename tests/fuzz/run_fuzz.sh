#!/usr/bin/env bash
# run_fuzz.sh BINARY SEED_DIR SCRATCH_DIR SECONDS [NAME]: one bounded libFuzzer run; new corpus
# entries go to SCRATCH_DIR (under build/), the committed seeds are only read. Prints the suite
# line, named NAME (default: the binary's name with '-' for '_').
set -u
bin=$1 seeds=$2 scratch=$3 secs=$4
name=${5:-$(basename "$bin" | tr _ -)}
if [ ! -x "$bin" ]; then
  if [ "${FIXEL_REQUIRE_ALL:-}" = 1 ]; then echo "$name: 0 passed, 1 failed (no clang/libFuzzer)"; exit 1; fi
  echo "$name: 0 passed, 0 failed, 1 skipped (clang with libFuzzer not found)"; exit 0
fi
mkdir -p "$scratch"
nice "$bin" -max_total_time="$secs" -timeout=10 -rss_limit_mb=1024 -print_final_stats=1 \
  -artifact_prefix="$scratch.crash-" "$scratch" "$seeds" 2>&1 | grep -v '^#[0-9]*.*\(NEW\|REDUCE\|pulse\)' | tail -25
rc=${PIPESTATUS[0]}
if [ "$rc" -eq 0 ]; then echo "$name: 1 passed, 0 failed"; else echo "$name: 0 passed, 1 failed (exit $rc; crash input: $scratch.crash-*)"; fi
exit "$rc"

#!/usr/bin/env bash
# mypy_check.sh VPY: the type check of host/fixel, host/tests and the Python scripts of
# tests/ ([tool.mypy] in host/pyproject.toml), as one suite of `make test`: "types: 1 passed,
# 0 failed" or a failure with mypy's report. Without mypy in the venv (installed by `make venv` from
# host[test]) the check is a skip, or a failure under FIXEL_REQUIRE_ALL=1.
set -u
vpy=$1
name=types
if ! "$vpy" -c "import mypy" 2>/dev/null; then
  if [ "${FIXEL_REQUIRE_ALL:-}" = 1 ]; then echo "$name: 0 passed, 1 failed (mypy not installed; make venv)"; exit 1; fi
  echo "$name: 0 passed, 0 failed, 1 skipped (mypy not installed; make venv)"; exit 0
fi
vpy_abs=$(cd "$(dirname "$vpy")" && pwd)/$(basename "$vpy")
if (cd host && "$vpy_abs" -m mypy); then
  echo "$name: 1 passed, 0 failed"
else
  echo "FAIL mypy found type errors in host/fixel, host/tests or tests/ (above)"
  echo "$name: 0 passed, 1 failed"
  exit 1
fi

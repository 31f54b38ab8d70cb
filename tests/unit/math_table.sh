#!/usr/bin/env bash
# The committed firmware/core/trig_table.h must be exactly what its generator writes.
set -u
if "${PYTHON:-python3}" tests/unit/gen_trig_table.py | cmp -s - firmware/core/trig_table.h; then
  echo "ok firmware/core/trig_table.h matches tests/unit/gen_trig_table.py"
  echo "trig-table: 1 passed, 0 failed"
else
  echo "not ok firmware/core/trig_table.h differs from tests/unit/gen_trig_table.py output"
  echo "trig-table: 0 passed, 1 failed"; exit 1
fi

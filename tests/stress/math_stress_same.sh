#!/usr/bin/env bash
# The stress figures of two configurations must be identical apart from the config label:
# FXL_MUL64=0 changes how products are formed, never their values.
#   math_stress_same.sh A.json B.json
set -u
a=$(sed 's/"config": "[^"]*", //' "$1"); b=$(sed 's/"config": "[^"]*", //' "$2")
if [ -n "$a" ] && [ "$a" = "$b" ]; then
  echo "ok $1 and $2 agree ($(echo "$a" | wc -l) records)"; echo "stress-same: 1 passed, 0 failed"
else
  diff <(echo "$a") <(echo "$b") | head -20; echo "stress-same: 0 passed, 1 failed"; exit 1
fi

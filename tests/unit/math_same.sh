#!/usr/bin/env bash
# Identical results across configurations: runs each math test in the reference build and
# in each other build and compares the digest lines (a hash of every result computed).
#   math_same.sh REFDIR OTHERDIR... -- TEST...
set -u
ref=$1; shift
others=()
while [ "$1" != "--" ]; do others+=("$1"); shift; done
shift
pass=0; fail=0
for t in "$@"; do
  want=$("$ref/$t" | grep '^digest ')
  for o in "${others[@]}"; do
    got=$("$o/$t" | grep '^digest ')
    if [ -n "$want" ] && [ "$want" = "$got" ]; then
      echo "ok $t: $o matches $ref ($want)"; pass=$((pass+1))
    else
      echo "not ok $t: $o gives '$got', $ref gives '$want'"; fail=$((fail+1))
    fi
  done
done
echo "math-same: $pass passed, $fail failed"
[ "$fail" -eq 0 ]

#!/usr/bin/env bash
# analyze.sh: clang's static analyzer (clang --analyze) over the C sources of the host builds
# (firmware core, render, proto, app, drivers; sim/; the reference renderer tests/ref/) and the
# board sources shared by every Cortex-M board (firmware/boards/common, for Cortex-M3), with
# the flags the Makefile compiles them with. A finding is a path on which the analyzer proves
# an out-of-bounds access, a null dereference, an uninitialised read, a division by zero, a
# leak, a dead store and the like.
#
# Each (configuration, file) is one test: it passes when every finding in it is listed in
# tests/harness/analyze_known.txt, the false positives with the reason each cannot happen.
# A finding is matched by file, checker and the text of its source line, not the line
# number, so that edits elsewhere in the file do not disturb the list.
#   ANALYZE_JOBS  files analysed at once (2)
#   CLANG         the compiler (clang)
set -u
CLANG=${CLANG:-clang}
JOBS=${ANALYZE_JOBS:-2}
KNOWN=tests/harness/analyze_known.txt
name=analyze
if ! command -v "$CLANG" >/dev/null; then
  if [ "${FIXEL_REQUIRE_ALL:-}" = 1 ]; then echo "$name: 0 passed, 1 failed ($CLANG not found)"; exit 1; fi
  echo "$name: 0 passed, 0 failed, 1 skipped ($CLANG not found)"; exit 0
fi

# The checkers: the stable core, unix (malloc, string and stdio calls) and deadcode groups,
# the insecure-call checks except the one that flags every memcpy and snprintf, and the alpha
# checkers that find reachable out-of-bounds accesses and pointer misuse without noise here.
# Not alpha.unix.cstring.OutOfBounds: it takes the word-wide memcpy over adjacent fields of
# the renderer's packed structs (checked by static assertions) for overflows of the first.
checkers=core,unix,deadcode,security.insecureAPI,alpha.security.ArrayBoundV2,alpha.core
checkers=$checkers,alpha.unix.cstring.BufferOverlap
disabled=security.insecureAPI.DeprecatedOrUnsafeBufferHandling
aflags=(--analyze -Xanalyzer -analyzer-output=text -Xanalyzer "-analyzer-checker=$checkers"
        -Xanalyzer "-analyzer-disable-checker=$disabled" -std=c99 -Ifirmware/include)

# the two longest first (raster.c, pipeline.c: about half the time), so that the jobs end together
host_srcs="firmware/render/raster.c firmware/render/pipeline.c firmware/render/*.c"
host_srcs="$host_srcs firmware/core/*.c firmware/proto/*.c firmware/app/*.c"
host_srcs="$host_srcs firmware/drivers/*.c sim/*.c tests/ref/*.c"
# The render paths the feature switches change most, in the smallest build: flat shading, no
# depth, texture, lighting or bands, one dirty rectangle. Stores left unread by a switched-off
# feature are what the switches are for: deadcode is checked in the full build only.
render_srcs="firmware/render/*.c"
minimal="-DFXL_GOURAUD=0 -DFXL_LIGHTING=0 -DFXL_DEPTH_BITS=0 -DFXL_TEXTURE=0 -DFXL_BANDS=0"
minimal="$minimal -DFXL_DIRTY_MAX=1 -DFXL_TRACK_OBJECTS=0 -DFXL_CULL_OBJECTS=0"
minimal="$minimal -DFXL_ENABLE_RGB565=0 -DFXL_ENABLE_GRAY8=0 -DFXL_ENABLE_GRAY4=0"
nodead="-Xanalyzer -analyzer-disable-checker=deadcode"
m3="--target=arm-none-eabi -mcpu=cortex-m3 -mthumb -mfloat-abi=soft --sysroot=/usr/lib/arm-none-eabi"
# name|flags|sources
configs=(
  "host|-O2 -Itests/scenes|$host_srcs"
  "host-minimal|-O2 $minimal $nodead|$render_srcs"
  "m3|-Os $m3 -Ifirmware/boards/common|firmware/boards/common/*.c"
)

out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
jobs=()
for c in "${configs[@]}"; do
  cfg=${c%%|*} rest=${c#*|}
  flags=${rest%%|*} srcs=${rest#*|}
  listed=" "
  # shellcheck disable=SC2086
  for f in $srcs; do
    case $listed in *" $f "*) continue ;; esac
    listed="$listed$f "
    jobs+=("$cfg|$flags|$f")
  done
done
# one analysis per job, its text output in $out/<n>.txt, its exit code in $out/<n>.rc
run_one() {
  local n=$1 job=$2 cfg flags f
  cfg=${job%%|*} job=${job#*|}
  flags=${job%%|*} f=${job#*|}
  # shellcheck disable=SC2086
  "$CLANG" "${aflags[@]}" $flags "$f" -o /dev/null > "$out/$n.txt" 2>&1
  echo $? > "$out/$n.rc"
}
export -f run_one
export CLANG out
aflags_q=$(printf '%q ' "${aflags[@]}")
for i in "${!jobs[@]}"; do printf '%s\0%s\0' "$i" "${jobs[$i]}"; done |
  xargs -0 -n 2 -P "$JOBS" bash -c "aflags=($aflags_q); run_one \"\$@\"" run_one

# known findings: file|checker|source line, trimmed; '#' starts a comment
known=$(grep -v '^[[:space:]]*\(#\|$\)' "$KNOWN" 2>/dev/null || true)
pass=0 fail=0 nknown=0
seen=""
for i in "${!jobs[@]}"; do
  job=${jobs[$i]}
  cfg=${job%%|*} f=${job##*|}
  rc=$(cat "$out/$i.rc" 2>/dev/null || echo 1)
  new=""
  if [ "$rc" != 0 ]; then
    new="clang exit $rc"
  fi
  while IFS= read -r w; do
    [ -n "$w" ] || continue
    loc=${w%%: warning:*}
    wf=${loc%%:*} wl=${loc#*:}; wl=${wl%%:*}
    checker=${w##*[}; checker=${checker%]}
    text=$(sed -n "${wl}p" "$wf" | sed 's/^[[:space:]]*//; s/[[:space:]]*$//')
    key="$wf|$checker|$text"
    if printf '%s\n' "$known" | grep -qxF -- "$key"; then
      nknown=$((nknown + 1)); seen="$seen$key"$'\n'
    else
      new="$new${new:+; }$w"
    fi
  done < <(grep -E '^[^ ].*: warning: .*\[[A-Za-z.0-9]+\]$' "$out/$i.txt")
  if [ -z "$new" ]; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1))
    echo "  FAIL [$cfg] $f: $new"
    sed 's/^/      /' "$out/$i.txt" | head -80
  fi
done
while IFS= read -r k; do
  [ -n "$k" ] || continue
  printf '%s' "$seen" | grep -qxF -- "$k" || echo "  note: $KNOWN lists a finding no longer reported: $k"
done <<< "$known"
echo "  ${#jobs[@]} analyses in ${#configs[@]} configurations, $nknown known findings (see $KNOWN)"
echo "$name: $pass passed, $fail failed"
[ "$fail" -eq 0 ]

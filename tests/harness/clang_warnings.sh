#!/usr/bin/env bash
# clang_warnings.sh: every firmware C source compiled (not linked) by clang with the project's
# warning flags, for the host and for Cortex-M0, in the configurations whose preprocessor paths
# differ most. clang warns where gcc does not (an unused static inline function, for one), and
# a user building Fixel with clang -Werror must not meet them. One test per configuration.
set -u
CLANG=${CLANG:-clang}
name=clang-warnings
if ! command -v "$CLANG" >/dev/null; then
  if [ "${FIXEL_REQUIRE_ALL:-}" = 1 ]; then echo "$name: 0 passed, 1 failed ($CLANG not found)"; exit 1; fi
  echo "$name: 0 passed, 0 failed, 1 skipped ($CLANG not found)"; exit 0
fi
srcs=(firmware/core/*.c firmware/render/*.c firmware/proto/*.c firmware/app/*.c firmware/drivers/*.c)
warn="-std=c99 -Wall -Wextra -Werror -pedantic -Ifirmware/include"
m0="--target=arm-none-eabi -mcpu=cortex-m0 -mthumb -mfloat-abi=soft --sysroot=/usr/lib/arm-none-eabi"
minimal="-DFXL_DEPTH_BITS=0 -DFXL_TEXTURE=0 -DFXL_GOURAUD=0 -DFXL_BANDS=0 -DFXL_ENABLE_RGB888=0"
minimal="$minimal -DFXL_ENABLE_GRAY8=0 -DFXL_ENABLE_GRAY4=0 -DFXL_ENABLE_MONO1=0"
configs=(
  "host|-O2"
  "host|-O0"
  "host|-O2 -DFXL_DEPTH_BITS=32 -DFXL_SUBPIXEL_BITS=4 -DFXL_OVERDRAW_COUNT=1"
  "host|-O2 -DFXL_MUL64=0 -DFXL_CLIP=0"
  "host|-O2 -DFXL_RECIP_METHOD=1 -DFXL_SKINNING=0 -DFXL_CULL_OBJECTS=0"
  "m0|-Os"
  "m0|-O2"
  "m0|-Os $minimal"
  "m0|-O2 -DFXL_TEXTURE=0 -DFXL_LIGHTING=0"
)
pass=0 fail=0
for c in "${configs[@]}"; do
  target=${c%%|*} flags=${c#*|}
  extra=""
  [ "$target" = m0 ] && extra=$m0
  bad=""
  for f in "${srcs[@]}"; do
    # shellcheck disable=SC2086
    if ! out=$("$CLANG" $warn $extra $flags -c "$f" -o /dev/null 2>&1); then
      bad="$bad $f"
      printf '%s\n' "$out" | head -6
    fi
  done
  if [ -z "$bad" ]; then
    pass=$((pass + 1)); echo "  ok   [$target $flags]"
  else
    fail=$((fail + 1)); echo "  FAIL [$target $flags]:$bad"
  fi
done
echo "$name: $pass passed, $fail failed"
[ "$fail" -eq 0 ]

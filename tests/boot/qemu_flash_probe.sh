#!/usr/bin/env bash
# Builds and runs qemu_flash_probe.c on QEMU's lm3s6965evb and checks what it found:
# exit 7 = the flash controller's WRITE did nothing, a plain store did nothing, and the
# controller registers read 0 (QEMU maps the flash as ROM and the controller is unimplemented).
set -u
out=${1:-build/boot}
here=$(dirname "$0")
for tool in arm-none-eabi-gcc qemu-system-arm; do
    if ! command -v $tool >/dev/null; then
        if [ "${FIXEL_REQUIRE_ALL:-}" = 1 ]; then echo "qemu-flash: $tool missing"; exit 1; fi
        echo "qemu-flash: 0 passed, 0 failed, 1 skipped ($tool missing)"; exit 0
    fi
done
mkdir -p "$out"
arm-none-eabi-gcc -mcpu=cortex-m3 -mthumb -Os -std=c99 -Wall -Wextra -Werror -nostdlib \
    -T "$here/qemu_flash_probe.ld" "$here/qemu_flash_probe.c" -o "$out/qemu_flash_probe.elf" || exit 1
timeout 20 qemu-system-arm -M lm3s6965evb -display none -monitor none -serial null \
    -semihosting-config enable=on,target=native -d unimp -D "$out/qemu_flash_probe.log" \
    -kernel "$out/qemu_flash_probe.elf" 2>/dev/null
rc=$?
grep -c "flash-control: unimplemented device write" "$out/qemu_flash_probe.log" >/dev/null 2>&1 \
    && echo "QEMU logged the flash controller writes as an unimplemented device:" \
    && grep "flash-control" "$out/qemu_flash_probe.log" | head -3
if [ "$rc" -eq 7 ]; then
    echo "ok lm3s6965evb flash is read-only under QEMU (probe exit 7: controller write ignored, store ignored, FMC reads 0)"
    echo "qemu-flash: 1 passed, 0 failed"
    exit 0
fi
echo "not ok probe exit $rc (7 expected): QEMU's flash behaviour changed; see tests/boot/QEMU-FLASH.md"
echo "qemu-flash: 0 passed, 1 failed"
exit 1

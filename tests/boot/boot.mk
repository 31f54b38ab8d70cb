# Is the lm3s6965evb's flash writable under QEMU? (tests/boot/QEMU-FLASH.md)
TEST_TARGETS += test-qemu-flash
test-qemu-flash:
	@$(SUITE) test-qemu-flash -- tests/boot/qemu_flash_probe.sh $(BUILD)/boot

# Is the lm3s6965evb's flash writable under QEMU? (tests/boot/QEMU-FLASH.md)
TEST_TARGETS += test-qemu-flash
test-qemu-flash:
	@$(SUITE) test-qemu-flash -- tests/boot/qemu_flash_probe.sh $(BUILD)/boot

# The bootloader core's unit tests (tests/unit/test_boot.c, power loss at every flash
# operation included) built for Cortex-M3 (-O2) and Cortex-M0 (-Os) and run under QEMU's
# lm3s6965evb with semihosting: the same results on the real instruction sets, in 64 KB.
BOOT_QEMU_VARIANTS := m3-o2 m0-os
BOOT_QEMU_CPU_m3-o2 := cortex-m3
BOOT_QEMU_CPU_m0-os := cortex-m0
BOOT_QEMU_RT := firmware/boards/common/startup.c firmware/boards/common/semihost.c \
                firmware/boards/common/syscalls_test.c
BOOT_QEMU_SRCS := tests/unit/test_boot.c firmware/app/boot.c firmware/app/boot_hash.c
BOOT_QEMU_LD := firmware/boards/lm3s6965evb/lm3s6965evb.ld

define boot_qemu_prog
$(BUILD)/arm/$(1)/qemu-boot/test_boot.elf: $(call fxl_arm_objs,$(1),$(BOOT_QEMU_RT)) \
    $(patsubst %.c,$(BUILD)/arm/$(1)/qemu-boot/obj/%.o,$(BOOT_QEMU_SRCS)) $(BOOT_QEMU_LD)
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(ARM_VFLAGS_$(1)) -nostartfiles -Lfirmware/boards/common -T$(BOOT_QEMU_LD) \
	  $(ARM_LDFLAGS) $$(filter %.o,$$^) -lc -lgcc -o $$@
$(BUILD)/arm/$(1)/qemu-boot/obj/%.o: %.c
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(ARM_CFLAGS) $$(ARM_VFLAGS_$(1)) $$(INCLUDES) -Itests/harness -Itests/unit \
	  -DFLASH_RAM_MAX=10240u -MMD -MP -c $$< -o $$@
$(call fxl_arm_objs,$(1),$(BOOT_QEMU_RT)): ARM_EXTRA_CFLAGS += -Ifirmware/boards/common
BOOT_QEMU_ELFS += $(BUILD)/arm/$(1)/qemu-boot/test_boot.elf
endef
$(foreach v,$(BOOT_QEMU_VARIANTS),$(eval $(call boot_qemu_prog,$(v))))

TEST_TARGETS += test-boot-qemu
test-boot-qemu: $(BOOT_QEMU_ELFS)
	@$(foreach v,$(BOOT_QEMU_VARIANTS),$(SUITE) test-boot-qemu.$(v) -- nice $(PYTHON) \
	  tests/emu/run_semihosted.py --machine lm3s6965evb --cpu $(BOOT_QEMU_CPU_$(v)) \
	  --timeout 240 $(BUILD)/arm/$(v)/qemu-boot/test_boot.elf;)

# libFuzzer on the bootloader handler with power cuts (tests/boot/fuzz_boot.c), bounded.
FUZZ_BOOT_SRCS := tests/boot/fuzz_boot.c firmware/app/boot_proto.c firmware/app/boot.c firmware/app/boot_hash.c
FUZZ_BOOT_SECONDS ?= 10
$(BUILD)/fuzz/fuzz_boot: $(FUZZ_BOOT_SRCS) tests/unit/flash_ram.h $(wildcard firmware/include/fixel/*.h)
	$(call fuzz_link,$(INCLUDES) -Itests/unit $(FUZZ_BOOT_SRCS))
TEST_TARGETS += test-fuzz-boot
test-fuzz-boot: $(BUILD)/fuzz/fuzz_boot
	@mkdir -p $(BUILD)/fuzz/corpus_boot_seed
	@$(SUITE) test-fuzz-boot -- tests/fuzz/run_fuzz.sh $(BUILD)/fuzz/fuzz_boot $(BUILD)/fuzz/corpus_boot_seed $(BUILD)/fuzz/corpus_boot $(FUZZ_BOOT_SECONDS)

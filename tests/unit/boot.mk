# Bootloader core: layout, upload session, verify, commit, power loss at every flash operation.
BOOT_CORE_SRCS := firmware/app/boot.c firmware/app/boot_hash.c
$(eval $(call fxl_prog,test_boot,tests/unit/test_boot.c $(BOOT_CORE_SRCS)))
$(BUILD)/o2/obj/tests/unit/%.o $(BUILD)/san/obj/tests/unit/%.o: EXTRA_CFLAGS += -Itests/harness -Itests/unit

TEST_TARGETS += test-boot
test-boot: $(BUILD)/o2/test_boot $(BUILD)/san/test_boot
	@$(SUITE) test-boot.o2 -- $(BUILD)/o2/test_boot
	@$(SUITE) test-boot.san -- $(BUILD)/san/test_boot

# Bootloader messages through the device-loop handler, and the simulator's file flash.
$(eval $(call fxl_prog,test_boot_proto,tests/unit/test_boot_proto.c firmware/app/boot_proto.c sim/flash_file.c $(BOOT_CORE_SRCS)))
TEST_TARGETS += test-boot-proto
test-boot-proto: $(BUILD)/o2/test_boot_proto $(BUILD)/san/test_boot_proto
	@$(SUITE) test-boot-proto.o2 -- $(BUILD)/o2/test_boot_proto
	@$(SUITE) test-boot-proto.san -- $(BUILD)/san/test_boot_proto

# Span kernels against their plain forms (tests/unit/test_kernels.c, raster.c compiled in).
KERNELS_HDRS := $(wildcard firmware/include/fixel/*.h firmware/render/*.h) tests/harness/fxt.h
define kernels_cfg
$(BUILD)/$(1)/test_kernels$(3): tests/unit/test_kernels.c firmware/render/raster.c $(KERNELS_HDRS)
	@mkdir -p $$(@D)
	$$(CC) $$(CFLAGS_$(1)) $(INCLUDES) -Itests/harness $(2) tests/unit/test_kernels.c $$(LDFLAGS_$(1)) -o $$@
endef
$(foreach c,$(TEST_CONFIGS),$(eval $(call kernels_cfg,$(c),,)))
$(eval $(call kernels_cfg,o2,-DFXL_DEPTH_BITS=32,_d32))
# The 32-bit cores' kernels (FXL__WIDE=0, FXL_MUL64=0 as on the Cortex-M0) on the host.
$(foreach c,$(TEST_CONFIGS),$(eval $(call kernels_cfg,$(c),-DFXL__WIDE=0 -DFXL_MUL64=0,_w32)))
TEST_TARGETS += test-kernels
test-kernels: $(BUILD)/o2/test_kernels $(BUILD)/san/test_kernels $(BUILD)/o2/test_kernels_d32 \
              $(BUILD)/o2/test_kernels_w32 $(BUILD)/san/test_kernels_w32
	@$(SUITE) test-kernels.o2 -- $(BUILD)/o2/test_kernels
	@$(SUITE) test-kernels.san -- $(BUILD)/san/test_kernels
	@$(SUITE) test-kernels.d32 -- $(BUILD)/o2/test_kernels_d32
	@$(SUITE) test-kernels.w32 -- $(BUILD)/o2/test_kernels_w32
	@$(SUITE) test-kernels.w32-san -- $(BUILD)/san/test_kernels_w32
.PHONY: test-kernels

# Every build draws the same pixels (tests/fuzz/agree_render.c): random ordinary scenes
# rendered by the host builds (-O2 with the 64-bit small-triangle set-up, -Os with the short
# divisions, the 32-bit cores' code paths built on the host at -O2 and -Os, FXL_MUL64=0, and
# ASan + UBSan) and by the Cortex-M0 (-Os and -O2) and Cortex-M3 (-O2) builds under QEMU;
# tests/fuzz/agree_check.py compares each build's per-case hashes with the host -O2 build's.
# Within each build the banded frames must equal the full-height ones.
AGREE_HOST_CASES ?= 20000
AGREE_ARM_CASES  ?= 2000
AGREE_SRCS := tests/fuzz/agree_render.c $(RENDER_SRCS) $(CORE_SRCS)
AGREE_HDRS := $(wildcard firmware/include/fixel/*.h firmware/render/*.h)
AGREE_HOST := o2 os w0 w0os mul32 san
AGREE_FLAGS_o2    := $(CFLAGS_o2)
AGREE_FLAGS_os    := $(CSTD) -Os -g -DFXL__SMALL_DIV=1
AGREE_FLAGS_w0    := $(CFLAGS_o2) -DFXL__WIDE=0
AGREE_FLAGS_w0os  := $(CSTD) -Os -g -DFXL__WIDE=0 -DFXL__SMALL_DIV=1
AGREE_FLAGS_mul32 := $(CFLAGS_o2) -DFXL_MUL64=0
AGREE_FLAGS_san   := $(CFLAGS_san)

define agree_host_prog
$(BUILD)/agree/$(1)/agree_render: $(AGREE_SRCS) $(AGREE_HDRS)
	@mkdir -p $$(@D)
	$$(CC) $(AGREE_FLAGS_$(1)) $$(INCLUDES) $(AGREE_SRCS) $(if $(filter san,$(1)),$$(LDFLAGS_san)) -lm -o $$@
endef
$(foreach b,$(AGREE_HOST),$(eval $(call agree_host_prog,$(b))))

# Cortex-M: variant, QEMU cpu
AGREE_ARM := m0-os m0-o2 m3-o2
AGREE_QCPU_m0-os := cortex-m0
AGREE_QCPU_m0-o2 := cortex-m0
AGREE_QCPU_m3-o2 := cortex-m3
define agree_arm_prog
$(BUILD)/arm/$(1)/agree/agree_render.elf: \
    $(call fxl_arm_objs,$(1),tests/fuzz/agree_render.c $(SEMIHOST_RT_SRCS)) \
    $(call fxl_arm_libs,$(1),core render) $(LM3S_LD)
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(ARM_VFLAGS_$(1)) -nostartfiles -L$(BOARD_COMMON) -T$(LM3S_LD) \
	  $(ARM_LDFLAGS) $$(filter %.o,$$^) -Wl,--start-group $$(filter %.a,$$^) -lm -lc -lgcc \
	  -Wl,--end-group -o $$@
$(call fxl_arm_objs,$(1),tests/fuzz/agree_render.c): ARM_EXTRA_CFLAGS += -DAGREE_CASES=$(AGREE_ARM_CASES)L
$(call fxl_arm_objs,$(1),$(SEMIHOST_RT_SRCS)): ARM_EXTRA_CFLAGS += -I$(BOARD_COMMON)
endef
$(foreach v,$(AGREE_ARM),$(eval $(call agree_arm_prog,$(v))))

AGREE_OUT := $(BUILD)/agree/out
.PHONY: test-agree
TEST_TARGETS += test-agree
test-agree: $(foreach b,$(AGREE_HOST),$(BUILD)/agree/$(b)/agree_render) \
            $(foreach v,$(AGREE_ARM),$(BUILD)/arm/$(v)/agree/agree_render.elf)
	@mkdir -p $(AGREE_OUT) && rm -f $(AGREE_OUT)/*.out
	@$(foreach b,$(AGREE_HOST),$(SUITE) test-agree.$(b) -- sh -c \
	  '$(BUILD)/agree/$(b)/agree_render $(AGREE_HOST_CASES) > $(AGREE_OUT)/$(b).out; rc=$$?; \
	   grep -v "^c " $(AGREE_OUT)/$(b).out; exit $$rc';)
	@$(foreach v,$(AGREE_ARM),$(SUITE) test-agree.$(v) -- sh -c \
	  'nice $(PYTHON) tests/emu/run_semihosted.py --machine lm3s6965evb --cpu $(AGREE_QCPU_$(v)) \
	   --timeout 600 --name test-agree.$(v) --out $(AGREE_OUT)/$(v).out \
	   $(BUILD)/arm/$(v)/agree/agree_render.elf | grep -v "^c "';)
	@$(SUITE) test-agree.check -- $(PYTHON) tests/fuzz/agree_check.py $(AGREE_OUT)/o2.out \
	  $(foreach b,$(filter-out o2,$(AGREE_HOST)),$(AGREE_OUT)/$(b).out) \
	  $(foreach v,$(AGREE_ARM),$(AGREE_OUT)/$(v).out)

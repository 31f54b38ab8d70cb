# Every build draws the same pixels (tests/fuzz/agree_render.c): random ordinary scenes
# rendered by several builds of one configuration, whose per-case hashes
# tests/fuzz/agree_check.py compares with the host -O2 build's. Within each build the banded
# frames must equal the full-height ones.
#   default configuration: host -O2 (the 64-bit small-triangle set-up and kernels), -Os with
#     the short divisions (the general body, the compact kernel), the 32-bit cores' code paths
#     built on the host (FXL__WIDE=0) at -O2 and -Os, FXL_MUL64=0, ASan + UBSan; Cortex-M0
#     (-Os and -O2) and Cortex-M3 (-O2) under QEMU, on the first AGREE_ARM_CASES scenes
#   d32: 32-bit depth; sp4: 4 subpixel bits; big: targets up to 320 x 240 (larger triangles
#     in pixels: the small set-up's limit and the general body), each at -O2, -Os and
#     FXL__WIDE=0
AGREE_HOST_CASES ?= 20000
AGREE_BIG_CASES  ?= 3000
AGREE_ARM_CASES  ?= 2000
AGREE_SRCS := tests/fuzz/agree_render.c $(RENDER_SRCS) $(CORE_SRCS)
AGREE_HDRS := $(wildcard firmware/include/fixel/*.h firmware/render/*.h)
AGREE_GROUPS := def d32 sp4 big
AGREE_CFG_def :=
AGREE_CFG_d32 := -DFXL_DEPTH_BITS=32
AGREE_CFG_sp4 := -DFXL_SUBPIXEL_BITS=4
AGREE_CFG_big := -DAG_MAXW=320 -DAG_MAXH=240
AGREE_N_def := $(AGREE_HOST_CASES)
AGREE_N_d32 := $(AGREE_HOST_CASES)
AGREE_N_sp4 := $(AGREE_HOST_CASES)
AGREE_N_big := $(AGREE_BIG_CASES)
AGREE_BUILDS_def := o2 os w0 w0os mul32 san
AGREE_BUILDS_d32 := o2 os w0
AGREE_BUILDS_sp4 := o2 os w0
AGREE_BUILDS_big := o2 os w0
AGREE_FLAGS_o2    := $(CFLAGS_o2)
AGREE_FLAGS_os    := $(CSTD) -Os -g -DFXL__SMALL_DIV=1
AGREE_FLAGS_w0    := $(CFLAGS_o2) -DFXL__WIDE=0
AGREE_FLAGS_w0os  := $(CSTD) -Os -g -DFXL__WIDE=0 -DFXL__SMALL_DIV=1
AGREE_FLAGS_mul32 := $(CFLAGS_o2) -DFXL_MUL64=0
AGREE_FLAGS_san   := $(CFLAGS_san)

# $(call agree_host_prog,GROUP,BUILD)
define agree_host_prog
$(BUILD)/agree/$(1)-$(2)/agree_render: $(AGREE_SRCS) $(AGREE_HDRS)
	@mkdir -p $$(@D)
	$$(CC) $(AGREE_FLAGS_$(2)) $(AGREE_CFG_$(1)) $$(INCLUDES) $(AGREE_SRCS) \
	  $(if $(filter san,$(2)),$$(LDFLAGS_san)) -lm -o $$@
endef
$(foreach g,$(AGREE_GROUPS),$(foreach b,$(AGREE_BUILDS_$(g)),$(eval $(call agree_host_prog,$(g),$(b)))))
AGREE_HOST_PROGS := $(foreach g,$(AGREE_GROUPS),$(foreach b,$(AGREE_BUILDS_$(g)),$(BUILD)/agree/$(g)-$(b)/agree_render))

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
test-agree: $(AGREE_HOST_PROGS) $(foreach v,$(AGREE_ARM),$(BUILD)/arm/$(v)/agree/agree_render.elf)
	@mkdir -p $(AGREE_OUT) && rm -f $(AGREE_OUT)/*.out
	@$(foreach g,$(AGREE_GROUPS),$(foreach b,$(AGREE_BUILDS_$(g)),$(SUITE) test-agree.$(g)-$(b) -- sh -c \
	  '$(BUILD)/agree/$(g)-$(b)/agree_render $(AGREE_N_$(g)) > $(AGREE_OUT)/$(g)-$(b).out; rc=$$?; \
	   grep -v "^c " $(AGREE_OUT)/$(g)-$(b).out; exit $$rc';))
	@$(foreach v,$(AGREE_ARM),$(SUITE) test-agree.$(v) -- sh -c \
	  'nice $(PYTHON) tests/emu/run_semihosted.py --machine lm3s6965evb --cpu $(AGREE_QCPU_$(v)) \
	   --timeout 600 --name test-agree.$(v) --out $(AGREE_OUT)/$(v).out \
	   $(BUILD)/arm/$(v)/agree/agree_render.elf | grep -v "^c "';)
	@$(foreach g,$(AGREE_GROUPS),$(SUITE) test-agree.check-$(g) -- $(PYTHON) tests/fuzz/agree_check.py \
	  $(AGREE_OUT)/$(g)-o2.out $(foreach b,$(filter-out o2,$(AGREE_BUILDS_$(g))),$(AGREE_OUT)/$(g)-$(b).out) \
	  $(if $(filter def,$(g)),$(foreach v,$(AGREE_ARM),$(AGREE_OUT)/$(v).out));)

# The same scenes against the double-precision reference (tests/ref): the golden images'
# criterion over all scenes, a bound per scene (agree_render.c, AGREE_REF). 32-bit depth and
# the default 16-bit depth (over all scenes only: its depth fights decide single scenes), on the 64 x 48
# targets and on targets up to 320 x 240.
AGREE_REF_SRCS := $(AGREE_SRCS) tests/golden/gutil.c tests/ref/ref.c tests/ref/ref_fxl.c
AGREE_REF_RUNS := d32 d16 big-d32 big-d16
AGREE_REF_CFG_d32 := -DFXL_DEPTH_BITS=32
AGREE_REF_CFG_d16 := -DAGREE_REF_PCT=100
AGREE_REF_CFG_big-d32 := -DFXL_DEPTH_BITS=32 -DAG_MAXW=320 -DAG_MAXH=240
AGREE_REF_CFG_big-d16 := -DAGREE_REF_PCT=100 -DAG_MAXW=320 -DAG_MAXH=240
AGREE_REF_N_d32 := $(AGREE_HOST_CASES)
AGREE_REF_N_d16 := $(AGREE_HOST_CASES)
AGREE_REF_N_big-d32 := $(AGREE_BIG_CASES)
AGREE_REF_N_big-d16 := $(AGREE_BIG_CASES)
$(foreach d,$(AGREE_REF_RUNS),$(eval \
$(BUILD)/agree/ref-$(d)/agree_ref: $(AGREE_REF_SRCS) $(AGREE_HDRS) tests/ref/ref.h tests/ref/ref_fxl.h tests/golden/gutil.h ; \
	@mkdir -p $$(@D) && $$(CC) $$(CFLAGS_o2) -DAGREE_REF $(AGREE_REF_CFG_$(d)) $$(INCLUDES) -Itests/golden -Itests/ref \
	  $(AGREE_REF_SRCS) -lm -o $$@))
TEST_TARGETS += test-agree-ref
.PHONY: test-agree-ref
test-agree-ref: $(foreach d,$(AGREE_REF_RUNS),$(BUILD)/agree/ref-$(d)/agree_ref)
	@$(foreach d,$(AGREE_REF_RUNS),$(SUITE) test-agree-ref.$(d) -- $(BUILD)/agree/ref-$(d)/agree_ref $(AGREE_REF_N_$(d));)

# Skinning and picking benchmark: instructions per skinned vertex (1, 2, 4 bones) and per
# pick on a 1000-triangle scene (with and without bounding-sphere rejection), on the host
# (callgrind) and on Cortex-M0 / M3 (unicorn, exact counts). `make bench` writes
# tests/bench/anim_results.json and tests/bench/ANIM.md (tests/bench/bench_anim.py).
BENCH_ANIM_SRCS := tests/bench/bench_anim_target.c
$(eval $(call fxl_prog,bench_anim_host,tests/bench/bench_anim_host.c $(BENCH_ANIM_SRCS) $(CORE_SRCS) $(RENDER_SRCS)))

BENCH_ANIM_VARIANTS := m0-os m0-o2 m3-os m3-o2
BENCH_ANIM_ARM_SRCS := tests/bench/bench_anim_arm.c $(BENCH_ANIM_SRCS) \
                       firmware/boards/common/startup.c firmware/boards/common/semihost.c
define bench_anim_elf
$(BUILD)/arm/$(1)/bench/bench_anim.elf: $(call fxl_arm_objs,$(1),$(BENCH_ANIM_ARM_SRCS)) \
    $(call fxl_arm_libs,$(1),render core) firmware/boards/lm3s6965evb/lm3s6965evb.ld
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(ARM_VFLAGS_$(1)) -nostartfiles -Lfirmware/boards/common \
	  -Tfirmware/boards/lm3s6965evb/lm3s6965evb.ld $(ARM_LDFLAGS) $$(filter %.o %.a,$$^) \
	  -lm -lc -lgcc -o $$@
endef
$(foreach v,$(BENCH_ANIM_VARIANTS),$(eval $(call bench_anim_elf,$(v))))
BENCH_ANIM_ELFS := $(foreach v,$(BENCH_ANIM_VARIANTS),$(BUILD)/arm/$(v)/bench/bench_anim.elf)

.PHONY: bench-anim
BENCH_TARGETS += bench-anim
bench-anim: $(VENV_STAMP) $(BUILD)/o2/bench_anim_host $(BENCH_ANIM_ELFS)
	$(VPY) tests/bench/bench_anim.py --host $(BUILD)/o2/bench_anim_host --json tests/bench/anim_results.json \
	  --md tests/bench/ANIM.md --cflags "$(CFLAGS_o2)" --arm-cflags "$(ARM_CFLAGS)" \
	  $(foreach v,$(BENCH_ANIM_VARIANTS),--variant $(v) $(BUILD)/arm/$(v)/bench/bench_anim.elf "$(ARM_VFLAGS_$(v))")

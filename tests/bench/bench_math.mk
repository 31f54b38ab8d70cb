# The math benchmark: exact instruction counts per call of the Q16.16 math on Cortex-M0 and
# Cortex-M3, beside the same operations in soft-float float (tests/bench/bench_math_float.c),
# counted under unicorn by tests/bench/bench_math.py. `make bench` writes
# tests/bench/math_results.json and tests/bench/MATH.md.
BENCH_MATH_VARIANTS := m0-os m0-o2 m3-os m3-o2
BENCH_MATH_SRCS := tests/bench/bench_math_target.c tests/bench/bench_math_float.c \
                   firmware/boards/common/startup.c firmware/boards/common/semihost.c

define bench_math_elf
$(BUILD)/arm/$(1)/bench/bench_math.elf: $(call fxl_arm_objs,$(1),$(BENCH_MATH_SRCS)) \
    $(call fxl_arm_libs,$(1),core) firmware/boards/lm3s6965evb/lm3s6965evb.ld
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(ARM_VFLAGS_$(1)) -nostartfiles -Lfirmware/boards/common \
	  -Tfirmware/boards/lm3s6965evb/lm3s6965evb.ld $(ARM_LDFLAGS) $$(filter %.o %.a,$$^) \
	  -lm -lc -lgcc -o $$@
$(call fxl_arm_objs,$(1),tests/bench/bench_math_float.c): ARM_EXTRA_CFLAGS += -fno-math-errno
endef
$(foreach v,$(BENCH_MATH_VARIANTS),$(eval $(call bench_math_elf,$(v))))
BENCH_MATH_ELFS := $(foreach v,$(BENCH_MATH_VARIANTS),$(BUILD)/arm/$(v)/bench/bench_math.elf)

.PHONY: bench-math
BENCH_TARGETS += bench-math
bench-math: $(VENV_STAMP) $(BENCH_MATH_ELFS)
	$(VPY) tests/bench/bench_math.py --build $(BUILD) --json tests/bench/math_results.json \
	  --md tests/bench/MATH.md --cc $(ARM_CC) --cflags "$(ARM_CFLAGS)" \
	  $(foreach v,$(BENCH_MATH_VARIANTS),--variant $(v) "$(ARM_VFLAGS_$(v))")

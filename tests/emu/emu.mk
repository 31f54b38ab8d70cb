# The C unit tests of the math, built for Cortex-M and run under QEMU's lm3s6965evb with
# semihosting (stdout and exit status): the same answers on the real instruction sets.
#   m3: the M3 build at -O2 on the board's Cortex-M3
#   m0: the M0 build at -Os (FXL_MUL64=0) with -cpu cortex-m0 (ARMv6-M: M3-only
#       instructions fault, so the M0 build is really checked)
#   m4: the M4 build at -Os (soft float) with -cpu cortex-m4
QEMU_UNIT_SRCS := $(sort $(wildcard tests/unit/test_q16*.c tests/unit/test_vec*.c \
                    tests/unit/test_mat4*.c tests/unit/test_quat*.c))
QEMU_UNIT_CPUS := m3 m0 m4
QEMU_UNIT_VARIANT_m3 := m3-o2
QEMU_UNIT_VARIANT_m0 := m0-os
QEMU_UNIT_VARIANT_m4 := m4-os
QEMU_UNIT_QEMUCPU_m3 := cortex-m3
QEMU_UNIT_QEMUCPU_m0 := cortex-m0
QEMU_UNIT_QEMUCPU_m4 := cortex-m4
QEMU_UNIT_TIMEOUT ?= 240

BOARD_COMMON := firmware/boards/common
SEMIHOST_RT_SRCS := $(BOARD_COMMON)/startup.c $(BOARD_COMMON)/semihost.c $(BOARD_COMMON)/syscalls_test.c
LM3S_LD := firmware/boards/lm3s6965evb/lm3s6965evb.ld
# The same number of random inputs on the target and in the host reference build below, so
# that their result digests can be compared.
QEMU_TQ_ITERS := 20000L
QEMU_TEST_CFLAGS := -Itests/harness -Itests/unit -I$(BOARD_COMMON) -DTQ_ITERS=$(QEMU_TQ_ITERS)

# $(call qemu_unit_prog,CPU,TEST_SOURCE)
define qemu_unit_prog
$(BUILD)/arm/$(QEMU_UNIT_VARIANT_$(1))/qemu/$(basename $(notdir $(2))).elf: \
    $(call fxl_arm_objs,$(QEMU_UNIT_VARIANT_$(1)),$(2) $(SEMIHOST_RT_SRCS)) \
    $(call fxl_arm_libs,$(QEMU_UNIT_VARIANT_$(1)),core) $(LM3S_LD)
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(ARM_VFLAGS_$(QEMU_UNIT_VARIANT_$(1))) -nostartfiles -L$(BOARD_COMMON) -T$(LM3S_LD) \
	  $(ARM_LDFLAGS) $$(filter %.o %.a,$$^) -lm -lc -lgcc -o $$@
QEMU_UNIT_ELFS_$(1) += $(BUILD)/arm/$(QEMU_UNIT_VARIANT_$(1))/qemu/$(basename $(notdir $(2))).elf
endef
$(foreach c,$(QEMU_UNIT_CPUS),$(foreach t,$(QEMU_UNIT_SRCS),$(eval $(call qemu_unit_prog,$(c),$(t)))))

# Test sources and the runtime see the harness and board headers.
$(foreach c,$(QEMU_UNIT_CPUS),$(eval \
  $(call fxl_arm_objs,$(QEMU_UNIT_VARIANT_$(c)),$(QEMU_UNIT_SRCS) $(SEMIHOST_RT_SRCS)): \
    ARM_EXTRA_CFLAGS += $(QEMU_TEST_CFLAGS)))

.PHONY: test-qemu-unit
TEST_TARGETS += test-qemu-unit
test-qemu-unit: $(foreach c,$(QEMU_UNIT_CPUS),$(QEMU_UNIT_ELFS_$(c)))
	@$(if $(QEMU_UNIT_SRCS),,echo "test-qemu-unit: no tests/unit/test_q16*.c yet: 0 passed, 1 failed"; exit 1)
	@$(foreach c,$(QEMU_UNIT_CPUS),$(foreach e,$(QEMU_UNIT_ELFS_$(c)),\
	  $(SUITE) test-qemu-unit.$(c).$(basename $(notdir $(e))) -- nice $(PYTHON) tests/emu/run_semihosted.py \
	    --machine lm3s6965evb --cpu $(QEMU_UNIT_QEMUCPU_$(c)) --timeout $(QEMU_UNIT_TIMEOUT) \
	    --out $(e:.elf=.out) $(e);))
	@$(SUITE) test-qemu-unit.digest -- $(PYTHON) tests/emu/digest_check.py --cpus $(QEMU_UNIT_CPUS) \
	  --out $(foreach c,$(QEMU_UNIT_CPUS),$(BUILD)/arm/$(QEMU_UNIT_VARIANT_$(c))/qemu) --host $(QEMU_DIGEST_HOST) \
	  --cross $(filter-out $(QEMU_DIGEST_TESTS),$(basename $(notdir $(QEMU_UNIT_SRCS))))

# Host builds of the same tests with the same input count: every result digest printed on the
# Cortex-M0 and M3 must equal the host's, i.e. the same answers bit for bit. The tests draw
# one random number per statement, so their inputs do not depend on the unspecified order in
# which function arguments are evaluated.
QEMU_DIGEST_TESTS := $(basename $(notdir $(QEMU_UNIT_SRCS)))
QEMU_DIGEST_HOST := $(foreach t,$(QEMU_DIGEST_TESTS),$(BUILD)/emuref/$(t))
$(BUILD)/emuref/%: tests/unit/%.c $(CORE_SRCS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_o2) $(INCLUDES) -Itests/harness -Itests/unit -DTQ_ITERS=$(QEMU_TQ_ITERS) $^ -lm -o $@
test-qemu-unit: $(QEMU_DIGEST_HOST)

# The instruction counter's own check: hand-written code with known counts.
$(BUILD)/arm/probe/count_probe.elf: tests/emu/count_probe.S
	@mkdir -p $(@D)
	$(ARM_CC) -mcpu=cortex-m0 -mthumb -nostdlib -Wl,-e,probe_call -Wl,-Ttext=0x100 \
	  -Wl,--no-warn-rwx-segments $< -o $@
HOST_TEST_DEPS += $(BUILD)/arm/probe/count_probe.elf $(BENCH_MATH_ELFS)

# Each board's device-loop limits fit the memory it reserves (host build, per board): every
# folder with a board.mk, so a new port is checked once it is registered. A port without a
# board_cfg.h fails here ("No rule to make target .../board_cfg.h").
BOARD_MEM_BOARDS := $(patsubst firmware/boards/%/board.mk,%,$(sort $(wildcard firmware/boards/*/board.mk)))
FW_ALL_SRCS := $(APP_SRCS) $(PROTO_SRCS) $(RENDER_SRCS) $(DRIVER_SRCS) $(CORE_SRCS)
$(BUILD)/emuref/board_mem_%: tests/emu/test_board_mem.c firmware/boards/%/board_cfg.h $(FW_ALL_SRCS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_o2) $(INCLUDES) -Itests/harness -Ifirmware/boards/$* $< $(FW_ALL_SRCS) -lm -o $@
.PHONY: test-board-mem
TEST_TARGETS += test-board-mem
test-board-mem: $(foreach b,$(BOARD_MEM_BOARDS),$(BUILD)/emuref/board_mem_$(b))
	@$(foreach b,$(BOARD_MEM_BOARDS),$(SUITE) test-board-mem.$(b) -- $(BUILD)/emuref/board_mem_$(b);)

# The QEMU end-to-end tests (host/tests/test_qemu_*.py) compare with the simulator.
ifneq ($(wildcard sim/*.mk),)
HOST_TEST_DEPS += $(BUILD)/o2/fixel-sim
endif

# SysTick under -icount measures instructions: a timed loop of known length.
ICOUNT_PROBE_SRCS := tests/emu/icount_probe.c tests/emu/count_probe.S $(SEMIHOST_RT_SRCS) \
                     $(BOARD_COMMON)/systick.c
$(BUILD)/arm/m3-os/emu/icount_probe.elf: $(call fxl_arm_objs,m3-os,$(ICOUNT_PROBE_SRCS:.S=.c)) $(LM3S_LD)
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_VFLAGS_m3-os) -nostartfiles -L$(BOARD_COMMON) -T$(LM3S_LD) $(ARM_LDFLAGS) \
	  $(filter %.o,$^) -lc -lgcc -o $@
$(call fxl_arm_objs,m3-os,tests/emu/icount_probe.c): ARM_EXTRA_CFLAGS += -I$(BOARD_COMMON)
HOST_TEST_DEPS += $(BUILD)/arm/m3-os/emu/icount_probe.elf

# Per-stage instruction counts of the board firmware under QEMU -icount (make bench).
.PHONY: bench-stages
BENCH_TARGETS += bench-stages
bench-stages: $(VENV_STAMP) fw-boards
	$(VPY) tests/emu/bench_stages.py --build $(BUILD) --json tests/emu/stage_results.json \
	  --md tests/emu/STAGES.md
HOST_TEST_DEPS += $(BUILD)/arm/m3-o2/qemu/test_q16.elf $(BUILD)/arm/m0-os/qemu/test_q16.elf

# The lm3s6965evb firmware made to fault once at its first start (tests/emu/fault_probe.c):
# host/tests/test_qemu_fault.py reads the fault record after the reset, on both cores.
FAULT_PROBE_SRCS := firmware/boards/lm3s6965evb/board.c $(BOARD_COMMON)/board_app.c \
                    tests/emu/fault_probe.c $(BOARD_COMMON_SRCS)
define fault_probe_elf
$(BUILD)/arm/$(1)/emu/fault_probe.elf: $(call fxl_arm_objs,$(1),$(FAULT_PROBE_SRCS)) \
    $(call fxl_arm_libs,$(1),app proto render drivers core) $(LM3S_LD)
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(ARM_VFLAGS_$(1)) -nostartfiles -L$(BOARD_COMMON) -T$(LM3S_LD) $(ARM_LDFLAGS) \
	  -Wl,--wrap=board_run_app $$(filter %.o,$$^) -Wl,--start-group $$(filter %.a,$$^) \
	  -lc -lgcc -Wl,--end-group -o $$@
$(call fxl_arm_objs,$(1),tests/emu/fault_probe.c): ARM_EXTRA_CFLAGS += -I$(BOARD_COMMON)
HOST_TEST_DEPS += $(BUILD)/arm/$(1)/emu/fault_probe.elf
endef
$(foreach v,m3-os m0-os,$(eval $(call fault_probe_elf,$(v))))

# The same firmware made to fault on every start, in its panel bring-up
# (tests/emu/fault_loop_probe.c): after a few faults in a row it starts in safe mode.
FAULT_LOOP_PROBE_SRCS := firmware/boards/lm3s6965evb/board.c $(BOARD_COMMON)/board_app.c \
                         tests/emu/fault_loop_probe.c $(BOARD_COMMON_SRCS)
define fault_loop_probe_elf
$(BUILD)/arm/$(1)/emu/fault_loop_probe.elf: $(call fxl_arm_objs,$(1),$(FAULT_LOOP_PROBE_SRCS)) \
    $(call fxl_arm_libs,$(1),app proto render drivers core) $(LM3S_LD)
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(ARM_VFLAGS_$(1)) -nostartfiles -L$(BOARD_COMMON) -T$(LM3S_LD) $(ARM_LDFLAGS) \
	  -Wl,--wrap=ssd0323_init $$(filter %.o,$$^) -Wl,--start-group $$(filter %.a,$$^) \
	  -lc -lgcc -Wl,--end-group -o $$@
HOST_TEST_DEPS += $(BUILD)/arm/$(1)/emu/fault_loop_probe.elf
endef
$(foreach v,m3-os m0-os,$(eval $(call fault_loop_probe_elf,$(v))))

# The same firmware with a panel whose init fails (tests/emu/panel_fail_probe.c): the board
# leaves the panel out and says so in FAULT_RECORD's mode.
PANEL_FAIL_PROBE_SRCS := firmware/boards/lm3s6965evb/board.c $(BOARD_COMMON)/board_app.c \
                         tests/emu/panel_fail_probe.c $(BOARD_COMMON_SRCS)
define panel_fail_probe_elf
$(BUILD)/arm/$(1)/emu/panel_fail_probe.elf: $(call fxl_arm_objs,$(1),$(PANEL_FAIL_PROBE_SRCS)) \
    $(call fxl_arm_libs,$(1),app proto render drivers core) $(LM3S_LD)
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(ARM_VFLAGS_$(1)) -nostartfiles -L$(BOARD_COMMON) -T$(LM3S_LD) $(ARM_LDFLAGS) \
	  -Wl,--wrap=ssd0323_init $$(filter %.o,$$^) -Wl,--start-group $$(filter %.a,$$^) \
	  -lc -lgcc -Wl,--end-group -o $$@
HOST_TEST_DEPS += $(BUILD)/arm/$(1)/emu/panel_fail_probe.elf
endef
$(foreach v,m3-os m0-os,$(eval $(call panel_fail_probe_elf,$(v))))

# The same firmware with a panel whose bus wedges after its bring-up
# (tests/emu/panel_stuck_probe.c): every flush fails, STATS panel_errors counts them.
PANEL_STUCK_PROBE_SRCS := firmware/boards/lm3s6965evb/board.c $(BOARD_COMMON)/board_app.c \
                          tests/emu/panel_stuck_probe.c $(BOARD_COMMON_SRCS)
define panel_stuck_probe_elf
$(BUILD)/arm/$(1)/emu/panel_stuck_probe.elf: $(call fxl_arm_objs,$(1),$(PANEL_STUCK_PROBE_SRCS)) \
    $(call fxl_arm_libs,$(1),app proto render drivers core) $(LM3S_LD)
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(ARM_VFLAGS_$(1)) -nostartfiles -L$(BOARD_COMMON) -T$(LM3S_LD) $(ARM_LDFLAGS) \
	  -Wl,--wrap=ssd0323_init $$(filter %.o,$$^) -Wl,--start-group $$(filter %.a,$$^) \
	  -lc -lgcc -Wl,--end-group -o $$@
HOST_TEST_DEPS += $(BUILD)/arm/$(1)/emu/panel_stuck_probe.elf
endef
$(foreach v,m3-os m0-os,$(eval $(call panel_stuck_probe_elf,$(v))))

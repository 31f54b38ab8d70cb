# Fixel: one target per thing people do.
#   make demo           build the simulator and render the demo scene (PPM + PNG)
#   make test           every test; ends with "N passed, N failed[, N skipped]"
#   make bench          benchmarks; figures go to tests/bench/results.json and RESULTS.md
#   make fw             cross-compile the firmware for Cortex-M
#   make size           flash and RAM of the firmware configurations
#   make golden-record  record the golden images again (after a deliberate change)
#   make clean          remove build/
#
# Each part of the tree adds its own rules in a fragment (firmware/*/*.mk, sim/sim.mk, ...):
# a fragment appends its test targets to TEST_TARGETS, its benchmarks to BENCH_TARGETS and so on.

.DEFAULT_GOAL := help
SHELL := /bin/bash

BUILD  ?= build
CC     ?= cc
PYTHON ?= python3
VENV   := .venv
VPY    := $(VENV)/bin/python
VENV_STAMP := $(VENV)/.fixel-installed

CSTD     := -std=c99 -Wall -Wextra -Werror -pedantic
INCLUDES := -Ifirmware/include
# Build configurations for host builds. Every C test runs in each of TEST_CONFIGS.
CFLAGS_o2  := $(CSTD) -O2 -g
CFLAGS_san := $(CSTD) -O1 -g -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
LDFLAGS_o2 :=
LDFLAGS_san := -fsanitize=address,undefined
TEST_CONFIGS := o2 san

# Runs one test program or command as a named suite: logs to $(BUILD)/logs/NAME.log.
SUITE := tests/harness/suite.sh $(BUILD)/logs

TEST_TARGETS  :=
BENCH_TARGETS :=
FW_TARGETS    :=
SIZE_TARGETS  :=
DEMO_TARGETS  :=

# Object rules, one tree per configuration: $(BUILD)/<cfg>/obj/<path>.o
define fxl_cfg_rules
$(BUILD)/$(1)/obj/%.o: %.c
	@mkdir -p $$(@D)
	$$(CC) $$(CFLAGS_$(1)) $$(INCLUDES) $$(EXTRA_CFLAGS) -MMD -MP -c $$< -o $$@
endef
$(foreach c,$(TEST_CONFIGS),$(eval $(call fxl_cfg_rules,$(c))))

# $(call fxl_objs,CFG,SOURCES)
fxl_objs = $(patsubst %.c,$(BUILD)/$(1)/obj/%.o,$(2))

# $(call fxl_prog,NAME,SOURCES) defines $(BUILD)/<cfg>/NAME for each configuration.
define fxl_prog_cfg
$(BUILD)/$(3)/$(1): $(call fxl_objs,$(3),$(2))
	@mkdir -p $$(@D)
	$$(CC) $$(CFLAGS_$(3)) $$^ $$(LDFLAGS_$(3)) -lm -o $$@
endef
define fxl_prog
$(foreach c,$(TEST_CONFIGS),$(eval $(call fxl_prog_cfg,$(1),$(2),$(c))))
endef

$(VENV_STAMP): host/pyproject.toml
	@test -x $(VPY) || $(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install -q --upgrade pip
	$(VPY) -m pip install -q -e 'host[test]'
	@touch $@

.PHONY: venv help demo test bench fw size clean
venv: $(VENV_STAMP)

help:
	@sed -n 's/^#   make /make /p' Makefile

# Sources of each library, for every fragment to link against.
CORE_SRCS   := $(wildcard firmware/core/*.c)
RENDER_SRCS := $(wildcard firmware/render/*.c)
PROTO_SRCS  := $(wildcard firmware/proto/*.c)
APP_SRCS    := $(wildcard firmware/app/*.c)
DRIVER_SRCS := $(wildcard firmware/drivers/*.c)

# Fragments: firmware first, then sim and tests; host last, since its end-to-end tests
# depend on programs the others define (HOST_TEST_DEPS).
include $(sort $(wildcard firmware/*.mk firmware/*/*.mk firmware/boards/*/*.mk))
include $(wildcard sim/*.mk)
include $(sort $(wildcard tests/*.mk tests/*/*.mk))
include $(wildcard host/*.mk)

demo: $(DEMO_TARGETS)

# Every suite runs even when an earlier one fails; the summary then decides.
# Suites run FIXEL_JOBS at a time (default: one per core), each one's output kept together.
FIXEL_JOBS ?= $(shell nproc 2>/dev/null || echo 2)
test: $(VENV_STAMP)
	@rm -rf $(BUILD)/logs && mkdir -p $(BUILD)/logs
	@$(MAKE) --no-print-directory -k -j$(FIXEL_JOBS) --output-sync=target $(TEST_TARGETS) || true
	@$(VPY) tests/harness/summary.py $(BUILD)/logs $(TEST_TARGETS)

bench: $(VENV_STAMP) $(BENCH_TARGETS)

fw: $(FW_TARGETS)

size: $(SIZE_TARGETS)

clean:
	rm -rf $(BUILD)

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)

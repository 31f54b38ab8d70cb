# Link throughput over the pty against fixel-sim (make bench): tests/bench/link_results.json.
FXL_SIM_BIN := $(if $(wildcard sim/main.c),$(BUILD)/o2/fixel-sim)
BENCH_TARGETS += bench-link
bench-link: $(VENV_STAMP) $(FXL_SIM_BIN)
	nice $(VPY) tests/bench/bench_link.py

# the end-to-end and fault tests drive the simulator
HOST_TEST_DEPS += $(FXL_SIM_BIN)

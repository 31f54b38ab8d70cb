# The renderer benchmarks (tests/bench/run_bench.py) and the report that merges every
# benchmark's results (tests/bench/report.py):
#   make bench          every BENCH_TARGETS entry, then the report:
#                       tests/bench/results.json, tests/bench/RESULTS.md, tests/bench/*.png
#   make bench-render   only the renderer part: tests/bench/render_results.json (and the report
#                       from whatever results files are there)
#   make bench-report   only the report, from the results files already there
# Both end with tests/bench/fill_readme.py: README.md's bench and math tables are copied from
# RESULTS.md ("## Headline") and MATH.md ("## -O2").
# The renderer part builds its own configurations into build/bench/ (host: cc -O2; Cortex-M:
# arm-none-eabi-gcc -O2, counted under unicorn), runs callgrind on fxl_render_frame and
# compares images against the double reference. BENCH_JOBS sets its parallelism;
# BENCH_SRC=head builds the firmware, scene and reference sources of the last commit instead
# of the working tree (results.json records which).
BENCH_JOBS ?= 2
BENCH_SRC ?= tree

.PHONY: bench-render bench-report
BENCH_TARGETS += bench-render
bench-render: $(VENV_STAMP)
	nice $(VPY) tests/bench/run_bench.py --out tests/bench/render_results.json --jobs $(BENCH_JOBS) \
	  --src $(BENCH_SRC)
	$(VPY) tests/bench/report.py

# `bench` (Makefile) has every BENCH_TARGETS entry as a prerequisite; this recipe runs after
# all of them, so the report sees every results file of this run.
bench:
	$(VPY) tests/bench/report.py
	$(VPY) tests/bench/fill_readme.py

bench-report: $(VENV_STAMP)
	$(VPY) tests/bench/report.py
	$(VPY) tests/bench/fill_readme.py

# The stability summary reads the math core's stress figures (tests/stress/math_stress.mk
# builds the program); run it here too so that `make bench` alone produces them.
ifneq ($(wildcard tests/stress/stress_math.c),)
BENCH_TARGETS += bench-stability
.PHONY: bench-stability
bench-stability: $(BUILD)/o2/stress_math
	@mkdir -p $(BUILD)/stress
	$(BUILD)/o2/stress_math $(BUILD)/stress/stress.json o2 > $(BUILD)/stress/stress.log
endif

# The benchmark's own machinery is tested in `make test`: image metrics and the Pareto test on
# known inputs, and render_bench (o2 and san) with the reference and the float baseline.
RENDER_BENCH_SRCS := tests/bench/render_bench.c tests/bench/bench_common.c tests/bench/bench_scenes.c \
                     tests/bench/float/fxf.c $(wildcard tests/scenes/*.c) $(wildcard tests/ref/*.c) \
                     $(CORE_SRCS) $(RENDER_SRCS)
$(eval $(call fxl_prog,render_bench,$(RENDER_BENCH_SRCS)))
$(foreach c,$(TEST_CONFIGS),$(eval $(call fxl_objs,$(c),tests/bench/render_bench.c \
  tests/bench/bench_common.c tests/bench/bench_scenes.c tests/bench/float/fxf.c): \
  EXTRA_CFLAGS += -Itests/bench -Itests))

.PHONY: test-bench
TEST_TARGETS += test-bench
test-bench: $(VENV_STAMP) $(BUILD)/o2/render_bench $(BUILD)/san/render_bench
	@$(SUITE) test-bench.o2 -- $(VPY) tests/bench/smoke.py $(BUILD)/o2/render_bench
	@$(SUITE) test-bench.san -- $(VPY) tests/bench/smoke.py $(BUILD)/san/render_bench

# Issue 6: drawing in 8-row bands costs at most 15 % more than one band (Cortex-M0 -O2 tris8000
# 320x240, counted under unicorn; tests/bench/band_cost.py builds the benchmark's M0 image).
.PHONY: test-band-cost
TEST_TARGETS += test-band-cost
test-band-cost: $(VENV_STAMP)
	@$(SUITE) test-band-cost -- $(VPY) tests/bench/band_cost.py

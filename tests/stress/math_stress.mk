# Numerical stability of the math core (tests/stress/stress_math.c): long rotation runs,
# normals under non-uniform scale, saturation at the range limit, perspective depth range.
# Runs in o2, san (UBSan must stay clean through the saturation cases) and FXL_MUL64=0. The
# figures go to the log and as JSON lines to build/stress/stress.json (o2; the other
# configurations to stress.<cfg>.json) for the benchmark report; the FXL_MUL64=0 figures must
# equal the default build's.
STRESS_MATH_CFGS := $(TEST_CONFIGS) nomul64
$(eval $(call fxl_prog,stress_math,tests/stress/stress_math.c $(CORE_SRCS)))
$(call core_prog,stress_math,tests/stress/stress_math.c $(CORE_SRCS),nomul64)
$(foreach c,$(STRESS_MATH_CFGS),$(eval \
  $(call fxl_objs,$(c),tests/stress/stress_math.c): EXTRA_CFLAGS += -Itests/harness))

.PHONY: test-stress-math
TEST_TARGETS += test-stress-math
test-stress-math: $(foreach c,$(STRESS_MATH_CFGS),$(BUILD)/$(c)/stress_math)
	@mkdir -p $(BUILD)/stress
	@$(SUITE) test-stress-math.o2 -- $(BUILD)/o2/stress_math $(BUILD)/stress/stress.json o2
	@$(SUITE) test-stress-math.san -- $(BUILD)/san/stress_math $(BUILD)/stress/stress.san.json san
	@$(SUITE) test-stress-math.nomul64 -- $(BUILD)/nomul64/stress_math $(BUILD)/stress/stress.nomul64.json nomul64
	@$(SUITE) test-stress-math.same -- tests/stress/math_stress_same.sh $(BUILD)/stress/stress.json \
	  $(BUILD)/stress/stress.nomul64.json

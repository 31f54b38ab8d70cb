# Unit tests of the math core (firmware/core): accuracy against double and exact integer
# references, in every host configuration. Each program prints its accuracy table and a
# digest of its results; test-math.same.* check that the digests of the FXL_MUL64=0 and
# FXL_RECIP_METHOD=1 builds (and of the sanitizer build, an undefined-behaviour canary)
# equal the default build's, i.e. identical results. The non-default trig table sizes run
# test_q16 against their own documented bounds. The accuracy tables also go to
# build/accuracy/<test>.<cfg>.json as JSON lines.
MATH_TESTS := test_q16 test_vec test_mat4 test_quat
MATH_TEST_CFGS := $(TEST_CONFIGS) nomul64 sannomul64
MATH_TRIG_CFGS := trig6 trig7 trig10 recip1

$(foreach t,$(MATH_TESTS),$(eval $(call fxl_prog,$(t),tests/unit/$(t).c $(CORE_SRCS))))
$(foreach t,$(MATH_TESTS),$(call core_prog,$(t),tests/unit/$(t).c $(CORE_SRCS),nomul64 sannomul64))
$(call core_prog,test_q16,tests/unit/test_q16.c $(CORE_SRCS),$(MATH_TRIG_CFGS))

MATH_ALL_CFGS := $(sort $(MATH_TEST_CFGS) $(MATH_TRIG_CFGS))
$(foreach c,$(MATH_ALL_CFGS),$(eval \
  $(call fxl_objs,$(c),$(foreach t,$(MATH_TESTS),tests/unit/$(t).c)): EXTRA_CFLAGS += -Itests/harness -Itests/unit))

MATH_PROGS := $(foreach c,$(MATH_TEST_CFGS),$(foreach t,$(MATH_TESTS),$(BUILD)/$(c)/$(t))) \
              $(foreach c,$(MATH_TRIG_CFGS),$(BUILD)/$(c)/test_q16)

.PHONY: test-math
TEST_TARGETS += test-math
test-math: $(MATH_PROGS)
	@mkdir -p $(BUILD)/accuracy
	@$(foreach c,$(MATH_TEST_CFGS),$(foreach t,$(MATH_TESTS),\
	  $(SUITE) test-math.$(c).$(t) -- $(BUILD)/$(c)/$(t) $(BUILD)/accuracy/$(t).$(c).json;))
	@$(foreach c,$(MATH_TRIG_CFGS),$(SUITE) test-math.$(c).test_q16 -- $(BUILD)/$(c)/test_q16 \
	  $(BUILD)/accuracy/test_q16.$(c).json;)
	@$(SUITE) test-math.same.san -- tests/unit/math_same.sh $(BUILD)/o2 $(BUILD)/san -- $(MATH_TESTS)
	@PYTHON=$(PYTHON) $(SUITE) test-math.table -- tests/unit/math_table.sh
	@$(SUITE) test-math.same.nomul64 -- tests/unit/math_same.sh $(BUILD)/o2 $(BUILD)/nomul64 -- $(MATH_TESTS)
	@$(SUITE) test-math.same.recip1 -- tests/unit/math_same.sh $(BUILD)/o2 $(BUILD)/recip1 -- test_q16

# Sphere-map environment mapping: golden image and double reference (test_envmap_golden.c).
ENVMAP_SRCS := tests/golden/test_envmap_golden.c tests/golden/gutil.c tests/ref/ref.c tests/ref/ref_fxl.c \
               $(RENDER_SRCS) $(CORE_SRCS)
define envmap_cfg
$(BUILD)/$(1)/test_envmap_golden: $(ENVMAP_SRCS) $(wildcard firmware/include/fixel/*.h tests/ref/*.h tests/golden/*.h)
	@mkdir -p $$(@D)
	$$(CC) $$(CFLAGS_$(1)) $(INCLUDES) -Itests/harness -Itests/ref -Itests/golden $(ENVMAP_SRCS) $$(LDFLAGS_$(1)) -lm -o $$@
endef
$(foreach c,$(TEST_CONFIGS),$(eval $(call envmap_cfg,$(c))))

TEST_TARGETS += test-envmap-golden
test-envmap-golden: $(BUILD)/o2/test_envmap_golden $(BUILD)/san/test_envmap_golden
	@$(SUITE) test-envmap-golden.o2 -- $(BUILD)/o2/test_envmap_golden tests/golden $(BUILD)/golden
	@$(SUITE) test-envmap-golden.san -- $(BUILD)/san/test_envmap_golden tests/golden $(BUILD)/golden

.PHONY: golden-record-envmap test-envmap-golden
golden-record-envmap: $(BUILD)/o2/test_envmap_golden
	$(BUILD)/o2/test_envmap_golden tests/golden $(BUILD)/golden --record

# Picking against the rasterizer and a double ray-cast reference (tests/unit/test_pick.c).
PIPE_RENDER := $(CORE_SRCS) $(RENDER_SRCS)
$(eval $(call fxl_prog,test_pick,tests/unit/test_pick.c tests/unit/pick_scenes.c $(PIPE_RENDER)))
$(BUILD)/o2/obj/tests/unit/pick_scenes.o $(BUILD)/san/obj/tests/unit/pick_scenes.o: EXTRA_CFLAGS += -Itests/harness -Itests/unit
TEST_TARGETS += test-pick
test-pick: $(BUILD)/o2/test_pick $(BUILD)/san/test_pick
	@$(SUITE) test-pick.o2 -- $(BUILD)/o2/test_pick
	@$(SUITE) test-pick.san -- $(BUILD)/san/test_pick

# On the renderer's golden scenes (tests/scenes), compiled from source like the golden tests.
PICK_GOLDEN_SRCS := tests/unit/test_pick_golden.c tests/scenes/scenes.c tests/ref/ref.c tests/ref/ref_fxl.c \
                    $(RENDER_SRCS) $(CORE_SRCS)
define pick_golden_cfg
$(BUILD)/$(1)/test_pick_golden: $(PICK_GOLDEN_SRCS) $(wildcard firmware/include/fixel/*.h tests/scenes/*.h tests/ref/*.h)
	@mkdir -p $$(@D)
	$$(CC) $$(CFLAGS_$(1)) $(INCLUDES) -Itests/harness -Itests/scenes -Itests/ref $(PICK_GOLDEN_SRCS) $$(LDFLAGS_$(1)) -lm -o $$@
endef
$(foreach c,$(TEST_CONFIGS),$(eval $(call pick_golden_cfg,$(c))))
TEST_TARGETS += test-pick-golden
test-pick-golden: $(BUILD)/o2/test_pick_golden $(BUILD)/san/test_pick_golden
	@$(SUITE) test-pick-golden.o2 -- $(BUILD)/o2/test_pick_golden
	@$(SUITE) test-pick-golden.san -- $(BUILD)/san/test_pick_golden

# The animation and picking messages through the device loop (fake link).
$(eval $(call fxl_prog,test_app_anim,tests/unit/test_app_anim.c $(APP_SRCS) $(PROTO_SRCS) $(RENDER_SRCS) $(CORE_SRCS)))
TEST_TARGETS += test-app-anim
test-app-anim: $(BUILD)/o2/test_app_anim $(BUILD)/san/test_app_anim
	@$(SUITE) test-app-anim.o2 -- $(BUILD)/o2/test_app_anim
	@$(SUITE) test-app-anim.san -- $(BUILD)/san/test_app_anim

# Phong specular with q16_vec3_reflect (FXL_SPECULAR_PHONG=1, renderer built from source).
PHONG_SRCS := tests/unit/test_phong.c $(RENDER_SRCS) $(CORE_SRCS)
define phong_cfg
$(BUILD)/$(1)/test_phong: $(PHONG_SRCS) $(wildcard firmware/include/fixel/*.h firmware/render/*.h)
	@mkdir -p $$(@D)
	$$(CC) $$(CFLAGS_$(1)) $(INCLUDES) -Itests/harness -DFXL_SPECULAR_PHONG=1 $(PHONG_SRCS) $$(LDFLAGS_$(1)) -lm -o $$@
endef
$(foreach c,$(TEST_CONFIGS),$(eval $(call phong_cfg,$(c))))
TEST_TARGETS += test-phong
test-phong: $(BUILD)/o2/test_phong $(BUILD)/san/test_phong
	@$(SUITE) test-phong.o2 -- $(BUILD)/o2/test_phong
	@$(SUITE) test-phong.san -- $(BUILD)/san/test_phong

# Reflection, rays, skinning and keyframes (math core), picking and sphere maps (renderer).
PIPE_CORE := $(CORE_SRCS)
$(eval $(call fxl_prog,test_reflect,tests/unit/test_reflect.c $(PIPE_CORE)))
$(eval $(call fxl_prog,test_ray,tests/unit/test_ray.c $(PIPE_CORE)))
$(BUILD)/o2/obj/tests/unit/test_%.o $(BUILD)/san/obj/tests/unit/test_%.o: EXTRA_CFLAGS += -Itests/harness -Itests/unit

TEST_TARGETS += test-reflect test-ray
test-reflect: $(BUILD)/o2/test_reflect $(BUILD)/san/test_reflect
	@$(SUITE) test-reflect.o2 -- $(BUILD)/o2/test_reflect
	@$(SUITE) test-reflect.san -- $(BUILD)/san/test_reflect
test-ray: $(BUILD)/o2/test_ray $(BUILD)/san/test_ray
	@$(SUITE) test-ray.o2 -- $(BUILD)/o2/test_ray
	@$(SUITE) test-ray.san -- $(BUILD)/san/test_ray
$(eval $(call fxl_prog,test_skin,tests/unit/test_skin.c $(PIPE_CORE)))
TEST_TARGETS += test-skin
test-skin: $(BUILD)/o2/test_skin $(BUILD)/san/test_skin
	@$(SUITE) test-skin.o2 -- $(BUILD)/o2/test_skin
	@$(SUITE) test-skin.san -- $(BUILD)/san/test_skin

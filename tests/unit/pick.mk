# Picking against the rasterizer and a double ray-cast reference (tests/unit/test_pick.c).
PIPE_RENDER := $(CORE_SRCS) $(RENDER_SRCS)
$(eval $(call fxl_prog,test_pick,tests/unit/test_pick.c tests/unit/pick_scenes.c $(PIPE_RENDER)))
$(BUILD)/o2/obj/tests/unit/pick_scenes.o $(BUILD)/san/obj/tests/unit/pick_scenes.o: EXTRA_CFLAGS += -Itests/harness -Itests/unit
TEST_TARGETS += test-pick
test-pick: $(BUILD)/o2/test_pick $(BUILD)/san/test_pick
	@$(SUITE) test-pick.o2 -- $(BUILD)/o2/test_pick
	@$(SUITE) test-pick.san -- $(BUILD)/san/test_pick

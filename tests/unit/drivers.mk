# Panel drivers against controller models (tests/models/): panel image == framebuffer,
# dirty-rectangle flushes send exactly their windows.
PANEL_MODEL_SRCS := $(wildcard tests/models/*.c)
DRIVER_TEST_SRCS := tests/unit/test_drivers.c $(PANEL_MODEL_SRCS) $(wildcard firmware/drivers/*.c)
$(eval $(call fxl_prog,test_drivers,$(DRIVER_TEST_SRCS)))
$(BUILD)/o2/obj/tests/unit/test_drivers.o $(BUILD)/san/obj/tests/unit/test_drivers.o: EXTRA_CFLAGS += -Itests/harness -Itests/models
$(BUILD)/o2/obj/tests/models/%.o $(BUILD)/san/obj/tests/models/%.o: EXTRA_CFLAGS += -Itests/models

TEST_TARGETS += test-drivers
test-drivers: $(BUILD)/o2/test_drivers $(BUILD)/san/test_drivers
	@$(SUITE) test-drivers.o2 -- $(BUILD)/o2/test_drivers
	@$(SUITE) test-drivers.san -- $(BUILD)/san/test_drivers

# The renderer's bands and dirty rectangles through each driver into its model.
$(eval $(call fxl_prog,test_drivers_render,tests/unit/test_drivers_render.c $(PANEL_MODEL_SRCS) $(DRIVER_SRCS) $(RENDER_SRCS) $(CORE_SRCS)))
$(BUILD)/o2/obj/tests/unit/test_drivers_render.o $(BUILD)/san/obj/tests/unit/test_drivers_render.o: EXTRA_CFLAGS += -Itests/harness -Itests/models
TEST_TARGETS += test-drivers-render
test-drivers-render: $(BUILD)/o2/test_drivers_render $(BUILD)/san/test_drivers_render
	@$(SUITE) test-drivers-render.o2 -- $(BUILD)/o2/test_drivers_render
	@$(SUITE) test-drivers-render.san -- $(BUILD)/san/test_drivers_render

# The simulator binary: every sim/*.c file plus the libraries; the render command also uses
# the scene set of tests/scenes (the demo scene and the benchmark scenes live there).
SIM_SRCS := $(sort $(wildcard sim/*.c)) tests/scenes/scenes.c \
            $(CORE_SRCS) $(RENDER_SRCS) $(PROTO_SRCS) $(APP_SRCS) $(DRIVER_SRCS)
$(eval $(call fxl_prog,fixel-sim,$(SIM_SRCS)))
$(foreach c,$(TEST_CONFIGS),$(BUILD)/$(c)/obj/sim/%.o): EXTRA_CFLAGS += -Itests/scenes
HOST_TEST_DEPS += $(BUILD)/o2/fixel-sim

# make demo: the demo scene as PPM and PNG (through the venv's Pillow).
DEMO_TARGETS += demo-render
.PHONY: demo-render test-sim-render
demo-render: $(BUILD)/o2/fixel-sim $(VENV_STAMP)
	@mkdir -p $(BUILD)/demo
	$(BUILD)/o2/fixel-sim render --demo -o $(BUILD)/demo/demo.ppm --stats
	$(VPY) -c "from PIL import Image; Image.open('$(BUILD)/demo/demo.ppm').save('$(BUILD)/demo/demo.png')"
	@echo "wrote $(BUILD)/demo/demo.ppm and $(BUILD)/demo/demo.png"

# The render command draws what the golden test holds (bit for bit), and rejects bad input.
TEST_TARGETS += test-sim-render
test-sim-render: $(BUILD)/o2/fixel-sim $(BUILD)/san/fixel-sim
	@mkdir -p $(BUILD)/sim
	@$(SUITE) test-sim-render.o2 -- tests/golden/sim_render_check.sh $(BUILD)/o2/fixel-sim $(BUILD)/sim
	@$(SUITE) test-sim-render.san -- tests/golden/sim_render_check.sh $(BUILD)/san/fixel-sim $(BUILD)/sim

# sim/outfile.c's symlink following, readlink replaced for one link (targets Linux cannot keep)
$(eval $(call fxl_prog,test_sim_outfile,tests/unit/test_sim_outfile.c))
TEST_TARGETS += test-sim-outfile
.PHONY: test-sim-outfile
test-sim-outfile: $(BUILD)/o2/test_sim_outfile $(BUILD)/san/test_sim_outfile
	@$(SUITE) test-sim-outfile.o2 -- $(BUILD)/o2/test_sim_outfile
	@$(SUITE) test-sim-outfile.san -- $(BUILD)/san/test_sim_outfile

# sim/link_tcp.c's error paths close the socket they opened
$(eval $(call fxl_prog,test_sim_link,tests/unit/test_sim_link.c))
TEST_TARGETS += test-sim-link
.PHONY: test-sim-link
test-sim-link: $(BUILD)/o2/test_sim_link $(BUILD)/san/test_sim_link
	@$(SUITE) test-sim-link.o2 -- $(BUILD)/o2/test_sim_link
	@$(SUITE) test-sim-link.san -- $(BUILD)/san/test_sim_link

# Nearly parallel rays and planes: error of t down to 1e-5 rad (prints a table).
$(eval $(call fxl_prog,stress_ray_sweep,tests/stress/ray_sweep.c $(CORE_SRCS)))
$(BUILD)/o2/obj/tests/stress/ray_sweep.o $(BUILD)/san/obj/tests/stress/ray_sweep.o: EXTRA_CFLAGS += -Itests/harness

TEST_TARGETS += test-stress-ray
test-stress-ray: $(BUILD)/o2/stress_ray_sweep $(BUILD)/san/stress_ray_sweep
	@$(SUITE) test-stress-ray.o2 -- $(BUILD)/o2/stress_ray_sweep
	@$(SUITE) test-stress-ray.san -- $(BUILD)/san/stress_ray_sweep

# Project-wide checks: the layer table of ARCHITECTURE.md and the firmware source rules.
TEST_TARGETS += test-layers
test-layers:
	@$(SUITE) test-layers -- $(PYTHON) tests/harness/layers.py

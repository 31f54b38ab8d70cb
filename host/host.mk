# Host tool: pytest over host/tests (the library, CLI and end-to-end tests).
TEST_TARGETS += test-host
test-host: $(VENV_STAMP) $(HOST_TEST_DEPS)
	@$(SUITE) test-host -- $(VPY) -m pytest -q host/tests

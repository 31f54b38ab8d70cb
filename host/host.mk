# Host tool: pytest over host/tests (the library, CLI and end-to-end tests).
TEST_TARGETS += test-host
test-host: $(VENV_STAMP) $(HOST_TEST_DEPS)
	@$(SUITE) test-host -- $(VPY) -m pytest -q host/tests

# Type check of host/fixel, host/tests and the Python scripts of tests/: mypy as configured in
# host/pyproject.toml [tool.mypy].
TEST_TARGETS += test-types
test-types: $(VENV_STAMP)
	@$(SUITE) test-types -- tests/harness/mypy_check.sh $(VPY)

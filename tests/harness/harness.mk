# Project-wide checks: the layer table of ARCHITECTURE.md, the firmware source rules, and the
# firmware sources under clang's warnings.
TEST_TARGETS += test-layers
test-layers:
	@$(SUITE) test-layers -- $(PYTHON) tests/harness/layers.py

# clang -Wall -Wextra -Werror -pedantic over the firmware sources, host and Cortex-M0.
TEST_TARGETS += test-clang-warnings
test-clang-warnings:
	@$(SUITE) test-clang-warnings -- tests/harness/clang_warnings.sh

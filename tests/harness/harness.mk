# Project-wide checks: the layer table of ARCHITECTURE.md, the firmware source rules, the
# firmware sources under clang's warnings, and the C sources under clang's static analyzer.
TEST_TARGETS += test-layers
test-layers:
	@$(SUITE) test-layers -- $(PYTHON) tests/harness/layers.py

# clang -Wall -Wextra -Werror -pedantic over the firmware sources, host and Cortex-M0.
TEST_TARGETS += test-clang-warnings
test-clang-warnings:
	@$(SUITE) test-clang-warnings -- tests/harness/clang_warnings.sh

# clang --analyze over the C sources of the host builds and firmware/boards/common; fails on a
# finding that tests/harness/analyze_known.txt does not list (about 2 CPU minutes: 1 minute
# on two idle cores).
TEST_TARGETS += test-analyze
test-analyze:
	@$(SUITE) test-analyze -- tests/harness/analyze.sh

# libFuzzer on the device loop (frame decoder + every handler), under ASan and UBSan.
# Bounded: 60 s with CI=true or FIXEL_REQUIRE_ALL=1, 10 s otherwise (FUZZ_PROTO_SECONDS overrides).
FUZZ_CC ?= clang
# the project's warning flags, as for every other build
FUZZ_CFLAGS := -std=c99 -Wall -Wextra -Werror -pedantic -O1 -g -fsanitize=fuzzer,address,undefined \
               -fno-sanitize-recover=all
# $(call fuzz_link,FLAGS AND SOURCES): the libFuzzer program $@ (here, tests/boot, tests/golden);
# without $(FUZZ_CC) a note, and run_fuzz.sh skips the run (fails under FIXEL_REQUIRE_ALL=1).
fuzz_link = @mkdir -p $(@D); if command -v $(FUZZ_CC) >/dev/null; then \
  $(FUZZ_CC) $(FUZZ_CFLAGS) $(1) -o $@; else echo "fuzz: $(FUZZ_CC) not found" >&2; fi
FUZZ_PROTO_SRCS := tests/fuzz/fuzz_proto.c $(APP_SRCS) $(PROTO_SRCS) $(RENDER_SRCS) $(CORE_SRCS)
ifeq ($(filter true,$(CI))$(filter 1,$(FIXEL_REQUIRE_ALL)),)
FUZZ_PROTO_SECONDS ?= 10
else
FUZZ_PROTO_SECONDS ?= 60
endif

$(BUILD)/fuzz/fuzz_proto: $(FUZZ_PROTO_SRCS) $(wildcard firmware/include/fixel/*.h firmware/app/*.h)
	$(call fuzz_link,$(INCLUDES) $(FUZZ_PROTO_SRCS) -lm)

TEST_TARGETS += test-fuzz-proto
test-fuzz-proto: $(BUILD)/fuzz/fuzz_proto
	@$(SUITE) test-fuzz-proto -- tests/fuzz/run_fuzz.sh $(BUILD)/fuzz/fuzz_proto tests/fuzz/corpus_proto $(BUILD)/fuzz/corpus_proto $(FUZZ_PROTO_SECONDS)

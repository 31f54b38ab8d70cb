# The device loop (firmware/app) against a fake link.
FXL_APP_TEST_SRCS := $(APP_SRCS) $(PROTO_SRCS) $(RENDER_SRCS) $(CORE_SRCS)
$(eval $(call fxl_prog,test_app,tests/unit/test_app.c $(FXL_APP_TEST_SRCS)))
$(BUILD)/o2/obj/tests/unit/test_app%.o $(BUILD)/san/obj/tests/unit/test_app%.o: EXTRA_CFLAGS += -Itests/harness

# The boards' FAULT_RECORD handler (firmware/boards/common/board_app.c) against fake records.
$(eval $(call fxl_prog,test_app_board,tests/unit/test_app_board.c $(FXL_APP_TEST_SRCS)))
$(BUILD)/o2/obj/tests/unit/test_app_board.o $(BUILD)/san/obj/tests/unit/test_app_board.o: EXTRA_CFLAGS += -Ifirmware/boards/common

TEST_TARGETS += test-app
test-app: $(BUILD)/o2/test_app $(BUILD)/san/test_app $(BUILD)/o2/test_app_board $(BUILD)/san/test_app_board
	@$(SUITE) test-app.o2 -- $(BUILD)/o2/test_app
	@$(SUITE) test-app.san -- $(BUILD)/san/test_app
	@$(SUITE) test-app-board.o2 -- $(BUILD)/o2/test_app_board
	@$(SUITE) test-app-board.san -- $(BUILD)/san/test_app_board

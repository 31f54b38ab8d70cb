# Protocol codec: unit tests and the shared vectors in tests/vectors/.
$(eval $(call fxl_prog,test_proto,tests/unit/test_proto.c $(PROTO_SRCS)))
$(eval $(call fxl_prog,test_proto_vectors,tests/unit/test_proto_vectors.c $(PROTO_SRCS)))
$(BUILD)/o2/obj/tests/unit/test_proto%.o $(BUILD)/san/obj/tests/unit/test_proto%.o: EXTRA_CFLAGS += -Itests/harness

TEST_TARGETS += test-proto
test-proto: $(BUILD)/o2/test_proto $(BUILD)/san/test_proto $(BUILD)/o2/test_proto_vectors $(BUILD)/san/test_proto_vectors
	@$(SUITE) test-proto.o2 -- $(BUILD)/o2/test_proto
	@$(SUITE) test-proto.san -- $(BUILD)/san/test_proto
	@$(SUITE) test-proto.vectors.o2 -- $(BUILD)/o2/test_proto_vectors tests/vectors
	@$(SUITE) test-proto.vectors.san -- $(BUILD)/san/test_proto_vectors tests/vectors

# Renderer tests: reference comparisons and coverage (tests/unit/test_render.c), golden
# images (tests/golden), the raster fuzz (tests/fuzz/fuzz_raster.c).
#
# These programs compile the renderer from source with test-only options (the overdraw
# counter hook, FXL_OVERDRAW_COUNT=1), so they do not share objects with the library build.

RT_INC   := $(INCLUDES) -Itests/harness -Itests/ref -Itests/scenes -Itests/golden
RT_LIB   := tests/golden/gutil.c tests/ref/ref.c tests/ref/ref_fxl.c tests/scenes/scenes.c \
            $(RENDER_SRCS) $(CORE_SRCS)
RT_HDRS  := $(wildcard firmware/include/fixel/*.h firmware/render/*.h tests/ref/*.h \
            tests/scenes/*.h tests/golden/*.h tests/harness/fxt.h)

# The sanitizer build also traps a double converted to an int out of its range (the
# reference rasterizer's and the tests' casts; -fsanitize=undefined leaves that check out).
RT_SAN_EXTRA := -fsanitize=float-cast-overflow

# $(call rt_prog,NAME,MAIN_SOURCES,EXTRA_FLAGS)
define rt_prog_cfg
$(BUILD)/$(3)/$(1): $(2) $(RT_LIB) $(RT_HDRS)
	@mkdir -p $$(@D)
	$$(CC) $$(CFLAGS_$(3)) $(if $(filter san,$(3)),$(RT_SAN_EXTRA)) $(RT_INC) $(4) $(2) $(RT_LIB) $$(LDFLAGS_$(3)) -lm -o $$@
endef
rt_prog = $(foreach c,$(TEST_CONFIGS),$(eval $(call rt_prog_cfg,$(1),$(2),$(c),$(3))))

$(call rt_prog,test_render,tests/unit/test_render.c,-DFXL_OVERDRAW_COUNT=1)
$(call rt_prog,test_golden,tests/golden/test_golden.c,)
$(call rt_prog,test_render_d32,tests/unit/test_render.c,-DFXL_OVERDRAW_COUNT=1 -DFXL_DEPTH_BITS=32 -DFXL_SUBPIXEL_BITS=8)
$(call rt_prog,fuzz_raster,tests/fuzz/fuzz_raster.c,)
$(call rt_prog,fuzz_raster_sub0,tests/fuzz/fuzz_raster.c,-DFXL_SUBPIXEL_BITS=0 -DFXL_DEPTH_BITS=32)
RT_MIN_FLAGS := -DFXL_DEPTH_BITS=0 -DFXL_TEXTURE=0 -DFXL_LIGHTING=0 -DFXL_BANDS=0 \
                -DFXL_ENABLE_RGB888=0 -DFXL_ENABLE_GRAY8=0 -DFXL_ENABLE_GRAY4=0 -DFXL_ENABLE_MONO1=0
$(call rt_prog,test_render_min,tests/unit/test_render_min.c,$(RT_MIN_FLAGS))
# Flat-only (FXL_GOURAUD=0), and that with the rest of `make size`'s minimal switches (no
# depth, one band, one dirty rectangle, no change tracking, no object culling; MONO1 plus
# RGB888 to compare).
RT_FLAT_FLAGS := -DFXL_GOURAUD=0 -DFXL_LIGHTING=0
RT_MINFLAT_FLAGS := $(RT_FLAT_FLAGS) -DFXL_DEPTH_BITS=0 -DFXL_TEXTURE=0 -DFXL_BANDS=0 \
                    -DFXL_DIRTY_MAX=1 -DFXL_TRACK_OBJECTS=0 -DFXL_CULL_OBJECTS=0 \
                    -DFXL_ENABLE_RGB565=0 -DFXL_ENABLE_GRAY8=0 -DFXL_ENABLE_GRAY4=0
# The -Os code paths of 32-bit cores built on the host: the short divisions (divide.c) must
# give C's quotients, and with the compact span kernel (FXL__COMPACT_KERNELS) the goldens bit
# for bit and the reference comparisons.
$(call rt_prog,test_golden_smalldiv,tests/golden/test_golden.c,-DFXL__SMALL_DIV=1 -DFXL__COMPACT_KERNELS=1)
$(call rt_prog,test_render_smalldiv,tests/unit/test_render.c,-DFXL_OVERDRAW_COUNT=1 -DFXL__SMALL_DIV=1 -DFXL__COMPACT_KERNELS=1)
$(call rt_prog,test_divide,tests/unit/test_divide.c,-DFXL__SMALL_DIV=1 -DFXL__PDIV=1)
$(call rt_prog,test_render_flat,tests/unit/test_render_flat.c,$(RT_FLAT_FLAGS))
$(call rt_prog,test_render_min_flat,tests/unit/test_render_flat.c,$(RT_MINFLAT_FLAGS))
$(call rt_prog,test_render_noclip,tests/unit/test_render_flat.c,$(RT_MINFLAT_FLAGS) -DFXL_CLIP=0)
# The code built for size (`__OPTIMIZE_SIZE__`: the compact kernel and clipper paths, the
# transform loop, the outcode from the plane distances) with the short divisions, as the
# Cortex-M0 -Os build has them: the minimal switches against the reference, the goldens
# bit for bit.
$(call rt_prog,test_render_min_flat_os,tests/unit/test_render_flat.c,$(RT_MINFLAT_FLAGS) -Os -DFXL__SMALL_DIV=1)
$(call rt_prog,test_golden_os,tests/golden/test_golden.c,-Os -DFXL__SMALL_DIV=1)
# The fuzz test on the code built for size too: the default switches, and the minimal ones
# (flat MONO1 triangles drawn by the edges alone) with the formats and bands they leave out
# skipped by the generator.
$(call rt_prog,fuzz_raster_os,tests/fuzz/fuzz_raster.c,-Os -DFXL__SMALL_DIV=1)
$(call rt_prog,fuzz_raster_min_os,tests/fuzz/fuzz_raster.c,$(RT_MINFLAT_FLAGS) -Os -DFXL__SMALL_DIV=1)
# make size's minimal build exactly: MONO1 the only format (the strides are constants then)
$(call rt_prog,fuzz_raster_mono_os,tests/fuzz/fuzz_raster.c,$(RT_MINFLAT_FLAGS) -DFXL_ENABLE_RGB888=0 -Os -DFXL__SMALL_DIV=1)
$(call rt_prog,test_render_mono_os,tests/unit/test_render_flat.c,$(RT_MINFLAT_FLAGS) -DFXL_ENABLE_RGB888=0 -Os -DFXL__SMALL_DIV=1)

TEST_TARGETS += test-render test-golden test-fuzz-raster
test-render: $(BUILD)/o2/test_render $(BUILD)/san/test_render $(BUILD)/o2/test_render_d32 \
             $(BUILD)/san/test_render_min $(BUILD)/san/test_render_flat $(BUILD)/san/test_render_min_flat $(BUILD)/san/test_render_noclip \
             $(BUILD)/o2/test_render_smalldiv $(BUILD)/san/test_divide $(BUILD)/san/test_render_min_flat_os \
             $(BUILD)/san/test_render_mono_os
	@$(SUITE) test-render.o2 -- $(BUILD)/o2/test_render
	@$(SUITE) test-render.san -- $(BUILD)/san/test_render
	@$(SUITE) test-render.d32-sub8 -- $(BUILD)/o2/test_render_d32
	@$(SUITE) test-render.min -- $(BUILD)/san/test_render_min
	@$(SUITE) test-render.flat -- $(BUILD)/san/test_render_flat
	@$(SUITE) test-render.min-flat -- $(BUILD)/san/test_render_min_flat
	@$(SUITE) test-render.noclip -- $(BUILD)/san/test_render_noclip
	@$(SUITE) test-render.min-flat-os -- $(BUILD)/san/test_render_min_flat_os
	@$(SUITE) test-render.mono-os -- $(BUILD)/san/test_render_mono_os
	@$(SUITE) test-render.smalldiv -- $(BUILD)/o2/test_render_smalldiv
	@$(SUITE) test-render.divide -- $(BUILD)/san/test_divide

test-golden: $(BUILD)/o2/test_golden $(BUILD)/san/test_golden $(BUILD)/san/test_golden_smalldiv \
             $(BUILD)/san/test_golden_os
	@$(SUITE) test-golden.o2 -- $(BUILD)/o2/test_golden tests/golden $(BUILD)/golden
	@$(SUITE) test-golden.san -- $(BUILD)/san/test_golden tests/golden $(BUILD)/golden
	@$(SUITE) test-golden.smalldiv -- $(BUILD)/san/test_golden_smalldiv tests/golden $(BUILD)/golden
	@$(SUITE) test-golden.os -- $(BUILD)/san/test_golden_os tests/golden $(BUILD)/golden

test-fuzz-raster: $(BUILD)/san/fuzz_raster $(BUILD)/san/fuzz_raster_sub0 $(BUILD)/san/fuzz_raster_os \
                  $(BUILD)/san/fuzz_raster_min_os $(BUILD)/san/fuzz_raster_mono_os
	@$(SUITE) test-fuzz-raster.san -- $(BUILD)/san/fuzz_raster 400
	@$(SUITE) test-fuzz-raster.sub0-d32 -- $(BUILD)/san/fuzz_raster_sub0 300 7
	@$(SUITE) test-fuzz-raster.os -- $(BUILD)/san/fuzz_raster_os 300 11
	@$(SUITE) test-fuzz-raster.min-os -- $(BUILD)/san/fuzz_raster_min_os 400 13
	@$(SUITE) test-fuzz-raster.mono-os -- $(BUILD)/san/fuzz_raster_mono_os 300 17

# The same generator driven by libFuzzer's bytes (-DFXL_LIBFUZZER), bounded like test-fuzz-proto.
$(BUILD)/fuzz/fuzz_raster: tests/fuzz/fuzz_raster.c $(RT_LIB) $(RT_HDRS)
	$(call fuzz_link,-DFXL_LIBFUZZER $(RT_INC) tests/fuzz/fuzz_raster.c $(RT_LIB) -lm)
TEST_TARGETS += test-fuzz-raster-lf
test-fuzz-raster-lf: $(BUILD)/fuzz/fuzz_raster
	@mkdir -p $(BUILD)/fuzz/corpus_raster_seed
	@$(SUITE) test-fuzz-raster-lf -- tests/fuzz/run_fuzz.sh $(BUILD)/fuzz/fuzz_raster \
	  $(BUILD)/fuzz/corpus_raster_seed $(BUILD)/fuzz/corpus_raster $(FUZZ_PROTO_SECONDS) fuzz-raster-lf

.PHONY: golden-record test-render test-golden test-fuzz-raster test-fuzz-raster-lf
golden-record: $(BUILD)/o2/test_golden
	$(BUILD)/o2/test_golden tests/golden $(BUILD)/golden --record

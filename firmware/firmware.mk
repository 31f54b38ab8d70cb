# Cortex-M cross builds with arm-none-eabi-gcc.
#
# A variant is a CPU and an optimisation level: build/arm/<cpu>-<opt>/ holds its objects
# (obj/<path>.o) and one static library per firmware part (libfxl_core.a, libfxl_render.a ...).
#   cpu: m0 (ARMv6-M, no 64-bit multiply: FXL_MUL64=0), m3, m4 (soft float: the FPU is never used)
#   opt: os (-Os), o2 (-O2)
# Every variant uses -ffunction-sections -fdata-sections so that --gc-sections drops what a
# program does not call; board ELFs link with ARM_LDFLAGS.
#
# Other fragments (boards, size, bench) define more variants with $(call fxl_arm_variant,...)
# and link programs with $(call fxl_arm_libs,VARIANT,PARTS).

ARM_PREFIX  ?= arm-none-eabi-
ARM_CC      := $(ARM_PREFIX)gcc
ARM_AR      := $(ARM_PREFIX)ar
ARM_NM      := $(ARM_PREFIX)nm
ARM_SIZE    := $(ARM_PREFIX)size
ARM_OBJCOPY := $(ARM_PREFIX)objcopy
QEMU_ARM    ?= qemu-system-arm

ARM_CPUS := m0 m3 m4
ARM_OPTS := os o2
ARM_CPUFLAGS_m0 := -mcpu=cortex-m0 -mthumb -mfloat-abi=soft -DFXL_MUL64=0
ARM_CPUFLAGS_m3 := -mcpu=cortex-m3 -mthumb -mfloat-abi=soft
ARM_CPUFLAGS_m4 := -mcpu=cortex-m4 -mthumb -mfloat-abi=soft
ARM_OPTFLAGS_os := -Os
ARM_OPTFLAGS_o2 := -O2

ARM_CFLAGS  := $(CSTD) -g -ffunction-sections -fdata-sections -fno-common
ARM_LDFLAGS := -Wl,--gc-sections -Wl,--no-warn-rwx-segments

# Firmware parts: name -> sources (the Makefile's wildcards).
ARM_PARTS := core render proto drivers app
ARM_SRCS_core    := $(CORE_SRCS)
ARM_SRCS_render  := $(RENDER_SRCS)
ARM_SRCS_proto   := $(PROTO_SRCS)
ARM_SRCS_drivers := $(DRIVER_SRCS)
ARM_SRCS_app     := $(APP_SRCS)
# Parts that have sources yet.
ARM_PARTS_PRESENT := $(foreach p,$(ARM_PARTS),$(if $(ARM_SRCS_$(p)),$(p)))

# $(call fxl_arm_objs,VARIANT,SOURCES)
fxl_arm_objs = $(patsubst %.c,$(BUILD)/arm/$(1)/obj/%.o,$(2))
# $(call fxl_arm_lib,VARIANT,PART): path of one part's library
fxl_arm_lib = $(BUILD)/arm/$(1)/libfxl_$(2).a
# $(call fxl_arm_libs,VARIANT,PARTS): the libraries of those parts that have sources
fxl_arm_libs = $(foreach p,$(filter $(ARM_PARTS_PRESENT),$(2)),$(call fxl_arm_lib,$(1),$(p)))

# $(call fxl_arm_variant,VARIANT,FLAGS): object rule and part libraries for one variant.
# ARM_EXTRA_CFLAGS may be set per target (target-specific variable).
define fxl_arm_variant
ARM_VFLAGS_$(1) := $(2)
$(BUILD)/arm/$(1)/obj/%.o: %.c
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(ARM_CFLAGS) $$(ARM_VFLAGS_$(1)) $$(INCLUDES) $$(ARM_EXTRA_CFLAGS) -MMD -MP -c $$< -o $$@
$(BUILD)/arm/$(1)/obj/%.o: %.S
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(ARM_VFLAGS_$(1)) $$(INCLUDES) -c $$< -o $$@
$(foreach p,$(ARM_PARTS_PRESENT),$$(eval $$(call fxl_arm_part_lib,$(1),$(p))))
endef
define fxl_arm_part_lib
$(call fxl_arm_lib,$(1),$(2)): $(call fxl_arm_objs,$(1),$(ARM_SRCS_$(2)))
	@mkdir -p $$(@D)
	@rm -f $$@
	$$(ARM_AR) rcs $$@ $$^
endef

ARM_VARIANTS := $(foreach c,$(ARM_CPUS),$(foreach o,$(ARM_OPTS),$(c)-$(o)))
$(foreach c,$(ARM_CPUS),$(foreach o,$(ARM_OPTS),\
  $(eval $(call fxl_arm_variant,$(c)-$(o),$(ARM_CPUFLAGS_$(c)) $(ARM_OPTFLAGS_$(o))))))

# Every part library in every variant.
ARM_ALL_LIBS := $(foreach v,$(ARM_VARIANTS),$(call fxl_arm_libs,$(v),$(ARM_PARTS)))

# All parts linked whole into one image (no --gc-sections), so that every helper any of
# them calls is pulled out of libgcc and libc and shows in the image's symbol table.
# Undefined hal functions are left unresolved: they belong to a board.
define fxl_arm_whole
$(BUILD)/arm/$(1)/fixel-whole.elf: $(call fxl_arm_libs,$(1),$(ARM_PARTS))
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(ARM_VFLAGS_$(1)) -nostartfiles -Wl,-e,0 -Wl,--no-warn-rwx-segments \
	  -Wl,--unresolved-symbols=ignore-all -Wl,--whole-archive $$^ -Wl,--no-whole-archive \
	  -lm -lc -lgcc -o $$@
endef
$(foreach v,$(ARM_VARIANTS),$(eval $(call fxl_arm_whole,$(v))))
ARM_WHOLE_ELFS := $(if $(ARM_PARTS_PRESENT),$(foreach v,$(ARM_VARIANTS),$(BUILD)/arm/$(v)/fixel-whole.elf))

.PHONY: fw-libs
FW_TARGETS += fw-libs
fw-libs: $(ARM_ALL_LIBS)
	@echo "fw-libs: built $(words $(ARM_ALL_LIBS)) libraries for $(ARM_VARIANTS) (parts: $(ARM_PARTS_PRESENT))"

# No float or double helper in firmware code. The checker reads the symbol tables of every
# part library, the whole-archive images and the board ELFs (BOARD_ELFS, from the board
# fragments); it first proves that it does flag a file that uses float (tests/emu/float_canary.c).
BOARD_ELFS ?=
TEST_TARGETS += test-fw-nofloat
NOFLOAT_CANARY := $(BUILD)/arm/m0-os/canary/float_canary.o
$(NOFLOAT_CANARY): tests/emu/float_canary.c
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_CFLAGS) $(ARM_VFLAGS_m0-os) -c $< -o $@
test-fw-nofloat: $(ARM_ALL_LIBS) $(ARM_WHOLE_ELFS) $(NOFLOAT_CANARY) fw-boards
	@$(SUITE) test-fw-nofloat -- $(PYTHON) tests/emu/nofloat.py --nm $(ARM_NM) \
	  --canary $(NOFLOAT_CANARY) $(ARM_ALL_LIBS) $(ARM_WHOLE_ELFS) $(BOARD_ELFS)

# Board fragments add their ELFs to fw-boards (their rules come later in the include order).
.PHONY: fw-boards
FW_TARGETS += fw-boards

# Boards. Board fragments (firmware/boards/*/board.mk, included before this file) register
# themselves; this file links them:
#   FXL_BOARDS += NAME@VARIANT ...         e.g. lm3s6965evb@m3-os
#   FXL_BOARD_SRCS_NAME, FXL_BOARD_LD_NAME, FXL_BOARD_INC_NAME (include directories)
# Each becomes $(BUILD)/arm/VARIANT/boards/NAME.elf (and .bin, .map) from the board's own
# sources, the shared Cortex-M startup and every firmware part library; BOARD_ELFS lists
# them and `make fw` builds them.
BOARD_COMMON_SRCS := firmware/boards/common/startup.c firmware/boards/common/systick.c \
                     firmware/boards/common/semihost.c
# $(call fxl_arm_board,NAME,VARIANT,SOURCES,LDSCRIPT,INCLUDE_DIRS)
define fxl_arm_board
$(BUILD)/arm/$(2)/boards/$(1).elf: $(call fxl_arm_objs,$(2),$(3) $(BOARD_COMMON_SRCS)) \
    $(call fxl_arm_libs,$(2),app proto render drivers core) $(4)
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(ARM_VFLAGS_$(2)) -nostartfiles -Lfirmware/boards/common -T$(4) $(ARM_LDFLAGS) \
	  -Wl,-Map=$$(@:.elf=.map) $$(filter %.o,$$^) -Wl,--start-group \
	  $$(filter %.a,$$^) -lc -lgcc -Wl,--end-group -o $$@
$(BUILD)/arm/$(2)/boards/$(1).bin: $(BUILD)/arm/$(2)/boards/$(1).elf
	$$(ARM_OBJCOPY) -O binary $$< $$@
$(call fxl_arm_objs,$(2),$(3) $(BOARD_COMMON_SRCS)): \
    ARM_EXTRA_CFLAGS += -Ifirmware/boards/common $(addprefix -I,$(5))
BOARD_ELFS += $(BUILD)/arm/$(2)/boards/$(1).elf
fw-boards: $(BUILD)/arm/$(2)/boards/$(1).elf $(BUILD)/arm/$(2)/boards/$(1).bin
endef

# ------------------------------------------------------------------ make size
# Renderer configurations for Cortex-M0 at -Os (the compile-time switches of fixel_config.h),
# each linked twice with --gc-sections: size_entry.elf, the renderer code that the goals count
# (what fxl_renderer_init and fxl_render_frame reach), and size_probe.elf, a whole program
# (tests/emu/size_probe.c) for flash and RAM:
#   minimal  flat-shaded MONO1, no depth
#   typical  Gouraud, 16-bit depth, RGB565
#   full     typical + textures and lighting
#   gray4    typical's switches with GRAY4 instead of RGB565: the RAM goal's 128x64 GRAY4
#            target in 8-row bands with 16-bit depth and 256 post-transform vertices
# and, to show that a disabled feature costs no code, the render library with one feature
# switched on over typical / minimal (tex, lit, depth, gouraud, track, cull; clip over minimal-noclip).
# Skinning (issue 7's skeletal animation) is in none of the three: FXL_SKINNING=0.
SIZE_FMT_OFF := -DFXL_ENABLE_RGB565=0 -DFXL_ENABLE_RGB888=0 -DFXL_ENABLE_GRAY8=0 \
                -DFXL_ENABLE_GRAY4=0 -DFXL_ENABLE_MONO1=0 -DFXL_SKINNING=0
# minimal is flat-shaded (FXL_GOURAUD=0: no vertex colours, so without depth and textures no
# attribute is interpolated at all) and, as a 128x64 MONO1 frame is 1 KB, drawn in one band
# (FXL_BANDS=0: no binning of triangles by band) into one dirty rectangle (FXL_DIRTY_MAX=1:
# the bounding box of what changed; a panel this small gains little from flushing several)
# without change tracking (FXL_TRACK_OBJECTS=0: the object signatures cost more code than
# flushing a whole 1 KB frame costs time) and without the objects' bounding-sphere test
# (FXL_CULL_OBJECTS=0: the same pixels; a scene for a panel this small has few objects, whose
# triangles are still culled one by one).
SIZE_CFG_minimal := -DFXL_DEPTH_BITS=0 -DFXL_TEXTURE=0 -DFXL_LIGHTING=0 -DFXL_GOURAUD=0 \
                    -DFXL_BANDS=0 -DFXL_DIRTY_MAX=1 -DFXL_TRACK_OBJECTS=0 -DFXL_CULL_OBJECTS=0 \
                    $(SIZE_FMT_OFF) \
                    -UFXL_ENABLE_MONO1 -DFXL_ENABLE_MONO1=1
# minimal-noclip: minimal without the clipper (FXL_CLIP=0: a triangle that crosses the near or
# far plane or the guard band is not drawn), for scenes kept in front of the camera. It draws
# less than minimal, so the minimal goal is not counted on it; shown for comparison.
SIZE_CFG_minimal-noclip := $(SIZE_CFG_minimal) -DFXL_CLIP=0
SIZE_CFG_typical := -DFXL_DEPTH_BITS=16 -DFXL_TEXTURE=0 -DFXL_LIGHTING=0 $(SIZE_FMT_OFF) \
                    -UFXL_ENABLE_RGB565 -DFXL_ENABLE_RGB565=1
SIZE_CFG_full    := -DFXL_DEPTH_BITS=16 -DFXL_TEXTURE=1 -DFXL_LIGHTING=1 $(SIZE_FMT_OFF) \
                    -UFXL_ENABLE_RGB565 -DFXL_ENABLE_RGB565=1
SIZE_CFG_gray4   := -DFXL_DEPTH_BITS=16 -DFXL_TEXTURE=0 -DFXL_LIGHTING=0 $(SIZE_FMT_OFF) \
                    -UFXL_ENABLE_GRAY4 -DFXL_ENABLE_GRAY4=1
SIZE_CFG_typical+tex   := $(SIZE_CFG_typical) -UFXL_TEXTURE -DFXL_TEXTURE=1
SIZE_CFG_typical+lit   := $(SIZE_CFG_typical) -UFXL_LIGHTING -DFXL_LIGHTING=1
SIZE_CFG_minimal+depth := $(SIZE_CFG_minimal) -UFXL_DEPTH_BITS -DFXL_DEPTH_BITS=16
SIZE_CFG_minimal+gouraud := $(SIZE_CFG_minimal) -UFXL_GOURAUD -DFXL_GOURAUD=1
SIZE_CFG_minimal+track := $(SIZE_CFG_minimal) -UFXL_TRACK_OBJECTS -DFXL_TRACK_OBJECTS=8
SIZE_CFG_minimal+cull := $(SIZE_CFG_minimal) -UFXL_CULL_OBJECTS -DFXL_CULL_OBJECTS=1
SIZE_CFG_minimal-noclip+clip := $(SIZE_CFG_minimal-noclip) -UFXL_CLIP -DFXL_CLIP=1
SIZE_PROBE_minimal := -DSIZE_FMT=5 -DSIZE_DEPTH=0 -DSIZE_SHADE=0 -DSIZE_TEXTURE=0
SIZE_PROBE_minimal-noclip := $(SIZE_PROBE_minimal)
SIZE_PROBE_typical := -DSIZE_FMT=1 -DSIZE_DEPTH=1 -DSIZE_SHADE=1 -DSIZE_TEXTURE=0
SIZE_PROBE_full    := -DSIZE_FMT=1 -DSIZE_DEPTH=1 -DSIZE_SHADE=2 -DSIZE_TEXTURE=1
SIZE_PROBE_gray4   := -DSIZE_FMT=4 -DSIZE_DEPTH=1 -DSIZE_SHADE=1 -DSIZE_TEXTURE=0
SIZE_CONFIGS  := minimal typical full gray4 minimal-noclip
SIZE_FEATURES := typical+tex typical+lit minimal+depth minimal+gouraud minimal+track minimal+cull \
                 minimal-noclip+clip

# Code that a switched-off feature leaves unused is reported as a warning here, not an error,
# so that the sizes can still be measured; the warnings are printed.
SIZE_WFLAGS := -Wno-error=unused-function -Wno-error=unused-variable -Wno-error=unused-parameter \
               -Wno-error=unused-but-set-variable
$(foreach c,$(SIZE_CONFIGS) $(SIZE_FEATURES),\
  $(eval $(call fxl_arm_variant,m0-os-$(c),$(ARM_CPUFLAGS_m0) -Os $(SIZE_WFLAGS) $(SIZE_CFG_$(c)))))

define fxl_size_probe
$(BUILD)/arm/m0-os-$(1)/size_probe.elf: $(BUILD)/arm/m0-os-$(1)/obj/tests/emu/size_probe.o \
    $(call fxl_arm_objs,m0-os-$(1),$(BOARD_COMMON_SRCS)) $(call fxl_arm_libs,m0-os-$(1),render core) \
    firmware/boards/lm3s6965evb/lm3s6965evb.ld
	$$(ARM_CC) $$(ARM_VFLAGS_m0-os-$(1)) -nostartfiles -Lfirmware/boards/common \
	  -Tfirmware/boards/lm3s6965evb/lm3s6965evb.ld $(ARM_LDFLAGS) -Wl,-Map=$$(@:.elf=.map) \
	  $$(filter %.o,$$^) -Wl,--start-group $$(filter %.a,$$^) -lc -lgcc -Wl,--end-group -o $$@
$(BUILD)/arm/m0-os-$(1)/obj/tests/emu/size_probe.o: ARM_EXTRA_CFLAGS += $(SIZE_PROBE_$(1))
# Renderer code, by definition: the renderer's entry points fxl_renderer_init and
# fxl_render_frame are the only roots of this link (no probe, no startup), so --gc-sections
# keeps exactly the render, core, libgcc and libc code they reach. The probe's own scene setup
# (camera, model matrix, mesh bounds) is in size_probe.elf only and is reported separately.
$(BUILD)/arm/m0-os-$(1)/size_entry.elf: $(call fxl_arm_libs,m0-os-$(1),render core) \
    firmware/boards/lm3s6965evb/lm3s6965evb.ld
	$$(ARM_CC) $$(ARM_VFLAGS_m0-os-$(1)) -nostartfiles -Lfirmware/boards/common \
	  -Tfirmware/boards/lm3s6965evb/lm3s6965evb.ld $(ARM_LDFLAGS) -Wl,-Map=$$(@:.elf=.map) \
	  -Wl,-e,fxl_render_frame -Wl,-u,fxl_renderer_init \
	  -Wl,--start-group $$(filter %.a,$$^) -lc -lgcc -Wl,--end-group -o $$@
endef
$(foreach c,$(SIZE_CONFIGS),$(eval $(call fxl_size_probe,$(c))))
SIZE_PROBES := $(foreach c,$(SIZE_CONFIGS),$(BUILD)/arm/m0-os-$(c)/size_probe.elf \
                 $(BUILD)/arm/m0-os-$(c)/size_entry.elf)
SIZE_LIBS := $(foreach c,$(SIZE_CONFIGS) $(SIZE_FEATURES),$(call fxl_arm_libs,m0-os-$(c),render))
SIZE_ARGS = --size $(ARM_SIZE) --nm $(ARM_NM) --build $(BUILD) \
  --configs $(SIZE_CONFIGS) --features $(SIZE_FEATURES)

.PHONY: size-report
SIZE_TARGETS += size-report
size-report: $(SIZE_PROBES) $(SIZE_LIBS) fw-boards
	@$(PYTHON) tests/emu/size_report.py $(SIZE_ARGS) --boards $(BOARD_ELFS) --json $(BUILD)/size/size.json

# The goals for Cortex-M0 at -Os, reported in `make test` and `make size`.
TEST_TARGETS += test-fw-size
# The GRAY4 RAM goal (<= 8 KB) and the minimal and typical code goals (<= 6 KB and <= 14 KB of
# renderer code) are met and checked strictly: the suite fails when a goal is missed or a
# feature switch stops removing its code. A goal not met yet would be named with
# --goals-advisory (printed as MISS, not counted).
test-fw-size: $(SIZE_PROBES) $(SIZE_LIBS)
	@$(SUITE) test-fw-size -- $(PYTHON) tests/emu/size_report.py $(SIZE_ARGS) --check

# Board variants with a renderer configuration: m3-os-typical is Cortex-M3 -Os with the
# typical switches (Gouraud, 16-bit depth, RGB565 only; no textures or lighting), for boards
# with 64 KB of flash.
$(eval $(call fxl_arm_variant,m3-os-typical,$(ARM_CPUFLAGS_m3) -Os $(SIZE_WFLAGS) $(SIZE_CFG_typical)))

# Boards run the device loop: they are linked once firmware/app has it.
FXL_APP_LOOP_READY := $(if $(shell grep -ls 'fxl_app_poll' $(APP_SRCS) /dev/null),1)
ifeq ($(FXL_APP_LOOP_READY),1)
$(foreach b,$(FXL_BOARDS),$(eval $(call fxl_arm_board,$(word 1,$(subst @, ,$(b))),$(word 2,$(subst @, ,$(b))),$(FXL_BOARD_SRCS_$(word 1,$(subst @, ,$(b)))),$(FXL_BOARD_LD_$(word 1,$(subst @, ,$(b)))),$(FXL_BOARD_INC_$(word 1,$(subst @, ,$(b)))))))
HOST_TEST_DEPS += $(BOARD_ELFS)
endif


# The math core's extra host configurations. o2 and san come from the Makefile; these build
# the same sources with one option changed, each in its own object tree build/<cfg>/obj, so
# that no object compiled with the defaults is ever linked into them.
#   nomul64  FXL_MUL64=0: the 16-bit-limb multiply of Cortex-M0, must match o2 bit for bit
#   sannomul64  the same under the sanitizers of san, so the M0 path is checked for UB too
#   recip1   FXL_RECIP_METHOD=1: Newton-Raphson reciprocal, must match o2 bit for bit
#   trig6 trig7 trig10  FXL_TRIG_TABLE_BITS=N: the accuracy each table size documents
CORE_XCFGS := nomul64 sannomul64 recip1 trig6 trig7 trig10
CFLAGS_nomul64 := $(CFLAGS_o2) -DFXL_MUL64=0
CFLAGS_sannomul64 := $(CFLAGS_san) -DFXL_MUL64=0
CFLAGS_recip1  := $(CFLAGS_o2) -DFXL_RECIP_METHOD=1
CFLAGS_trig6   := $(CFLAGS_o2) -DFXL_TRIG_TABLE_BITS=6
CFLAGS_trig7   := $(CFLAGS_o2) -DFXL_TRIG_TABLE_BITS=7
CFLAGS_trig10  := $(CFLAGS_o2) -DFXL_TRIG_TABLE_BITS=10
$(foreach c,$(CORE_XCFGS),$(eval LDFLAGS_$(c) :=))
LDFLAGS_sannomul64 := $(LDFLAGS_san)
$(foreach c,$(CORE_XCFGS),$(eval $(call fxl_cfg_rules,$(c))))

# $(call core_prog,NAME,SOURCES,CFGS): like fxl_prog for the configurations listed.
core_prog = $(foreach c,$(3),$(eval $(call fxl_prog_cfg,$(1),$(2),$(c))))

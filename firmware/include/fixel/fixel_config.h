/* Fixel compile-time configuration. Each option is a documented mode with its cost;
 * override with -DFXL_...=N or by providing FXL_USER_CONFIG (a header included first).
 * Dependent options are forced and impossible combinations stop the build with #error. */
#ifndef FIXEL_CONFIG_H
#define FIXEL_CONFIG_H

#ifdef FXL_USER_CONFIG
#include FXL_USER_CONFIG
#endif

/* FXL_MUL64: how 32x32->64 products are formed.
 *   1 (default) the compiler's 64-bit multiply (SMULL on Cortex-M3/M4, one instruction).
 *   0 four 16x16->32 partial products, for cores whose 64-bit multiply is a libgcc call
 *     (Cortex-M0: __aeabi_lmul). Same results, bit for bit. */
#ifndef FXL_MUL64
#define FXL_MUL64 1
#endif
#if FXL_MUL64 != 0 && FXL_MUL64 != 1
#error "FXL_MUL64 must be 0 or 1"
#endif

#endif

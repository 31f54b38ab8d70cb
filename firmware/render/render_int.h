/* Internals of the renderer, shared by the files of firmware/render only.
 *
 * RANGES (the reason no product below can overflow):
 *   clip coordinates      q16, saturated at transform time;
 *   screen positions      |X|, |Y| <= 8192 px = 2^(13 + SB) subpixels (SB = FXL_SUBPIXEL_BITS
 *                         <= 8): guaranteed by the guard-band clip, so differences < 2^22 and
 *                         the doubled triangle area < 2^44;
 *   depth Z               [2^12, 2^30 - 2^12] (z_ndc -1..1), margins absorb stepping error;
 *   colours               8.16 in [2^15, 255 * 2^16 + 2^15] (bias 1/2 level, see raster.c);
 *   edge DDA              denominators S * dY < 2^30 fit int32, steps S * dX < 2^30 too; on
 *                         32-bit cores the start is split at the pixel grid, x0 - HI = b S + f:
 *                         f dY + (yc - y0) dX < 2^31 when dY, |dX| < 2^15 (64 bits otherwise);
 *   planes                modular uint64 with 16 fraction bits (raster.c); on 32-bit cores
 *                         the start at the left edge multiplies by el.x S + HI - X0 and
 *                         y S + HI - Y0 (< 2^24) and el.q S (< 2^31);
 *   reciprocal division   doubled areas below 2^32 divide |n| 2^16 + area / 2 < 2^62 exactly
 *                         through one reciprocal (fxl__rcp_t), 32-bit numerator products when
 *                         the attribute differences fit int32;
 *   gradients             (dA1 dY2 - dA2 dY1) S with |dA| < 2^31, |dY| < 2^22: < 2^62;
 *   small triangles       (raster.c: fxl__raster_small) vertex differences <= 2^14 units:
 *                         doubled area < 2^29, numerators < 2^45, plane multipliers < 2^15.
 */
#ifndef FXL__RENDER_INT_H
#define FXL__RENDER_INT_H

#include <stdint.h>
#include <string.h>
#include "fixel/render.h"

#define FXL__SB   FXL_SUBPIXEL_BITS
#define FXL__S    (1L << FXL__SB)
/* Internal units: 1/(K S) px, with K = 2 when S = 1 so that pixel centres are integers. */
#define FXL__K    (FXL__SB == 0 ? 2 : 1)
#define FXL__SI   ((int64_t)FXL__S * FXL__K)
#define FXL__HI   (FXL__SI / 2)

/* FXL__WIDE: 1 where the CPU has 64-bit words, so that a 64-bit product or quotient is one
 * instruction; 0 on 32-bit cores, where each is a library call (the Cortex-M0 has neither a
 * long multiply nor a divider). The raster setup then evaluates attribute planes by
 * additions from row to row instead of products per row, and divides by the doubled area
 * through its reciprocal (raster.c: fxl__rcp_t). Both forms give the same bits. */
#ifndef FXL__WIDE
#if UINTPTR_MAX > 0xFFFFFFFFu
#define FXL__WIDE 1
#else
#define FXL__WIDE 0
#endif
#endif

/* FXL__OPAQUE(v): v stays in a register as it is, hidden from the optimiser, where gcc would
 * otherwise rewrite its use into more instructions: a product by a constant expanded into
 * shifts and adds, neighbouring 32-bit fields packed into a vector register to be stored
 * together, a 64-bit value's low word formed by an add of its own. Each use says which, and
 * was measured. */
/* Helpers that some compile-time configurations do not call: clang, unlike gcc, warns of an
 * unused static inline function in a source file (-Wunused-function). */
#if defined(__GNUC__)
#define FXL__MAYBE_UNUSED __attribute__((unused))
#else
#define FXL__MAYBE_UNUSED
#endif

#if defined(__GNUC__)
#define FXL__OPAQUE(v) __asm__("" : "+r"(v))
#else
#define FXL__OPAQUE(v) (void)0
#endif

/* FXL__SDIV64, FXL__UDIV64, FXL__SDIV32, FXL__UDIV32: C's `/`, except in builds optimised
 * for size on 32-bit cores without a divide instruction (FXL__SMALL_DIV 1: the Cortex-M0),
 * where they call the short shift-subtract loop of divide.c instead of the toolchain's
 * division routines (about 1.8 KB of code there); the 32-bit ones widen their operands to
 * it (one loop for all four: the loop's turns are the quotient's bits, so a 32-bit quotient
 * costs no more turns, only wider ones). The same quotients, more instructions: a core with
 * a divider (Cortex-M3, M4) keeps its own. */
#ifndef FXL__SMALL_DIV
#if !FXL__WIDE && defined(__OPTIMIZE_SIZE__) && !defined(__ARM_FEATURE_IDIV)
#define FXL__SMALL_DIV 1
#else
#define FXL__SMALL_DIV 0
#endif
#endif
#if FXL__SMALL_DIV
uint64_t fxl__udiv64(uint64_t n, uint64_t d);
int64_t fxl__sdiv64(int64_t n, int64_t d);
#define FXL__UDIV64(n, d) fxl__udiv64((uint64_t)(n), (uint64_t)(d))
#define FXL__SDIV64(n, d) fxl__sdiv64((int64_t)(n), (int64_t)(d))
#define FXL__UDIV32(n, d) ((uint32_t)fxl__udiv64((uint32_t)(n), (uint32_t)(d)))
#define FXL__SDIV32(n, d) ((int32_t)fxl__sdiv64((int32_t)(n), (int32_t)(d)))
#else
#define FXL__UDIV64(n, d) ((uint64_t)(n) / (uint64_t)(d))
#define FXL__SDIV64(n, d) ((int64_t)(n) / (int64_t)(d))
#define FXL__UDIV32(n, d) ((uint32_t)(n) / (uint32_t)(d))
#define FXL__SDIV32(n, d) ((int32_t)(n) / (int32_t)(d))
#endif

/* FXL__PDIV: the projection's 64-bit divisions (screen x, y by 2 w, depth by w) through a
 * reciprocal of the divisor (divide.c), in builds for speed on 32-bit cores without a divide
 * instruction, where C's `/` is the toolchain's 64-bit division (libgcc's __divdi3, about
 * 300 Cortex-M0 instructions each, three per vertex). The same quotients. fxl__rtab
 * (raster.c) is its first step. A core with a divider keeps `/` (on the Cortex-M3 libgcc's
 * division uses it: lit1000's transform stage measured 506,117 -> 643,901 instructions with
 * the reciprocal). */
#ifndef FXL__PDIV
#if !FXL__WIDE && !defined(__OPTIMIZE_SIZE__) && !defined(__ARM_FEATURE_IDIV)
#define FXL__PDIV 1
#else
#define FXL__PDIV 0
#endif
#endif
#if FXL__PDIV
typedef struct {
    uint64_t d;      /* the divisor, 1 <= d < 2^61 */
    uint32_t y;      /* 2^62 / D within 2, D = d's leading 32 bits (truncated) */
    unsigned b;      /* bitlen(d) */
} fxl__prcp_t;
void fxl__prcp_init(fxl__prcp_t *r, uint64_t d);
uint64_t fxl__prcp_div(uint64_t n, const fxl__prcp_t *r);   /* floor(n / d), n < 2^61 */
#endif
#if FXL__PDIV || (!FXL__WIDE && !defined(__OPTIMIZE_SIZE__))
extern const uint16_t fxl__rtab[256];
#endif

/* Outcode bits of a clip-space vertex. */
#define FXL__OC_LEFT   0x01u  /* x < -w */
#define FXL__OC_RIGHT  0x02u  /* x >  w */
#define FXL__OC_BOTTOM 0x04u  /* y < -w */
#define FXL__OC_TOP    0x08u  /* y >  w */
#define FXL__OC_NEAR   0x10u  /* z < -w, or w <= 0 */
#define FXL__OC_FAR    0x20u  /* z >  w */
#define FXL__OC_GUARD  0x40u  /* outside the guard band in x or y */
#define FXL__OC_FRUSTUM 0x3Fu
#define FXL__OC_CLIP   (FXL__OC_NEAR | FXL__OC_FAR | FXL__OC_GUARD)

/* A material whose vertex colours are interpolated (not FXL_SHADE_FLAT); never with
 * FXL_GOURAUD 0, which draws every triangle flat. */
#define FXL__SMOOTH(mat) (FXL_GOURAUD && (mat)->state.shade != FXL_SHADE_FLAT)
/* The target's format fmtv is f, whose FXL_ENABLE_<format> is en: a constant 0 when f is
 * compiled out and 1 when it is the only format compiled in (fxl_renderer_init refuses the
 * others), so that code for the formats not built is left out. */
#define FXL__NFMT (FXL_ENABLE_RGB565 + FXL_ENABLE_RGB888 + FXL_ENABLE_GRAY8 + FXL_ENABLE_GRAY4 + \
                   FXL_ENABLE_MONO1)
#define FXL__FMT_IS(fmtv, f, en) ((en) && (FXL__NFMT == 1 || (fmtv) == (f)))
/* fxl_row_bytes of the target's format (fmtv, one the renderer accepted), for the renderer's
 * own strides: at -Os from the formats compiled in (a constant with one of them, and no call
 * or case table), elsewhere the public function. */
#if defined(__OPTIMIZE_SIZE__)
#define FXL__ROW_BYTES(w, fmtv) \
    (FXL__FMT_IS(fmtv, FXL_FMT_MONO1, FXL_ENABLE_MONO1) || \
     FXL__FMT_IS(fmtv, FXL_FMT_GRAY8, FXL_ENABLE_GRAY8) ? (uint32_t)(w) : \
     FXL__FMT_IS(fmtv, FXL_FMT_GRAY4, FXL_ENABLE_GRAY4) ? ((uint32_t)(w) + 1u) / 2u : \
     FXL__FMT_IS(fmtv, FXL_FMT_RGB888, FXL_ENABLE_RGB888) ? 3u * (uint32_t)(w) : 2u * (uint32_t)(w))
#else
#define FXL__ROW_BYTES(w, fmtv) fxl_row_bytes((uint16_t)(w), (fxl_format_t)(fmtv))
#endif
/* Perspective correction only changes interpolated values: colours and texture coordinates. */
#define FXL__PERSP (FXL_GOURAUD || FXL_TEXTURE)
/* Some attribute can vary over a triangle (depth, colour or texture coordinates): without
 * any, every pixel of a triangle takes its material colour and no plane is set up. */
#define FXL__PLANES (FXL_GOURAUD || FXL_TEXTURE || FXL_DEPTH_BITS)

#define FXL__Z_MIN   (1L << 12)
#define FXL__Z_RANGE ((1L << 30) - (1L << 13))
#define FXL__C_BIAS  (1L << 15)   /* half a level: the final floor rounds */

/* Floor shifts. A right shift of a negative value is implementation-defined in C99; every
 * compiler Fixel targets (gcc, clang, arm-none-eabi-gcc) shifts arithmetically, and the
 * typedef below refuses to compile where the constant evaluation says otherwise. The plain
 * shift is one instruction; the portable form costs a branch in the hot setup paths. */
typedef char fxl__asr_is_arithmetic[((-1L >> 1) == -1L && (-8 >> 1) == -4) ? 1 : -1];
static inline int32_t fxl__asr32(int32_t v, unsigned s)
{
    return v >> s;
}
static inline int64_t fxl__asr64(int64_t v, unsigned s)
{
    return v >> s;
}
/* Two's-complement view of an unsigned accumulator. */
static inline int32_t fxl__s32(uint32_t u)
{
    return u > (uint32_t)INT32_MAX ? -(int32_t)(~u) - 1 : (int32_t)u;
}
static inline int32_t fxl__sat32(int64_t v)
{
#if defined(__OPTIMIZE_SIZE__)
    /* Built for size: v fits exactly when its high word is its low word's sign (one
     * comparison of 32-bit words instead of two 64-bit ones). */
    const int32_t hi = (int32_t)fxl__asr64(v, 32), lo = fxl__s32((uint32_t)(uint64_t)v);
    return hi == fxl__asr32(lo, 31) ? lo : hi < 0 ? INT32_MIN : INT32_MAX;
#else
    return v > INT32_MAX ? INT32_MAX : v < INT32_MIN ? INT32_MIN : (int32_t)v;
#endif
}
/* a b, 32 x 32 -> 64 bits (the raster's reciprocals, the projection's divisions). The
 * Cortex-M0 has no long multiply, and a 64-bit one is a library call there (FXL_MUL64 0):
 * four 16 x 16-bit products instead. */
static inline uint64_t fxl__mulu32x32(uint32_t a, uint32_t b)
{
#if FXL_MUL64 && !defined(__ARM_ARCH_6M__)
    return (uint64_t)a * b;
#else
    uint32_t al = a & 0xFFFFu, ah = a >> 16, bl = b & 0xFFFFu, bh = b >> 16;
    uint32_t ll = al * bl, lh = al * bh, hl = ah * bl, hh = ah * bh;
    uint32_t mid = lh + hl, midc = mid < lh;
    uint32_t lo = ll + (mid << 16);
    uint32_t hi = hh + (mid >> 16) + (midc << 16) + (lo < ll);
    return ((uint64_t)hi << 32) | lo;
#endif
}
/* ceil(n / d) for d > 0. */
static inline int64_t fxl__ceil_div(int64_t n, int64_t d)
{
    int64_t q = FXL__SDIV64(n, d);
    if (q * d < n)
        q++;
    return q;
}
static inline int fxl__bitlen64(uint64_t v)
{
    int n = 0;
    if (v >> 32) { v >>= 32; n += 32; }
    if (v >> 16) { v >>= 16; n += 16; }
    if (v >> 8)  { v >>= 8;  n += 8; }
    if (v >> 4)  { v >>= 4;  n += 4; }
    if (v >> 2)  { v >>= 2;  n += 2; }
    if (v >> 1)  { v >>= 1;  n += 1; }
    return n + (int)v;
}

/* FXL__TRI_FN: with textures compiled in (-O2) the frame chooses the triangle function once,
 * in the region's tri: fxl__raster_tri_nt when no object of the scene has a texture, so that
 * an untextured scene is drawn by the same code as in a build without textures, with no test
 * per triangle. */
#if FXL_TEXTURE && !defined(__OPTIMIZE_SIZE__)
#define FXL__TRI_FN 1
#else
#define FXL__TRI_FN 0
#endif

/* A region of the current band being drawn: pixels [x0, x1) x [y0, y1), all within the
 * band, plus the band's buffers. */
typedef struct fxl__region {
#if FXL__TRI_FN
    void (*tri)(struct fxl__region *rg, const fxl_tri_t *t);   /* FXL__RASTER's */
#endif
    const fxl_scene_t *scene;
    fxl_renderer_t *r;
    uint8_t *color;
    void    *depth;
    uint32_t stride;       /* colour bytes per row (per page for MONO1) */
    int band_y0;
    int x0, x1, y0, y1;
    uint16_t width;
    uint8_t format;
} fxl__region_t;

/* raster.c: draws one binned triangle clipped to the region. */
void fxl__raster_tri(fxl__region_t *rg, const fxl_tri_t *t);
#if FXL__TRI_FN
/* the same for a triangle whose material has no texture */
void fxl__raster_tri_nt(fxl__region_t *rg, const fxl_tri_t *t);
#define FXL__RASTER(rg, t) ((rg)->tri((rg), (t)))
#else
#define FXL__RASTER(rg, t) fxl__raster_tri((rg), (t))
#endif

/* format.c: clears the region to the clear colour and far depth. */
void fxl__clear_region(fxl__region_t *rg, fxl_color_t c, int with_depth);
/* MONO1 ordered-dither threshold at screen (x, y): lit when luma >= threshold. At -Os one
 * table (format.c) for the span kernels and the clear; otherwise a copy in each file, whose
 * known values the span loops' byte stores cannot change (no reload). */
#define FXL__BAYER_INIT { 0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5 }
#if defined(__OPTIMIZE_SIZE__)
extern const uint8_t fxl__bayer[16];
#endif
static inline unsigned fxl__dither(int x, int y)
{
#if !defined(__OPTIMIZE_SIZE__)
    static const uint8_t fxl__bayer[16] = FXL__BAYER_INIT;
#endif
    return (unsigned)fxl__bayer[((y & 3) << 2) | (x & 3)] * 16u + 8u;
}
static inline unsigned fxl__luma(unsigned r, unsigned g, unsigned b)
{
    return (77u * r + 150u * g + 29u * b) >> 8;
}
#if defined(__OPTIMIZE_SIZE__) && FXL_ENABLE_MONO1
/* format.c, at -Os: pixels [x, xend) of MONO1 row y, in its page p, lit where luma >= the
 * dither threshold: the flat triangles' spans and the clear (row by row) share it. */
void fxl__mono_span(uint8_t *p, int x, int xend, int y, unsigned luma);
#endif

#endif

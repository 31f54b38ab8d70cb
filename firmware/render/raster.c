/* Triangle setup and span filling.
 *
 * COVERAGE. Vertices are integers in units of 1/(K S) px (S = 2^FXL_SUBPIXEL_BITS; K = 2 when
 * S = 1 so that pixel centres, at +0.5, are integers too). Row py is covered from the first
 * pixel whose centre is at or right of the left edge to the last one strictly left of the
 * right edge, and rows whose centre is at or below the top vertex and strictly above the
 * bottom vertex: the top-left rule. Each edge is walked by an exact integer DDA
 * (x = ceil(num / den), remainder kept), so two triangles sharing an edge agree on every row
 * and no pixel is drawn twice or missed. The DDA is started exactly at the first row drawn,
 * which makes the result independent of where a band or dirty rectangle begins.
 *
 * ATTRIBUTES. Depth, colour, texture coordinates and (for perspective correction) q = w_min/w
 * are planes over the triangle. At the start of each row the plane is evaluated exactly at
 * the row's first pixel on screen, x = max(left edge, 0), from normalised barycentric weights
 * (Q30); along the row the value steps by the per-pixel gradient. Every pixel's value thus
 * depends only on the triangle and the pixel, never on the band or region being drawn.
 * Stepping error is below 2^11 units after 2048 px: colours carry a bias of half a level
 * (2^15 of 2^16, which also makes the final truncation round to nearest) and depth margins
 * of 2^12, so neither can leave its range.
 *
 * PERSPECTIVE. Exact mode interpolates A q and q and divides per pixel (one reciprocal, one
 * multiply per attribute). Subdivision mode does so every FXL_SUBDIV_SPAN pixels (segments
 * aligned to the row's on-screen start) and steps linearly between. Triangles whose three w
 * are equal take the affine path in every mode: it is then exact.
 *
 * PATHS. The general body (fxl__raster_tri_body) draws every triangle in every mode. At -O2,
 * small untextured triangles take set-ups of their own with the same values bit for bit
 * (fxl__raster_small, "small triangles" below): affine and exact ones on every core,
 * subdivided ones on 64-bit hosts only (fxl__raster_untex_s; 32-bit cores leave those to the
 * general body). -Os keeps the general body alone (or its flat copy, fxl__raster_flat).
 */
#include <stddef.h>
#include "render_int.h"

/* Compact span kernels when optimising for size: one kernel for every enabled format, with
 * the byte order, depth mode, texturing and perspective mode read at run time (the -O2 builds
 * keep one specialised copy per combination). The pixels are the same. */
#ifndef FXL__COMPACT_KERNELS
#if defined(__OPTIMIZE_SIZE__)
#define FXL__COMPACT_KERNELS 1
#else
#define FXL__COMPACT_KERNELS 0
#endif
#endif

#if defined(__GNUC__)
#define FXL__INLINE static inline __attribute__((always_inline)) FXL__MAYBE_UNUSED
#define FXL__NOINLINE static __attribute__((noinline))
#else
#define FXL__INLINE static inline
#define FXL__NOINLINE static
#endif


enum { A_Z = 0, A_R, A_G, A_B, A_U, A_V, A_Q, A_COUNT };

typedef struct {
    int32_t x, err, q, r, den;
} fxl__edge_t;

/* Per-span inputs of the kernels. Accumulators are unsigned: the arithmetic wraps instead of
 * overflowing for pathological (saturated) gradients; ranges above keep normal ones exact. */
typedef struct {
    uint8_t *row;            /* colour row (page for MONO1) */
    void *drow;              /* depth row, or NULL */
    const fxl_texture_t *tex;
    uint32_t a[A_COUNT];     /* values at the first pixel */
    uint32_t d[A_COUNT];     /* per-pixel steps */
    uint8_t depth_test, depth_write;
#if FXL__WIDE
    uint64_t pst[2];         /* RGB565 steps in pairs (fxl__span_prep565) */
#endif
#if FXL__COMPACT_KERNELS
    uint8_t kmode;           /* compact kernel: format | FXL__KM_EXACT | FXL__KM_DEPTH */
#endif
    uint32_t written;
#if FXL_OVERDRAW_COUNT
    uint8_t *overdraw;       /* row of the overdraw counters */
#endif
} fxl__span_t;

typedef void (*fxl__kernel_fn)(fxl__span_t *s, int x, int y, int n);

/* ------------------------------------------------------------------ textures */
#if FXL_TEXTURE
static fxl_color_t fxl__texel(const fxl_texture_t *t, uint32_t tx, uint32_t ty)
{
    uint32_t i = ty * t->width + tx;
    switch (t->format) {
    case FXL_TEX_RGB565: {
        unsigned v = ((const uint16_t *)t->texels)[i];
        unsigned r = (v >> 11) & 31u, g = (v >> 5) & 63u, b = v & 31u;
        return FXL_RGB((r << 3) | (r >> 2), (g << 2) | (g >> 4), (b << 3) | (b >> 2));
    }
    case FXL_TEX_PAL8: {
        unsigned k = ((const uint8_t *)t->texels)[i];
        return t->palette[k < t->palette_count ? k : 0];
    }
    default: {
        unsigned v = ((const uint8_t *)t->texels)[i];
        return FXL_RGB(v, v, v);
    }
    }
}

static uint32_t fxl__tc(int32_t c, uint32_t size, int clamp)
{
    if (clamp)
        return c < 0 ? 0u : (uint32_t)c >= size ? size - 1u : (uint32_t)c;
    return (uint32_t)c & (size - 1u);
}

/* u, v in texels with 16 fraction bits. */
static fxl_color_t fxl__sample(const fxl_texture_t *t, int32_t u, int32_t v)
{
    int clamp = t->wrap == FXL_WRAP_CLAMP;
#if FXL_TEXTURE_BILINEAR
    if (t->filter == FXL_FILTER_BILINEAR) {
        int32_t uu = u - 0x8000, vv = v - 0x8000;   /* |u|, |v| <= 2^30: no overflow */
        int32_t ix = fxl__asr32(uu, 16), iy = fxl__asr32(vv, 16);
        uint32_t fx = ((uint32_t)uu >> 8) & 0xFFu, fy = ((uint32_t)vv >> 8) & 0xFFu;
        uint32_t x0 = fxl__tc(ix, t->width, clamp), x1 = fxl__tc(ix + 1, t->width, clamp);
        uint32_t y0 = fxl__tc(iy, t->height, clamp), y1 = fxl__tc(iy + 1, t->height, clamp);
        fxl_color_t c00 = fxl__texel(t, x0, y0), c10 = fxl__texel(t, x1, y0);
        fxl_color_t c01 = fxl__texel(t, x0, y1), c11 = fxl__texel(t, x1, y1);
        uint32_t w00 = (256u - fx) * (256u - fy), w10 = fx * (256u - fy);
        uint32_t w01 = (256u - fx) * fy, w11 = fx * fy;
        uint32_t out = 0;
        int sh;
        for (sh = 0; sh <= 16; sh += 8) {
            uint32_t ch = ((c00 >> sh) & 255u) * w00 + ((c10 >> sh) & 255u) * w10 +
                          ((c01 >> sh) & 255u) * w01 + ((c11 >> sh) & 255u) * w11;
            out |= ((ch + 32768u) >> 16) << sh;
        }
        return out;
    }
#endif
    return fxl__texel(t, fxl__tc(fxl__asr32(u, 16), t->width, clamp),
                      fxl__tc(fxl__asr32(v, 16), t->height, clamp));
}

/* round(a * b / 255) for a, b <= 255. */
FXL__INLINE unsigned fxl__mul255(unsigned a, unsigned b)
{
    unsigned x = a * b + 128u;
    return (x + (x >> 8)) >> 8;
}
#endif

/* ------------------------------------------------------------------ pixel writers */
FXL__INLINE void fxl__put(uint8_t *row, int x, int y, unsigned r, unsigned g, unsigned b,
                          const int fmt)
{
    unsigned v;
    switch (fmt) {
    case FXL_FMT_RGB565_LE:
        v = ((r & 0xF8u) << 8) | ((g & 0xFCu) << 3) | (b >> 3);
        row[2 * x] = (uint8_t)v;
        row[2 * x + 1] = (uint8_t)(v >> 8);
        break;
    case FXL_FMT_RGB565_BE:
        v = ((r & 0xF8u) << 8) | ((g & 0xFCu) << 3) | (b >> 3);
        row[2 * x] = (uint8_t)(v >> 8);
        row[2 * x + 1] = (uint8_t)v;
        break;
    case FXL_FMT_RGB888:
        row[3 * x] = (uint8_t)r;
        row[3 * x + 1] = (uint8_t)g;
        row[3 * x + 2] = (uint8_t)b;
        break;
    case FXL_FMT_GRAY8:
        row[x] = (uint8_t)fxl__luma(r, g, b);
        break;
    case FXL_FMT_GRAY4: {
        uint8_t *p = row + (x >> 1);
        v = fxl__luma(r, g, b) >> 4;
        *p = (x & 1) ? (uint8_t)((*p & 0xF0u) | v) : (uint8_t)((*p & 0x0Fu) | (v << 4));
        break;
    }
    default: { /* MONO1: row points at the page */
        unsigned bit = 1u << (y & 7);
        if (fxl__luma(r, g, b) >= fxl__dither(x, y))
            row[x] = (uint8_t)(row[x] | bit);
        else
            row[x] = (uint8_t)(row[x] & ~bit);
        break;
    }
    }
}

/* Depth of an accumulator as stored. */
#if FXL_DEPTH_BITS == 16
typedef uint16_t fxl__depth_t;
#define FXL__ZSTORE(z) ((fxl__depth_t)((z) >> 14))
#else
typedef uint32_t fxl__depth_t;
#define FXL__ZSTORE(z) ((fxl__depth_t)(z))
#endif

/* ------------------------------------------------------------------ kernels */
/* One RGB565 pixel in the target's byte order: a single 16-bit store where the compiler says
 * the host's byte order and unaligned 16-bit stores are allowed, two byte stores otherwise. */
#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__) && \
    (defined(__x86_64__) || defined(__i386__) || defined(__aarch64__) || defined(__ARM_FEATURE_UNALIGNED))
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define FXL__HOST_BE 0
#elif __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
#define FXL__HOST_BE 1
#endif
#endif
FXL__INLINE void fxl__store565(uint8_t *p, unsigned v, const int be)
{
#ifdef FXL__HOST_BE
    uint16_t w = (uint16_t)v;
    if (be != FXL__HOST_BE)
        w = (uint16_t)((w >> 8) | (w << 8));   /* one rotate */
    memcpy(p, &w, 2);
#else
    p[0] = (uint8_t)(be ? v >> 8 : v);
    p[1] = (uint8_t)(be ? v : v >> 8);
#endif
}

/* RGB565 without texture, the common case. The colour accumulators are kept shifted left by
 * 8 bits: the sums of the shifted values modulo 2^32 hold bits 0..23 of the plain sums
 * exactly (carries only move upwards), and RGB565 reads only bits 16..23 (19..23 of red and
 * blue, 18..23 of green), which now sit at the top of each word: the same pixels as the
 * generic kernel, packed by shifts alone (no mask constants). On x86 and AArch64 one index
 * runs from -n up to 0 against the row ends (one add and branch per pixel); elsewhere (the
 * Cortex-M0 has few registers and no scaled index) the pointers step. Pixels written are
 * counted as n minus those that fail the depth test. n >= 1. */
#if defined(__x86_64__) || defined(__i386__) || defined(__aarch64__)
#define FXL__INDEXED 1
#else
#define FXL__INDEXED 0
#endif
FXL__INLINE void fxl__kernel565n(fxl__span_t *s, int x, int n, const int be, const int depth)
{
    uint32_t c0 = s->a[A_R] << 8, c1 = s->a[A_G] << 8, c2 = s->a[A_B] << 8;
    const uint32_t d0 = s->d[A_R] << 8, d1 = s->d[A_G] << 8, d2 = s->d[A_B] << 8;
    uint32_t skipped = 0;   /* 64-bit hosts: n added to the record's count first, a reject
                             * taking one off (a register fewer, nothing to fold in at the end) */
#if FXL__INDEXED
    uint8_t *p = s->row + 2 * (x + n);
    ptrdiff_t i = -(ptrdiff_t)n;
#define FXL__PX(a, k) (a)[k]
#else
    uint8_t *p = s->row + 2 * x, *pend = p + 2 * n;
#define FXL__PX(a, k) *(a)
#endif
#if FXL_DEPTH_BITS
    uint32_t z = s->a[A_Z];
    const uint32_t dz = s->d[A_Z];
#if FXL__INDEXED
    fxl__depth_t *dp = depth ? (fxl__depth_t *)s->drow + x + n : NULL;
#else
    fxl__depth_t *dp = depth ? (fxl__depth_t *)s->drow + x : NULL;
#endif
    const int dtest = depth == 1 || s->depth_test, dwrite = depth == 1 || s->depth_write;
#endif
#if FXL_OVERDRAW_COUNT
    uint8_t *od = s->overdraw ? s->overdraw + x + (FXL__INDEXED ? n : 0) : NULL;
#endif
    (void)depth;
    if (FXL__WIDE)
        s->written += (uint32_t)n;
    do {
#if FXL_DEPTH_BITS
        if (depth) {
            fxl__depth_t zz = FXL__ZSTORE(z);
            z += dz;
            if (dtest && zz >= FXL__PX(dp, i)) {
                if (FXL__WIDE)
                    s->written--;
                else
                    skipped++;
                goto next;
            }
            if (dwrite)
                FXL__PX(dp, i) = zz;
        }
#endif
        fxl__store565(&FXL__PX(p, 2 * i),
                      ((c0 >> 27) << 11) | ((c1 >> 26) << 5) | (c2 >> 27), be);
#if FXL_OVERDRAW_COUNT
        if (od)
            FXL__PX(od, i)++;
#endif
#if FXL_DEPTH_BITS
    next:
#endif
        c0 += d0; c1 += d1; c2 += d2;
#if FXL__INDEXED
    } while (++i < 0);
#else
#if FXL_DEPTH_BITS
        if (depth)
            dp++;
#endif
#if FXL_OVERDRAW_COUNT
        if (od)
            od++;
#endif
        p += 2;
    } while (p != pend);
#endif
#undef FXL__PX
    if (!FXL__WIDE)
        s->written += (uint32_t)n - skipped;
}


/* On 64-bit hosts with the index form: two accumulators in each 64-bit register, red above
 * green and blue above depth (its stored bits), one add stepping both. For a low word v that
 * takes the values v + k dv, k = 0..n-1 (dv read as signed), the 64-bit sum holds the low word
 * exactly and no carry or borrow reaches the high word as long as every v + k dv lies in
 * [0, 2^32); the sum being linear in k, both ends in range prove it for the whole span. Then
 * both halves are bit for bit the 32-bit accumulators of fxl__kernel565n; otherwise (only
 * pathological, saturated gradients leave the range) the span takes that loop. The pixel:
 * the top 5 bits of red (bits 59..63) and 6 of green (26..31) masked, green moved under red by
 * one product with 1 + 2^10 + 2^27 (green's copies land at 26..31, 36..41 and 53..58, red's
 * above bit 63 but the first: nothing overlaps, so no carries; the 2^10 term only keeps the
 * constant a multiply instead of a shift and an add), the eleven bits 53..63 then shifted
 * down to 5..15; blue is the top 5 bits of its word. Two pixels per loop turn, the second's
 * values one step on from the first's. */
#if FXL__WIDE && FXL__INDEXED
#define FXL__PAIRED 1
#else
#define FXL__PAIRED 0
#endif
#if FXL__PAIRED
FXL__INLINE int fxl__fits32(uint32_t v, uint32_t dv, int n)
{
    int64_t e = (int64_t)v + (int64_t)(n - 1) * fxl__s32(dv);   /* |.| < 2^32 + 2^47 */
    return ((uint64_t)e >> 32) == 0;
}
/* A pair's step: the high word's step above the low word's signed one, modulo 2^64. */
FXL__INLINE uint64_t fxl__pair_step(uint32_t dhi, uint32_t dlo)
{
    return ((uint64_t)dhi << 32) + (uint64_t)(int64_t)fxl__s32(dlo);
}
#if defined(__GNUC__)
#define FXL__UNLIKELY(c) __builtin_expect(!!(c), 0)
#else
#define FXL__UNLIKELY(c) (c)
#endif
#define FXL__RG565(rg) ((unsigned)((((rg) & UINT64_C(0xF8000000FC000000)) * UINT64_C(0x8000401)) >> 48))
#if FXL_OVERDRAW_COUNT
#define FXL__ODINC(j) do { if (od) od[j]++; } while (0)
#else
#define FXL__ODINC(j) (void)0
#endif
/* One pixel with depth: test, write, colour from the pairs rg, zb. */
#define FXL__PX565D(rg, zb, j) do { \
        fxl__depth_t zz_ = FXL__ZSTORE((uint32_t)(zb)); \
        if (FXL__UNLIKELY(dtest && zz_ >= dp[j])) { \
            skipped++; \
        } else { \
            if (dwrite) \
                dp[j] = zz_; \
            fxl__store565(&p[2 * (j)], FXL__RG565(rg) | (unsigned)((zb) >> 59), be); \
            FXL__ODINC(j); \
        } \
    } while (0)

FXL__INLINE void fxl__kernel565w(fxl__span_t *s, int x, int n, const int be, const int depth,
                                 const uint64_t drg, const uint64_t dzb)
{
    const uint32_t g = s->a[A_G] << 8, dg = (uint32_t)drg;
    const ptrdiff_t e = (ptrdiff_t)x + n;
    uint64_t rg;
    uint8_t *p;
    ptrdiff_t i;
#if FXL_OVERDRAW_COUNT
    uint8_t *od = s->overdraw ? s->overdraw + e : NULL;
#endif
#if FXL_DEPTH_BITS
    if (depth) {
        const uint32_t z = s->a[A_Z], dz = (uint32_t)dzb;
        uint64_t zb, drg2, dzb2;
        fxl__depth_t *dp;
        const int dtest = depth == 1 || s->depth_test, dwrite = depth == 1 || s->depth_write;
        uint32_t skipped = 0;
        if (!fxl__fits32(g, dg, n) || !fxl__fits32(z, dz, n)) {
            fxl__kernel565n(s, x, n, be, depth);
            return;
        }
        rg = ((uint64_t)(s->a[A_R] << 8) << 32) | g;
        zb = ((uint64_t)(s->a[A_B] << 8) << 32) | z;
        drg2 = 2 * drg;
        dzb2 = 2 * dzb;
        p = s->row + 2 * e;
        dp = (fxl__depth_t *)s->drow + e;
        i = -(ptrdiff_t)n;
        /* two pixels per loop turn, the second's values formed from the first's; an odd
         * span enters at the second */
        if (n & 1) {
            FXL__PX565D(rg, zb, i);
            rg += drg;
            zb += dzb;
            if (++i == 0)
                goto done;
        }
        do {
            uint64_t zb1 = zb + dzb;
            FXL__OPAQUE(zb1);   /* a 64-bit add (gcc formed the low word by an add of its own:
                                 * one more register in the loop) */
            FXL__PX565D(rg, zb, i);
            FXL__PX565D(rg + drg, zb1, i + 1);
            rg += drg2;
            zb += dzb2;
            i += 2;
        } while (i < 0);
    done:
        s->written += (uint32_t)n - skipped;
        return;
    }
#endif
    {
        uint32_t b = s->a[A_B] << 8;
        const uint32_t db = s->d[A_B] << 8;
        (void)depth;
        (void)dzb;
        if (!fxl__fits32(g, dg, n)) {
            fxl__kernel565n(s, x, n, be, depth);
            return;
        }
        rg = ((uint64_t)(s->a[A_R] << 8) << 32) | g;
        p = s->row + 2 * e;
        i = -(ptrdiff_t)n;
        do {
            fxl__store565(&p[2 * i], FXL__RG565(rg) | (b >> 27), be);
#if FXL_OVERDRAW_COUNT
            if (od)
                od[i]++;
#endif
            rg += drg;
            b += db;
        } while (++i < 0);
        s->written += (uint32_t)n;
    }
}
/* Short spans (small triangles) in the 32-bit loop: forming and checking the pairs costs
 * more than they save there. */
#define FXL__PAIR_MIN 16
FXL__INLINE void fxl__kernel565(fxl__span_t *s, int x, int n, const int be, const int depth)
{
    if (n < FXL__PAIR_MIN)
        fxl__kernel565n(s, x, n, be, depth);
    else
        fxl__kernel565w(s, x, n, be, depth, fxl__pair_step(s->d[A_R] << 8, s->d[A_G] << 8),
                        depth ? fxl__pair_step(s->d[A_B] << 8, s->d[A_Z]) : 0u);
}
#else
#define fxl__kernel565 fxl__kernel565n
#endif

/* The row loop's RGB565 kernel with depth test and write: the steps in pairs are formed
 * once per triangle (fxl__span_prep565, after the steps are final), not once per row. On
 * 64-bit hosts it is called out of line: inlined into the row loop, its values do not all
 * stay in registers (two of the steps were reloaded from the stack per pixel pair). */
FXL__INLINE void fxl__span_prep565(fxl__span_t *s)
{
#if FXL__PAIRED
    s->pst[0] = fxl__pair_step(s->d[A_R] << 8, s->d[A_G] << 8);
    s->pst[1] = fxl__pair_step(s->d[A_B] << 8, s->d[A_Z]);
#else
    (void)s;
#endif
}
#if FXL__PAIRED
#define FXL__KR(be) \
    FXL__NOINLINE void fxl__k565r_##be(fxl__span_t *s, int x, int n) \
    { fxl__kernel565w(s, x, n, be, 1, s->pst[0], s->pst[1]); }
FXL__KR(0) FXL__KR(1)
#endif
FXL__INLINE void fxl__kernel565r(fxl__span_t *s, int x, int n, const int be)
{
#if FXL__PAIRED
    (be ? fxl__k565r_1 : fxl__k565r_0)(s, x, n);
#else
    fxl__kernel565n(s, x, n, be, 1);
#endif
}

/* floor(2^46 / q) for 2^14 <= q < 2^31: w / w_min in Q18, at most 2^32. With FXL_MUL64 = 0
 * (cores whose 64-bit divide and multiply are library calls) by shift-subtract in 32-bit
 * registers: with b = bitlen(q), the dividend's bits above 47 - b give the remainder 2^(b-1)
 * < q (a power of two q is exact at once), then one step per remaining quotient bit; r < q
 * < 2^31, so 2r never overflows. Bit for bit the quotient of the 64-bit division. */
FXL__INLINE uint64_t fxl__recip46(uint32_t q)
{
#if FXL_MUL64
    return ((uint64_t)1 << 46) / q;
#else
    uint32_t r, quo = 0;
    int b = 0, i;
    if (q >> 16) { b = 16; }
    if (q >> (b + 8)) b += 8;
    if (q >> (b + 4)) b += 4;
    if (q >> (b + 2)) b += 2;
    if (q >> (b + 1)) b += 1;
    b += 1;                        /* bitlen(q), 15..31 */
    r = 1u << (b - 1);
    if (r == q)
        return (uint64_t)1 << (47 - b);
#define FXL__RSTEP() do { r <<= 1; quo <<= 1; if (r >= q) { r -= q; quo |= 1u; } } while (0)
    for (i = 47 - b; i >= 4; i -= 4) {   /* four quotient bits per loop turn */
        FXL__RSTEP(); FXL__RSTEP(); FXL__RSTEP(); FXL__RSTEP();
    }
    for (; i > 0; i--)
        FXL__RSTEP();
#undef FXL__RSTEP
    return quo;
#endif
}

/* 32-bit cores (unless optimising for size): the exact mode's reciprocal from a table and one
 * Newton step, its products in 32 bits, for the pixels whose values allow it (nearly all). */
#if !FXL__WIDE && !defined(__OPTIMIZE_SIZE__)
#define FXL__RTAB 1
#else
#define FXL__RTAB 0
#endif
#if FXL__RTAB || FXL__PDIV
/* fxl__rtab[j] = round(2^46 / (2^30 + (j + 1/2) 2^22)): 2^46 / D for D in [2^30, 2^31) by the
 * 8 bits below its leading one, within 2^-9, in (2^15, 2^16). 512 bytes of flash, shared with
 * the projection's reciprocal (divide.c: fxl__prcp_init). */
const uint16_t fxl__rtab[256] = {
    65408, 65154, 64902, 64652, 64404, 64158, 63913, 63671, 63430, 63191, 62954, 62719,
    62485, 62253, 62023, 61795, 61568, 61343, 61119, 60897, 60677, 60458, 60241, 60026,
    59812, 59599, 59388, 59179, 58971, 58764, 58559, 58356, 58153, 57952, 57753, 57555,
    57358, 57163, 56968, 56776, 56584, 56394, 56205, 56017, 55831, 55646, 55462, 55279,
    55098, 54917, 54738, 54560, 54383, 54207, 54033, 53859, 53687, 53516, 53346, 53177,
    53009, 52842, 52676, 52511, 52347, 52184, 52022, 51862, 51702, 51543, 51385, 51228,
    51072, 50917, 50763, 50610, 50458, 50306, 50156, 50007, 49858, 49710, 49563, 49417,
    49272, 49128, 48985, 48842, 48700, 48559, 48419, 48280, 48141, 48003, 47867, 47730,
    47595, 47460, 47326, 47193, 47061, 46929, 46798, 46668, 46539, 46410, 46282, 46155,
    46028, 45902, 45777, 45652, 45528, 45405, 45283, 45161, 45040, 44919, 44799, 44680,
    44561, 44443, 44326, 44209, 44093, 43977, 43862, 43748, 43634, 43521, 43408, 43296,
    43185, 43074, 42963, 42854, 42744, 42636, 42528, 42420, 42313, 42207, 42101, 41996,
    41891, 41786, 41683, 41579, 41476, 41374, 41272, 41171, 41070, 40970, 40870, 40771,
    40672, 40574, 40476, 40378, 40281, 40185, 40089, 39993, 39898, 39804, 39709, 39616,
    39522, 39429, 39337, 39245, 39153, 39062, 38971, 38881, 38791, 38702, 38613, 38524,
    38436, 38348, 38260, 38173, 38087, 38000, 37915, 37829, 37744, 37659, 37575, 37491,
    37407, 37324, 37241, 37159, 37077, 36995, 36914, 36833, 36752, 36672, 36592, 36512,
    36433, 36354, 36275, 36197, 36119, 36041, 35964, 35887, 35810, 35734, 35658, 35583,
    35507, 35432, 35358, 35283, 35209, 35136, 35062, 34989, 34916, 34844, 34771, 34700,
    34628, 34557, 34486, 34415, 34344, 34274, 34204, 34135, 34065, 33996, 33928, 33859,
    33791, 33723, 33655, 33588, 33521, 33454, 33387, 33321, 33255, 33189, 33124, 33059,
    32994, 32929, 32864, 32800,
};
#endif
#if FXL__RTAB

/* floor(2^46 / q) for 2^15 <= q < 2^30, bit for bit the quotient of the division, without one.
 * b = bitlen(q) (16..30), D = q 2^(31-b) in [2^30, 2^31), T = fxl__rtab[...] ~ 2^46 / D. One
 * Newton step: E = 2^31 - D T / 2^15 (|E| < 2^22: the table's error times 2^31; both products
 * 16 x 16 bits), Y = T 2^15 + T (E >> 7) / 2^9 ~ 2^61 / D (|T (E >> 7)| < 2^31) within about
 * 2^-17. inv = Y >> (b - 16) is then within about 2^(30-b) + 1 of the quotient, so the remainder
 * r = 2^46 - inv q is below 2^31 in magnitude and exact from the low words of the products
 * (2^46 = 0 modulo 2^32). Its quotient estimate k = (r >> 16) (Y >> 15) / 2^(b-1) (error below
 * one) and at most three single steps (r < 0: inv - 1; r >= q: inv + 1) make inv the quotient
 * and r its remainder. tests/unit/test_kernels.c checks it against the division for every q. */
FXL__INLINE uint32_t fxl__recip46b(uint32_t q, unsigned b)   /* b = bitlen(q) */
{
    uint32_t d, t, inv, r;
    int32_t e, y, k;
    d = q << (31 - b);
    t = fxl__rtab[(d >> 22) & 255u];
    e = fxl__s32(0x80000000u - (d >> 15) * t - (((d & 0x7FFFu) * t) >> 15));
    y = (int32_t)(t << 15) + fxl__asr32((int32_t)t * fxl__asr32(e, 7), 9);
    inv = (uint32_t)y >> (b - 16);
    r = 0u - inv * q;
    k = fxl__asr32(fxl__asr32(fxl__s32(r), 16) * fxl__asr32(y, 15), b - 1);
    inv += (uint32_t)k;
    r -= (uint32_t)k * q;
    while (fxl__s32(r) < 0) {
        inv--;
        r += q;
    }
    while (r >= q) {
        inv++;
        r -= q;
    }
    return inv;
}
FXL__INLINE uint32_t fxl__recip46t(uint32_t q)
{
    unsigned b = 15;
    if (q >> (b + 7)) b += 8;
    if (q >> (b + 3)) b += 4;
    if (q >> (b + 1)) b += 2;
    if (q >> b) b += 1;
    return fxl__recip46b(q, b);
}

/* floor(c inv / 2^16) for 0 <= c < 4 q, inv = floor(2^46 / q): t = c inv < 2^48. With
 * inv = ih 2^16 + il and c = ch 2^16 + cl, floor(t / 2^16) = c ih + ch il + floor(cl il / 2^16),
 * every term and partial sum below 2^32: three 32-bit products. */
FXL__INLINE uint32_t fxl__pmul16(uint32_t c, uint32_t ih, uint32_t il)
{
    return c * ih + (c >> 16) * il + (((c & 0xFFFFu) * il) >> 16);
}
/* A channel level from floor(t / 2^16): t >= 2^42 is 255 */
#define FXL__LVL16(u) ((u) >= (1u << 26) ? 255u : (u) >> 18)
#endif

/* (A q) * inv for |A q| < 2^31, inv <= 2^32: four 16x16 products when FXL_MUL64 = 0. */
FXL__INLINE int64_t fxl__pmul(uint32_t c, uint64_t inv)
{
#if FXL_MUL64
    return (int64_t)fxl__s32(c) * (int64_t)inv;
#else
    int32_t sc = fxl__s32(c);
    uint32_t a = sc < 0 ? 0u - (uint32_t)sc : (uint32_t)sc, b = (uint32_t)inv;
    uint64_t m;
    if (inv >> 32)                 /* inv = 2^32 */
        return (int64_t)sc * ((int64_t)1 << 32);
    {
        uint32_t al = a & 0xFFFFu, ah = a >> 16, bl = b & 0xFFFFu, bh = b >> 16;
        uint32_t ll = al * bl, lh = al * bh, hl = ah * bl, hh = ah * bh;
        uint32_t mid = lh + hl, midc = mid < lh;
        uint32_t lo = ll + (mid << 16);
        uint32_t hi = hh + (mid >> 16) + (midc << 16) + (lo < ll);
        m = ((uint64_t)hi << 32) | lo;
    }
    return sc < 0 ? -(int64_t)m : (int64_t)m;   /* m <= 2^63 - 2^32: no overflow */
#endif
}

/* One RGB565 channel level of the perspective-exact value: t = (A q) * inv, A = t >> 18 in
 * 8.16, clamped to [0, 255] levels (t < 2^42 is A < 2^24); the generic kernel's values. */
FXL__INLINE unsigned fxl__persp8(uint32_t c, uint64_t inv)
{
    int64_t t = fxl__pmul(c, inv);
    return t <= 0 ? 0u : t >= ((int64_t)1 << 42) ? 255u : (unsigned)(t >> 34);
}

/* FXL__PX64: the perspective-exact RGB565 loops of 64-bit hosts (below) */
#if FXL__PAIRED && defined(__SIZEOF_INT128__)
#define FXL__PX64 1
#else
#define FXL__PX64 0
#endif
#if FXL__RTAB || FXL__PX64
/* The RGB565 pixel of the perspective-exact values A q of the three channels and q (clamped),
 * the generic way: out of line, since on these cores it is the rare case (fewer values live
 * in the span loop). */
FXL__NOINLINE unsigned fxl__persp565_slow(uint32_t c0, uint32_t c1, uint32_t c2, int32_t qq)
{
    const uint64_t inv = fxl__recip46((uint32_t)qq);
    const int64_t t0 = fxl__pmul(c0, inv), t1 = fxl__pmul(c1, inv), t2 = fxl__pmul(c2, inv);
    if (((uint64_t)t0 | (uint64_t)t1 | (uint64_t)t2) < ((uint64_t)1 << 42))
        return (unsigned)(((uint64_t)t0 >> 37) << 11 | ((uint64_t)t1 >> 36) << 5 |
                          ((uint64_t)t2 >> 37));
    return ((fxl__persp8(c0, inv) >> 3) << 11) | ((fxl__persp8(c1, inv) >> 2) << 5) |
           (fxl__persp8(c2, inv) >> 3);
}
#endif

/* RGB565 perspective exact on 64-bit hosts, for spans whose values need no clamp: q in
 * (2^14, 2^31) and every channel's A q in [0, q / 16) at both ends. The exact values a + k d
 * (d read as signed) being linear in k, both ends in range prove it for every pixel; they then
 * equal the wrapped 32-bit accumulators of the generic loop, q needs no clamp and inv =
 * floor(2^46 / q) < 2^32, and t = A q inv <= A q 2^46 / q < 2^42 is in [0, 2^42): the level is
 * t >> 34 with no clamp, the pixel (t0 >> 37, t1 >> 36, t2 >> 37) as in fxl__kernel565p. Those
 * come as the high words of 64 x 64-bit products: the accumulators are kept shifted left by
 * 27, 28 and 27 bits (A q < 2^27, so below 2^55), and floor(A q 2^27 inv / 2^64) = t >> 37.
 * q is the low word of a 64-bit pair with the depth above it (fxl__kernel565w's pairs: q's
 * range keeps the low word from carrying), one add stepping both. Other spans, and spans
 * under FXL__PX64_MIN pixels (the range test costs more than it saves there), take
 * fxl__kernel565h. */
#if FXL__PX64
__extension__ typedef unsigned __int128 fxl__u128;
#define FXL__PX64_MIN 6
/* the accumulator a + (n - 1) d at the span's last pixel, as an integer: |.| < 2^32 + 2^44 */
FXL__INLINE int64_t fxl__last(uint32_t a, uint32_t d, int n)
{
    return (int64_t)a + (int64_t)(n - 1) * fxl__s32(d);
}
FXL__INLINE int fxl__px64_fits(const fxl__span_t *s, int n)
{
    const uint64_t q0 = s->a[A_Q], q1 = (uint64_t)fxl__last(s->a[A_Q], s->d[A_Q], n);
    const uint64_t lo = (1u << 14) + 1u, span = (UINT64_C(1) << 31) - lo;
    /* 0 <= c < q / 16 at both ends; a negative end fails as unsigned */
#define FXL__FITS(k) (((uint64_t)s->a[k] << 4) < q0 && \
                      ((uint64_t)fxl__last(s->a[k], s->d[k], n) << 4) < q1)
    return q0 - lo < span && q1 - lo < span && FXL__FITS(A_R) && FXL__FITS(A_G) && FXL__FITS(A_B);
#undef FXL__FITS
}
/* floor(a b / 2^64) */
FXL__INLINE unsigned fxl__mulhi(uint64_t a, uint64_t b)
{
    return (unsigned)(((fxl__u128)a * b) >> 64);
}
/* floor(2^46 / q) for 2^14 < q < 2^32 (below 2^32) */
FXL__INLINE uint64_t fxl__recip46w(uint32_t q)
{
    return (UINT64_C(1) << 46) / q;
}
FXL__INLINE uint64_t fxl__sstep(uint32_t d, int sh)   /* a signed step shifted left, mod 2^64 */
{
    return (uint64_t)(int64_t)fxl__s32(d) << sh;
}
/* One pixel, then every accumulator one step on: depth test and write, colour. */
#if FXL_DEPTH_BITS
#define FXL__PXE_Z(j, k) do { \
        if (depth) { \
            const fxl__depth_t zz_ = FXL__ZSTORE((uint32_t)(zq >> 32)); \
            if (FXL__UNLIKELY(dtest && zz_ >= dp[j])) { \
                skipped++; \
                goto next##k; \
            } \
            if (dwrite) \
                dp[j] = zz_; \
        } \
    } while (0)
#define FXL__PXE_NEXT(k) next##k:
#else
#define FXL__PXE_Z(j, k) (void)0
#define FXL__PXE_NEXT(k)
#endif
#define FXL__PXE(j, k) do { \
        uint64_t inv_; \
        FXL__PXE_Z(j, k); \
        inv_ = fxl__recip46w((uint32_t)zq); \
        fxl__store565(&p[2 * (j)], (fxl__mulhi(c0, inv_) << 11) | (fxl__mulhi(c1, inv_) << 5) | \
                                   fxl__mulhi(c2, inv_), be); \
        FXL__ODINC(j); \
        FXL__PXE_NEXT(k) \
        c0 += d0; c1 += d1; c2 += d2; zq += dzq; \
    } while (0)
FXL__INLINE void fxl__kernel565x(fxl__span_t *s, int x, int n, const int be, const int depth)
{
    const ptrdiff_t e = (ptrdiff_t)x + n;
    uint8_t *p = s->row + 2 * e;
    uint64_t c0 = (uint64_t)s->a[A_R] << 27, c1 = (uint64_t)s->a[A_G] << 28;
    uint64_t c2 = (uint64_t)s->a[A_B] << 27;
    const uint64_t d0 = fxl__sstep(s->d[A_R], 27), d1 = fxl__sstep(s->d[A_G], 28);
    const uint64_t d2 = fxl__sstep(s->d[A_B], 27);
    uint64_t zq = ((uint64_t)s->a[A_Z] << 32) | s->a[A_Q];
    const uint64_t dzq = fxl__pair_step(s->d[A_Z], s->d[A_Q]);
    uint32_t skipped = 0;
    ptrdiff_t i = -(ptrdiff_t)n;
#if FXL_DEPTH_BITS
    fxl__depth_t *dp = depth ? (fxl__depth_t *)s->drow + e : NULL;
    const int dtest = depth == 1 || s->depth_test, dwrite = depth == 1 || s->depth_write;
#endif
#if FXL_OVERDRAW_COUNT
    uint8_t *od = s->overdraw ? s->overdraw + e : NULL;
#endif
    (void)depth;
    do {
        FXL__PXE(i, 0);
    } while (++i < 0);
    s->written += (uint32_t)n - skipped;
}
#define FXL__K565X fxl__kernel565x
static void fxl__k565g_00(fxl__span_t *s, int x, int n);
static void fxl__k565g_10(fxl__span_t *s, int x, int n);
#if FXL_DEPTH_BITS
static void fxl__k565g_01(fxl__span_t *s, int x, int n);
static void fxl__k565g_11(fxl__span_t *s, int x, int n);
static void fxl__k565g_02(fxl__span_t *s, int x, int n);
static void fxl__k565g_12(fxl__span_t *s, int x, int n);
#endif
#define FXL__KX(be, depth) \
    FXL__NOINLINE void fxl__k565x_##be##depth(fxl__span_t *s, int x, int n) \
    { \
        if (fxl__px64_fits(s, n)) \
            FXL__K565X(s, x, n, be, depth); \
        else \
            fxl__k565g_##be##depth(s, x, n); \
    }
FXL__KX(0, 0) FXL__KX(1, 0)
#if FXL_DEPTH_BITS
FXL__KX(0, 1) FXL__KX(1, 1) FXL__KX(0, 2) FXL__KX(1, 2)
static void (*const fxl__k565x[2][3])(fxl__span_t *, int, int) = {
    { fxl__k565x_00, fxl__k565x_01, fxl__k565x_02 }, { fxl__k565x_10, fxl__k565x_11, fxl__k565x_12 }
};
#else
static void (*const fxl__k565x[2][1])(fxl__span_t *, int, int) = { { fxl__k565x_00 }, { fxl__k565x_10 } };
#endif
#undef FXL__KX
#undef FXL__PXE
#undef FXL__PXE_Z
#undef FXL__PXE_NEXT

/* The other spans on 64-bit hosts, any values: the generic loop's pixels, with the common
 * case first. q in (2^14, 2^31) needs no clamp and has inv = floor(2^46 / q) in [2^15, 2^32)
 * (one 32-bit divide); the products c inv of the accumulators read as unsigned are then below
 * 2^64, and equal to the signed ones when c < 2^31, while a c of 2^31 or more (negative as
 * signed) gives at least 2^46: so all three below 2^42 are the generic loop's in-range values,
 * and the rest (and other q) take fxl__persp565_slow. One index against the row ends. */
FXL__INLINE void fxl__kernel565h(fxl__span_t *s, int x, int n, const int be, const int depth)
{
    const ptrdiff_t e = (ptrdiff_t)x + n;
    uint8_t *p = s->row + 2 * e;
    uint32_t c0 = s->a[A_R], c1 = s->a[A_G], c2 = s->a[A_B], q = s->a[A_Q];
    ptrdiff_t i = -(ptrdiff_t)n;
#if FXL_DEPTH_BITS
    uint32_t z = s->a[A_Z];
    fxl__depth_t *dp = depth ? (fxl__depth_t *)s->drow + e : NULL;
    const int dtest = depth == 1 || s->depth_test, dwrite = depth == 1 || s->depth_write;
#endif
#if FXL_OVERDRAW_COUNT
    uint8_t *od = s->overdraw ? s->overdraw + e : NULL;
#endif
    (void)depth;
    s->written += (uint32_t)n;
    do {
        unsigned v565;
#if FXL_DEPTH_BITS
        if (depth) {
            const fxl__depth_t zz = FXL__ZSTORE(z);
            z += s->d[A_Z];
            if (dtest && zz >= dp[i]) {
                s->written--;   /* in memory: one register fewer in the loop (rare) */
                goto next;
            }
            if (dwrite)
                dp[i] = zz;
        }
#endif
        if (q - ((1u << 14) + 1u) < (1u << 31) - ((1u << 14) + 1u)) {
            const uint64_t inv = fxl__recip46w(q);
            const uint64_t t0 = c0 * inv, t1 = c1 * inv, t2 = c2 * inv;
            if (!((t0 | t1 | t2) >> 42))
                v565 = (unsigned)(((t0 >> 37) << 11) | ((t1 >> 36) << 5) | (t2 >> 37));
            else
                v565 = fxl__persp565_slow(c0, c1, c2, fxl__s32(q));
        } else {
            const int32_t qq = fxl__s32(q);
            v565 = fxl__persp565_slow(c0, c1, c2, qq < (1 << 14) ? (1 << 14) : qq);
        }
        fxl__store565(&p[2 * i], v565, be);
        FXL__ODINC(i);
#if FXL_DEPTH_BITS
    next:
#endif
        c0 += s->d[A_R]; c1 += s->d[A_G]; c2 += s->d[A_B]; q += s->d[A_Q];
    } while (++i < 0);
}
#endif

/* RGB565 perspective exact without texture: the generic exact kernel's pixels (one reciprocal
 * per pixel drawn, none for a pixel the depth test rejects), packed and stored as above. */
FXL__INLINE void fxl__kernel565g(fxl__span_t *s, int x, int n, const int be, const int depth)
{
    uint8_t *p = s->row + 2 * x;
    uint32_t c0 = s->a[A_R], c1 = s->a[A_G], c2 = s->a[A_B], q = s->a[A_Q];
    const uint32_t d0 = s->d[A_R], d1 = s->d[A_G], d2 = s->d[A_B], dq = s->d[A_Q];
    uint32_t skipped = 0;
    int i;
#if FXL__RTAB
    unsigned qb = 28;   /* bitlen(q) of the last pixel on the fast path */
#endif
#if FXL_DEPTH_BITS
    uint32_t z = s->a[A_Z];
    const uint32_t dz = s->d[A_Z];
    fxl__depth_t *dp = depth ? (fxl__depth_t *)s->drow + x : NULL;
    const int dtest = depth == 1 || s->depth_test, dwrite = depth == 1 || s->depth_write;
#endif
    (void)depth;
    for (i = 0; i < n; i++) {
        int32_t qq;
#if FXL_DEPTH_BITS
        if (depth) {
            fxl__depth_t zz = FXL__ZSTORE(z);
            z += dz;
            if (dtest && zz >= dp[i]) {
                skipped++;
                goto next;
            }
            if (dwrite)
                dp[i] = zz;
        }
#endif
        /* q in Q28, clamped to >= 2^14 (a w ratio of 16384 within one triangle):
         * inv = w / w_min in Q18 <= 2^32; |A q| <= 2^30, so products < 2^62. */
#if FXL__RTAB
        /* fast: q in [2^15, 2^29) (no clamp) and every A q in [0, 4 q) (so not negative):
         * t = A q inv < 2^48. bitlen(q) from the last pixel's: q changes little. */
        if (q - (1u << 15) < (1u << 29) - (1u << 15) && ((c0 | c1 | c2) >> 2) < q) {
            uint32_t iv, ih, il, u0, u1, u2;
            unsigned v565;
            while (q >> qb)
                qb++;
            while (!(q >> (qb - 1)))
                qb--;
            iv = fxl__recip46b(q, qb);
            ih = iv >> 16;
            il = iv & 0xFFFFu;
            u0 = fxl__pmul16(c0, ih, il);
            u1 = fxl__pmul16(c1, ih, il);
            u2 = fxl__pmul16(c2, ih, il);
            if ((u0 | u1 | u2) < (1u << 26))   /* t < 2^42: the top bits of t >> 34 */
                v565 = ((u0 >> 21) << 11) | ((u1 >> 20) << 5) | (u2 >> 21);
            else
                v565 = ((FXL__LVL16(u0) >> 3) << 11) | ((FXL__LVL16(u1) >> 2) << 5) | (FXL__LVL16(u2) >> 3);
            fxl__store565(p + 2 * i, v565, be);
        } else {
            qq = fxl__s32(q);
            if (qq < (1 << 14))
                qq = 1 << 14;
            fxl__store565(p + 2 * i, fxl__persp565_slow(c0, c1, c2, qq), be);
        }
#else
        qq = fxl__s32(q);
        if (qq < (1 << 14))
            qq = 1 << 14;
        {
            const uint64_t inv = fxl__recip46((uint32_t)qq);
            int64_t t0 = fxl__pmul(c0, inv), t1 = fxl__pmul(c1, inv), t2 = fxl__pmul(c2, inv);
            unsigned v565;
            if (((uint64_t)t0 | (uint64_t)t1 | (uint64_t)t2) < ((uint64_t)1 << 42))
                /* all three in [0, 2^42): the levels are t >> 34, their top bits t >> 37, 36 */
                v565 = (unsigned)(((uint64_t)t0 >> 37) << 11 | ((uint64_t)t1 >> 36) << 5 |
                                  ((uint64_t)t2 >> 37));
            else
                v565 = ((fxl__persp8(c0, inv) >> 3) << 11) | ((fxl__persp8(c1, inv) >> 2) << 5) |
                       (fxl__persp8(c2, inv) >> 3);
            fxl__store565(p + 2 * i, v565, be);
        }
#endif
#if FXL_OVERDRAW_COUNT
        if (s->overdraw)
            s->overdraw[x + i]++;
#endif
#if FXL_DEPTH_BITS
    next:
#endif
        c0 += d0; c1 += d1; c2 += d2; q += dq;
    }
    s->written += (uint32_t)n - skipped;
}

#if FXL__PX64
/* On 64-bit hosts both loops out of line, so that a span takes the length test alone before
 * the one it needs (tail calls: no saved registers for the test); the long-span loop's
 * function tests the ranges and hands failing spans to the other. */
#define FXL__KG(be, depth) \
    FXL__NOINLINE void fxl__k565g_##be##depth(fxl__span_t *s, int x, int n) \
    { fxl__kernel565h(s, x, n, be, depth); }
FXL__KG(0, 0) FXL__KG(1, 0)
#if FXL_DEPTH_BITS
FXL__KG(0, 1) FXL__KG(1, 1) FXL__KG(0, 2) FXL__KG(1, 2)
static void (*const fxl__k565g[2][3])(fxl__span_t *, int, int) = {
    { fxl__k565g_00, fxl__k565g_01, fxl__k565g_02 }, { fxl__k565g_10, fxl__k565g_11, fxl__k565g_12 }
};
#else
static void (*const fxl__k565g[2][1])(fxl__span_t *, int, int) = { { fxl__k565g_00 }, { fxl__k565g_10 } };
#endif
#undef FXL__KG
#endif
FXL__INLINE void fxl__kernel565p(fxl__span_t *s, int x, int n, const int be, const int depth)
{
#if FXL__PX64
    if (n >= FXL__PX64_MIN)
        fxl__k565x[be][depth](s, x, n);
    else
        fxl__k565g[be][depth](s, x, n);
#else
    fxl__kernel565g(s, x, n, be, depth);
#endif
}

/* Affine kernel: attributes step linearly. mode 0 affine, 1 perspective exact. */
FXL__INLINE void fxl__kernel(fxl__span_t *s, int x, int y, int n, const int fmt,
                             const int depth, const int tex, const int exact)
{
    if ((fmt == FXL_FMT_RGB565_LE || fmt == FXL_FMT_RGB565_BE) && !tex) {
        if (exact)
            fxl__kernel565p(s, x, n, fmt == FXL_FMT_RGB565_BE, depth);
        else
            fxl__kernel565(s, x, n, fmt == FXL_FMT_RGB565_BE, depth);
        return;
    }
    {
    uint8_t *row = s->row;
    uint32_t z = s->a[A_Z], dz = s->d[A_Z];
    uint32_t c0 = s->a[A_R], c1 = s->a[A_G], c2 = s->a[A_B];
    uint32_t d0 = s->d[A_R], d1 = s->d[A_G], d2 = s->d[A_B];
    uint32_t u = s->a[A_U], v = s->a[A_V], du = s->d[A_U], dv = s->d[A_V];
    uint32_t q = s->a[A_Q], dq = s->d[A_Q];
    uint32_t written = 0;
    int end = x + n;
#if FXL_DEPTH_BITS
    /* depth 1: test and write (the common case, flags constant); 2: as the state says */
    const int dtest = depth == 1 || s->depth_test, dwrite = depth == 1 || s->depth_write;
#endif
#if FXL_DEPTH_BITS
    fxl__depth_t *drow = (fxl__depth_t *)s->drow;
#endif
    (void)u; (void)v; (void)du; (void)dv; (void)q; (void)dq; (void)tex; (void)depth; (void)z;
    for (; x < end; x++) {
        unsigned r, g, b;
#if FXL_DEPTH_BITS
        if (depth) {
            fxl__depth_t zz = FXL__ZSTORE(z);
            if (dtest && zz >= drow[x])
                goto next;
            if (dwrite)
                drow[x] = zz;
        }
#endif
        if (exact) {
            /* q in Q28, clamped to >= 2^14 (a w ratio of 16384 within one triangle):
             * inv = w / w_min in Q18 <= 2^32; |A q| <= 2^30, so products < 2^62. */
            int32_t qq = fxl__s32(q);
            uint64_t inv;
            int64_t t;
            if (qq < (1 << 14))
                qq = 1 << 14;
            inv = fxl__recip46((uint32_t)qq);
            t = fxl__pmul(c0, inv);
            r = t <= 0 ? 0u : (unsigned)((t >> 18) > 0xFFFFFF ? 255 : (t >> 34) & 0xFF);
            t = fxl__pmul(c1, inv);
            g = t <= 0 ? 0u : (unsigned)((t >> 18) > 0xFFFFFF ? 255 : (t >> 34) & 0xFF);
            t = fxl__pmul(c2, inv);
            b = t <= 0 ? 0u : (unsigned)((t >> 18) > 0xFFFFFF ? 255 : (t >> 34) & 0xFF);
#if FXL_TEXTURE
            if (tex) {
                int32_t uu = fxl__sat32(fxl__asr64(fxl__pmul(u, inv), 18));
                int32_t vv = fxl__sat32(fxl__asr64(fxl__pmul(v, inv), 18));
                fxl_color_t tc;
                uu = uu > (1 << 30) ? (1 << 30) : uu < -(1 << 30) ? -(1 << 30) : uu;
                vv = vv > (1 << 30) ? (1 << 30) : vv < -(1 << 30) ? -(1 << 30) : vv;
                tc = fxl__sample(s->tex, uu, vv);
                r = fxl__mul255(r, FXL_RED(tc));
                g = fxl__mul255(g, FXL_GREEN(tc));
                b = fxl__mul255(b, FXL_BLUE(tc));
            }
#endif
        } else if ((fmt == FXL_FMT_RGB565_LE || fmt == FXL_FMT_RGB565_BE) && !tex) {
            /* straight from the accumulators: the same bits as packing (c >> 16) & 0xFF */
            unsigned v565 = ((c0 >> 8) & 0xF800u) | ((c1 >> 13) & 0x07E0u) | ((c2 >> 19) & 0x001Fu);
            if (fmt == FXL_FMT_RGB565_LE) {
                row[2 * x] = (uint8_t)v565;
                row[2 * x + 1] = (uint8_t)(v565 >> 8);
            } else {
                row[2 * x] = (uint8_t)(v565 >> 8);
                row[2 * x + 1] = (uint8_t)v565;
            }
            goto written;
        } else {
            r = (c0 >> 16) & 0xFFu;
            g = (c1 >> 16) & 0xFFu;
            b = (c2 >> 16) & 0xFFu;
#if FXL_TEXTURE
            if (tex) {
                int32_t uu = fxl__s32(u), vv = fxl__s32(v);
                fxl_color_t tc;
                uu = uu > (1 << 30) ? (1 << 30) : uu < -(1 << 30) ? -(1 << 30) : uu;
                vv = vv > (1 << 30) ? (1 << 30) : vv < -(1 << 30) ? -(1 << 30) : vv;
                tc = fxl__sample(s->tex, uu, vv);
                r = fxl__mul255(r, FXL_RED(tc));
                g = fxl__mul255(g, FXL_GREEN(tc));
                b = fxl__mul255(b, FXL_BLUE(tc));
            }
#endif
        }
        fxl__put(row, x, y, r, g, b, fmt);
    written:
#if FXL_OVERDRAW_COUNT
        if (s->overdraw)
            s->overdraw[x]++;
#endif
        written++;
#if FXL_DEPTH_BITS
    next:
#endif
        z += dz;
        c0 += d0; c1 += d1; c2 += d2;
        if (tex) { u += du; v += dv; }
        if (exact) q += dq;
    }
    s->written += written;
    }
}

#if FXL__COMPACT_KERNELS
/* The generic kernel's pixels with everything read at run time: format and perspective mode
 * from s->kmode; with FXL__KM_DEPTH the state's test and write flags say what the depth does
 * (the same as depth modes 1 and 2); the texture is NULL unless textured. */
#define FXL__KM_EXACT 16u
#define FXL__KM_DEPTH 32u
/* The exact mode's per-pixel values out of line, so that the span loop keeps few values live:
 * the reciprocal of q (Q28, clamped to >= 2^14: as in the generic kernel) and one channel
 * level (t = (A q) * inv clamped to [0, 255] levels). */
FXL__NOINLINE uint64_t fxl__kinv(uint32_t q)
{
    int32_t qq = fxl__s32(q);
    return fxl__recip46((uint32_t)(qq < (1 << 14) ? (1 << 14) : qq));
}
FXL__NOINLINE unsigned fxl__klevel(uint32_t c, uint64_t inv)
{
    int64_t t = fxl__pmul(c, inv);
    return t <= 0 ? 0u : (unsigned)((t >> 18) > 0xFFFFFF ? 255 : (t >> 34) & 0xFF);
}
#if FXL_TEXTURE
/* Texture sample modulating r, g, b (u, v: the accumulators, divided by q when exact). */
FXL__NOINLINE void fxl__ktex(const fxl__span_t *s, uint32_t u, uint32_t v, int exact,
                             uint64_t inv, unsigned *rgb)
{
    int32_t uu, vv;
    fxl_color_t tc;
    if (exact) {
        uu = fxl__sat32(fxl__asr64(fxl__pmul(u, inv), 18));
        vv = fxl__sat32(fxl__asr64(fxl__pmul(v, inv), 18));
    } else {
        uu = fxl__s32(u);
        vv = fxl__s32(v);
    }
    uu = uu > (1 << 30) ? (1 << 30) : uu < -(1 << 30) ? -(1 << 30) : uu;
    vv = vv > (1 << 30) ? (1 << 30) : vv < -(1 << 30) ? -(1 << 30) : vv;
    tc = fxl__sample(s->tex, uu, vv);
    rgb[0] = fxl__mul255(rgb[0], FXL_RED(tc));
    rgb[1] = fxl__mul255(rgb[1], FXL_GREEN(tc));
    rgb[2] = fxl__mul255(rgb[2], FXL_BLUE(tc));
}
#endif
static void fxl__kcompact(fxl__span_t *s, int x, int y, int n)
{
    uint8_t *row = s->row;
    const unsigned mode = s->kmode;
    const int fmt = (int)(mode & 15u), exact = FXL__PERSP && (mode & FXL__KM_EXACT) != 0;
    uint32_t c0 = s->a[A_R], c1 = s->a[A_G], c2 = s->a[A_B], q = s->a[A_Q];
#if FXL_TEXTURE
    uint32_t u = s->a[A_U], v = s->a[A_V];
#endif
#if FXL_DEPTH_BITS
    uint32_t z = s->a[A_Z];
    fxl__depth_t *drow = (mode & FXL__KM_DEPTH) ? (fxl__depth_t *)s->drow : NULL;
#endif
    uint32_t written = 0;
    const int end = x + n;
    for (; x < end; x++) {
        unsigned rgb[3];
        uint64_t inv = 0;
#if FXL_DEPTH_BITS
        if (drow) {
            fxl__depth_t zz = FXL__ZSTORE(z);
            if (s->depth_test && zz >= drow[x])
                goto next;
            if (s->depth_write)
                drow[x] = zz;
        }
#endif
        if (exact) {
            inv = fxl__kinv(q);
            rgb[0] = fxl__klevel(c0, inv);
            rgb[1] = fxl__klevel(c1, inv);
            rgb[2] = fxl__klevel(c2, inv);
        } else {
            rgb[0] = (c0 >> 16) & 0xFFu;
            rgb[1] = (c1 >> 16) & 0xFFu;
            rgb[2] = (c2 >> 16) & 0xFFu;
        }
#if FXL_TEXTURE
        if (s->tex)
            fxl__ktex(s, u, v, exact, inv, rgb);
#endif
        switch (fmt) {
#define FXL__KPUT(f) case f: fxl__put(row, x, y, rgb[0], rgb[1], rgb[2], f); break;
#if FXL_ENABLE_RGB565
        FXL__KPUT(FXL_FMT_RGB565_LE)
        FXL__KPUT(FXL_FMT_RGB565_BE)
#endif
#if FXL_ENABLE_RGB888
        FXL__KPUT(FXL_FMT_RGB888)
#endif
#if FXL_ENABLE_GRAY8
        FXL__KPUT(FXL_FMT_GRAY8)
#endif
#if FXL_ENABLE_GRAY4
        FXL__KPUT(FXL_FMT_GRAY4)
#endif
#if FXL_ENABLE_MONO1
        FXL__KPUT(FXL_FMT_MONO1)
#endif
#undef FXL__KPUT
        default: break;
        }
#if FXL_OVERDRAW_COUNT
        if (s->overdraw)
            s->overdraw[x]++;
#endif
        written++;
#if FXL_DEPTH_BITS
    next:
        z += s->d[A_Z];
#endif
        c0 += s->d[A_R]; c1 += s->d[A_G]; c2 += s->d[A_B];
#if FXL_TEXTURE
        u += s->d[A_U]; v += s->d[A_V];
#endif
        q += s->d[A_Q];
    }
    s->written += written;
}

/* The kernel of a triangle: the compact kernel, told the format and mode in the span (the
 * texture by s->tex); no table and no entry functions. */
#define FXL__KSELECT(sp, fmt, exact, tex, dmode) \
    ((sp)->kmode = (uint8_t)((unsigned)(fmt) | ((exact) ? FXL__KM_EXACT : 0u) | \
                             ((dmode) ? FXL__KM_DEPTH : 0u)), (void)(tex), fxl__kcompact)
#define FXL__KDEF_F(base, fmt)
#else
#define FXL__KDEF(name, fmt, depth, tex, exact) \
    static void name(fxl__span_t *s, int x, int y, int n) \
    { fxl__kernel(s, x, y, n, fmt, depth, tex, exact); }

#if FXL_DEPTH_BITS
#define FXL__KDEF_D(base, fmt, tex, exact) \
    FXL__KDEF(base##_n, fmt, 0, tex, exact) FXL__KDEF(base##_d, fmt, 1, tex, exact) \
    FXL__KDEF(base##_g, fmt, 2, tex, exact)
#define FXL__KROW_D(base) base##_n, base##_d, base##_g
#else
#define FXL__KDEF_D(base, fmt, tex, exact) FXL__KDEF(base##_n, fmt, 0, tex, exact)
#define FXL__KROW_D(base) base##_n, base##_n, base##_n
#endif
#if FXL_TEXTURE
#define FXL__KDEF_T(base, fmt, exact) \
    FXL__KDEF_D(base##_u, fmt, 0, exact) FXL__KDEF_D(base##_t, fmt, 1, exact)
#define FXL__KROW_T(base) { FXL__KROW_D(base##_u) }, { FXL__KROW_D(base##_t) }
#else
#define FXL__KDEF_T(base, fmt, exact) FXL__KDEF_D(base##_u, fmt, 0, exact)
#define FXL__KROW_T(base) { FXL__KROW_D(base##_u) }, { FXL__KROW_D(base##_u) }
#endif
#if FXL__PERSP
#define FXL__KDEF_F(base, fmt) FXL__KDEF_T(base##_a, fmt, 0) FXL__KDEF_T(base##_e, fmt, 1)
#define FXL__KROW_F(base) { { FXL__KROW_T(base##_a) }, { FXL__KROW_T(base##_e) } }
#else   /* nothing is interpolated that perspective could correct */
#define FXL__KDEF_F(base, fmt) FXL__KDEF_T(base##_a, fmt, 0)
#define FXL__KROW_F(base) { { FXL__KROW_T(base##_a) }, { FXL__KROW_T(base##_a) } }
#endif
#define FXL__KNONE { { { 0, 0, 0 }, { 0, 0, 0 } }, { { 0, 0, 0 }, { 0, 0, 0 } } }
#endif

#if FXL_ENABLE_RGB565
FXL__KDEF_F(fxl__k565le, FXL_FMT_RGB565_LE)
FXL__KDEF_F(fxl__k565be, FXL_FMT_RGB565_BE)
#define FXL__K565LE FXL__KROW_F(fxl__k565le)
#define FXL__K565BE FXL__KROW_F(fxl__k565be)
#else
#define FXL__K565LE FXL__KNONE
#define FXL__K565BE FXL__KNONE
#endif
#if FXL_ENABLE_RGB888
FXL__KDEF_F(fxl__k888, FXL_FMT_RGB888)
#define FXL__K888 FXL__KROW_F(fxl__k888)
#else
#define FXL__K888 FXL__KNONE
#endif
#if FXL_ENABLE_GRAY8
FXL__KDEF_F(fxl__kg8, FXL_FMT_GRAY8)
#define FXL__KG8 FXL__KROW_F(fxl__kg8)
#else
#define FXL__KG8 FXL__KNONE
#endif
#if FXL_ENABLE_GRAY4
FXL__KDEF_F(fxl__kg4, FXL_FMT_GRAY4)
#define FXL__KG4 FXL__KROW_F(fxl__kg4)
#else
#define FXL__KG4 FXL__KNONE
#endif
#if FXL_ENABLE_MONO1
FXL__KDEF_F(fxl__km1, FXL_FMT_MONO1)
#define FXL__KM1 FXL__KROW_F(fxl__km1)
#else
#define FXL__KM1 FXL__KNONE
#endif

#if !FXL__COMPACT_KERNELS
/* [format][exact][textured][depth: none, test+write, as the state says] */
static const fxl__kernel_fn fxl__kernels[FXL_FMT_COUNT][2][2][3] = {
    FXL__K565LE, FXL__K565BE, FXL__K888, FXL__KG8, FXL__KG4, FXL__KM1
};
#define FXL__KSELECT(sp, fmt, exact, tex, dmode) fxl__kernels[fmt][exact][tex][dmode]
#endif

/* ------------------------------------------------------------------ setup */
/* log2 of the internal units per pixel (FXL__SI is a power of two) */
#define FXL__LSI (FXL__SB == 0 ? 1 : FXL__SB)

/* The edge (x0, y0) -> (x1, y1), y0 < y1, at the centre of row py, which lies in
 * [y0, y1): x = ceil(num / den) with num = (x0 - HI) dy + (yc - y0) dx, den = SI dy.
 * On 64-bit hosts num (< 2^45) is divided as it is. On 32-bit cores, writing
 * x0 - HI = b SI + f (0 <= f < SI), num = b den + f dy + (yc - y0) dx, so
 * x = b + ceil(n' / den) with n' = f dy + (yc - y0) dx and the remainder is that of n'.
 * 0 <= yc - y0 < dy; when dy, |dx| < 2^15, |n'| < 2^8 2^15 + 2^30 < 2^31 (32-bit path),
 * otherwise |n'| < 2^30 + 2^44. The step SI dx / den always fits 32 bits (< 2^30). */
/* A 32 x 32-bit product widened to 64 bits, for the -Os set-ups below: without a long
 * multiply (FXL_MUL64 0, the Cortex-M0) the core's limb product (q16_mul64), which the
 * transform uses too, instead of libgcc's 64 x 64-bit __aeabi_lmul. The same value. */
#if FXL_MUL64 || FXL__WIDE
#define FXL__SMUL32(a, b) ((int64_t)(int32_t)(a) * (int32_t)(b))
#else
#define FXL__SMUL32(a, b) q16_mul64((int32_t)(a), (int32_t)(b))
#endif

#if FXL__SMALL_DIV && !FXL__WIDE
/* ceil(n / d) for 0 < d < 2^31 and |ceil(n / d)| < 2^31, and *err = ceil(n / d) d - n, in
 * [0, d): from C's quotient (truncated, through the one 64-bit division loop of divide.c)
 * and its remainder n - q d, which lies in (-d, d), so its low 32 bits are all of it.
 * floor(n / d) is -ceil(-n / d), with remainder n - floor(n / d) d = that err. */
FXL__NOINLINE int32_t fxl__ceil_err(int64_t n, int32_t d, int32_t *err)
{
    int32_t q = (int32_t)FXL__SDIV64(n, d);
    int32_t r = fxl__s32((uint32_t)n - (uint32_t)q * (uint32_t)d);
    if (r > 0) {
        q++;
        r -= d;
    }
    *err = -r;
    return q;
}
#endif

FXL__INLINE void fxl__edge_set(fxl__edge_t *e, int32_t x0, int32_t y0, int32_t x1, int32_t y1,
                              int py)
{
    int32_t dy = y1 - y0, dx = x1 - x0;        /* 0 < dy < 2^22, |dx| < 2^22 */
    int32_t den = (int32_t)FXL__SI * dy;       /* < 2^30 */
    int32_t yr = py * (int32_t)FXL__SI + (int32_t)FXL__HI - y0;   /* 0 <= yr < dy */
    int32_t xh = x0 - (int32_t)FXL__HI;
    int32_t step = (int32_t)FXL__SI * dx, sq;
#if FXL__WIDE
    {
        /* the quotients rounded up and down from C's (toward zero) and its remainder */
        const int64_t n = (int64_t)xh * dy + (int64_t)yr * dx;   /* < 2^45 */
        int64_t q = n / den, rm = n % den;     /* |q| < 2^14: within the guard band */
        if (rm > 0) {
            q++;
            rm -= den;
        }
        e->x = (int32_t)q;
        e->err = (int32_t)-rm;                 /* q den - n, in [0, den) */
        e->den = den;
        sq = step / den;
        rm = step % den;
        if (rm < 0) {
            sq--;
            rm += den;
        }
        e->q = sq;
        e->r = (int32_t)rm;                    /* step - sq den, in [0, den) */
        return;
    }
#elif FXL__SMALL_DIV
    {
        /* at -Os on cores without a divider: n' and the step each through fxl__ceil_err
         * (the same quotients and remainders as below, with one division routine) */
        const int32_t b = fxl__asr32(xh, FXL__LSI), f = xh - b * (int32_t)FXL__SI;
        e->x = b + fxl__ceil_err(FXL__SMUL32(yr, dx) + f * dy, den, &e->err);   /* f dy < 2^30 */
        e->den = den;
        e->q = -fxl__ceil_err(-(int64_t)step, den, &e->r);
        (void)sq;
        return;
    }
#else
    {
        int32_t b = fxl__asr32(xh, FXL__LSI), f = xh - b * (int32_t)FXL__SI, q;
        if (dy < (1 << 15) && dx < (1 << 15) && dx > -(1 << 15)) {
            int32_t n = f * dy + yr * dx;
            q = FXL__SDIV32(n, den);
            if (q * den < n)
                q++;
            e->err = q * den - n;
        } else {
            int64_t n = (int64_t)f * dy + (int64_t)yr * dx;
            int64_t q64 = fxl__ceil_div(n, den);
            q = (int32_t)q64;                  /* |q| < 2^15: within the guard band */
            e->err = (int32_t)(q64 * den - n);
        }
        e->x = b + q;
    }
#endif
    e->den = den;
    sq = FXL__SDIV32(step, den);
    if (sq * den > step)
        sq--;
    e->q = sq;
    e->r = step - sq * den;
}

static void fxl__edge_init(fxl__edge_t *e, int32_t x0, int32_t y0, int32_t x1, int32_t y1,
                           int py)
{
    fxl__edge_set(e, x0, y0, x1, y1, py);
}

static inline void fxl__edge_step(fxl__edge_t *e)
{
    e->x += e->q;
    e->err -= e->r;
    if (e->err < 0) {
        e->x++;
        e->err += e->den;
    }
}

/* max - min of three vertex colour channels (0..0xFFFF each) */
FXL__INLINE int32_t fxl__span3(int32_t a, int32_t b, int32_t c)
{
    int32_t lo = a < b ? a : b, hi = a < b ? b : a;
    lo = c < lo ? c : lo;
    hi = c > hi ? c : hi;
    return hi - lo;
}

/* Gradient fraction bits beyond an attribute's own units, per internal subpixel unit. */
#define FXL__GF 16

/* round(num * 2^GF / den) for den > 0 without overflow: |num| < 2^55, den < 2^45. Gradients
 * beyond 2^46 per unit (slivers under a subpixel wide) saturate there. */
static int64_t fxl__grad(int64_t num, int64_t den)
{
    int64_t q, r;
    const int64_t lim = (int64_t)1 << (46 - FXL__GF);
    if (num < ((int64_t)1 << 46) && num > -((int64_t)1 << 46))   /* one division */
        return FXL__SDIV64(num * ((int64_t)1 << FXL__GF) + (num >= 0 ? den / 2 : -den / 2), den);
    q = FXL__SDIV64(num, den);
    r = num - q * den;
    if (q >= lim || q <= -lim)
        return q > 0 ? ((int64_t)1 << 46) : -((int64_t)1 << 46);
    return q * ((int64_t)1 << FXL__GF) + FXL__SDIV64(r * ((int64_t)1 << FXL__GF) + (r >= 0 ? den / 2 : -den / 2), den);
}

/* Gradients through the reciprocal of the doubled area: on 32-bit cores, unless optimising
 * for size (the plain 64-bit divisions are less code). */
#if !FXL__WIDE && !defined(__OPTIMIZE_SIZE__)
#define FXL__RCP 1
#else
#define FXL__RCP 0
#endif

#if FXL__RCP
/* a b for |a|, |b| < 2^31 through the unsigned product */
static int64_t fxl__muls32(int32_t a, int32_t b)
{
    uint32_t ua = a < 0 ? 0u - (uint32_t)a : (uint32_t)a, ub = b < 0 ? 0u - (uint32_t)b : (uint32_t)b;
    int64_t p = (int64_t)fxl__mulu32x32(ua, ub);   /* < 2^62 */
    return (a < 0) != (b < 0) ? -p : p;
}

/* Division by one divisor c (0 < c < 2^32) through its reciprocal (Moller and Granlund,
 * "Improved division by invariant integers", 2011, algorithm 4): d = c 2^s normalised to
 * bit 31, v = floor((2^64 - 1) / d) - 2^32. Each 32-bit quotient digit then costs one
 * 32x32 -> 64 product and two corrections; the quotients are exact. */
typedef struct {
    uint32_t d, v;
    unsigned s;
} fxl__rcp_t;

/* (hi : lo) / d for hi < d, so that the quotient fits 32 bits: shift and subtract, the
 * remainder below d (one carry bit is all the extra precision the comparison needs). */
static uint32_t fxl__div64_32(uint32_t hi, uint32_t lo, uint32_t d)
{
    uint32_t q = 0;
    int i;
    for (i = 0; i < 32; i++) {
        uint32_t top = hi >> 31;
        hi = (hi << 1) | (lo >> 31);
        lo <<= 1;
        q <<= 1;
        if (top || hi >= d) {
            hi -= d;
            q |= 1u;
        }
    }
    return q;
}

/* (~d : 2^32 - 1) / d for d >= 2^31 (~d < d): fxl__div64_32's loop for this dividend, whose
 * low word shifts in a one at every step. With the remainder h < d, a step subtracts d exactly
 * when 2 h + 1 >= d, and the new remainder is 2 h + 1 - d or 2 h + 1. Here g = h + 1 (1 <= g
 * <= d, starting at 2^32 - d): a step subtracts when g > d / 2 (rounded down), and the new
 * g = 2 g - d or 2 g lies in 1..d, so it is exact modulo 2^32. Four steps a turn. */
static uint32_t fxl__rcp_v(uint32_t d)
{
    const uint32_t half = d >> 1;
    uint32_t g = 0u - d, q = 0;
    int i;
#define FXL__RCP_STEP() do { \
        if (g > half) { g = g * 2u - d; q = q * 2u + 1u; } \
        else { g *= 2u; q *= 2u; } \
    } while (0)
    for (i = 0; i < 8; i++) {
        FXL__RCP_STEP();
        FXL__RCP_STEP();
        FXL__RCP_STEP();
        FXL__RCP_STEP();
    }
#undef FXL__RCP_STEP
    return q;
}

static void fxl__rcp_init(fxl__rcp_t *r, uint32_t c)
{
    uint32_t d = c;
    unsigned s = 0;
    if (!(d & 0xFFFF0000u)) { d <<= 16; s += 16; }
    if (!(d & 0xFF000000u)) { d <<= 8; s += 8; }
    if (!(d & 0xF0000000u)) { d <<= 4; s += 4; }
    if (!(d & 0xC0000000u)) { d <<= 2; s += 2; }
    if (!(d & 0x80000000u)) { d <<= 1; s += 1; }
    r->d = d;
    r->v = fxl__rcp_v(d);
    r->s = s;
}

/* (u1 : u0) / d for u1 < d: the quotient digit, the remainder in *rem. */
static uint32_t fxl__div21(uint32_t u1, uint32_t u0, const fxl__rcp_t *r, uint32_t *rem)
{
    uint64_t p = fxl__mulu32x32(r->v, u1) + (((uint64_t)u1 << 32) | u0);   /* modulo 2^64 */
    uint32_t q1 = (uint32_t)(p >> 32) + 1u, q0 = (uint32_t)p;
    uint32_t rr = u0 - q1 * r->d;
    if (rr > q0) {
        q1--;
        rr += r->d;
    }
    if (rr >= r->d) {
        q1++;
        rr -= r->d;
    }
    *rem = rr;
    return q1;
}

/* floor(n / c) for n < 2^63: n 2^s has at most 95 bits, its top word below d. */
static uint64_t fxl__rcp_div(uint64_t n, const fxl__rcp_t *r)
{
    uint32_t n2 = r->s ? (uint32_t)(n >> (64 - r->s)) : 0u;
    uint64_t m = n << r->s;
    uint32_t rem, q1, q0;
    if (!n2 && (uint32_t)(m >> 32) < r->d) {   /* a quotient below 2^32: one digit */
        q1 = 0;
        rem = (uint32_t)(m >> 32);
    } else
        q1 = fxl__div21(n2, (uint32_t)(m >> 32), r, &rem);
    q0 = fxl__div21(rem, (uint32_t)m, r, &rem);
    return ((uint64_t)q1 << 32) | q0;
}
#endif

#if FXL_TEXTURE
static int32_t fxl__clamp30(int64_t v)
{
    return v > (1L << 30) ? (int32_t)(1L << 30) : v < -(1L << 30) ? -(int32_t)(1L << 30) : (int32_t)v;
}
#endif

/* The common RGB565 depth kernels inlined into the row loop (no call per row), except when
 * optimising for size: the two copies would double their code. */
#if FXL_ENABLE_RGB565 && FXL_DEPTH_BITS && !defined(__OPTIMIZE_SIZE__)
#define FXL__INLINE_565 1
#else
#define FXL__INLINE_565 0
#endif

/* tex_on and depth_on are constants at each call: 0 compiles a copy without any texture or
 * depth code. */
FXL__INLINE void fxl__raster_tri_body(fxl__region_t *rg, const fxl_tri_t *t, const int tex_on,
                                      const int depth_on)
{
    const fxl_vertex_t *vv[3];
    const fxl_object_t *obj = &rg->scene->objects[t->obj];
    const fxl_material_t *m = obj->material;
    int32_t X[3], Y[3];
    int32_t val[3][A_COUNT];       /* vertex values, |v| <= 2^30 */
    int64_t cross;
    int sgn;
    fxl__span_t sp;
    fxl__edge_t el, er;
    fxl__kernel_fn kern;
    int ys = t->y0 > rg->y0 ? t->y0 : rg->y0;
    int ye = t->y1 < rg->y1 ? t->y1 : rg->y1;
    int i, k, kend, py, exact = 0, subdiv = 0, textured = 0, use_depth = 0, long_left;
    int pybreak, ku;
    /* Planes in modular (uint64) arithmetic, GF fraction bits: the value at pixel (px, py)
     * is bits GF..GF+31 of pc + pgx px + pgy py (the rounding half is in pc). At a covered
     * pixel the value is in range, so its residue is the value itself. */
    uint64_t pc[A_COUNT], pgx[A_COUNT], pgy[A_COUNT];
#if !FXL__WIDE
    uint64_t gs[2][A_COUNT];       /* gsx, gsy of the attributes that vary (bits of vary) */
    unsigned vary = 0;
#endif
    uint32_t base[A_COUNT], tested = 0;
#if FXL__INLINE_565
    int inl;
#endif
    if (ys >= ye || t->x1 <= rg->x0 || t->x0 >= rg->x1)
        return;
    for (i = 0; i < 3; i++) {
        vv[i] = &rg->r->verts[t->v[i]];
        X[i] = vv[i]->sx * (int32_t)FXL__K;    /* |X|, |Y| <= 2^21 */
        Y[i] = vv[i]->sy * (int32_t)FXL__K;
    }
    cross = (int64_t)(X[1] - X[0]) * (Y[2] - Y[0]) - (int64_t)(X[2] - X[0]) * (Y[1] - Y[0]);
    if (cross == 0)
        return;
    sgn = cross > 0 ? 1 : -1;
    if (cross < 0)
        cross = -cross;
    long_left = sgn > 0;   /* v1 right of the long edge v0 -> v2 */

#if !FXL_DEPTH_BITS
    (void)depth_on;
#endif
#if FXL_DEPTH_BITS
    use_depth = depth_on && rg->depth != NULL && (m->state.depth_test || m->state.depth_write);
#endif
#if FXL_TEXTURE
    textured = tex_on && m->texture != NULL;
#else
    (void)tex_on;
#endif
    sp.tex = textured ? m->texture : NULL;
    if (m->state.persp != FXL_PERSP_AFFINE &&
        (vv[0]->cw != vv[1]->cw || vv[0]->cw != vv[2]->cw) && (textured || FXL__SMOOTH(m))) {
        /* Screen-linear interpolation is within e = (r - 1) R / 4 of the perspective-correct
         * value, r = w_max / w_min, R = the attribute's range over the triangle (the weights
         * 1/w_i / sum differ from the affine ones by at most (r - 1) / 2 in sum). When that
         * is below 1/8 colour level and 1/16 texel, the triangle is drawn affine: the result
         * is the perspective-correct one to within the output's quantization. */
        int32_t wmin = vv[0]->cw, wmax = vv[0]->cw;
        int64_t rc = 0, rt = 0;
        for (i = 1; i < 3; i++) {
            if (vv[i]->cw < wmin) wmin = vv[i]->cw;
            if (vv[i]->cw > wmax) wmax = vv[i]->cw;
        }
        if (FXL__SMOOTH(m)) {
            int32_t sr = fxl__span3(vv[0]->r, vv[1]->r, vv[2]->r);
            int32_t sg = fxl__span3(vv[0]->g, vv[1]->g, vv[2]->g);
            int32_t sb = fxl__span3(vv[0]->b, vv[1]->b, vv[2]->b);
            if (sg > sr) sr = sg;
            if (sb > sr) sr = sb;
            rc = sr;   /* the largest channel range, in levels */
        }
#if FXL_TEXTURE
        if (textured) {
            int64_t lo[2], hi[2];
            lo[0] = hi[0] = vv[0]->u;
            lo[1] = hi[1] = vv[0]->v;
            for (i = 1; i < 3; i++) {
                if (vv[i]->u < lo[0]) lo[0] = vv[i]->u;
                if (vv[i]->u > hi[0]) hi[0] = vv[i]->u;
                if (vv[i]->v < lo[1]) lo[1] = vv[i]->v;
                if (vv[i]->v > hi[1]) hi[1] = vv[i]->v;
            }
            rt = (((hi[0] - lo[0]) * m->texture->width) >> 16) + 1;
            if ((((hi[1] - lo[1]) * m->texture->height) >> 16) + 1 > rt)
                rt = (((hi[1] - lo[1]) * m->texture->height) >> 16) + 1;
        }
#endif
        if (2 * rc < 4 * rt)
            rc = 2 * rt;
        /* (w_max - w_min) 2 R <= w_min; 2^32 * 2^16 at most */
        if (wmin <= 0 || ((int64_t)wmax - wmin) * 2 * rc > (int64_t)wmin) {
            if (m->state.persp == FXL_PERSP_EXACT)
                exact = 1;
            else
                subdiv = 1;
        }
    }

    /* Vertex values. */
    {
        int32_t wmin = vv[0]->cw;
        int32_t q[3];
        for (i = 1; i < 3; i++)
            if (vv[i]->cw < wmin)
                wmin = vv[i]->cw;
        for (i = 0; i < 3; i++) {
            const fxl_vertex_t *p = vv[i];
            int32_t c[3];
            if (!(exact || subdiv) || (p->cw == wmin && wmin > 0))
                q[i] = 1 << 28;
#if FXL__RCP
            else if (wmin > 0)   /* 0 < wmin <= cw: wmin 2^28 / cw < 2^32 without a 64-bit division */
                q[i] = (int32_t)fxl__div64_32((uint32_t)wmin >> 4, (uint32_t)wmin << 28, (uint32_t)p->cw);
#endif
            else
                q[i] = (int32_t)FXL__SDIV64((int64_t)wmin << 28, p->cw > 0 ? p->cw : 1);
            val[i][A_Z] = p->sz;
            /* levels 0..255: 8.16 plus the bias, within [2^15, 255 * 2^16 + 2^15] */
            if (!FXL__SMOOTH(m)) {
                c[0] = ((int32_t)FXL_RED(m->color) << 16) + (int32_t)FXL__C_BIAS;
                c[1] = ((int32_t)FXL_GREEN(m->color) << 16) + (int32_t)FXL__C_BIAS;
                c[2] = ((int32_t)FXL_BLUE(m->color) << 16) + (int32_t)FXL__C_BIAS;
            } else {
                c[0] = ((int32_t)p->r << 16) + (int32_t)FXL__C_BIAS;
                c[1] = ((int32_t)p->g << 16) + (int32_t)FXL__C_BIAS;
                c[2] = ((int32_t)p->b << 16) + (int32_t)FXL__C_BIAS;
            }
            if (exact || subdiv) {
                for (k = 0; k < 3; k++)
                    val[i][A_R + k] = (int32_t)(((int64_t)c[k] * q[i]) >> 28);
            } else {
                val[i][A_R] = c[0];
                val[i][A_G] = c[1];
                val[i][A_B] = c[2];
            }
#if FXL_TEXTURE
            if (textured) {
                int64_t tu = fxl__clamp30((int64_t)p->u * m->texture->width);
                int64_t tv = fxl__clamp30((int64_t)p->v * m->texture->height);
                if (exact || subdiv) {
                    tu = fxl__asr64(tu * q[i], 28);
                    tv = fxl__asr64(tv * q[i], 28);
                }
                val[i][A_U] = (int32_t)tu;
                val[i][A_V] = (int32_t)tv;
            } else
#endif
            {
                val[i][A_U] = 0;
                val[i][A_V] = 0;
            }
            val[i][A_Q] = q[i];
        }
    }
    /* depth and colour always (a constant one has zero gradients), u, v, q when used */
    kend = !FXL__PLANES ? 0 : (textured || exact || subdiv) ? A_COUNT : A_U;
    /* per row beyond depth and colour: u, v when textured (all for subdivision, which
     * rewrites a[]), q when perspective */
    ku = (textured || subdiv) ? A_U : A_Q;
    {
        int64_t dy2 = (int64_t)(Y[2] - Y[0]) * sgn, dy1 = (int64_t)(Y[1] - Y[0]) * sgn;
        int64_t dx1 = (int64_t)(X[1] - X[0]) * sgn, dx2 = (int64_t)(X[2] - X[0]) * sgn;
        const int64_t half = cross / 2;
#if FXL__RCP
        /* the doubled area below 2^32 (triangles under ~32,000 px at 8 subpixel bits): one
         * reciprocal, then each gradient without a 64-bit division */
        const int small = cross < ((int64_t)1 << 32);
        int have_rcp = 0;
        fxl__rcp_t rcp;
#endif
#if FXL__WIDE
        /* HI - X0, HI - Y0 as modular multipliers */
        const uint64_t ox = (uint64_t)(int64_t)((int32_t)FXL__HI - X[0]);
        const uint64_t oy = (uint64_t)(int64_t)((int32_t)FXL__HI - Y[0]);
#endif
        /* the attributes that may vary: flat colours are constant unless scaled by q */
        const unsigned want = (use_depth ? 1u << A_Z : 0u) |
                              (FXL__SMOOTH(m) || exact || subdiv ? 7u << A_R : 0u) |
                              (textured ? 3u << A_U : 0u) | (exact || subdiv ? 1u << A_Q : 0u);
#if defined(__OPTIMIZE_SIZE__)
        for (k = 0; k < A_COUNT; k++)   /* constant until shown otherwise: a[] keeps v0's value */
            sp.a[k] = (uint32_t)val[0][k];
        /* no loop: a loop of zero stores is compiled into a call to memset, 166 bytes of libc
         * on the Cortex-M0 that the minimal configuration has no other use for */
        sp.d[A_Z] = sp.d[A_R] = sp.d[A_G] = sp.d[A_B] = sp.d[A_U] = sp.d[A_V] = sp.d[A_Q] = 0;
#else
        for (k = 0; k < A_COUNT; k++) {   /* constant until shown otherwise: a[] keeps v0's value */
            sp.a[k] = (uint32_t)val[0][k];
            sp.d[k] = 0;
        }
#endif
        for (k = 0; k < kend; k++) {
            int64_t d1, d2, gsx, gsy;
            pc[k] = ((uint64_t)(int64_t)val[0][k] << FXL__GF) + ((uint64_t)1 << (FXL__GF - 1));
            pgx[k] = pgy[k] = 0;
            if (!(want & (1u << k)))
                continue;
            d1 = (int64_t)val[1][k] - val[0][k];
            d2 = (int64_t)val[2][k] - val[0][k];
            if (d1 == 0 && d2 == 0)
                continue;
            {
                /* |d| < 2^31, |dX|, |dY| < 2^23: numerators < 2^55 */
                int64_t nx, ny;
                const int64_t fast = (int64_t)1 << 46;
#if FXL__RCP
                if (d1 == (int32_t)d1 && d2 == (int32_t)d2) {   /* 32x32 products, no library call */
                    nx = fxl__muls32((int32_t)d1, (int32_t)dy2) - fxl__muls32((int32_t)d2, (int32_t)dy1);
                    ny = fxl__muls32((int32_t)d2, (int32_t)dx1) - fxl__muls32((int32_t)d1, (int32_t)dx2);
                } else
#endif
                {
                    nx = d1 * dy2 - d2 * dy1;
                    ny = d2 * dx1 - d1 * dx2;
                }
                if (nx < fast && nx > -fast && ny < fast && ny > -fast) {   /* one division each */
#if FXL__RCP
                    if (small) {   /* |n| 2^GF + half < 2^62: floor through the reciprocal */
                        uint64_t qx, qy;
                        if (!have_rcp) {
                            fxl__rcp_init(&rcp, (uint32_t)cross);
                            have_rcp = 1;
                        }
                        qx = fxl__rcp_div(((uint64_t)(nx >= 0 ? nx : -nx) << FXL__GF) + (uint64_t)half, &rcp);
                        qy = fxl__rcp_div(((uint64_t)(ny >= 0 ? ny : -ny) << FXL__GF) + (uint64_t)half, &rcp);
                        gsx = nx >= 0 ? (int64_t)qx : -(int64_t)qx;
                        gsy = ny >= 0 ? (int64_t)qy : -(int64_t)qy;
                    } else
#endif
                    {
                        gsx = FXL__SDIV64(nx * ((int64_t)1 << FXL__GF) + (nx >= 0 ? half : -half), cross);
                        gsy = FXL__SDIV64(ny * ((int64_t)1 << FXL__GF) + (ny >= 0 ? half : -half), cross);
                    }
                } else {
                    gsx = fxl__grad(nx, cross);
                    gsy = fxl__grad(ny, cross);
                }
            }
            /* the step (gsx SI + 2^(GF-1)) >> GF, formed without the product: SI divides
             * 2^(GF-1), and |gsx| (up to 2^61 for slivers with no pixel centre) would overflow it */
            sp.d[k] = (uint32_t)fxl__sat32(fxl__asr64(gsx + ((int64_t)1 << (FXL__GF - 1 - FXL__LSI)),
                                                      FXL__GF - FXL__LSI));
            /* the plane through vertex 0 at pixel centres: value(px, py) =
             * v0 + gsx (px SI + HI - X0) + gsy (py SI + HI - Y0), with the rounding half */
            pgx[k] = (uint64_t)gsx * (uint64_t)FXL__SI;
            pgy[k] = (uint64_t)gsy * (uint64_t)FXL__SI;
#if FXL__WIDE
            pc[k] += (uint64_t)gsx * ox + (uint64_t)gsy * oy;
#else   /* the offsets from vertex 0 are applied where the left edge starts */
            gs[0][k] = (uint64_t)gsx;
            gs[1][k] = (uint64_t)gsy;
            vary |= 1u << k;
#endif
        }
    }

    kern = FXL__KSELECT(&sp, rg->format, exact, textured,
                        !use_depth ? 0 : m->state.depth_test && m->state.depth_write ? 1 : 2);
    if (!kern)
        return;
#if FXL__INLINE_565
    inl = exact || textured || !use_depth || !m->state.depth_test || !m->state.depth_write ? 0 :
          rg->format == FXL_FMT_RGB565_BE ? 1 : rg->format == FXL_FMT_RGB565_LE ? 2 : 0;
    if (inl)
        fxl__span_prep565(&sp);
#endif
    sp.depth_test = m->state.depth_test;
    sp.depth_write = m->state.depth_write;
    sp.written = 0;

    /* Edges: the long one v0 -> v2, the short ones v0 -> v1 then v1 -> v2, the lower one from
     * the first row whose centre is at or below v1 (row pybreak). */
    pybreak = (int)fxl__asr32(Y[1] - (int32_t)FXL__HI + (int32_t)FXL__SI - 1, FXL__LSI);
    {
        fxl__edge_t *elong = long_left ? &el : &er, *eshort = long_left ? &er : &el;
#if FXL__WIDE
        /* the plane evaluated at each drawn row's start: two products per attribute */
#define FXL__ROWV(k) (sp.a[k] = (uint32_t)((pc[k] + pgy[k] * upy + pgx[k] * uxe) >> FXL__GF))
#else
        /* acc: the plane at (el.x, py), kept by additions only (no 64-bit product per row):
         * from row to row the left edge moves by el.q or el.q + 1 pixels, so acc gains st0
         * or st1; exact in modular arithmetic, so the same bits as the products. */
        uint64_t acc[A_COUNT], st0[A_COUNT], st1[A_COUNT];
        int setl = 1;   /* the left edge (re)starts at this row: acc from the products */
#define FXL__ROWV(k) (sp.a[k] = (uint32_t)((xe == xl ? acc[k] : acc[k] + pgx[k] * uxl) >> FXL__GF))
#endif
        fxl__edge_init(elong, X[0], Y[0], X[2], Y[2], ys);
        if (ys < pybreak)
            fxl__edge_init(eshort, X[0], Y[0], X[1], Y[1], ys);
        else
            fxl__edge_init(eshort, X[1], Y[1], X[2], Y[2], ys);
        for (py = ys; py < ye; py++) {
            int xl, xr, xe, xs, xend;
            if (py > ys) {
#if !FXL__WIDE
                int32_t xprev = el.x;
#endif
                fxl__edge_step(elong);
                if (py == pybreak) {
                    fxl__edge_init(eshort, X[1], Y[1], X[2], Y[2], py);
#if !FXL__WIDE
                    setl = !long_left;   /* the left edge starts again */
#endif
                } else
                    fxl__edge_step(eshort);
#if !FXL__WIDE
                if (!setl) {
                    const uint64_t *stp = el.x - xprev == el.q ? st0 : st1;
                    for (k = 0; k < kend; k++)
                        acc[k] += stp[k];
                }
#endif
            }
#if !FXL__WIDE
            if (setl) {
                /* el.x SI + HI - X0 and py SI + HI - Y0 < 2^24, el.q SI < 2^31 in magnitude */
                for (k = 0; k < kend; k++) {
                    acc[k] = pc[k];
                    st0[k] = st1[k] = 0;
                    if (vary & (1u << k)) {
                        acc[k] += gs[0][k] * (uint64_t)(int64_t)(el.x * (int32_t)FXL__SI + (int32_t)FXL__HI - X[0]) +
                                  gs[1][k] * (uint64_t)(int64_t)(py * (int32_t)FXL__SI + (int32_t)FXL__HI - Y[0]);
                        st0[k] = pgy[k] + gs[0][k] * (uint64_t)(int64_t)(el.q * (int32_t)FXL__SI);
                        st1[k] = st0[k] + pgx[k];
                    }
                }
                setl = 0;
            }
#endif
            xl = el.x;
            xr = er.x;
            xs = xl > rg->x0 ? xl : rg->x0;
            xend = xr < rg->x1 ? xr : rg->x1;
            if (xs >= xend)
                continue;
            xe = xl > 0 ? xl : 0;
            {
                uint32_t off = (uint32_t)(xs - xe);
                int rowy = py - rg->band_y0;
#if FXL__WIDE
                const uint64_t upy = (uint64_t)(int64_t)py, uxe = (uint64_t)(int64_t)xe;
#else
                const uint64_t uxl = (uint64_t)(int64_t)(xe - xl);   /* xl < 0: the plane at 0 */
#endif
                /* bits GF..GF+31 of the sum: the low word of the floor shift, either sign */
                if (FXL__PLANES) {   /* otherwise a[] keeps the constant values */
                    FXL__ROWV(A_Z);
                    FXL__ROWV(A_R);
                    FXL__ROWV(A_G);
                    FXL__ROWV(A_B);
                }
                for (k = ku; k < kend; k++)
                    FXL__ROWV(k);
#undef FXL__ROWV
                if (subdiv)
                    for (k = 0; k < A_COUNT; k++)
                        base[k] = sp.a[k];
                if (off)   /* the region starts right of the row's first pixel on screen */
                    for (k = 0; k < kend; k++)
                        sp.a[k] += off * sp.d[k];
                if (FXL__FMT_IS(rg->format, FXL_FMT_MONO1, FXL_ENABLE_MONO1))
                    sp.row = rg->color + (uint32_t)(rowy >> 3) * rg->stride;
                else
                    sp.row = rg->color + (uint32_t)rowy * rg->stride;
#if FXL_DEPTH_BITS
                sp.drow = use_depth ? (void *)((fxl__depth_t *)rg->depth + (uint32_t)rowy * rg->width)
                                    : NULL;
#else
                sp.drow = NULL;
#endif
#if FXL_OVERDRAW_COUNT
                sp.overdraw = rg->r->overdraw ? rg->r->overdraw + (uint32_t)py * rg->width : NULL;
#endif
                tested += (uint32_t)(xend - xs);
                if (!subdiv) {
#if FXL__INLINE_565
                    /* the common kernels: inline on 32-bit cores (no call per row), on
                     * 64-bit hosts out of line with their steps prepared per triangle */
                    if (inl == 1)
                        fxl__kernel565r(&sp, xs, xend - xs, 1);
                    else if (inl == 2)
                        fxl__kernel565r(&sp, xs, xend - xs, 0);
                    else
#endif
                    kern(&sp, xs, py, xend - xs);
                } else {
                    /* Segments [xe + j L, xe + (j + 1) L): exact values at both ends. */
                    int x = xs;
                    while (x < xend) {
                        int seg0 = xe + ((x - xe) / FXL_SUBDIV_SPAN) * FXL_SUBDIV_SPAN;
                        int seg1 = seg0 + FXL_SUBDIV_SPAN;
                        int last = seg1 < xr ? seg1 : xr - 1;
                        int len = last - seg0;
                        int runend = seg1 < xend ? seg1 : xend;
                        uint32_t pa[A_COUNT], pb[A_COUNT];
                        uint32_t saved[A_COUNT];
                        int32_t qa, qb;
                        uint64_t ia, ib;
                        for (k = 0; k < A_COUNT; k++) {
                            pa[k] = base[k] + (uint32_t)(seg0 - xe) * sp.d[k];
                            pb[k] = base[k] + (uint32_t)(last - xe) * sp.d[k];
                        }
                        qa = fxl__s32(pa[A_Q]);
                        qb = fxl__s32(pb[A_Q]);
                        qa = qa < (1 << 14) ? (1 << 14) : qa;
                        qb = qb < (1 << 14) ? (1 << 14) : qb;
                        ia = FXL__UDIV64((uint64_t)1 << 46, qa);
                        ib = FXL__UDIV64((uint64_t)1 << 46, qb);
                        for (k = A_R; k <= A_V; k++) {
                            int64_t va = fxl__asr64((int64_t)fxl__s32(pa[k]) * (int64_t)ia, 18);
                            int64_t vb = fxl__asr64((int64_t)fxl__s32(pb[k]) * (int64_t)ib, 18);
                            int64_t lo = k <= A_B ? 0 : -(1L << 30);
                            int64_t hi = k <= A_B ? (255L << 16) + FXL__C_BIAS : (1L << 30);
                            va = va < lo ? lo : va > hi ? hi : va;
                            vb = vb < lo ? lo : vb > hi ? hi : vb;
                            saved[k] = sp.d[k];
                            sp.d[k] = len > 0 ? (uint32_t)(int32_t)FXL__SDIV64(vb - va, len) : 0u;
                            sp.a[k] = (uint32_t)(int32_t)va + (uint32_t)(x - seg0) * sp.d[k];
                        }
                        sp.a[A_Z] = pa[A_Z] + (uint32_t)(x - seg0) * sp.d[A_Z];
                        kern(&sp, x, py, runend - x);
                        for (k = A_R; k <= A_V; k++)
                            sp.d[k] = saved[k];
                        x = runend;
                    }
                }
            }
        }
    }
    rg->r->stats.pixels_tested += tested;
    rg->r->stats.pixels_written += sp.written;
    rg->r->stats.tris_drawn++;
}

/* Without any attribute plane (FXL__PLANES 0: no depth, flat colours, no textures, as in
 * `make size`'s minimal) at -Os, the body above reduces to its edges and rows: every pixel
 * of a triangle takes the material colour, perspective never applies and every covered pixel
 * is written. This is that body without its arrays and planes: the same edges, rows, pixels
 * and statistics. */
#if !FXL__PLANES && defined(__OPTIMIZE_SIZE__) && !FXL_OVERDRAW_COUNT
#define FXL__FLAT_OS 1
#else
#define FXL__FLAT_OS 0
#endif
#if FXL__FLAT_OS
FXL__NOINLINE void fxl__edge_next(fxl__edge_t *e)
{
    fxl__edge_step(e);
}
static void fxl__edge_vv(fxl__edge_t *e, const fxl_vertex_t *a, const fxl_vertex_t *b, int py)
{
    fxl__edge_set(e, a->sx * (int32_t)FXL__K, a->sy * (int32_t)FXL__K, b->sx * (int32_t)FXL__K,
                  b->sy * (int32_t)FXL__K, py);
}
FXL__INLINE void fxl__raster_flat(fxl__region_t *rg, const fxl_tri_t *t)
{
    const fxl_color_t c = rg->scene->objects[t->obj].material->color;
    const unsigned cr = FXL_RED(c), cg = FXL_GREEN(c), cb = FXL_BLUE(c), fmt = rg->format;
    const fxl_vertex_t *v0 = &rg->r->verts[t->v[0]], *v1 = &rg->r->verts[t->v[1]],
                       *v2 = &rg->r->verts[t->v[2]];
    const int32_t X0 = v0->sx * (int32_t)FXL__K, Y0 = v0->sy * (int32_t)FXL__K;
    const int32_t X1 = v1->sx * (int32_t)FXL__K, Y1 = v1->sy * (int32_t)FXL__K;
    const int32_t X2 = v2->sx * (int32_t)FXL__K, Y2 = v2->sy * (int32_t)FXL__K;
    const int ys = t->y0 > rg->y0 ? t->y0 : rg->y0;
    const int ye = t->y1 < rg->y1 ? t->y1 : rg->y1;
    const int pybreak = (int)fxl__asr32(Y1 - (int32_t)FXL__HI + (int32_t)FXL__SI - 1, FXL__LSI);
    fxl__edge_t el, er, *elong = &el, *eshort = &er;
    uint32_t tested = 0;
    int64_t cross;
    int py = ys;
    if (ys >= ye || t->x1 <= rg->x0 || t->x0 >= rg->x1)
        return;
    cross = FXL__SMUL32(X1 - X0, Y2 - Y0) - FXL__SMUL32(X2 - X0, Y1 - Y0);
    if (cross == 0)
        return;
    if (cross < 0) {
        elong = &er;
        eshort = &el;
    }
    fxl__edge_vv(elong, v0, v2, ys);
    fxl__edge_vv(eshort, ys < pybreak ? v0 : v1, ys < pybreak ? v1 : v2, ys);
    for (;;) {
        int x = el.x > rg->x0 ? el.x : rg->x0;
        const int xend = er.x < rg->x1 ? er.x : rg->x1;
        if (x < xend) {
            uint8_t *row;
            tested += (uint32_t)(xend - x);
            if (FXL__FMT_IS(fmt, FXL_FMT_MONO1, FXL_ENABLE_MONO1))
                row = rg->color + (uint32_t)((py - rg->band_y0) >> 3) * rg->stride;
            else
                row = rg->color + (uint32_t)(py - rg->band_y0) * rg->stride;
            switch (fmt) {
#define FXL__FPUT(f) case f: for (; x < xend; x++) fxl__put(row, x, py, cr, cg, cb, f); break;
#if FXL_ENABLE_RGB565
            FXL__FPUT(FXL_FMT_RGB565_LE)
            FXL__FPUT(FXL_FMT_RGB565_BE)
#endif
#if FXL_ENABLE_RGB888
            FXL__FPUT(FXL_FMT_RGB888)
#endif
#if FXL_ENABLE_GRAY8
            FXL__FPUT(FXL_FMT_GRAY8)
#endif
#if FXL_ENABLE_GRAY4
            FXL__FPUT(FXL_FMT_GRAY4)
#endif
#if FXL_ENABLE_MONO1
            case FXL_FMT_MONO1: fxl__mono_span(row, x, xend, py, fxl__luma(cr, cg, cb)); break;
#endif
#undef FXL__FPUT
            default: break;
            }
        }
        if (++py >= ye)
            break;
        fxl__edge_next(elong);
        if (py == pybreak)
            fxl__edge_vv(eshort, v1, v2, py);
        else
            fxl__edge_next(eshort);
    }
    rg->r->stats.pixels_tested += tested;
    rg->r->stats.pixels_written += tested;
    rg->r->stats.tris_drawn++;
}
#endif

/* ------------------------------------------------------------------ small triangles */
/* Triangles whose vertex coordinates differ by less than 2^14 internal units in x and y (64 px
 * at 8 subpixel bits), untextured, take a set-up of their own (-O2 only; subdivided ones on
 * 64-bit hosts only): the general body's values, bit for bit, in straight-line code. The doubled area is below
 * 2^29 and every edge fits the 32-bit DDA start; attribute differences are below 2^30, so a
 * gradient numerator is below 2^45 and always takes the single division; the plane of each
 * attribute is built once, without the arrays, loops and range checks of the general body.
 * On 32-bit cores (FXL__WIDE 0) the same planes come from 32-bit products only: numerators
 * from 30 x 15-bit products, the quotients through the area's reciprocal as there, the row
 * planes by additions and, where an edge starts, by 64 x 15-bit products built from three
 * 32-bit ones (the offsets from vertex 0 of a pixel on an edge and of a row's centre are below
 * 2^14 + SI in magnitude, an edge's offset left of the screen below 2^13 px). */
#if !defined(__OPTIMIZE_SIZE__)
#define FXL__SMALL 1
#else
#define FXL__SMALL 0
#endif

#if FXL__SMALL
#define FXL__SMALL_LIM ((int32_t)1 << 14)

#if !FXL__WIDE
/* One attribute's plane as the general body builds it on 32-bit cores: gsx, gsy (sx, sy) rounded
 * half away from zero through the reciprocal of the doubled area, c = the value at vertex 0
 * with the rounding half, gx, gy = gsx SI, gsy SI; the value at pixel (px, py) is bits
 * GF..GF+31 of c + gsx (px SI + HI - X0) + gsy (py SI + HI - Y0) (modulo 2^64). acc holds it
 * at the left edge's pixel of the current row, st what acc gains when that edge moves by its
 * quotient step (st + gx for one pixel more). */
typedef struct {
    uint64_t c, gx, gy, sx, sy, acc, st;
} fxl__splane_t;

/* a b exactly for |a| <= 2^30, |b| < 2^15: two 32-bit products */
FXL__INLINE int64_t fxl__mul30x15(int32_t a, int32_t b)
{
    int32_t hi = fxl__asr32(a, 16) * b;              /* |.| < 2^14 2^15 */
    int32_t lo = (int32_t)((uint32_t)a & 0xFFFFu) * b;   /* |.| < 2^16 2^15 */
    return (int64_t)(((uint64_t)(int64_t)hi << 16) + (uint64_t)(int64_t)lo);
}

/* g m modulo 2^64 for |m| < 2^15: three 32-bit products */
FXL__INLINE uint64_t fxl__mulm15(uint64_t g, int32_t m)
{
    uint32_t lo = (uint32_t)g, hi = (uint32_t)(g >> 32);
    int32_t ph = (int32_t)(lo >> 16) * m, pl = (int32_t)(lo & 0xFFFFu) * m;
    return ((uint64_t)(hi * (uint32_t)m) << 32) + ((uint64_t)(int64_t)ph << 16) + (uint64_t)(int64_t)pl;
}

FXL__INLINE uint32_t fxl__splane(fxl__splane_t *p, int32_t a0, int32_t a1, int32_t a2,
                                 int32_t dx1, int32_t dy1, int32_t dx2, int32_t dy2,
                                 const fxl__rcp_t *rcp, uint64_t half)
{
    int32_t d1 = a1 - a0, d2 = a2 - a0;
    int64_t gsx = 0, gsy = 0;
    if (d1 | d2) {   /* a constant attribute has zero gradients (half < the area) */
        int64_t nx = fxl__mul30x15(d1, dy2) - fxl__mul30x15(d2, dy1);   /* < 2^45 */
        int64_t ny = fxl__mul30x15(d2, dx1) - fxl__mul30x15(d1, dx2);
        /* |n| 2^GF + half < 2^62: floor through the reciprocal, the sign applied after */
        uint64_t qx = fxl__rcp_div(((uint64_t)(nx >= 0 ? nx : -nx) << FXL__GF) + half, rcp);
        uint64_t qy = fxl__rcp_div(((uint64_t)(ny >= 0 ? ny : -ny) << FXL__GF) + half, rcp);
        gsx = nx >= 0 ? (int64_t)qx : -(int64_t)qx;
        gsy = ny >= 0 ? (int64_t)qy : -(int64_t)qy;
    }
    p->sx = (uint64_t)gsx;
    p->sy = (uint64_t)gsy;
    p->gx = (uint64_t)gsx << FXL__LSI;
    p->gy = (uint64_t)gsy << FXL__LSI;
    p->c = ((uint64_t)(int64_t)a0 << FXL__GF) + ((uint64_t)1 << (FXL__GF - 1));
    return (uint32_t)fxl__sat32(fxl__asr64(gsx + ((int64_t)1 << (FXL__GF - 1 - FXL__LSI)), FXL__GF - FXL__LSI));
}
#endif

/* The general body's perspective bound (w_max - w_min) 2 R > w_min for 0 < w_min <= w_max, R
 * <= 255: in 32 bits when the difference is below 2^22. */
FXL__INLINE int fxl__wbound(int32_t wmin, int32_t wmax, int32_t sr)
{
#if FXL__WIDE
    return ((int64_t)wmax - wmin) * 2 * sr > (int64_t)wmin;
#else
    uint32_t dw = (uint32_t)wmax - (uint32_t)wmin, k = 2u * (uint32_t)sr;
    return dw < (1u << 22) ? dw * k > (uint32_t)wmin : (uint64_t)dw * k > (uint64_t)(uint32_t)wmin;
#endif
}

/* q = w_min 2^28 / w for 0 < w_min < w (the general body's quotient) */
FXL__INLINE int32_t fxl__qdiv(int32_t wmin, int32_t w)
{
#if FXL__WIDE
    return (int32_t)(((int64_t)wmin << 28) / w);
#else
    return (int32_t)fxl__div64_32((uint32_t)wmin >> 4, (uint32_t)wmin << 28, (uint32_t)w);
#endif
}

/* q = w_min / w in Q28 at each vertex whose w is not w_min (0 < w_min) */
FXL__INLINE void fxl__small_q(const fxl_vertex_t *v0, const fxl_vertex_t *v1, const fxl_vertex_t *v2,
                              int32_t *q0, int32_t *q1, int32_t *q2)
{
    int32_t wmin = v0->cw;
    if (v1->cw < wmin) wmin = v1->cw;
    if (v2->cw < wmin) wmin = v2->cw;
    if (v0->cw != wmin)
        *q0 = fxl__qdiv(wmin, v0->cw);
    if (v1->cw != wmin)
        *q1 = fxl__qdiv(wmin, v1->cw);
    if (v2->cw != wmin)
        *q2 = fxl__qdiv(wmin, v2->cw);
}

/* The small set-ups' perspective bound (the general body's, textures aside): -1 when the
 * triangle is for the general body (subdivision, or a w <= 0), 1 when it is drawn exact, with
 * q = w_min / w in Q28 (1 at the vertex of least w) in q0..q2, 0 when affine is exact enough
 * (q stays 1; with q0 NULL q is left to the caller). uni: one colour at the three vertices,
 * so a colour range of 0. */
FXL__INLINE int fxl__small_persp(const fxl_material_t *m, const fxl_vertex_t *v0,
                                 const fxl_vertex_t *v1, const fxl_vertex_t *v2, const int flat,
                                 const int uni, int32_t *q0, int32_t *q1, int32_t *q2)
{
    int32_t wmin = v0->cw, wmax = v0->cw, sr = 0, sg, sb;
    if (m->state.persp == FXL_PERSP_AFFINE || flat || (v0->cw == v1->cw && v0->cw == v2->cw))
        return 0;
    if (uni && v0->cw > 0 && v1->cw > 0 && v2->cw > 0)
        return 0;   /* one colour, w_min > 0: the bound below decides so, without w_min and w_max */
    if (v1->cw < wmin) wmin = v1->cw;
    if (v1->cw > wmax) wmax = v1->cw;
    if (v2->cw < wmin) wmin = v2->cw;
    if (v2->cw > wmax) wmax = v2->cw;
    if (!uni) {
        /* 64-bit hosts: the bound grows with R, so red's range alone often decides it (the
         * others are needed only when it does not, and only with w_min > 0, where R counts) */
        sr = fxl__span3(v0->r, v1->r, v2->r);
        if (!FXL__WIDE || (wmin > 0 && !fxl__wbound(wmin, wmax, sr))) {
            sg = fxl__span3(v0->g, v1->g, v2->g);
            sb = fxl__span3(v0->b, v1->b, v2->b);
            if (sg > sr) sr = sg;
            if (sb > sr) sr = sb;
        }
    }
    if (wmin > 0 && (uni || !fxl__wbound(wmin, wmax, sr)))
        return 0;
    if (m->state.persp != FXL_PERSP_EXACT || wmin <= 0)
        return -1;
    if (q0)   /* else the caller forms them later (fxl__small_q) */
        fxl__small_q(v0, v1, v2, q0, q1, q2);
    return 1;
}

/* c q >> 28 for a colour c = (2 L + 1) 2^15 (level L <= 255 with its bias) and 0 < q <= 2^28:
 * floor((2 L + 1) q / 2^13) from q's two parts on 32-bit cores, each product below 2^24. */
FXL__INLINE int32_t fxl__cq(int32_t c, int32_t q)
{
#if FXL__WIDE
    return (int32_t)(((int64_t)c * q) >> 28);
#else
    uint32_t l = (uint32_t)c >> 15, uq = (uint32_t)q;
    return (int32_t)(l * (uq >> 13) + ((l * (uq & 0x1FFFu)) >> 13));
#endif
}

#if FXL__WIDE
/* The same bound for a material in subdivision mode (64-bit hosts): 2 when the triangle is to
 * be subdivided, with q0..q2 as for the exact mode, 0 when affine is exact enough, -1 for a
 * w <= 0 (the general body). */
FXL__INLINE int fxl__small_persp_s(const fxl_material_t *m, const fxl_vertex_t *v0,
                                   const fxl_vertex_t *v1, const fxl_vertex_t *v2, const int flat,
                                   const int uni, int32_t *q0, int32_t *q1, int32_t *q2)
{
    int32_t wmin = v0->cw, wmax = v0->cw, sr = 0, sg, sb;
    if (flat || (v0->cw == v1->cw && v0->cw == v2->cw))
        return 0;
    if (uni && v0->cw > 0 && v1->cw > 0 && v2->cw > 0)
        return 0;   /* as in fxl__small_persp */
    if (v1->cw < wmin) wmin = v1->cw;
    if (v1->cw > wmax) wmax = v1->cw;
    if (v2->cw < wmin) wmin = v2->cw;
    if (v2->cw > wmax) wmax = v2->cw;
    if (!uni) {   /* red's range first, as in fxl__small_persp */
        sr = fxl__span3(v0->r, v1->r, v2->r);
        if (wmin > 0 && !fxl__wbound(wmin, wmax, sr)) {
            sg = fxl__span3(v0->g, v1->g, v2->g);
            sb = fxl__span3(v0->b, v1->b, v2->b);
            if (sg > sr) sr = sg;
            if (sb > sr) sr = sb;
        }
    }
    if (wmin > 0 && (uni || !fxl__wbound(wmin, wmax, sr)))
        return 0;
    if (wmin <= 0)
        return -1;
    (void)m;
    if (v0->cw != wmin)
        *q0 = fxl__qdiv(wmin, v0->cw);
    if (v1->cw != wmin)
        *q1 = fxl__qdiv(wmin, v1->cw);
    if (v2->cw != wmin)
        *q2 = fxl__qdiv(wmin, v2->cw);
    return 2;
}

/* 64-bit hosts. The planes are built where the triangle's first non-empty row starts (a
 * triangle that covers no pixel centre builds none), attributes that do not vary over the
 * triangle get none, and the rows are walked by a copy of the row loop per combination of
 * planes and kernel (fxl__srows): each plane is kept at the left edge's pixel of the row and
 * stepped by additions as the edge moves (what the general body computes by products per row,
 * the same bits: modular arithmetic), the RGB565 kernels inlined. */
typedef struct {
    fxl__region_t *rg;
    fxl__kernel_fn kern;
    fxl__edge_t el, er;              /* at row py (the rows step them) */
    const fxl_vertex_t *v1, *v2;     /* the lower short edge, from row pybreak */
    int py, ye, pybreak, long_left;
    uint8_t depth_test, depth_write;
#if FXL__COMPACT_KERNELS
    uint8_t kmode;                   /* FXL__KSELECT's */
#endif
    /* the plane of attribute k: its value at (el.x, py) is bits GF..GF+31 of acc[k]; gx, gy
     * its gradients per pixel, modulo 2^64 */
    uint64_t acc[A_COUNT], gx[A_COUNT], gy[A_COUNT];
    uint32_t a[A_COUNT], d[A_COUNT]; /* values of the constant attributes; steps per pixel */
} fxl__srow_t;

/* fxl__edge_step as an always-inline copy for the 64-bit small set-up: in its large function
 * gcc's inlining limits left the shared one out of line (a call per row; measured), and
 * forcing the shared one would change the other paths' code. */
FXL__INLINE void fxl__wedge_step(fxl__edge_t *e)
{
    int32_t x = e->x + e->q, err = e->err - e->r;
    if (err < 0) {
        x++;
        err += e->den;
    }
    FXL__OPAQUE(x);   /* two stores: gcc's SLP vectorizer packed x and err into a vector register */
    e->x = x;
    e->err = err;
}

/* One attribute's plane as the general body builds it: gsx, gsy rounded half away from zero
 * (numerators below 2^45), the value at pixel centre (px, py) v0 + gsx (px SI + HI - X0) +
 * gsy (py SI + HI - Y0) with the rounding half, here at the row's left edge pixel (mx, my: its
 * offsets from vertex 0). An attribute that does not vary takes the same formulas, with no
 * test of its own: zero numerators give zero gradients (half < the area) and acc = base.
 * The step per pixel is the general body's (gsx SI + 2^(GF-1)) >> GF, without the product
 * (SI divides 2^(GF-1), and |gsx|, up to 2^61 for slivers with no pixel centre, cannot
 * overflow this way) and without its saturation to 32 bits, which cannot act on a pixel:
 * the step is only ever multiplied by the distance between two pixel centres of one row that
 * lie in the triangle (the span's pixels, the row's first pixel on screen, the segment ends
 * of the subdivision mode; a one-pixel row adds it after its pixel), where the plane's values
 * lie between its vertex values, so |step| <= their range + 1 < 2^31 (depth below 2^30,
 * colours below 2^24, q at most 2^28): saturated or not, the same bits. */
FXL__INLINE void fxl__wplane(fxl__srow_t *w, const int k, int32_t a0, int32_t a1, int32_t a2,
                             int64_t dx1, int64_t dy1, int64_t dx2, int64_t dy2, int64_t cross,
                             int64_t half, uint64_t mx, uint64_t my)
{
    const int64_t d1 = (int64_t)a1 - a0, d2 = (int64_t)a2 - a0;
    const uint64_t base = ((uint64_t)(int64_t)a0 << FXL__GF) + ((uint64_t)1 << (FXL__GF - 1));
    const int64_t nx = d1 * dy2 - d2 * dy1, ny = d2 * dx1 - d1 * dx2;   /* < 2^45 */
    const int64_t gsx = (nx * ((int64_t)1 << FXL__GF) + (nx >= 0 ? half : -half)) / cross;
    const int64_t gsy = (ny * ((int64_t)1 << FXL__GF) + (ny >= 0 ? half : -half)) / cross;
    w->gx[k] = (uint64_t)gsx * (uint64_t)FXL__SI;
    w->gy[k] = (uint64_t)gsy * (uint64_t)FXL__SI;
    w->acc[k] = base + (uint64_t)gsx * mx + (uint64_t)gsy * my;
    w->d[k] = (uint32_t)fxl__asr64(gsx + ((int64_t)1 << (FXL__GF - 1 - FXL__LSI)), FXL__GF - FXL__LSI);
}

/* The three vertices have one colour: r, g, b (and clip after them, masked off) compared as
 * one 32-bit word each. */
typedef char fxl__rgb_adjacent[offsetof(fxl_vertex_t, clip) == offsetof(fxl_vertex_t, r) + 3 ? 1 : -1];
/* the exact colours below take FXL__C_BIAS as half a level of 8.16 */
typedef char fxl__cbias_half[FXL__C_BIAS == (1L << 15) ? 1 : -1];
FXL__INLINE int fxl__rgb_same(const fxl_vertex_t *v0, const fxl_vertex_t *v1,
                              const fxl_vertex_t *v2)
{
    static const uint8_t mb[4] = { 0xFF, 0xFF, 0xFF, 0 };
    uint32_t mask, c0, c1, c2;
    memcpy(&mask, mb, 4);
    memcpy(&c0, &v0->r, 4);
    memcpy(&c1, &v1->r, 4);
    memcpy(&c2, &v2->r, 4);
    return (((c0 ^ c1) | (c0 ^ c2)) & mask) == 0;
}

/* Subdivision mode, one row of a small triangle: the general body's segments [xe + j L,
 * xe + (j + 1) L) of the row (L = FXL_SUBDIV_SPAN, xe = max(xl, 0)), each with the colours
 * divided by q at its first pixel and at its last one in the triangle, last = min(xe + (j + 1)
 * L, xr - 1), clamped to the level range, stepped by their difference over last - first
 * (truncated: the values stay between the ends), depth linear; the span [x, xend) drawn by
 * the affine kernel segment by segment. sp->a holds the planes at xe (depth, colours, q), st
 * their steps per pixel; the colour steps in sp->d are the segments' own afterwards. The
 * values are those of the general body, bit for bit: the same operations on the same
 * operands (|A q| < 2^31, 2^46 / q <= 2^32: products below 2^63; the clamped values and their
 * differences fit 32 bits, so a 32-bit division gives the same quotient). */
#if defined(__GNUC__)
#define FXL__SLIKELY(c) __builtin_expect(!!(c), 1)
#else
#define FXL__SLIKELY(c) (c)
#endif
FXL__INLINE int32_t fxl__sdivq(uint32_t c, uint64_t inv)
{
    const int64_t v = fxl__asr64((int64_t)fxl__s32(c) * (int64_t)inv, 18);
    const int64_t hi = (255L << 16) + FXL__C_BIAS;
    if (FXL__SLIKELY((uint64_t)v <= (uint64_t)hi))   /* in range: one test */
        return (int32_t)v;
    return v < 0 ? 0 : (int32_t)hi;
}
FXL__INLINE uint64_t fxl__sinvq(uint32_t q)
{
    int32_t qq = fxl__s32(q);
    qq = qq < (1 << 14) ? (1 << 14) : qq;
    return ((uint64_t)1 << 46) / (uint64_t)qq;
}
/* One segment: z..q the planes at xe, o and o1 the offsets from xe of its first pixel and of
 * its last one in the triangle (len = o1 - o), m that of x, where its n pixels start. */
FXL__INLINE void fxl__sseg(fxl__span_t *sp, const fxl__srow_t *w, uint32_t z, uint32_t r,
                           uint32_t g, uint32_t b, uint32_t q, uint32_t o, int len, uint32_t mx,
                           int x, int n, int py, const int depth, const int inl)
{
    const uint32_t *const st = w->d;
    const uint32_t m = mx - o;
    const uint64_t ia = fxl__sinvq(q + o * st[A_Q]);
    const int32_t ra = fxl__sdivq(r + o * st[A_R], ia), ga = fxl__sdivq(g + o * st[A_G], ia);
    const int32_t ba = fxl__sdivq(b + o * st[A_B], ia);
    if (len > 0) {
        const uint32_t o1 = o + (uint32_t)len;
        const uint64_t ib = fxl__sinvq(q + o1 * st[A_Q]);
        const int32_t rb = fxl__sdivq(r + o1 * st[A_R], ib), gb = fxl__sdivq(g + o1 * st[A_G], ib);
        const int32_t bb = fxl__sdivq(b + o1 * st[A_B], ib);
        if (len == 1) {   /* the division by 1 (two pixels, the most common span after one) */
            sp->d[A_R] = (uint32_t)(rb - ra);
            sp->d[A_G] = (uint32_t)(gb - ga);
            sp->d[A_B] = (uint32_t)(bb - ba);
        } else {
            sp->d[A_R] = (uint32_t)((rb - ra) / len);
            sp->d[A_G] = (uint32_t)((gb - ga) / len);
            sp->d[A_B] = (uint32_t)((bb - ba) / len);
        }
    } else
        sp->d[A_R] = sp->d[A_G] = sp->d[A_B] = 0;
    sp->a[A_R] = (uint32_t)ra + m * sp->d[A_R];
    sp->a[A_G] = (uint32_t)ga + m * sp->d[A_G];
    sp->a[A_B] = (uint32_t)ba + m * sp->d[A_B];
    if (depth)
        sp->a[A_Z] = z + mx * st[A_Z];
#if FXL__INLINE_565
    /* spans of at most FXL_SUBDIV_SPAN pixels: the 32-bit loop (the pairs' loop gives the
     * same bits) */
    if (inl == 1 && n == 1)   /* one pixel: the loop's, inline */
        fxl__kernel565n(sp, x, 1, 1, 1);
    else if (inl == 2 && n == 1)
        fxl__kernel565n(sp, x, 1, 0, 1);
    else if (inl == 1)
        fxl__kernel565n(sp, x, n, 1, 1);
    else if (inl == 2)
        fxl__kernel565n(sp, x, n, 0, 1);
    else
#endif
    w->kern(sp, x, py, n);
    (void)inl;
}
FXL__INLINE void fxl__ssegs(fxl__span_t *sp, const fxl__srow_t *w, int xe, int x, int xend,
                            int xr, int py, const int depth, const int inl)
{
    const uint32_t z = sp->a[A_Z], r = sp->a[A_R], g = sp->a[A_G], b = sp->a[A_B], q = sp->a[A_Q];
    if (x == xe && xend - xe <= FXL_SUBDIV_SPAN) {   /* one segment from xe: nearly every row */
        const int len = xr - 1 - xe < FXL_SUBDIV_SPAN ? xr - 1 - xe : FXL_SUBDIV_SPAN;
        fxl__sseg(sp, w, z, r, g, b, q, 0, len, 0, x, xend - x, py, depth, inl);
        return;
    }
    do {
        const uint32_t o = (uint32_t)(x - xe) / FXL_SUBDIV_SPAN * FXL_SUBDIV_SPAN;   /* x >= xe */
        const int seg0 = xe + (int)o, seg1 = seg0 + FXL_SUBDIV_SPAN;
        const int last = seg1 < xr ? seg1 : xr - 1;
        const int n = (seg1 < xend ? seg1 : xend) - x;
        fxl__sseg(sp, w, z, r, g, b, q, o, last - seg0, (uint32_t)(x - xe), x, n, py, depth, inl);
        x += n;
    } while (x < xend);
}

/* The rows py..ye-1 of a small triangle from its first non-empty row. depth: the depth plane
 * is in use; vc: the colour planes; ex: q (1 the exact kernels, 2 subdivision: fxl__ssegs);
 * inl: the RGB565 kernel with depth test and write inlined, 1 big-endian, 2 little-endian (3,
 * 4: the exact ones), 0 the kernel called. */
FXL__INLINE void fxl__srows(fxl__srow_t *w, const int depth, const int vc, const int ex,
                            const int inl)
{
    fxl__region_t *const rg = w->rg;
    /* the edges stepped in place (local copies measured slower: spilled); w's other fields
     * are read where they are used (kept in w, not copied) */
    fxl__edge_t *const el = &w->el, *const er = &w->er;
    int py = w->py;
    const int rx0 = rg->x0, rx1 = rg->x1;
    const int mono = !inl && FXL__FMT_IS(rg->format, FXL_FMT_MONO1, FXL_ENABLE_MONO1);
    const uint32_t stride = rg->stride;
    uint8_t *const color = rg->color;
    const int band_y0 = rg->band_y0;
    /* row pointers of row py, stepped from row to row (MONO1: its page, from py) */
    uint8_t *crow = mono ? color : color + (uint32_t)(py - band_y0) * stride;
    const uint32_t cstep = mono ? 0u : stride;
#if FXL_DEPTH_BITS
    fxl__depth_t *drow = depth ? (fxl__depth_t *)rg->depth + (uint32_t)(py - band_y0) * rg->width : NULL;
    const uint32_t width = rg->width;
#endif
    uint64_t acc[A_COUNT], st[A_COUNT];
    const uint64_t *const gx = w->gx, *const gy = w->gy;
    fxl__span_t sp;
    uint32_t tested = 0;
    /* the constants, zero steps where the kernel can see them (the RGB565 kernels called
     * with inl read neither u, v, the texture nor the depth flags) */
    if (!inl) {
        sp.a[A_U] = sp.a[A_V] = 0;
        sp.d[A_U] = sp.d[A_V] = 0;
        sp.tex = NULL;
        sp.depth_test = w->depth_test;
        sp.depth_write = w->depth_write;
    }
    sp.a[A_Z] = w->a[A_Z];
    sp.d[A_Z] = depth ? w->d[A_Z] : 0u;
    if (vc) {
        sp.d[A_R] = w->d[A_R];
        sp.d[A_G] = w->d[A_G];
        sp.d[A_B] = w->d[A_B];
    } else {
        sp.a[A_R] = w->a[A_R];
        sp.a[A_G] = w->a[A_G];
        sp.a[A_B] = w->a[A_B];
        sp.d[A_R] = sp.d[A_G] = sp.d[A_B] = 0;
    }
    sp.a[A_Q] = w->a[A_Q];
    sp.d[A_Q] = ex ? w->d[A_Q] : 0u;
    sp.written = 0;
#if FXL__COMPACT_KERNELS
    sp.kmode = w->kmode;
#endif
/* OP(k) for each plane in use */
#define FXL__WALL(OP) do { \
        if (depth) OP(A_Z); \
        if (vc) { OP(A_R); OP(A_G); OP(A_B); } \
        if (ex) OP(A_Q); \
    } while (0)
    /* st: what acc gains when the left edge steps by its quotient (st + gx for one more);
     * the products kept in scalar registers (FXL__OPAQUE): gcc's vectorizer formed them in
     * SSE2, which has no 64-bit multiply (three 32-bit products and shifts per pair, more
     * instructions than two scalar products) */
#define FXL__WINIT(k) do { \
        acc[k] = w->acc[k]; \
        st[k] = gy[k] + gx[k] * (uint64_t)(int64_t)el->q; \
        FXL__OPAQUE(st[k]); \
    } while (0)
    FXL__WALL(FXL__WINIT);
#undef FXL__WINIT
    rg->r->stats.tris_drawn++;   /* here, apart from the other two counts (gcc packed the three) */
    for (;;) {
        const int xl = el->x;
        const int xs = xl > rx0 ? xl : rx0, xend = er->x < rx1 ? er->x : rx1;
        if (xs < xend) {
            const int n = xend - xs;
            /* the plane at the row's first pixel on screen, x = max(xl, 0), then stepped to
             * the region's first pixel */
#define FXL__WOFF(k) (sp.a[k] += off * sp.d[k])
            if (xl >= 0) {
#define FXL__WA(k) (sp.a[k] = (uint32_t)(acc[k] >> FXL__GF))
                FXL__WALL(FXL__WA);
#undef FXL__WA
                if (ex != 2 && xs != xl) {   /* subdivision: from xe (fxl__ssegs) */
                    const uint32_t off = (uint32_t)(xs - xl);
                    FXL__WALL(FXL__WOFF);
                }
            } else {
                const uint64_t m0 = (uint64_t)(int64_t)-xl;   /* < 2^14: the guard band */
#define FXL__WA(k) (sp.a[k] = (uint32_t)((acc[k] + gx[k] * m0) >> FXL__GF))
                FXL__WALL(FXL__WA);
#undef FXL__WA
                if (ex != 2 && xs != 0) {
                    const uint32_t off = (uint32_t)xs;
                    FXL__WALL(FXL__WOFF);
                }
            }
#undef FXL__WOFF
            sp.row = mono ? color + (uint32_t)((py - band_y0) >> 3) * stride : crow;
#if FXL_DEPTH_BITS
            sp.drow = drow;
#else
            sp.drow = NULL;
#endif
#if FXL_OVERDRAW_COUNT
            sp.overdraw = rg->r->overdraw ? rg->r->overdraw + (uint32_t)py * rg->width : NULL;
#endif
            tested += (uint32_t)n;
            if (ex == 2)
                fxl__ssegs(&sp, w, xl > 0 ? xl : 0, xs, xend, er->x, py, depth, inl);
            else
#if FXL__INLINE_565
            if (inl == 1 && !vc)   /* one colour: the pairs would gain nothing */
                fxl__kernel565n(&sp, xs, n, 1, 1);
            else if (inl == 2 && !vc)
                fxl__kernel565n(&sp, xs, n, 0, 1);
            else if (inl == 1)
                fxl__kernel565(&sp, xs, n, 1, 1);
            else if (inl == 2)
                fxl__kernel565(&sp, xs, n, 0, 1);
#if FXL__PX64
            else if (inl == 3 && n == 1)   /* one pixel: the short loop's, inline */
                fxl__kernel565h(&sp, xs, 1, 1, 1);
            else if (inl == 4 && n == 1)
                fxl__kernel565h(&sp, xs, 1, 0, 1);
            else if (inl >= 3 && n == 2) {   /* two: the same, twice, values stepped between */
                fxl__kernel565h(&sp, xs, 1, inl == 3, 1);
                sp.a[A_Z] += sp.d[A_Z];
                sp.a[A_R] += sp.d[A_R];
                sp.a[A_G] += sp.d[A_G];
                sp.a[A_B] += sp.d[A_B];
                sp.a[A_Q] += sp.d[A_Q];
                fxl__kernel565h(&sp, xs + 1, 1, inl == 3, 1);
            }
#endif
            else if (inl == 3)
                fxl__kernel565p(&sp, xs, n, 1, 1);
            else if (inl == 4)
                fxl__kernel565p(&sp, xs, n, 0, 1);
            else
#endif
            w->kern(&sp, xs, py, n);
        }
        if (++py >= w->ye)
            break;
        crow += cstep;
#if FXL_DEPTH_BITS
        if (depth)
            drow += width;
#endif
        /* the edges: the long one steps, the short one starts again at row pybreak */
        if (py != w->pybreak || w->long_left) {
            int32_t x, err;   /* the left edge's, stored once (FXL__OPAQUE) */
            if (py != w->pybreak)
                fxl__wedge_step(er);
            else
                fxl__edge_set(er, w->v1->sx * (int32_t)FXL__K, w->v1->sy * (int32_t)FXL__K,
                              w->v2->sx * (int32_t)FXL__K, w->v2->sy * (int32_t)FXL__K, py);
            /* the left edge steps by q or q + 1 pixels: acc gains st or st + gx */
            x = el->x + el->q;
            err = el->err - el->r;
#define FXL__WST(k) (acc[k] += st[k])
            FXL__WALL(FXL__WST);
#undef FXL__WST
            if (err < 0) {
                x++;
                err += el->den;
#define FXL__WST(k) (acc[k] += gx[k])
                FXL__WALL(FXL__WST);
#undef FXL__WST
            }
            FXL__OPAQUE(x);
            el->x = x;
            el->err = err;
        } else {   /* the left edge starts again: acc moves by one row and the edge's jump */
            const int32_t x0 = el->x;
            uint64_t jump;
            fxl__wedge_step(er);
            fxl__edge_set(el, w->v1->sx * (int32_t)FXL__K, w->v1->sy * (int32_t)FXL__K,
                          w->v2->sx * (int32_t)FXL__K, w->v2->sy * (int32_t)FXL__K, py);
            jump = (uint64_t)(int64_t)(el->x - x0);
#define FXL__WST(k) do { \
        uint64_t j_ = gy[k] + gx[k] * jump; \
        FXL__OPAQUE(j_); \
        acc[k] += j_; \
        st[k] = gy[k] + gx[k] * (uint64_t)(int64_t)el->q; \
        FXL__OPAQUE(st[k]); \
    } while (0)
            FXL__WALL(FXL__WST);
#undef FXL__WST
        }
    }
#undef FXL__WALL
    FXL__OPAQUE(tested);   /* two adds (gcc packed the pair into a vector register) */
    rg->r->stats.pixels_tested += tested;
    rg->r->stats.pixels_written += sp.written;
}

#define FXL__SROWS(name, depth, vc, ex, inl) \
    FXL__NOINLINE void name(fxl__srow_t *w) { fxl__srows(w, depth, vc, ex, inl); }
#if FXL_DEPTH_BITS
FXL__SROWS(fxl__srows_d, 1, 0, 0, 0)
FXL__SROWS(fxl__srows_dc, 1, 1, 0, 0)
FXL__SROWS(fxl__srows_dce, 1, 1, 1, 0)
#if FXL__INLINE_565
FXL__SROWS(fxl__srows_d1, 1, 0, 0, 1)
FXL__SROWS(fxl__srows_d2, 1, 0, 0, 2)
FXL__SROWS(fxl__srows_dc1, 1, 1, 0, 1)
FXL__SROWS(fxl__srows_dc2, 1, 1, 0, 2)
FXL__SROWS(fxl__srows_dce3, 1, 1, 1, 3)
FXL__SROWS(fxl__srows_dce4, 1, 1, 1, 4)
FXL__SROWS(fxl__srows_dcs1, 1, 1, 2, 1)
FXL__SROWS(fxl__srows_dcs2, 1, 1, 2, 2)
#endif
FXL__SROWS(fxl__srows_dcs, 1, 1, 2, 0)
#endif
FXL__SROWS(fxl__srows_n, 0, 0, 0, 0)
FXL__SROWS(fxl__srows_nc, 0, 1, 0, 0)
FXL__SROWS(fxl__srows_nce, 0, 1, 1, 0)
FXL__SROWS(fxl__srows_ncs, 0, 1, 2, 0)
#undef FXL__SROWS

/* The small set-up after the perspective bound: exact 0 affine, 1 exact, 2 subdivision (the
 * planes of the exact mode, the affine kernel per segment); fxl__raster_small has a copy for
 * each, with exact a constant in each (measured: 80 K fewer instructions in tris8000 than one
 * copy that tests it). */
FXL__INLINE int fxl__small_tail(fxl__region_t *rg, const fxl_tri_t *t, const fxl_material_t *m,
                                const int depth_on, const fxl_vertex_t *v0, const fxl_vertex_t *v1,
                                const fxl_vertex_t *v2, const int32_t X0, const int32_t Y0,
                                const int32_t X1, const int32_t Y1, const int32_t X2,
                                const int32_t Y2, int32_t dx1, int32_t dy1, int32_t dx2,
                                int32_t dy2, int32_t cross, const int flat, const int uni,
                                const int32_t q0, const int32_t q1, const int32_t q2, const int ys,
                                const int exact)
{
    int use_depth = 0, vc = 0, inl = 0;
    fxl__srow_t w;
    fxl__edge_t *elong, *eshort;
#if FXL_DEPTH_BITS
    use_depth = depth_on && rg->depth != NULL && (m->state.depth_test || m->state.depth_write);
#else
    (void)depth_on;
#endif
#if FXL__INLINE_565
    inl = !use_depth || !m->state.depth_test || !m->state.depth_write ? 0 :
          rg->format == FXL_FMT_RGB565_BE ? 1 : rg->format == FXL_FMT_RGB565_LE ? 2 : 0;
    if (inl && exact == 1)
        inl += 2;
#endif
    if (!inl) {
        w.kern = FXL__KSELECT(&w, rg->format, exact == 1, 0,
                              !use_depth ? 0 : m->state.depth_test && m->state.depth_write ? 1 : 2);
        if (!w.kern)
            return 1;
    }
    w.rg = rg;
    w.ye = t->y1 < rg->y1 ? t->y1 : rg->y1;
    w.long_left = cross > 0;
    if (cross < 0) {   /* the general body's sign: differences times sgn, the area positive */
        cross = -cross;
        dx1 = -dx1; dy1 = -dy1; dx2 = -dx2; dy2 = -dy2;
    }
    /* the general body's edges: the long one v0 -> v2, the short ones v0 -> v1, then v1 -> v2
     * from the first row whose centre is at or below v1 (row pybreak) */
    w.pybreak = (int)fxl__asr32(Y1 - (int32_t)FXL__HI + (int32_t)FXL__SI - 1, FXL__LSI);
    w.v1 = v1; w.v2 = v2;
    elong = w.long_left ? &w.el : &w.er;
    eshort = w.long_left ? &w.er : &w.el;
    fxl__edge_set(elong, X0, Y0, X2, Y2, ys);
    if (ys < w.pybreak)
        fxl__edge_set(eshort, X0, Y0, X1, Y1, ys);
    else
        fxl__edge_set(eshort, X1, Y1, X2, Y2, ys);
    /* the first row with a pixel in the region: nothing is set up for a triangle without one */
    for (w.py = ys;;) {
        int xs, xend;
        if (w.py >= w.ye) {
            rg->r->stats.tris_drawn++;
            return 1;
        }
        xs = w.el.x > rg->x0 ? w.el.x : rg->x0;
        xend = w.er.x < rg->x1 ? w.er.x : rg->x1;
        if (xs < xend)
            break;
        if (++w.py < w.ye) {
            fxl__wedge_step(elong);
            if (w.py == w.pybreak)
                fxl__edge_set(eshort, X1, Y1, X2, Y2, w.py);
            else
                fxl__wedge_step(eshort);
        }
    }
    w.depth_test = m->state.depth_test;
    w.depth_write = m->state.depth_write;
    w.a[A_U] = w.a[A_V] = 0;
    w.d[A_U] = w.d[A_V] = w.d[A_Q] = w.d[A_Z] = 0;
    w.a[A_Q] = (uint32_t)q0;
    w.a[A_Z] = (uint32_t)v0->sz;
    {
        /* planes at the left edge's pixel of row py: its centre's offsets from vertex 0 */
        const uint64_t mx = (uint64_t)(int64_t)(w.el.x * (int32_t)FXL__SI + (int32_t)FXL__HI - X0);
        const uint64_t my = (uint64_t)(int64_t)(w.py * (int32_t)FXL__SI + (int32_t)FXL__HI - Y0);
        const int64_t half = (int64_t)((uint32_t)cross >> 1);   /* cross / 2: cross > 0 here */
        if (use_depth)
            fxl__wplane(&w, A_Z, v0->sz, v1->sz, v2->sz, dx1, dy1, dx2, dy2, cross, half, mx, my);
        /* levels 0..255: 8.16 plus the bias */
        if (flat) {
            w.a[A_R] = ((uint32_t)FXL_RED(m->color) << 16) + (uint32_t)FXL__C_BIAS;
            w.a[A_G] = ((uint32_t)FXL_GREEN(m->color) << 16) + (uint32_t)FXL__C_BIAS;
            w.a[A_B] = ((uint32_t)FXL_BLUE(m->color) << 16) + (uint32_t)FXL__C_BIAS;
            w.d[A_R] = w.d[A_G] = w.d[A_B] = 0;
        } else if (uni) {   /* never exact or subdivided (a colour range of 0): constant planes */
            w.a[A_R] = ((uint32_t)v0->r << 16) + (uint32_t)FXL__C_BIAS;
            w.a[A_G] = ((uint32_t)v0->g << 16) + (uint32_t)FXL__C_BIAS;
            w.a[A_B] = ((uint32_t)v0->b << 16) + (uint32_t)FXL__C_BIAS;
            w.d[A_R] = w.d[A_G] = w.d[A_B] = 0;
        } else {
            /* colours scaled by q when exact or subdivided: c q >> 28 < 2^24 */
            /* exact: fxl__cq's c q >> 28 for c = (L << 16) + FXL__C_BIAS = (2 L + 1) 2^15 and
             * 0 < q <= 2^28, that is (2 L + 1) q >> 13, without forming c */
#define FXL__WC(v, ch, q) (exact ? (int32_t)(((int64_t)(2 * (int32_t)(v)->ch + 1) * (q)) >> 13) : \
                                   ((int32_t)(v)->ch << 16) + (int32_t)FXL__C_BIAS)
            vc = 1;   /* a channel that does not vary gets zero gradients */
            fxl__wplane(&w, A_R, FXL__WC(v0, r, q0), FXL__WC(v1, r, q1), FXL__WC(v2, r, q2),
                        dx1, dy1, dx2, dy2, cross, half, mx, my);
            fxl__wplane(&w, A_G, FXL__WC(v0, g, q0), FXL__WC(v1, g, q1), FXL__WC(v2, g, q2),
                        dx1, dy1, dx2, dy2, cross, half, mx, my);
            fxl__wplane(&w, A_B, FXL__WC(v0, b, q0), FXL__WC(v1, b, q1), FXL__WC(v2, b, q2),
                        dx1, dy1, dx2, dy2, cross, half, mx, my);
#undef FXL__WC
        }
        if (exact)
            fxl__wplane(&w, A_Q, q0, q1, q2, dx1, dy1, dx2, dy2, cross, half, mx, my);
    }
    if (exact == 2) {   /* colour planes (never uni), q */
#if FXL_DEPTH_BITS
        if (use_depth) {
#if FXL__INLINE_565
            if (inl)
                (inl == 1 ? fxl__srows_dcs1 : fxl__srows_dcs2)(&w);
            else
#endif
            fxl__srows_dcs(&w);
        } else
#endif
        fxl__srows_ncs(&w);
        return 1;
    }
#if FXL_DEPTH_BITS
    if (use_depth) {
#if FXL__INLINE_565
        if (inl == 1)
            (vc ? fxl__srows_dc1 : fxl__srows_d1)(&w);
        else if (inl == 2)
            (vc ? fxl__srows_dc2 : fxl__srows_d2)(&w);
        else if (inl)
            (inl == 3 ? fxl__srows_dce3 : fxl__srows_dce4)(&w);
        else
#endif
        (exact ? fxl__srows_dce : vc ? fxl__srows_dc : fxl__srows_d)(&w);
    } else
#endif
    (exact ? fxl__srows_nce : vc ? fxl__srows_nc : fxl__srows_n)(&w);
    return 1;
}

/* Returns 0 when the triangle is not one for this path (nothing done), 1 when it is drawn.
 * The caller has checked the row and column ranges against the region. sub: the material's
 * mode is subdivision (fxl__raster_untex_s): the triangles to be subdivided take this path
 * too; otherwise the general body takes them. */
FXL__INLINE int fxl__raster_small_w(fxl__region_t *rg, const fxl_tri_t *t, const fxl_material_t *m,
                                    const int depth_on, const int sub)
{
    const fxl_vertex_t *v0 = &rg->r->verts[t->v[0]], *v1 = &rg->r->verts[t->v[1]],
                       *v2 = &rg->r->verts[t->v[2]];
    const int32_t X0 = v0->sx * (int32_t)FXL__K, Y0 = v0->sy * (int32_t)FXL__K;
    const int32_t X1 = v1->sx * (int32_t)FXL__K, Y1 = v1->sy * (int32_t)FXL__K;
    const int32_t X2 = v2->sx * (int32_t)FXL__K, Y2 = v2->sy * (int32_t)FXL__K;
    int32_t dx1 = X1 - X0, dy1 = Y1 - Y0, dx2 = X2 - X0, dy2 = Y2 - Y0;
    int32_t cross;
    int exact, flat = !FXL__SMOOTH(m), uni;
    const int ys = t->y0 > rg->y0 ? t->y0 : rg->y0;
    int32_t q1 = 1 << 28, q2 = 1 << 28, q0 = 1 << 28;
    /* |d| <= 2^14 for the four differences: products <= 2^28, the doubled area < 2^29 */
    if (((uint32_t)(dx1 + FXL__SMALL_LIM) | (uint32_t)(dy1 + FXL__SMALL_LIM) |   /* d + 2^14 < 2^15 */
         (uint32_t)(dx2 + FXL__SMALL_LIM) | (uint32_t)(dy2 + FXL__SMALL_LIM)) >= 2u * (uint32_t)FXL__SMALL_LIM)
        return 0;
    cross = dx1 * dy2 - dx2 * dy1;
    if (cross == 0)
        return 1;
    /* one colour at the three vertices: constant colour planes, and a colour range of 0 in the
     * perspective bound */
    uni = flat || fxl__rgb_same(v0, v1, v2);
    exact = sub ? fxl__small_persp_s(m, v0, v1, v2, flat, uni, &q0, &q1, &q2) :
                  fxl__small_persp(m, v0, v1, v2, flat, uni, &q0, &q1, &q2);
    if (exact < 0)
        return 0;   /* subdivision unless sub, or a w the general body handles */
#define FXL__TAIL(ex) fxl__small_tail(rg, t, m, depth_on, v0, v1, v2, X0, Y0, X1, Y1, X2, Y2, \
                                      dx1, dy1, dx2, dy2, cross, flat, uni, q0, q1, q2, ys, ex)
    if (sub)   /* the mode is subdivision: never 1 */
        return exact ? FXL__TAIL(2) : FXL__TAIL(0);
    return exact ? FXL__TAIL(1) : FXL__TAIL(0);
#undef FXL__TAIL
}
FXL__INLINE int fxl__raster_small(fxl__region_t *rg, const fxl_tri_t *t, const fxl_material_t *m,
                                  const int depth_on)
{
    return fxl__raster_small_w(rg, t, m, depth_on, 0);
}


#else
/* Returns 0 when the triangle is not one for this path (nothing done), 1 when it is drawn.
 * The caller has checked the row and column ranges against the region. */
FXL__INLINE int fxl__raster_small(fxl__region_t *rg, const fxl_tri_t *t, const fxl_material_t *m,
                                  const int depth_on)
{
    const fxl_vertex_t *v0 = &rg->r->verts[t->v[0]], *v1 = &rg->r->verts[t->v[1]],
                       *v2 = &rg->r->verts[t->v[2]];
    const int32_t X0 = v0->sx * (int32_t)FXL__K, Y0 = v0->sy * (int32_t)FXL__K;
    const int32_t X1 = v1->sx * (int32_t)FXL__K, Y1 = v1->sy * (int32_t)FXL__K;
    const int32_t X2 = v2->sx * (int32_t)FXL__K, Y2 = v2->sy * (int32_t)FXL__K;
    int32_t dx1 = X1 - X0, dy1 = Y1 - Y0, dx2 = X2 - X0, dy2 = Y2 - Y0;
    int32_t cross;
    int exact = 0, use_depth = 0, flat = !FXL__SMOOTH(m), long_left, py, pybreak;
    const int ys = t->y0 > rg->y0 ? t->y0 : rg->y0;
    const int ye = t->y1 < rg->y1 ? t->y1 : rg->y1;
    int32_t q1 = 1 << 28, q2 = 1 << 28, q0 = 1 << 28;
    int32_t c0[3], c1[3], c2[3];
    fxl__splane_t pz, pr, pg, pb, pq;
    fxl__span_t sp;
    fxl__edge_t el, er, *elong, *eshort;
    fxl__kernel_fn kern;
    uint32_t tested = 0;
#if FXL__INLINE_565
    int inl;
#endif
    /* |d| <= 2^14 for the four differences: products <= 2^28, the doubled area < 2^29 */
    if (((dx1 ^ (dx1 >> 31)) | (dy1 ^ (dy1 >> 31)) | (dx2 ^ (dx2 >> 31)) | (dy2 ^ (dy2 >> 31))) >=
        FXL__SMALL_LIM)
        return 0;
    cross = dx1 * dy2 - dx2 * dy1;
    if (cross == 0)
        return 1;
    exact = fxl__small_persp(m, v0, v1, v2, flat, 0, NULL, NULL, NULL);
    if (exact < 0)
        return 0;   /* subdivision, or a w the general body handles */
#if FXL_DEPTH_BITS
    use_depth = depth_on && rg->depth != NULL && (m->state.depth_test || m->state.depth_write);
#else
    (void)depth_on;
#endif
    long_left = cross > 0;
    if (cross < 0) {   /* the general body's sign: differences times sgn, the area positive */
        cross = -cross;
        dx1 = -dx1; dy1 = -dy1; dx2 = -dx2; dy2 = -dy2;
    }
    sp.tex = NULL;
    kern = FXL__KSELECT(&sp, rg->format, exact, 0,
                        !use_depth ? 0 : m->state.depth_test && m->state.depth_write ? 1 : 2);
    if (!kern)
        return 1;
#if FXL__INLINE_565
    /* on 32-bit cores the kernels are called: inlined here, with the set-up's values live,
     * their loop spilled (big12 at 128x64 measured +8% on the Cortex-M0) */
    inl = !FXL__WIDE || exact || !use_depth || !m->state.depth_test || !m->state.depth_write ? 0 :
          rg->format == FXL_FMT_RGB565_BE ? 1 : rg->format == FXL_FMT_RGB565_LE ? 2 : 0;
#endif
    sp.depth_test = m->state.depth_test;
    sp.depth_write = m->state.depth_write;
    sp.written = 0;

    /* the general body's edges: the long one v0 -> v2, the short ones v0 -> v1, then v1 -> v2
     * from the first row whose centre is at or below v1 (row pybreak) */
    pybreak = (int)fxl__asr32(Y1 - (int32_t)FXL__HI + (int32_t)FXL__SI - 1, FXL__LSI);
    elong = long_left ? &el : &er;
    eshort = long_left ? &er : &el;
    fxl__edge_set(elong, X0, Y0, X2, Y2, ys);
    if (ys < pybreak)
        fxl__edge_set(eshort, X0, Y0, X1, Y1, ys);
    else
        fxl__edge_set(eshort, X1, Y1, X2, Y2, ys);
    {
        /* the region's fields, which the kernel calls could otherwise make the loop reload */
        const int rx0 = rg->x0, rx1 = rg->x1, mono = rg->format == FXL_FMT_MONO1;
        const uint32_t stride = rg->stride;
        uint8_t *const color = rg->color;
        const int band_y0 = rg->band_y0;
        uint8_t *crow;
        uint32_t cstep;
#if FXL_DEPTH_BITS
        fxl__depth_t *drow;
        const uint32_t width = rg->width;
#endif
        int restart = 1;   /* the left edge (re)starts at this row: acc from the products */
        int py0;
        /* The edges alone down to the first row with a pixel in the region, py0: the planes
         * only from there, and none for a triangle without one (a band often meets a
         * triangle in rows of no pixel: the same set-up once per band). Its left edge then
         * starts there (restart): acc from the products, the same values (modulo 2^64) as the
         * steps from row ys would give. */
        for (py = ys; ; py++) {
            if (py >= ye) {
                rg->r->stats.tris_drawn++;
                return 1;
            }
            if (py > ys) {
                if (py == pybreak && long_left)
                    fxl__edge_set(&er, X1, Y1, X2, Y2, py);
                else
                    fxl__edge_step(&er);
                if (py == pybreak && !long_left)
                    fxl__edge_set(&el, X1, Y1, X2, Y2, py);
                else
                    fxl__edge_step(&el);
            }
            if ((el.x > rx0 ? el.x : rx0) < (er.x < rx1 ? er.x : rx1))
                break;
        }
        py0 = py;
        /* levels 0..255: 8.16 plus the bias */
        if (flat) {
            c0[0] = ((int32_t)FXL_RED(m->color) << 16) + (int32_t)FXL__C_BIAS;
            c0[1] = ((int32_t)FXL_GREEN(m->color) << 16) + (int32_t)FXL__C_BIAS;
            c0[2] = ((int32_t)FXL_BLUE(m->color) << 16) + (int32_t)FXL__C_BIAS;
        } else {
            c0[0] = ((int32_t)v0->r << 16) + (int32_t)FXL__C_BIAS;
            c0[1] = ((int32_t)v0->g << 16) + (int32_t)FXL__C_BIAS;
            c0[2] = ((int32_t)v0->b << 16) + (int32_t)FXL__C_BIAS;
            c1[0] = ((int32_t)v1->r << 16) + (int32_t)FXL__C_BIAS;
            c1[1] = ((int32_t)v1->g << 16) + (int32_t)FXL__C_BIAS;
            c1[2] = ((int32_t)v1->b << 16) + (int32_t)FXL__C_BIAS;
            c2[0] = ((int32_t)v2->r << 16) + (int32_t)FXL__C_BIAS;
            c2[1] = ((int32_t)v2->g << 16) + (int32_t)FXL__C_BIAS;
            c2[2] = ((int32_t)v2->b << 16) + (int32_t)FXL__C_BIAS;
            if (exact) {   /* colours scaled by q: c q >> 28 < 2^24 */
                int k;
                fxl__small_q(v0, v1, v2, &q0, &q1, &q2);
                for (k = 0; k < 3; k++) {
                    c0[k] = fxl__cq(c0[k], q0);
                    c1[k] = fxl__cq(c1[k], q1);
                    c2[k] = fxl__cq(c2[k], q2);
                }
            }
        }
        /* Planes of the attributes in use: depth when tested or written, colour unless flat (a
         * flat colour is constant: flat is never exact), q when exact. */
        {
            const uint64_t half = (uint64_t)(cross / 2);
            const int32_t ex1 = dx1, ey1 = dy1, ex2 = dx2, ey2 = dy2;
            fxl__rcp_t rcp = { 0, 0, 0 };
            if (use_depth || !flat)
                fxl__rcp_init(&rcp, (uint32_t)cross);
            sp.d[A_U] = sp.d[A_V] = sp.d[A_Q] = 0;
            sp.a[A_U] = sp.a[A_V] = 0;
            sp.a[A_Q] = (uint32_t)q0;
            sp.a[A_Z] = (uint32_t)v0->sz;
            sp.d[A_Z] = 0;
            if (use_depth)
                sp.d[A_Z] = fxl__splane(&pz, v0->sz, v1->sz, v2->sz, ex1, ey1, ex2, ey2, &rcp, half);
            else
                pz.c = pz.gx = pz.gy = pz.sx = pz.sy = pz.acc = pz.st = 0;
            if (!flat) {
                sp.d[A_R] = fxl__splane(&pr, c0[0], c1[0], c2[0], ex1, ey1, ex2, ey2, &rcp, half);
                sp.d[A_G] = fxl__splane(&pg, c0[1], c1[1], c2[1], ex1, ey1, ex2, ey2, &rcp, half);
                sp.d[A_B] = fxl__splane(&pb, c0[2], c1[2], c2[2], ex1, ey1, ex2, ey2, &rcp, half);
            } else {
                pr.c = pr.gx = pr.gy = pr.sx = pr.sy = pr.acc = pr.st = 0;
                pg = pb = pr;
                sp.d[A_R] = sp.d[A_G] = sp.d[A_B] = 0;
                sp.a[A_R] = (uint32_t)c0[0];
                sp.a[A_G] = (uint32_t)c0[1];
                sp.a[A_B] = (uint32_t)c0[2];
            }
            if (exact)
                sp.d[A_Q] = fxl__splane(&pq, q0, q1, q2, ex1, ey1, ex2, ey2, &rcp, half);
            else
                pq.c = pq.gx = pq.gy = pq.sx = pq.sy = pq.acc = pq.st = 0;
        }
        /* row pointers of row py, stepped from row to row (MONO1: its page, from py) */
        crow = mono ? color : color + (uint32_t)(py0 - band_y0) * stride;
        cstep = mono ? 0u : stride;
#if FXL_DEPTH_BITS
        drow = use_depth ? (fxl__depth_t *)rg->depth + (uint32_t)(py0 - band_y0) * rg->width : NULL;
#endif
/* OP(k, plane) for each plane in use */
#define FXL__SALL(OP) do { \
        if (use_depth) OP(A_Z, pz); \
        if (!flat) { OP(A_R, pr); OP(A_G, pg); OP(A_B, pb); } \
        if (exact) OP(A_Q, pq); \
    } while (0)
#define FXL__SACC(k, p) ((p).acc += (p).st)
#define FXL__SACC1(k, p) ((p).acc += (p).gx)
        for (; py < ye; py++) {
            int xl, xr, xs, xend, n;
            if (py > py0) {
                crow += cstep;
#if FXL_DEPTH_BITS
                if (drow)
                    drow += width;
#endif
                if (py == pybreak && long_left)
                    fxl__edge_set(&er, X1, Y1, X2, Y2, py);
                else
                    fxl__edge_step(&er);
                if (py == pybreak && !long_left) {
                    fxl__edge_set(&el, X1, Y1, X2, Y2, py);
                    restart = 1;
                } else {
                    /* the left edge steps by q or q + 1 pixels: acc gains st or st + gx */
                    el.x += el.q;
                    el.err -= el.r;
                    FXL__SALL(FXL__SACC);
                    if (el.err < 0) {
                        el.x++;
                        el.err += el.den;
                        FXL__SALL(FXL__SACC1);
                    }
                }
            }
            if (restart) {   /* every multiplier below 2^15 in magnitude (see above) */
                const int32_t mx = el.x * (int32_t)FXL__SI + (int32_t)FXL__HI - X0;
                const int32_t my = py * (int32_t)FXL__SI + (int32_t)FXL__HI - Y0;
                /* the edge's step: below 2^15 unless the edge is flatter than 1/64 (it is
                 * then never stepped far; the 64-bit product) */
                const int32_t mq = el.q * (int32_t)FXL__SI;
                const int qsmall = mq < (1 << 15) && mq > -(1 << 15);
#define FXL__SSET(k, p) ((p).acc = (p).c + fxl__mulm15((p).sx, mx) + fxl__mulm15((p).sy, my), \
                         (p).st = (p).gy + (qsmall ? fxl__mulm15((p).sx, mq) : (p).sx * (uint64_t)(int64_t)mq))
                FXL__SALL(FXL__SSET);
#undef FXL__SSET
                restart = 0;
            }
            xl = el.x;
            xr = er.x;
            xs = xl > rx0 ? xl : rx0;
            xend = xr < rx1 ? xr : rx1;
            if (xs >= xend)
                continue;
            if (xs == xl) {   /* the row starts at the edge: acc is its value there */
#define FXL__SROW(k, p) (sp.a[k] = (uint32_t)((p).acc >> FXL__GF))
                FXL__SALL(FXL__SROW);
#undef FXL__SROW
            } else {   /* the region starts right of it: from the row's first pixel on screen */
                const int xe = xl > 0 ? xl : 0;
                const uint32_t off = (uint32_t)(xs - xe);
                const int32_t dxe = xe - xl;   /* < 2^14: the guard band */
#define FXL__SROW(k, p) (sp.a[k] = (uint32_t)(((p).acc + fxl__mulm15((p).gx, dxe)) >> FXL__GF) + off * sp.d[k])
                FXL__SALL(FXL__SROW);
#undef FXL__SROW
            }
            sp.row = mono ? color + (uint32_t)((py - band_y0) >> 3) * stride : crow;
#if FXL_DEPTH_BITS
            sp.drow = drow;
#else
            sp.drow = NULL;
#endif
#if FXL_OVERDRAW_COUNT
            sp.overdraw = rg->r->overdraw ? rg->r->overdraw + (uint32_t)py * rg->width : NULL;
#endif
            n = xend - xs;
            tested += (uint32_t)n;
#if FXL__INLINE_565
            if (inl == 1)
                fxl__kernel565(&sp, xs, n, 1, 1);
            else if (inl == 2)
                fxl__kernel565(&sp, xs, n, 0, 1);
            else
#endif
            kern(&sp, xs, py, n);
        }
#undef FXL__SALL
#undef FXL__SACC
#undef FXL__SACC1
    }
    rg->r->stats.pixels_tested += tested;
    rg->r->stats.pixels_written += sp.written;
    rg->r->stats.tris_drawn++;
    return 1;
}
#endif

/* On 32-bit cores out of line, one copy with depth and one without, so that the general
 * body's inlined span loop keeps its registers (inlined, big12 measured +10% on the
 * Cortex-M0); 64-bit hosts measured better inline. */
#if !FXL__WIDE && defined(__GNUC__)
#define FXL__SMALL_CALL static __attribute__((noinline)) int
#else
#define FXL__SMALL_CALL FXL__INLINE int
#endif
FXL__SMALL_CALL fxl__raster_small_d(fxl__region_t *rg, const fxl_tri_t *t, const fxl_material_t *m)
{
    return fxl__raster_small(rg, t, m, 1);
}
FXL__SMALL_CALL fxl__raster_small_n(fxl__region_t *rg, const fxl_tri_t *t, const fxl_material_t *m)
{
    return fxl__raster_small(rg, t, m, 0);
}
/* and so are the general body's copies there */
#if !FXL__WIDE && defined(__GNUC__)
#define FXL__BODY_CALL static __attribute__((noinline)) void
#else
#define FXL__BODY_CALL FXL__INLINE void
#endif
FXL__BODY_CALL fxl__raster_tri_t(fxl__region_t *rg, const fxl_tri_t *t)
{
    fxl__raster_tri_body(rg, t, 1, 1);
}
FXL__BODY_CALL fxl__raster_tri_d(fxl__region_t *rg, const fxl_tri_t *t)
{
    fxl__raster_tri_body(rg, t, 0, 1);
}
FXL__BODY_CALL fxl__raster_tri_n(fxl__region_t *rg, const fxl_tri_t *t)
{
    fxl__raster_tri_body(rg, t, 0, 0);
}
#endif

#if FXL__SMALL
/* The untextured triangles (-O2): on 64-bit hosts out of line, so that this function, which
 * holds the small set-ups, is compiled the same whether textures are compiled in or not (the
 * textured branch in the same function changed its register allocation: tris8000 +1.0 to
 * +1.4% with textures compiled in but unused); the call is a tail jump. */
#if FXL__WIDE && defined(__GNUC__)
static __attribute__((noinline)) void
#else
FXL__INLINE void
#endif
fxl__raster_untex(fxl__region_t *rg, const fxl_tri_t *t, const fxl_material_t *m)
{
    if (t->y0 >= rg->y1 || t->y1 <= rg->y0 || t->x1 <= rg->x0 || t->x0 >= rg->x1)
        return;
    if (!FXL_DEPTH_BITS || (rg->depth && (m->state.depth_test || m->state.depth_write))) {
        if (!fxl__raster_small_d(rg, t, m))
            fxl__raster_tri_d(rg, t);
    } else {
        if (!fxl__raster_small_n(rg, t, m))
            fxl__raster_tri_n(rg, t);
    }
}
#endif

#if FXL__SMALL && FXL__WIDE
/* Untextured triangles in subdivision mode on 64-bit hosts: the small ones, subdivided or not,
 * take the small set-up, with depth as fxl__raster_untex chooses it (the set-up's own test
 * is the same); the others fxl__raster_untex. Apart from it, which then compiles as before (a
 * third set-up there changed the code of the other two: tris8000 exact +35 K instructions),
 * and reached by a tail jump. A triangle whose rows or columns (t->y0..y1, x0..x1, clipped to
 * the screen) span more than 2^14 / SI + 1, 2^15 / SI + 1 pixels has vertices 2^14 units
 * apart or more: never a small one (the vertices are sorted by y, so dy2 = Y2 - Y0 >= 0; the
 * columns bound any two of them); those go to fxl__raster_untex at once, without the small
 * set-up's frame. */
FXL__NOINLINE void fxl__raster_untex_s(fxl__region_t *rg, const fxl_tri_t *t, const fxl_material_t *m)
{
    if (t->y1 - t->y0 > (1 << (14 - FXL__LSI)) + 1 || t->x1 - t->x0 > (1 << (15 - FXL__LSI)) + 1) {
        fxl__raster_untex(rg, t, m);
        return;
    }
    if (t->y0 >= rg->y1 || t->y1 <= rg->y0 || t->x1 <= rg->x0 || t->x0 >= rg->x1)
        return;
    if (!fxl__raster_small_w(rg, t, m, 1, 1))
        fxl__raster_untex(rg, t, m);
}
#endif

#if FXL__TRI_FN
void fxl__raster_tri_nt(fxl__region_t *rg, const fxl_tri_t *t)
{
    const fxl_material_t *m = rg->scene->objects[t->obj].material;
#if FXL__WIDE
    if (m->state.persp == FXL_PERSP_SUBDIV) {
        fxl__raster_untex_s(rg, t, m);
        return;
    }
#endif
    fxl__raster_untex(rg, t, m);
}
#endif

void fxl__raster_tri(fxl__region_t *rg, const fxl_tri_t *t)
{
#if FXL__SMALL   /* -O2 */
    /* Triangles without texture, and those without depth as well, take copies compiled
     * without that code, so that a build with a feature costs a scene that does not use it
     * nothing measurable (-Os keeps one copy); small ones of those take their own set-up. */
    const fxl_material_t *m = rg->scene->objects[t->obj].material;
    if (FXL_TEXTURE && m->texture)
        fxl__raster_tri_t(rg, t);
#if FXL__WIDE
    else if (m->state.persp == FXL_PERSP_SUBDIV)
        fxl__raster_untex_s(rg, t, m);
#endif
    else
        fxl__raster_untex(rg, t, m);
#elif FXL__FLAT_OS
    fxl__raster_flat(rg, t);
#else
    fxl__raster_tri_body(rg, t, 1, 1);
#endif
}

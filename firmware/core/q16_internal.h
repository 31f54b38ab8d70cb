/* Helpers shared by the math core; not part of the public API.
 *
 * Everything here avoids implementation-defined and undefined behaviour: right shifts of
 * negative values go through fxl__asr*, unsigned-to-signed conversions through fxl__s*,
 * and no helper calls a 64-bit multiply or divide routine when FXL_MUL64 is 0. */
#ifndef FXL__Q16_INTERNAL_H
#define FXL__Q16_INTERNAL_H

#include <stdint.h>
#include "fixel/q16.h"

/* floor(v / 2^s): ~v is non-negative for negative v, so only logical shifts are used and
 * the compiler still emits a single arithmetic shift. */
static inline int32_t fxl__asr32(int32_t v, unsigned s)
{
    return v < 0 ? ~(int32_t)((uint32_t)~v >> s) : (int32_t)((uint32_t)v >> s);
}
static inline int64_t fxl__asr64(int64_t v, unsigned s)
{
    return v < 0 ? ~(int64_t)((uint64_t)~v >> s) : (int64_t)((uint64_t)v >> s);
}

/* Two's-complement reinterpretation without implementation-defined conversions. */
static inline int32_t fxl__s32(uint32_t u)
{
    return u > (uint32_t)INT32_MAX ? -(int32_t)(~u) - 1 : (int32_t)u;
}
static inline int64_t fxl__s64(uint64_t u)
{
    return u > (uint64_t)INT64_MAX ? -(int64_t)(~u) - 1 : (int64_t)u;
}

/* v * 2^s without the undefined left shift of a negative value (and, on cores without a
 * 64-bit multiply, without a multiply routine); the caller keeps the result in range. */
static inline int64_t fxl__shl64(int64_t v, unsigned s)
{
    return fxl__s64((uint64_t)v << s);
}

/* -v, with -Q16_MIN saturated to Q16_MAX as q16_abs does: the one negation that would
 * overflow. */
static inline q16_t fxl__neg_sat(q16_t v)
{
    return v == Q16_MIN ? Q16_MAX : -v;
}

/* |v| as unsigned; exact for INT32_MIN / INT64_MIN. */
static inline uint32_t fxl__uabs32(int32_t v)
{
    return v < 0 ? 0u - (uint32_t)v : (uint32_t)v;
}
static inline uint64_t fxl__uabs64(int64_t v)
{
    return v < 0 ? 0u - (uint64_t)v : (uint64_t)v;
}

static inline unsigned fxl__clz32(uint32_t v)
{
    unsigned n = 0;
    if (v == 0)
        return 32;
    if (!(v & 0xFFFF0000u)) { n += 16; v <<= 16; }
    if (!(v & 0xFF000000u)) { n += 8;  v <<= 8; }
    if (!(v & 0xF0000000u)) { n += 4;  v <<= 4; }
    if (!(v & 0xC0000000u)) { n += 2;  v <<= 2; }
    if (!(v & 0x80000000u)) { n += 1; }
    return n;
}

/* 32x32 -> 64 products (FXL_MUL64 selects how), inline so that the matrix and vector loops
 * pay no call per product; q16_mul64 is the public name of the signed one. */
static inline uint64_t fxl__umul64(uint32_t a, uint32_t b)
{
#if FXL_MUL64
    return (uint64_t)a * b;
#else
    /* Four 16x16 -> 32 products; the middle sum can carry into bit 32 of itself. */
    uint32_t al = a & 0xFFFFu, ah = a >> 16, bl = b & 0xFFFFu, bh = b >> 16;
    uint32_t ll = al * bl, lh = al * bh, hl = ah * bl, hh = ah * bh;
    uint32_t mid = lh + hl;
    uint32_t midc = mid < lh;
    uint32_t lo = ll + (mid << 16);
    uint32_t hi = hh + (mid >> 16) + (midc << 16) + (lo < ll);
    return ((uint64_t)hi << 32) | lo;
#endif
}

#if FXL_MUL64
static inline int64_t fxl__mul64(int32_t a, int32_t b)
{
    return (int64_t)a * b;
}
#else
/* Out of line on purpose: inlined into the matrix loops, the limb multiply runs out of the
 * M0's eight low registers and spills, costing more than the call. */
int64_t fxl__mul64_limbs(int32_t a, int32_t b);
static inline int64_t fxl__mul64(int32_t a, int32_t b)
{
    return fxl__mul64_limbs(a, b);
}
#endif


/* (hi:lo) / d for hi < d (so the quotient fits 32 bits), remainder in *rem. Exact; a
 * 32-step shift-subtract loop unless hi == 0, so no 64-bit divide routine is needed. */
uint32_t fxl__udiv64_32(uint32_t hi, uint32_t lo, uint32_t d, uint32_t *rem);

/* round(n / d), ties away from zero, saturated to the q16 range, for |d| < 2^32, d != 0.
 * Returns 1 when it saturated. */
int fxl__div_round(int64_t n, int64_t d, q16_t *out);

/* round(n * 2^sh / d) saturated (sh of either sign, d != 0), returning 1 when it saturated.
 * d is first rounded to 31 bits, so the quotient is good to about 2^-30 relative: the tool
 * for ratios of wide intermediate values such as cofactors over determinants. */
int fxl__ratio(int64_t n, int sh, int64_t d, q16_t *out);

/* Number of significant bits of v (0 for 0). */
static inline unsigned fxl__bits64(uint64_t v)
{
    unsigned b = 0;
    while (v) { b++; v >>= 1; }
    return b;
}

/* Unit vector (q16) in the direction of the n <= 4 wide components in[]; zero stays zero. */
void fxl__normalize64(const int64_t *in, q16_t *out, int n);

/* sin and cos of a, scaled together so that s^2 + c^2 is 1 to within rounding: each alone
 * is within the trig bound, but a rotation built from a pair whose norm is off by an ulp
 * scales what it rotates, and repeated rotations compound that. */
void fxl__sincos_unit(q16_angle_t a, q16_t *s, q16_t *c);

/* round(sum(p[i]) / 2^16) saturated, for n <= 4 exact 32x32 products (|p| <= 2^62):
 * summed in quarters so that no partial sum can overflow. */
q16_t fxl__sum_round_sat(const int64_t *p, int n);

#endif

/* Division in few instructions, for builds optimised for size on 32-bit cores
 * (FXL__SMALL_DIV, render_int.h): the toolchain's division routines (on the Cortex-M0
 * __aeabi_ldivmod and __aeabi_uldivmod with __udivmoddi4, about 1 KB, and __aeabi_idiv and
 * __aeabi_uidiv, unrolled, about 700 bytes) are replaced by one shift-subtract loop, which
 * the 32-bit divisions (FXL__UDIV32, FXL__SDIV32) call too. The quotients are the same as
 * C's `/` (truncated toward zero). */
#include "render_int.h"

#if FXL__SMALL_DIV
/* floor(n / d) for d > 0: the divisor is first shifted up to the dividend (d 2^s <= n <
 * d 2^(s+1), or d 2^s has its top bit set), then restoring division produces the s + 1
 * quotient bits, one per turn: as many turns as the quotient has bits (one when n < d, which
 * gives 0). Written on 32-bit halves, which the Cortex-M0 keeps in registers: 100 bytes
 * there, and fewer instructions a turn than the 64-bit form (190 bytes, whose byte steps
 * before the bit steps paid less than the registers cost). */
uint64_t fxl__udiv64(uint64_t n, uint64_t d)
{
    uint32_t nh = (uint32_t)(n >> 32), nl = (uint32_t)n, dh = (uint32_t)(d >> 32), dl = (uint32_t)d;
    uint64_t q = 0;
    int s = 0;
    while (!(dh >> 31) &&   /* while 2 d <= n */
           ((dh << 1 | dl >> 31) < nh || ((dh << 1 | dl >> 31) == nh && dl << 1 <= nl))) {
        dh = dh << 1 | dl >> 31;
        dl <<= 1;
        s++;
    }
    for (;;) {
        q += q;
        if (nh > dh || (nh == dh && nl >= dl)) {   /* n >= d: subtract, with the borrow */
            nh -= dh + (nl < dl);
            nl -= dl;
            q++;
        }
        if (s-- == 0)
            return q;
        dl = dl >> 1 | dh << 31;
        dh >>= 1;
    }
}

/* n / d truncated toward zero, d != 0, the quotient representable (not INT64_MIN / -1). */
int64_t fxl__sdiv64(int64_t n, int64_t d)
{
    uint64_t un = n < 0 ? 0u - (uint64_t)n : (uint64_t)n;
    uint64_t ud = d < 0 ? 0u - (uint64_t)d : (uint64_t)d;
    uint64_t q = fxl__udiv64(un, ud);
    if ((n < 0) != (d < 0))
        return q ? -(int64_t)(q - 1u) - 1 : 0;
    return (int64_t)q;
}

#else
typedef int fxl__divide_unused;   /* ISO C: a translation unit is not empty */
#endif

#if FXL__PDIV
/* The projection's divisions on 32-bit cores (FXL__PDIV, render_int.h): floor(n / d) from a
 * reciprocal of d's leading 32 bits, formed once per divisor (x and y share 2 w), then an
 * estimate of the quotient and its exact remainder.
 *
 * fxl__prcp_init: b = bitlen(d), D = d's leading 32 bits (d 2^(32-b) or floor(d / 2^(b-32)),
 * in [2^31, 2^32)), h = floor(D / 2) in [2^30, 2^31). T = fxl__rtab[...] ~ 2^46 / h within 2^-9
 * and one Newton step as fxl__recip46b: Y1 ~ 2^61 / h ~ 2^62 / D within about 2^-17. A second
 * step from the exact error E = 2^62 - D Y1 (|E| < 2^47, a 32 x 32-bit product):
 * Y = Y1 + (E / 2^16) (Y1 / 2) / 2^45, within 2 of 2^62 / D (the step's error is the square of
 * the first one's, under 2^-32 Y, plus the truncations).
 *
 * fxl__prcp_div, for n, d < 2^61 and a quotient below 2^31 (n's bit length at most 30 above
 * d's; others, and n < d, by C's `/` and at once): N = n's leading 32 bits, and
 * q = N Y / 2^(62 + b - bitlen(n)), below the quotient by the truncations of N, D and Y
 * (2^-31, 2^-31, 2^-29.9 of it: at most 4 for a quotient below 2^31) plus the floor, or above
 * it by as much. Then the remainder r = n - q d, exact in 64 bits (|r| < 6 d < 2^64), and single
 * steps until 0 <= r < d make q the quotient: whatever the estimate, the result is floor(n / d).
 * tests/unit/test_divide.c compares it with C's `/`. */
static unsigned fxl__pblen32(uint32_t x)   /* x > 0 */
{
    unsigned b = 1;
    if (x >> 16) { x >>= 16; b += 16; }
    if (x >> 8) { x >>= 8; b += 8; }
    if (x >> 4) { x >>= 4; b += 4; }
    if (x >> 2) { x >>= 2; b += 2; }
    return b + (x >> 1);
}

static unsigned fxl__pblen64(uint64_t x)   /* x > 0 */
{
    uint32_t h = (uint32_t)(x >> 32);
    return h ? 32u + fxl__pblen32(h) : fxl__pblen32((uint32_t)x);
}

/* a b, 32 x 32 -> 64 bits (fxl__mulu32x32, render_int.h), out of line here: inlined, the
 * Cortex-M0 lit1000 transform stage measured 2,009,197 instructions instead of 1,926,285
 * (spills). */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static uint64_t fxl__pmulu(uint32_t a, uint32_t b)
{
    return fxl__mulu32x32(a, b);
}

void fxl__prcp_init(fxl__prcp_t *r, uint64_t d)
{
    unsigned b = fxl__pblen64(d);
    uint32_t D = b > 32 ? (uint32_t)(d >> (b - 32)) : (uint32_t)d << (32 - b);
    uint32_t h = D >> 1, t = fxl__rtab[(h >> 22) & 255u];
    int32_t e = fxl__s32(0x80000000u - (h >> 15) * t - (((h & 0x7FFFu) * t) >> 15));
    uint32_t y = (t << 15) + (uint32_t)fxl__asr32((int32_t)t * fxl__asr32(e, 7), 9);
    int64_t e2 = (int64_t)(((uint64_t)1 << 62) - fxl__pmulu(D, y));   /* |e2| < 2^47 */
    int32_t eh = (int32_t)fxl__asr64(e2, 16);
    uint64_t m = fxl__pmulu(eh < 0 ? 0u - (uint32_t)eh : (uint32_t)eh, y >> 1);
    uint32_t c = (uint32_t)(m >> 45);
    r->d = d;
    r->y = eh < 0 ? y - c - ((m & (((uint64_t)1 << 45) - 1u)) != 0) : y + c;   /* floor */
    r->b = b;
}

uint64_t fxl__prcp_div(uint64_t n, const fxl__prcp_t *r)
{
    unsigned nb;
    uint32_t N, q;
    uint64_t p, d = r->d;
    if (n < d)
        return 0;
    nb = fxl__pblen64(n);
    if (nb - r->b > 30)
        return n / d;
    N = nb > 32 ? (uint32_t)(n >> (nb - 32)) : (uint32_t)n << (32 - nb);
    q = (uint32_t)(fxl__pmulu(N, r->y) >> (62 + r->b - nb));
    p = fxl__pmulu(q, (uint32_t)d) + ((uint64_t)(q * (uint32_t)(d >> 32)) << 32);
    if (p > n) {
        do {
            q--;
            p -= d;
        } while (p > n);
    } else
        while (n - p >= d) {
            q++;
            p += d;
        }
    return q;
}
#endif

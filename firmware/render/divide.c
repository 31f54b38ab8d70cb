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

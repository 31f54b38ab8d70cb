/* Division in few instructions, for builds optimised for size on 32-bit cores
 * (FXL__SMALL_DIV, render_int.h): the toolchain's division routines (on the Cortex-M0
 * __aeabi_ldivmod and __aeabi_uldivmod with __udivmoddi4, about 1 KB, and __aeabi_idiv and
 * __aeabi_uidiv, unrolled, about 700 bytes) are replaced by one shift-subtract loop, which
 * the 32-bit divisions (FXL__UDIV32, FXL__SDIV32) call too. The quotients are the same as
 * C's `/` (truncated toward zero). */
#include "render_int.h"

#if FXL__SMALL_DIV
/* floor(n / d) for d > 0: the divisor is first shifted up to the dividend (by bytes, then by
 * bits; d 2^s <= n < d 2^(s+1), or d 2^s has its top bit set), then restoring division
 * produces the s + 1 quotient bits, one per turn: as many turns as the quotient has bits. */
uint64_t fxl__udiv64(uint64_t n, uint64_t d)
{
    uint64_t q = 0;
    int s = 0;
    if (n < d)
        return 0;
    while (d < ((uint64_t)1 << 56) && (d << 8) <= n) {
        d <<= 8;
        s += 8;
    }
    while (d < ((uint64_t)1 << 63) && (d << 1) <= n) {
        d <<= 1;
        s++;
    }
    for (;;) {
        q <<= 1;
        if (n >= d) {
            n -= d;
            q |= 1u;
        }
        if (s-- == 0)
            return q;
        d >>= 1;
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

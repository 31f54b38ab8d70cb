/* Division in few instructions, for builds optimised for size on 32-bit cores
 * (FXL__SMALL_DIV, render_int.h): the toolchain's division routines (on the Cortex-M0
 * __aeabi_ldivmod and __aeabi_uldivmod with __udivmoddi4, about 1 KB, and __aeabi_idiv and
 * __aeabi_uidiv, unrolled, about 700 bytes) are replaced by shift-subtract loops. The
 * quotients are the same as C's `/` (truncated toward zero). */
#include "render_int.h"

#if FXL__SMALL_DIV
/* floor(n / d) for d > 0: restoring division, one quotient bit per turn shifted into n as
 * the dividend's bits leave it (a dividend below 2^32 starts 32 bits later). r < d < 2^64
 * and r 2 + 1 may need 65 bits: the bit shifted out of r (top) says r 2 + 1 >= d. */
uint64_t fxl__udiv64(uint64_t n, uint64_t d)
{
    uint64_t r = 0;
    int i = 64;
    if (!(n >> 32)) {
        n <<= 32;
        i = 32;
    }
    while (i-- > 0) {
        uint64_t top = r >> 63;
        r = (r << 1) | (n >> 63);
        n <<= 1;
        if (top || r >= d) {
            r -= d;
            n |= 1u;
        }
    }
    return n;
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

/* The same for 32 bits (replacing __aeabi_idiv and __aeabi_uidiv, about 700 bytes). */
uint32_t fxl__udiv32(uint32_t n, uint32_t d)
{
    uint32_t r = 0;
    int i;
    for (i = 0; i < 32; i++) {
        uint32_t top = r >> 31;
        r = (r << 1) | (n >> 31);
        n <<= 1;
        if (top || r >= d) {
            r -= d;
            n |= 1u;
        }
    }
    return n;
}

int32_t fxl__sdiv32(int32_t n, int32_t d)
{
    uint32_t un = n < 0 ? 0u - (uint32_t)n : (uint32_t)n;
    uint32_t ud = d < 0 ? 0u - (uint32_t)d : (uint32_t)d;
    uint32_t q = fxl__udiv32(un, ud);
    if ((n < 0) != (d < 0))
        return q ? -(int32_t)(q - 1u) - 1 : 0;
    return (int32_t)q;
}
#else
typedef int fxl__divide_unused;   /* ISO C: a translation unit is not empty */
#endif

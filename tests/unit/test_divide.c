/* The -Os division loops of divide.c (built here with -DFXL__SMALL_DIV=1, golden.mk) against
 * C's `/`: random operands of every magnitude and both signs, and the edge cases; and the
 * projection's reciprocal division of 32-bit cores (fxl__prcp_div, -DFXL__PDIV=1 here) for
 * every dividend and divisor below 2^61. */
#include <stdint.h>

#include "fxt.h"
#include "test_q16_util.h"
#include "../../firmware/render/render_int.h"

#if !FXL__SMALL_DIV || !FXL__PDIV
#error "test_divide expects -DFXL__SMALL_DIV=1 -DFXL__PDIV=1"
#endif

#define rnd tq_next   /* the math tests' fixed-seed generator */

static void test_div64(void)
{
    long i, bad = 0;
    for (i = 0; i < 2000000; i++) {
        uint64_t n = rnd() >> (rnd() % 64), d = rnd() >> (rnd() % 64);
        int64_t sn, sd;
        if (!d)
            d = 1;
        bad += fxl__udiv64(n, d) != n / d;
        sn = (int64_t)(n >> 1) * ((rnd() & 1) ? -1 : 1);
        sd = (int64_t)(d >> 1);
        if (!sd)
            sd = 1;
        if (rnd() & 1)
            sd = -sd;
        bad += fxl__sdiv64(sn, sd) != sn / sd;
    }
    FXT_CHECK_EQ_I(bad, 0);
    FXT_CHECK(fxl__udiv64(UINT64_MAX, UINT64_MAX) == 1);
    FXT_CHECK(fxl__udiv64(UINT64_MAX, (uint64_t)1 << 63) == 1);
    FXT_CHECK(fxl__udiv64(((uint64_t)1 << 63) + 5, ((uint64_t)1 << 63) + 1) == 1);
    FXT_CHECK(fxl__udiv64(UINT64_MAX, 3) == UINT64_MAX / 3);
    FXT_CHECK(fxl__sdiv64(INT64_MIN, 1) == INT64_MIN);
    FXT_CHECK(fxl__sdiv64(INT64_MIN, 2) == INT64_MIN / 2);
    FXT_CHECK(fxl__sdiv64(INT64_MAX, -1) == -INT64_MAX);
    FXT_CHECK(fxl__sdiv64(-7, 2) == -3 && fxl__sdiv64(7, -2) == -3 && fxl__sdiv64(-1, 5) == 0);
}

static void test_div32(void)
{
    long i, bad = 0;
    for (i = 0; i < 2000000; i++) {
        uint32_t n = (uint32_t)rnd() >> (rnd() % 32), d = (uint32_t)rnd() >> (rnd() % 32);
        int32_t sn, sd;
        if (!d)
            d = 1;
        bad += FXL__UDIV32(n, d) != n / d;
        sn = (int32_t)(n >> 1) * ((rnd() & 1) ? -1 : 1);
        sd = (int32_t)(d >> 1);
        if (!sd)
            sd = 1;
        if (rnd() & 1)
            sd = -sd;
        bad += FXL__SDIV32(sn, sd) != sn / sd;
    }
    FXT_CHECK_EQ_I(bad, 0);
    FXT_CHECK(FXL__UDIV32(UINT32_MAX, UINT32_MAX) == 1);
    FXT_CHECK(FXL__UDIV32(UINT32_MAX, (uint32_t)1 << 31) == 1);
    FXT_CHECK(FXL__UDIV32(((uint32_t)1 << 31) + 5, ((uint32_t)1 << 31) + 1) == 1);
    FXT_CHECK(FXL__UDIV32(UINT32_MAX, 3) == UINT32_MAX / 3);
    FXT_CHECK(FXL__SDIV32(INT32_MIN, 1) == INT32_MIN);
    FXT_CHECK(FXL__SDIV32(INT32_MIN, 2) == INT32_MIN / 2);
    FXT_CHECK(FXL__SDIV32(INT32_MAX, -1) == -INT32_MAX);
    FXT_CHECK(FXL__SDIV32(-7, 2) == -3 && FXL__SDIV32(7, -2) == -3 && FXL__SDIV32(-1, 5) == 0);
}


static uint64_t pdiv(uint64_t n, uint64_t d)
{
    fxl__prcp_t r;
    fxl__prcp_init(&r, d);
    return fxl__prcp_div(n, &r);
}

/* n / d and the dividends next to multiples of d: q d - 1, q d, q d + 1, q d + d - 1 */
static long pdiv_around(uint64_t n, uint64_t d)
{
    const uint64_t lim = (uint64_t)1 << 61;
    fxl__prcp_t r;
    uint64_t q, m[5];
    long bad = 0;
    int k;
    fxl__prcp_init(&r, d);
    q = n / d;
    m[0] = n;
    m[1] = q * d - 1u;
    m[2] = q * d;
    m[3] = q * d + 1u;
    m[4] = q * d + d - 1u;
    for (k = 0; k < 5; k++)
        if (m[k] < lim)
            bad += fxl__prcp_div(m[k], &r) != m[k] / d;
    return bad;
}

static void test_pdiv(void)
{
    const uint64_t lim = (uint64_t)1 << 61;
    long i, bad = 0;
    unsigned j, s, t;
    /* random operands of every bit length below 2^61, quotients of every size (the
     * reciprocal's path below 2^31, C's `/` above) */
    for (i = 0; i < 4000000; i++) {
        uint64_t d = (rnd() >> 3) >> (rnd() % 61), n = (rnd() >> 3) >> (rnd() % 61);
        if (!d)
            d = 1;
        bad += pdiv_around(n, d);
    }
    FXT_CHECK_EQ_I(bad, 0);
    /* quotients of 2^29 to 2^32 (the estimate's path ends at bit lengths 30 apart) */
    for (i = 0; i < 1000000; i++) {
        uint64_t d = (rnd() >> 3) >> (rnd() % 61), q = rnd() >> (32 + rnd() % 4);
        if (!d)
            d = 1;
        if (d > lim / (q + 1u))
            continue;
        bad += pdiv_around(q * d + rnd() % d, d);
    }
    FXT_CHECK_EQ_I(bad, 0);
    /* every table entry: divisors whose leading bits are at either end of entry j, shifted
     * to every bit length, by quotients at the path's two ends and in between */
    for (j = 0; j < 512; j++)
        for (s = 0; s < 61; s++)
            for (t = 0; t < 3; t++) {
                uint64_t D = ((uint64_t)512 + j) << 22 | (t == 0 ? 0u : t == 1 ? 0x3FFFFFu : (uint32_t)rnd() & 0x3FFFFFu);
                uint64_t d = s >= 32 ? D << (s - 32) | (rnd() & ((((uint64_t)1) << (s - 32)) - 1u)) : D >> (32 - s);
                if (!d || d >= lim)
                    continue;
                bad += pdiv_around(UINT64_C(0x7FFFFFFF) * d < lim && d < lim / 0x7FFFFFFFu ? 0x7FFFFFFFu * d : lim - 1u, d);
                bad += pdiv_around((rnd() >> 3) % (d < lim / 0x80000000u ? d * 0x80000000u : lim), d);
                bad += pdiv_around(d * (1u + (rnd() & 0xFF)) < lim && d < lim / 256u ? d * (1u + (rnd() & 0xFF)) : d, d);
            }
    FXT_CHECK_EQ_I(bad, 0);
    /* the projection's operands: x, y rounded as (|x24| W S + w) / (2 w), w from 1 to 2^39,
     * |x24| up to 2^39, W S up to 2^20; depth |cz| (Z_RANGE / 2) / cw */
    for (i = 0; i < 2000000; i++) {
        uint64_t w = ((rnd() >> 25) >> (rnd() % 39)) + 1u, ws = ((rnd() >> 44) >> (rnd() % 20)) + 1u;
        uint64_t x = (rnd() & 1) ? (rnd() >> 25) >> (rnd() % 39) : (w + (rnd() % 512)) & (((uint64_t)1 << 39) - 1u);
        uint64_t cw = ((rnd() >> 33) >> (rnd() % 31)) + 1u, cz = rnd() % (cw + 1u);
        bad += pdiv(x * ws + w, 2u * w) != (x * ws + w) / (2u * w);
        bad += pdiv(cz * (uint64_t)(FXL__Z_RANGE / 2), cw) != cz * (uint64_t)(FXL__Z_RANGE / 2) / cw;
    }
    FXT_CHECK_EQ_I(bad, 0);
    FXT_CHECK(pdiv(0, 1) == 0 && pdiv(1, 1) == 1 && pdiv(lim - 1u, 1) == lim - 1u);
    FXT_CHECK(pdiv(lim - 1u, lim - 1u) == 1 && pdiv(lim - 2u, lim - 1u) == 0);
    FXT_CHECK(pdiv(lim - 1u, 3) == (lim - 1u) / 3 && pdiv(lim - 1u, (uint64_t)1 << 31) == (lim - 1u) >> 31);
    FXT_CHECK(pdiv(((uint64_t)1 << 31) * 0xFFFFFFFFu, 0xFFFFFFFFu) == (uint64_t)1 << 31);
    FXT_CHECK(pdiv(((uint64_t)1 << 31) * 0x80000001u - 1u, 0x80000001u) == ((uint64_t)1 << 31) - 1u);
}

int main(void)
{
    FXT_RUN(test_div64);
    FXT_RUN(test_div32);
    FXT_RUN(test_pdiv);
    return fxt_done("divide");
}

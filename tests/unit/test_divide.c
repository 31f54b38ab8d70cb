/* The -Os division loops of divide.c (built here with -DFXL__SMALL_DIV=1, golden.mk) against
 * C's `/`: random operands of every magnitude and both signs, and the edge cases. */
#include <stdint.h>

#include "fxt.h"
#include "test_q16_util.h"
#include "../../firmware/render/render_int.h"

#if !FXL__SMALL_DIV
#error "test_divide expects -DFXL__SMALL_DIV=1"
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

int main(void)
{
    FXT_RUN(test_div64);
    FXT_RUN(test_div32);
    return fxt_done("divide");
}

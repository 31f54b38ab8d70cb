/* Span kernels against their plain forms, on random spans with normal and pathological
 * (saturated, wrapping) accumulators: the specialised kernels of raster.c must give the same
 * pixels, depths and written counts as the straightforward loops they replace. raster.c is
 * compiled into this program (its kernels are static). */
#include "../../firmware/render/raster.c"
#include "fxt.h"

static uint32_t rng_state = 0x12345678u;
static uint32_t rnd(void)
{
    uint32_t x = rng_state;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return rng_state = x;
}

#define SPAN_MAX 320
#define ROW_PAD 8

/* a random accumulator start and step: mostly in the ranges of render_int.h, sometimes any */
static void rnd_channel(uint32_t *a, uint32_t *d, int n, int z)
{
    switch (rnd() % 4u) {
    case 0:   /* anything: wraps, carries into the pair's high word */
        *a = rnd();
        *d = rnd();
        break;
    case 1:   /* near the ends of the range, with a step that may leave it */
        *a = (rnd() & 1u) ? rnd() % (1u << 20) : 0u - rnd() % (1u << 20);
        *d = (uint32_t)((int32_t)(rnd() % (1u << 22)) - (1 << 21));
        break;
    default: {   /* normal: a level or depth in range, a step keeping it there */
        uint32_t lo = z ? (1u << 12) : (1u << 15), hi = z ? (1u << 30) - (1u << 12) : (255u << 16) + (1u << 15);
        uint32_t end = lo + rnd() % (hi - lo);
        *a = lo + rnd() % (hi - lo);
        *d = n > 1 ? (uint32_t)(((int64_t)end - *a) / (n - 1)) : 0u;
        break;
    }
    }
}

static void rnd_span(fxl__span_t *s, int n)
{
    int k;
    memset(s, 0, sizeof *s);
    for (k = 0; k < A_COUNT; k++)
        rnd_channel(&s->a[k], &s->d[k], n, k == A_Z);
    s->depth_test = (uint8_t)(rnd() & 1u);
    s->depth_write = (uint8_t)(rnd() & 1u);
}

#if FXL_ENABLE_RGB565
/* The paired RGB565 kernel (64-bit hosts) against the 32-bit accumulator loop, at every span
 * length (fxl__kernel565 itself keeps short spans in the 32-bit loop). */
#if FXL__PAIRED
#define K565(s, x, n, be, depth) \
    fxl__kernel565w(s, x, n, be, depth, fxl__pair_step((s)->d[A_R] << 8, (s)->d[A_G] << 8), \
                    fxl__pair_step((s)->d[A_B] << 8, (s)->d[A_Z]))
#else
#define K565 fxl__kernel565
#endif
static void test_kernel565_pairs(void)
{
    static uint8_t row0[2 * (SPAN_MAX + ROW_PAD)], row1[2 * (SPAN_MAX + ROW_PAD)];
    static fxl__depth_t dep0[SPAN_MAX + ROW_PAD], dep1[SPAN_MAX + ROW_PAD];
    int it, mism = 0;
    for (it = 0; it < 60000; it++) {
        fxl__span_t s0, s1;
        int n = 1 + (int)(rnd() % (it < 1000 ? 8u : (unsigned)SPAN_MAX)), x = (int)(rnd() % 4u);
        int mode = (int)(rnd() % 6u), k;
        rnd_span(&s0, n);
        for (k = 0; k < (int)(sizeof row0); k++)
            row0[k] = row1[k] = (uint8_t)rnd();
        for (k = 0; k < SPAN_MAX + ROW_PAD; k++)
            dep0[k] = dep1[k] = (fxl__depth_t)((rnd() & 1u) ? rnd() : 0xFFFFFFFFu);
        s0.row = row0;
        s0.drow = dep0;
        s0.written = rnd() % 1000u;
        s1 = s0;
        s1.row = row1;
        s1.drow = dep1;
        switch (mode) {
        case 0: K565(&s0, x, n, 0, 0); fxl__kernel565n(&s1, x, n, 0, 0); break;
        case 1: K565(&s0, x, n, 1, 0); fxl__kernel565n(&s1, x, n, 1, 0); break;
#if FXL_DEPTH_BITS
        case 2: K565(&s0, x, n, 0, 1); fxl__kernel565n(&s1, x, n, 0, 1); break;
        case 3: K565(&s0, x, n, 1, 1); fxl__kernel565n(&s1, x, n, 1, 1); break;
        case 4: K565(&s0, x, n, 0, 2); fxl__kernel565n(&s1, x, n, 0, 2); break;
        default:
            if (it & 1) {   /* the row loop's form: steps prepared in the span */
                fxl__span_prep565(&s0);
                fxl__kernel565r(&s0, x, n, (int)(it >> 1) & 1);
                fxl__kernel565n(&s1, x, n, (int)(it >> 1) & 1, 1);
            } else {
                K565(&s0, x, n, 1, 2);
                fxl__kernel565n(&s1, x, n, 1, 2);
            }
            break;
#else
        default: K565(&s0, x, n, 1, 0); fxl__kernel565n(&s1, x, n, 1, 0); break;
#endif
        }
        if (memcmp(row0, row1, sizeof row0) || memcmp(dep0, dep1, sizeof dep0) ||
            s0.written != s1.written) {
            if (mism++ < 5)
                FXT_CHECK_MSG(0, "span %d: n %d x %d mode %d a %08x %08x %08x %08x d %08x %08x %08x %08x",
                              it, n, x, mode, (unsigned)s0.a[A_Z], (unsigned)s0.a[A_R],
                              (unsigned)s0.a[A_G], (unsigned)s0.a[A_B], (unsigned)s0.d[A_Z],
                              (unsigned)s0.d[A_R], (unsigned)s0.d[A_G], (unsigned)s0.d[A_B]);
        }
    }
    FXT_CHECK_EQ_I(mism, 0);
}
#endif

int main(void)
{
#if FXL_ENABLE_RGB565
    FXT_RUN(test_kernel565_pairs);
#endif
    return fxt_done("kernels");
}

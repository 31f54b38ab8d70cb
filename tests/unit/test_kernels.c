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

/* The exact mode's RGB565 pixel computed independently: 64-bit division and products. */
static unsigned ref_level(uint32_t c, int32_t qq)
{
    int64_t t = (int64_t)fxl__s32(c) * (int64_t)(((uint64_t)1 << 46) / (uint64_t)qq);
    return t <= 0 ? 0u : t >= ((int64_t)1 << 42) ? 255u : (unsigned)(t >> 34);
}

#if FXL_ENABLE_RGB565
/* The perspective-exact RGB565 kernel (on 32-bit cores: the table reciprocal and 32-bit
 * products for most pixels; on 64-bit hosts the loop without clamps for the spans that
 * fxl__px64_fits admits) against the pixels of the plain formula, on spans up to SPAN_MAX
 * pixels, some with q near 2^14 and channels at the q / 16 bound at either end. */
static void test_kernel565_exact(void)
{
    static uint8_t row[2 * (SPAN_MAX + ROW_PAD)], want[2 * (SPAN_MAX + ROW_PAD)];
    static fxl__depth_t dep[SPAN_MAX + ROW_PAD], wdep[SPAN_MAX + ROW_PAD];
    int it, mism = 0;
#if FXL__PX64
    int fast = 0;
#endif
    for (it = 0; it < 40000; it++) {
        fxl__span_t s;
        int n = 1 + (int)(rnd() % ((it & 1) ? 64u : (unsigned)SPAN_MAX)), x = (int)(rnd() % 4u);
        int k, be = (int)(rnd() & 1u);
        int depth = FXL_DEPTH_BITS ? (int)(rnd() % 3u) : 0;
        uint32_t written, skipped = 0;
        rnd_span(&s, n);
        if (rnd() % 4u) {   /* perspective-like: q in (2^14, 2^28], A q = A q / 2^28 for A in range */
            uint32_t q0 = (1u << 14) + rnd() % (1u << 28), q1 = (1u << 14) + rnd() % (1u << 28);
            int edge = (int)(rnd() % 8u);
            if (edge == 1)   /* q near its lower bound 2^14 at one end */
                q0 = (1u << 14) - 2u + rnd() % 5u;
            else if (edge == 2)
                q1 = (1u << 14) - 2u + rnd() % 5u;
            s.a[A_Q] = q0;
            s.d[A_Q] = n > 1 ? (uint32_t)(((int64_t)q1 - q0) / (n - 1)) : 0u;
            for (k = A_R; k <= A_B; k++) {
                uint32_t a0 = (1u << 15) + rnd() % (255u << 16), a1 = (1u << 15) + rnd() % (255u << 16);
                uint32_t e0 = (uint32_t)(((uint64_t)a0 * q0) >> 28), e1 = (uint32_t)(((uint64_t)a1 * q1) >> 28);
                if (edge == 3 && rnd() % 2u)   /* at the q / 16 bound (just in, on it, or past) */
                    e0 = (q0 >> 4) - 2u + rnd() % 4u;
                else if (edge == 4 && rnd() % 2u)
                    e1 = (q1 >> 4) - 2u + rnd() % 4u;
                else if (edge == 5 && rnd() % 2u)   /* at 0, or just below at the far end */
                    e1 = rnd() % 3u;
                s.a[k] = e0 + (rnd() % 3u == 0 ? rnd() % 64u : 0u);
                s.d[k] = n > 1 ? (uint32_t)(((int64_t)e1 - s.a[k]) / (n - 1)) - (edge == 5 ? rnd() % 2u : 0u) : 0u;
            }
        }
#if FXL__PX64
        fast += n >= FXL__PX64_MIN && fxl__px64_fits(&s, n);
#endif
        for (k = 0; k < (int)(sizeof row); k++)
            row[k] = want[k] = (uint8_t)rnd();
        for (k = 0; k < SPAN_MAX + ROW_PAD; k++)
            dep[k] = wdep[k] = (fxl__depth_t)((rnd() & 1u) ? rnd() : 0xFFFFFFFFu);
        s.row = row;
        s.drow = dep;
        s.written = 0;
        /* the reference */
        for (k = 0; k < n; k++) {
            uint32_t c0 = s.a[A_R] + (uint32_t)k * s.d[A_R], c1 = s.a[A_G] + (uint32_t)k * s.d[A_G];
            uint32_t c2 = s.a[A_B] + (uint32_t)k * s.d[A_B], q = s.a[A_Q] + (uint32_t)k * s.d[A_Q];
            int32_t qq = fxl__s32(q) < (1 << 14) ? (1 << 14) : fxl__s32(q);
            unsigned v;
#if FXL_DEPTH_BITS
            if (depth) {
                fxl__depth_t zz = FXL__ZSTORE(s.a[A_Z] + (uint32_t)k * s.d[A_Z]);
                if ((depth == 1 || s.depth_test) && zz >= wdep[x + k]) {
                    skipped++;
                    continue;
                }
                if (depth == 1 || s.depth_write)
                    wdep[x + k] = zz;
            }
#endif
            v = ((ref_level(c0, qq) >> 3) << 11) | ((ref_level(c1, qq) >> 2) << 5) | (ref_level(c2, qq) >> 3);
            want[2 * (x + k)] = (uint8_t)(be ? v >> 8 : v);
            want[2 * (x + k) + 1] = (uint8_t)(be ? v : v >> 8);
        }
        written = (uint32_t)n - skipped;
        switch (depth * 2 + be) {
        case 0: fxl__kernel565p(&s, x, n, 0, 0); break;
        case 1: fxl__kernel565p(&s, x, n, 1, 0); break;
#if FXL_DEPTH_BITS
        case 2: fxl__kernel565p(&s, x, n, 0, 1); break;
        case 3: fxl__kernel565p(&s, x, n, 1, 1); break;
        case 4: fxl__kernel565p(&s, x, n, 0, 2); break;
        default: fxl__kernel565p(&s, x, n, 1, 2); break;
#else
        default: break;
#endif
        }
        if (memcmp(row, want, sizeof row) || memcmp(dep, wdep, sizeof dep) || s.written != written) {
            if (mism++ < 5)
                FXT_CHECK_MSG(0, "span %d: n %d depth %d q %08x dq %08x", it, n, depth,
                              (unsigned)s.a[A_Q], (unsigned)s.d[A_Q]);
        }
    }
    FXT_CHECK_EQ_I(mism, 0);
#if FXL__PX64
    FXT_CHECK_MSG(fast > 10000, "spans on the 64-bit loop: %d", fast);
#endif
}
#endif

#if FXL__RTAB
/* The table reciprocal against the division: every 7th q of its range (every 61st under the
 * sanitizers; every q with FXL_EXHAUSTIVE=1 in the environment, about 20 s), and the 32-bit
 * products against the 64-bit ones. */
static void test_recip_table(void)
{
#if defined(__SANITIZE_ADDRESS__)
    uint32_t stride = 61;
#else
    uint32_t stride = 7;
#endif
    uint32_t q, bad = 0;
    int it;
    if (getenv("FXL_EXHAUSTIVE") && strcmp(getenv("FXL_EXHAUSTIVE"), "1") == 0)
        stride = 1;
    for (q = 1u << 15; q < (1u << 30); q += stride) {
        if (fxl__recip46t(q) != (uint32_t)(((uint64_t)1 << 46) / q) && bad++ < 5)
            FXT_CHECK_MSG(0, "q %u: %u", (unsigned)q, (unsigned)fxl__recip46t(q));
    }
    FXT_CHECK_EQ_I(bad, 0);
    for (it = 0; it < 1000000; it++) {
        uint32_t qq = (1u << 15) + rnd() % ((1u << 29) - (1u << 15));
        uint32_t c = (uint32_t)(((uint64_t)rnd() * (4u * (uint64_t)qq)) >> 32);
        uint32_t iv = (uint32_t)(((uint64_t)1 << 46) / qq);
        uint64_t t = (uint64_t)c * iv;
        if (fxl__pmul16(c, iv >> 16, iv & 0xFFFFu) != (uint32_t)(t >> 16) && bad++ < 5)
            FXT_CHECK_MSG(0, "c %u q %u", (unsigned)c, (unsigned)qq);
    }
    FXT_CHECK_EQ_I(bad, 0);
}
#endif

int main(void)
{
#if FXL_ENABLE_RGB565
    FXT_RUN(test_kernel565_pairs);
    FXT_RUN(test_kernel565_exact);
#endif
#if FXL__RTAB
    FXT_RUN(test_recip_table);
#endif
    return fxt_done("kernels");
}

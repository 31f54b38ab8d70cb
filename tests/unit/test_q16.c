/* Scalar Q16.16 against exact integer references and double: conversions, add/sub,
 * mul, div, recip, sqrt, rsqrt, sin/cos, atan2, angle conversions, lerp, saturation. */
#include "test_q16_util.h"

/* Each binary test runs every pair of edges and then TQ_ITERS random pairs drawn from three
 * distributions (uniform bits, random magnitude, small values). */
static void tq_pair(long i, int32_t *a, int32_t *b)
{
    if (i < (long)TQ_NEDGES * TQ_NEDGES) {
        *a = tq_edges[i / TQ_NEDGES];
        *b = tq_edges[i % TQ_NEDGES];
        return;
    }
    switch (i % 3) {
    case 0: *a = tq_i32(); *b = tq_i32(); break;
    case 1: *a = tq_logi(); *b = tq_logi(); break;
    default: *a = tq_range(0x40000); *b = tq_logi(); break;
    }
}
#define TQ_PAIRS (TQ_ITERS + (long)TQ_NEDGES * TQ_NEDGES)

static void test_conversions(void)
{
    long i;
    int32_t k;
    for (k = -40000; k <= 40000; k++)
        FXT_CHECK_EQ_I(q16_from_int(k), tq_sat((int64_t)k * 65536));
    FXT_CHECK_EQ_I(q16_from_int(INT32_MAX), INT32_MAX);
    FXT_CHECK_EQ_I(q16_from_int(INT32_MIN), INT32_MIN);
    for (i = 0; i < TQ_PAIRS; i++) {
        int32_t a, b;
        double d;
        tq_pair(i, &a, &b);
        d = a / 65536.0;
        FXT_CHECK_EQ_I(q16_floor_int(a), (int64_t)floor(d));
        FXT_CHECK_EQ_I(q16_ceil_int(a), (int64_t)ceil(d));
        /* round(): C99's round is half away from zero, the rule Fixel uses. */
        FXT_CHECK_EQ_I(q16_round_int(a), (int64_t)round(d));
        tq_mix(q16_round_int(a));
    }
    FXT_CHECK_EQ_I(q16_round_int(0x18000), 2);
    FXT_CHECK_EQ_I(q16_round_int(-0x18000), -2);
    FXT_CHECK_EQ_I(q16_round_int(0x17FFF), 1);
    FXT_CHECK_EQ_I(q16_round_int(INT32_MAX), 32768);
    FXT_CHECK_EQ_I(q16_round_int(INT32_MIN), -32768);
    FXT_CHECK_EQ_I(q16_ceil_int(INT32_MAX), 32768);
    FXT_CHECK(Q16(1.5) == 0x18000 && Q16(-0.25) == -0x4000 && Q16_DEG(90) == Q16_TURN_QUARTER);
}

static void test_add_sub_minmax(void)
{
    long i;
    for (i = 0; i < TQ_PAIRS; i++) {
        int32_t a, b;
        int64_t s, d;
        tq_pair(i, &a, &b);
        s = (int64_t)a + b;
        d = (int64_t)a - b;
        FXT_CHECK_EQ_I(q16_add_sat(a, b), tq_sat(s));
        FXT_CHECK_EQ_I(q16_sub_sat(a, b), tq_sat(d));
        if (s >= INT32_MIN && s <= INT32_MAX)
            FXT_CHECK_EQ_I(q16_add(a, b), s);
        if (d >= INT32_MIN && d <= INT32_MAX)
            FXT_CHECK_EQ_I(q16_sub(a, b), d);
        FXT_CHECK_EQ_I(q16_min(a, b), a < b ? a : b);
        FXT_CHECK_EQ_I(q16_max(a, b), a > b ? a : b);
        FXT_CHECK_EQ_I(q16_abs(a), a == INT32_MIN ? INT32_MAX : (a < 0 ? -a : a));
        if (a <= b)
            FXT_CHECK_EQ_I(q16_clamp(tq_i32() , a, b) >= a && q16_clamp(tq_i32(), a, b) <= b, 1);
    }
    FXT_CHECK_EQ_I(q16_clamp(5, 1, 3), 3);
    FXT_CHECK_EQ_I(q16_clamp(-5, 1, 3), 1);
    FXT_CHECK_EQ_I(q16_clamp(2, 1, 3), 2);
}

static void test_mul64_round64(void)
{
    long i;
    for (i = 0; i < TQ_PAIRS; i++) {
        int32_t a, b;
        int64_t p, v;
        tq_pair(i, &a, &b);
        p = (int64_t)a * b;
        FXT_CHECK_EQ_I(q16_mul64(a, b), p);
        tq_mix(q16_mul64(a, b));
        {
            uint64_t bits = tq_next();   /* one random draw per statement */
            v = (int64_t)(bits >> (tq_next() % 64));
        }
        if (tq_next() & 1)
            v = -v;
        FXT_CHECK_EQ_I(q16_round64_sat(v), tq_sat(tq_round_shift(v, 16)));
        FXT_CHECK_EQ_I(q16_round64_sat(p), tq_sat(tq_round_shift(p, 16)));
    }
    FXT_CHECK_EQ_I(q16_mul64(INT32_MIN, INT32_MIN), (int64_t)1 << 62);
    FXT_CHECK_EQ_I(q16_round64_sat(INT64_MAX), INT32_MAX);
    FXT_CHECK_EQ_I(q16_round64_sat(INT64_MIN), INT32_MIN);
    FXT_CHECK_EQ_I(q16_round64_sat(((int64_t)INT32_MAX << 16) + 0x7FFF), INT32_MAX);
    FXT_CHECK_EQ_I(q16_round64_sat(-((int64_t)1 << 47) - 0x8000), INT32_MIN);
    FXT_CHECK_EQ_I(q16_round64_sat(-((int64_t)1 << 47) - 0x7FFF), INT32_MIN);
}

static void test_mul(void)
{
    tq_row *r = tq_row_new("q16_mul", 0.5, 1);
    tq_row *rs = tq_row_new("q16_mul_sat", 0.5, 1);
    long i;
    for (i = 0; i < TQ_PAIRS; i++) {
        int32_t a, b;
        int64_t p, ref;
        tq_pair(i, &a, &b);
        p = (int64_t)a * b;
        ref = tq_round_shift(p, 16);
        if (ref >= INT32_MIN && ref <= INT32_MAX) {
            int32_t got = q16_mul(a, b);
            tq_err(r, got, (double)a * (double)b / 65536.0);
            r->mismatches += got != ref;
        } else {
            r->samples++;   /* out of q16_mul's domain: only q16_mul_sat is defined there */
        }
        {
            int32_t got = q16_mul_sat(a, b);
            rs->mismatches += got != tq_sat(ref);
            if (ref >= INT32_MIN && ref <= INT32_MAX)
                tq_err(rs, got, (double)a * (double)b / 65536.0);
            else
                rs->samples++;
            tq_mix(got);
        }
    }
    /* Ties go away from zero: 1.5 ulp * 0.5 etc. */
    FXT_CHECK_EQ_I(q16_mul(3, 0x8000), 2);
    FXT_CHECK_EQ_I(q16_mul(-3, 0x8000), -2);
    FXT_CHECK_EQ_I(q16_mul(1, 0x8000), 1);
    FXT_CHECK_EQ_I(q16_mul(-1, 0x8000), -1);
    FXT_CHECK_EQ_I(q16_mul(1, 0x7FFF), 0);
    FXT_CHECK_EQ_I(q16_mul_sat(INT32_MIN, INT32_MIN), INT32_MAX);
    FXT_CHECK_EQ_I(q16_mul_sat(INT32_MIN, INT32_MAX), INT32_MIN);
    FXT_CHECK_EQ_I(q16_mul_sat(INT32_MIN, Q16_ONE), INT32_MIN);
    FXT_CHECK_EQ_I(q16_mul_sat(INT32_MAX, -Q16_ONE), -INT32_MAX);
    tq_row_check(r);
    tq_row_check(rs);
}

static int32_t tq_div_ref(int32_t a, int32_t b)
{
    if (b == 0)
        return a < 0 ? INT32_MIN : INT32_MAX;
    return tq_sat(tq_round_div((int64_t)a * 65536, b));
}

static void test_div_recip(void)
{
    tq_row *r = tq_row_new("q16_div", 0.5, 1);
    tq_row *rr = tq_row_new("q16_recip", 0.5, 1);
    long i;
    for (i = 0; i < TQ_PAIRS; i++) {
        int32_t a, b, got, ref;
        tq_pair(i, &a, &b);
        got = q16_div(a, b);
        ref = tq_div_ref(a, b);
        r->mismatches += got != ref;
        if (b != 0 && ref != INT32_MAX && ref != INT32_MIN)
            tq_err(r, got, (double)a * 65536.0 / (double)b);
        else
            r->samples++;
        tq_mix(got);
        got = q16_recip(b);
        ref = tq_div_ref(Q16_ONE, b);
        rr->mismatches += got != ref;
        if (b != 0 && ref != INT32_MAX && ref != INT32_MIN)
            tq_err(rr, got, 4294967296.0 / (double)b);
        else
            rr->samples++;
        tq_mix(got);
    }
    FXT_CHECK_EQ_I(q16_div(Q16_ONE, 0), INT32_MAX);
    FXT_CHECK_EQ_I(q16_div(0, 0), INT32_MAX);
    FXT_CHECK_EQ_I(q16_div(-1, 0), INT32_MIN);
    FXT_CHECK_EQ_I(q16_div(INT32_MIN, -Q16_ONE), INT32_MAX);
    FXT_CHECK_EQ_I(q16_div(INT32_MIN, Q16_ONE), INT32_MIN);
    FXT_CHECK_EQ_I(q16_div(1, 2 * Q16_ONE), 1);     /* 0.5 ulp: tie away from zero */
    FXT_CHECK_EQ_I(q16_div(-1, 2 * Q16_ONE), -1);
    FXT_CHECK_EQ_I(q16_div(Q16(1), Q16(3)), 21845);
    FXT_CHECK_EQ_I(q16_recip(1), INT32_MAX);
    FXT_CHECK_EQ_I(q16_recip(-2), INT32_MIN);       /* -32768 exactly */
    FXT_CHECK_EQ_I(q16_recip(2), INT32_MAX);
    tq_row_check(r);
    tq_row_check(rr);
}

static int32_t tq_sqrt_ref(int32_t a)
{
    uint64_t n, s;
    if (a <= 0)
        return 0;
    n = (uint64_t)a << 16;
    s = tq_isqrt(n);
    return (int32_t)(s + (n - s * s > s));
}

static void test_sqrt_rsqrt(void)
{
    tq_row *r = tq_row_new("q16_sqrt", 0.5, 1);
    tq_row *rr = tq_row_new("q16_rsqrt", 1.0, 0);
    long i;
    for (i = 0; i < TQ_PAIRS; i++) {
        int32_t a, b, got;
        tq_pair(i, &a, &b);
        if (i % 2)
            a = b;
        got = q16_sqrt(a);
        r->mismatches += got != tq_sqrt_ref(a);
        tq_err(r, got, a > 0 ? sqrt((double)a * 65536.0) : 0.0);
        tq_mix(got);
        got = q16_rsqrt(a);
        if (a > 0)
            tq_err(rr, got, 16777216.0 / sqrt((double)a));
        else {
            FXT_CHECK_EQ_I(got, INT32_MAX);
            rr->samples++;
        }
        tq_mix(got);
    }
    /* Every sqrt with a 16-bit input exhaustively, and the perfect squares and their
     * neighbours, where an off-by-one in the remainder test would show. */
    for (i = 0; i < 65536; i++) {
        uint64_t k = (uint64_t)i * 2896 + 1;  /* k^2 up to 2^47 */
        int32_t a = (int32_t)i, g = q16_sqrt(a);
        r->mismatches += g != tq_sqrt_ref(a);
        if (k * k < ((uint64_t)1 << 47)) {
            int32_t sq = (int32_t)((k * k) >> 16);
            r->mismatches += q16_sqrt(sq) != tq_sqrt_ref(sq);
            r->mismatches += q16_sqrt(sq + 1) != tq_sqrt_ref(sq + 1);
        }
    }
    FXT_CHECK_EQ_I(q16_sqrt(Q16(4)), Q16(2));
    FXT_CHECK_EQ_I(q16_sqrt(-5), 0);
    FXT_CHECK_EQ_I(q16_sqrt(1), 256);
    FXT_CHECK_EQ_I(q16_sqrt(INT32_MAX), 11863283);
    FXT_CHECK_EQ_I(q16_rsqrt(1), 16777216);
    FXT_CHECK_EQ_I(q16_rsqrt(Q16(4)), Q16(0.5));
    tq_row_check(r);
    tq_row_check(rr);
}

/* floor(sqrt(n)) of a 64-bit integer: r^2 <= n <= r^2 + 2r (so n < (r + 1)^2) and the
 * remainder n - r^2, checked in integers (r^2 < 2^64; (r + 1)^2 can overflow), on random
 * values of every magnitude, the perfect squares and their neighbours, and the ends. */
static void tq_isqrt_check(uint64_t n)
{
    uint64_t rem = ~(uint64_t)0, rr;
    uint32_t r = q16_isqrt64(n, &rem);
    rr = (uint64_t)r * r;
    FXT_CHECK(rr <= n && n - rr <= 2u * (uint64_t)r);
    FXT_CHECK(rem == n - rr);
    FXT_CHECK(q16_isqrt64(n, NULL) == r);
}

static void test_isqrt64(void)
{
    static const uint64_t ends[] = { 0, 1, 2, 3, 4, 5, 8, 9, 15, 16, 17,
                                     0xFFFFFFFFFFFFFFFFull, 0xFFFFFFFE00000001ull,
                                     0xFFFFFFFE00000000ull, (uint64_t)1 << 62, ((uint64_t)1 << 62) - 1 };
    long i;
    unsigned k;
    for (k = 0; k < sizeof ends / sizeof ends[0]; k++)
        tq_isqrt_check(ends[k]);
    FXT_CHECK_EQ_I((int64_t)q16_isqrt64(0xFFFFFFFFFFFFFFFFull, NULL), (int64_t)0xFFFFFFFFu);
    FXT_CHECK_EQ_I((int64_t)q16_isqrt64(0xFFFFFFFE00000001ull, NULL), (int64_t)0xFFFFFFFFu);
    FXT_CHECK_EQ_I((int64_t)q16_isqrt64(0xFFFFFFFE00000000ull, NULL), (int64_t)0xFFFFFFFEu);
    for (i = 0; i < TQ_ITERS / 8; i++) {
        uint64_t n = tq_next() >> (tq_u32() % 64u);
        uint64_t q = (uint64_t)(uint32_t)(tq_next() >> (tq_u32() % 32u)), sq = q * q;
        tq_isqrt_check(n);
        tq_isqrt_check(sq);
        tq_isqrt_check(sq - 1u);   /* q = 0: 2^64 - 1 */
        tq_isqrt_check(sq + 1u);
        tq_isqrt_check(sq + 2u * q);
    }
}

static double tq_turn_rad(uint32_t a) { return (double)a * (2.0 * TQ_PI / 4294967296.0); }

/* The bound of each table size (fixel_config.h); the default must meet the 2 ulp. */
static double tq_trig_bound(void)
{
    switch (FXL_TRIG_TABLE_BITS) {
    case 6: return 3.5;
    case 7: return 1.5;
    case 8: return 0.75;
    default: return 0.6;
    }
}

static void test_sin_cos(void)
{
    tq_row *rs = tq_row_new("q16_sin", tq_trig_bound(), 0);
    tq_row *rc = tq_row_new("q16_cos", tq_trig_bound(), 0);
    long i;
    static const uint32_t edges[] = { 0, 1, 0xFFFFFFFFu, 0x40000000u, 0x3FFFFFFFu, 0x40000001u,
        0x80000000u, 0x7FFFFFFFu, 0xC0000000u, 0x20000000u, 0x00FFFFFFu, 0x01000000u };
    for (i = 0; i < TQ_ITERS + 12; i++) {
        uint32_t a = i < 12 ? edges[i] : tq_u32();
        q16_t s, c;
        q16_sincos(a, &s, &c);
        tq_err(rs, s, sin(tq_turn_rad(a)) * 65536.0);
        tq_err(rc, c, cos(tq_turn_rad(a)) * 65536.0);
        FXT_CHECK(s == q16_sin(a) && c == q16_cos(a));
        FXT_CHECK(q16_sin(0u - a) == -s);                 /* odd */
        FXT_CHECK(q16_sin(0x80000000u - a) == s);         /* sin(pi - x) = sin(x) */
        tq_mix(s);
        tq_mix(c);
    }
    FXT_CHECK_EQ_I(q16_sin(0), 0);
    FXT_CHECK_EQ_I(q16_sin(Q16_TURN_QUARTER), Q16_ONE);
    FXT_CHECK_EQ_I(q16_cos(0), Q16_ONE);
    FXT_CHECK_EQ_I(q16_cos(Q16_TURN_HALF), -Q16_ONE);
    FXT_CHECK(abs(q16_sin(Q16_DEG(30)) - Q16(0.5)) <= (int)tq_trig_bound());
    tq_row_check(rs);
    tq_row_check(rc);
}

static void test_atan2(void)
{
    tq_row *r = tq_row_new("q16_atan2", 4.0, 0);
    long i;
    for (i = 0; i < TQ_PAIRS; i++) {
        int32_t y, x, got;
        tq_pair(i, &y, &x);
        got = q16_atan2(y, x);
        tq_err(r, got, (x == 0 && y == 0) ? 0.0 : atan2((double)y, (double)x) * 65536.0);
        FXT_CHECK(got >= -205887 && got <= 205887);   /* within [-pi, pi] after rounding */
        tq_mix(got);
    }
    FXT_CHECK_EQ_I(q16_atan2(0, 0), 0);
    FXT_CHECK_EQ_I(q16_atan2(0, -Q16_ONE), 205887);   /* +pi on the negative x axis */
    FXT_CHECK_EQ_I(q16_atan2(0, Q16_ONE), 0);
    FXT_CHECK_EQ_I(q16_atan2(Q16_ONE, 0), 102944);    /* pi/2 = 102943.7 */
    FXT_CHECK_EQ_I(q16_atan2(-Q16_ONE, 0), -102944);
    tq_row_check(r);
}

static void test_angles(void)
{
    /* from_rad in binary-angle units (2^-32 turn): the 2^17-scaled constant is good to
     * 2^-31 relative, i.e. a few units for |rad| < 4 pi; the table shows it in q16 ulp. */
    tq_row *rf = tq_row_new("q16_angle_from_rad (turn/2^32)", 4.0, 0);
    tq_row *rt = tq_row_new("q16_angle_to_rad", 1.0, 0);
    long i;
    for (i = 0; i < TQ_ITERS; i++) {
        int32_t rad = tq_range(823550);   /* 4 pi */
        uint32_t a = tq_u32(), got;
        double ref = (double)rad / 65536.0 / (2.0 * TQ_PI) * 4294967296.0, e;
        got = q16_angle_from_rad(rad);
        e = (double)(int32_t)(got - (uint32_t)(int64_t)llround(ref)) + (llround(ref) - ref);
        tq_err(rf, e, 0);
        tq_err(rt, q16_angle_to_rad(a), (double)(int32_t)a * (2.0 * TQ_PI / 4294967296.0) * 65536.0);
        tq_mix(got);
    }
    /* pi in q16 is 0.416 ulp short of pi: 2^31 - 4342.4 binary-angle units */
    FXT_CHECK(labs((long)(q16_angle_from_rad(205887) - 2147479306u)) <= 2);
    FXT_CHECK_EQ_I(q16_angle_from_rad(-205887), 0u - q16_angle_from_rad(205887));
    FXT_CHECK_EQ_I(q16_angle_from_rad(0), 0);
    FXT_CHECK_EQ_I(q16_angle_to_rad(Q16_TURN_QUARTER), 102944);
    FXT_CHECK_EQ_I(q16_angle_to_rad(Q16_TURN_HALF), -205887);
    tq_row_check(rf);
    tq_row_check(rt);
}

static void test_lerp(void)
{
    tq_row *r = tq_row_new("q16_lerp", 0.5, 1);
    long i;
    for (i = 0; i < TQ_PAIRS; i++) {
        int32_t a, b, t = tq_range(Q16_ONE), got;
        int64_t ref;
        tq_pair(i, &a, &b);
        if (i % 5 == 0)
            t = (i % 10 == 0) ? 0 : Q16_ONE;
        got = q16_lerp(a, b, t);
        ref = tq_sat(tq_round_shift((int64_t)a * 65536 + ((int64_t)b - a) * t, 16));
        r->mismatches += got != ref;
        if (ref != INT32_MAX && ref != INT32_MIN)
            tq_err(r, got, (double)a + ((double)b - a) * (t / 65536.0));
        else
            r->samples++;
        tq_mix(got);
    }
    FXT_CHECK_EQ_I(q16_lerp(INT32_MIN, INT32_MAX, Q16_ONE), INT32_MAX);
    FXT_CHECK_EQ_I(q16_lerp(INT32_MIN, INT32_MAX, 0), INT32_MIN);
    tq_row_check(r);
}

int main(int argc, char **argv)
{
    tq_json_path = argc > 1 ? argv[1] : NULL;
    tq_seed(0x5EED0001u);
    FXT_RUN(test_conversions);
    FXT_RUN(test_add_sub_minmax);
    FXT_RUN(test_mul64_round64);
    FXT_RUN(test_mul);
    FXT_RUN(test_div_recip);
    FXT_RUN(test_sqrt_rsqrt);
    FXT_RUN(test_isqrt64);
    FXT_RUN(test_sin_cos);
    FXT_RUN(test_atan2);
    FXT_RUN(test_angles);
    FXT_RUN(test_lerp);
    tq_print_table("q16 scalar");
    printf("digest %016llx\n", (unsigned long long)tq_digest);
    return fxt_done("test_q16");
}

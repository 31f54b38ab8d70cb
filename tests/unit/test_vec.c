/* vec3 and vec4 against exact integer references and double. */
#include "test_q16_util.h"
#include "fixel/vec.h"

/* round(sum(p) / 2^16) saturated, computed exactly by splitting each product at 2^16 (a
 * different route from the library's quarter sums). */
static int32_t tv_sum_ref(const int64_t *p, int n)
{
    int64_t q = 0, r = 0, qq, rr;
    int i;
    for (i = 0; i < n; i++) {
        int64_t lo = p[i] % 65536;
        if (lo < 0)
            lo += 65536;
        q += (p[i] - lo) / 65536;
        r += lo;
    }
    qq = q + r / 65536;
    rr = r % 65536;
    if (qq >= 0)
        return tq_sat(qq + (rr >= 32768));
    return tq_sat(qq + (rr > 32768));
}

static int32_t tv_comp(void)
{
    switch (tq_next() % 4) {
    case 0: return tq_i32();
    case 1: return tq_logi();
    case 2: return tq_range(Q16_ONE * 8);
    default: return tq_edges[tq_next() % TQ_NEDGES];
    }
}
/* One component per statement: argument evaluation order is unspecified, and the inputs
 * must be the same on every compiler for the digest to compare across targets. */
static q16_vec3_t tv_v3(void)
{
    q16_t x = tv_comp();
    q16_t y = tv_comp();
    q16_t z = tv_comp();
    return q16_vec3(x, y, z);
}

/* A vector of random direction and random magnitude 2^-16 .. 2^15. */
static q16_vec3_t tv_dir3(double *x, double *y, double *z)
{
    double s = ldexp(1.0, (int)(tq_next() % 31));
    s *= 0.5 + 0.5 * fabs(tq_unit());
    *x = tq_unit() * s;
    *y = tq_unit() * s;
    *z = tq_unit() * s;
    return q16_vec3((q16_t)*x, (q16_t)*y, (q16_t)*z);
}

static void test_dot_cross(void)
{
    tq_row *rd = tq_row_new("q16_vec3_dot", 0.5, 1);
    tq_row *rc = tq_row_new("q16_vec3_cross", 0.5, 1);
    tq_row *r4 = tq_row_new("q16_vec4_dot", 0.5, 1);
    long i;
    for (i = 0; i < TQ_ITERS; i++) {
        q16_vec3_t a = tv_v3(), b = tv_v3(), c;
        q16_vec4_t a4 = q16_vec4(a.x, a.y, a.z, tv_comp()), b4 = q16_vec4(b.x, b.y, b.z, tv_comp());
        int64_t p[4];
        int32_t got, ref;
        p[0] = (int64_t)a.x * b.x; p[1] = (int64_t)a.y * b.y; p[2] = (int64_t)a.z * b.z;
        got = q16_vec3_dot(a, b);
        ref = tv_sum_ref(p, 3);
        rd->mismatches += got != ref;
        if (ref != INT32_MAX && ref != INT32_MIN)
            tq_err(rd, got, ((double)p[0] + (double)p[1] + (double)p[2]) / 65536.0);
        else
            rd->samples++;
        tq_mix(got);
        p[3] = (int64_t)a4.w * b4.w;
        got = q16_vec4_dot(a4, b4);
        ref = tv_sum_ref(p, 4);
        r4->mismatches += got != ref;
        if (ref != INT32_MAX && ref != INT32_MIN)
            tq_err(r4, got, ((double)p[0] + (double)p[1] + (double)p[2] + (double)p[3]) / 65536.0);
        else
            r4->samples++;
        c = q16_vec3_cross(a, b);
        p[0] = (int64_t)a.y * b.z; p[1] = -((int64_t)a.z * b.y);
        ref = tv_sum_ref(p, 2);
        rc->mismatches += c.x != ref;
        if (ref != INT32_MAX && ref != INT32_MIN)
            tq_err(rc, c.x, ((double)p[0] + (double)p[1]) / 65536.0);
        else
            rc->samples++;
        p[0] = (int64_t)a.z * b.x; p[1] = -((int64_t)a.x * b.z);
        rc->mismatches += c.y != tv_sum_ref(p, 2);
        p[0] = (int64_t)a.x * b.y; p[1] = -((int64_t)a.y * b.x);
        rc->mismatches += c.z != tv_sum_ref(p, 2);
        tq_mix(c.x ^ c.y ^ c.z);
    }
    {   /* the extreme that overflows a plain 64-bit sum */
        q16_vec3_t m = q16_vec3(INT32_MIN, INT32_MIN, INT32_MIN);
        FXT_CHECK_EQ_I(q16_vec3_dot(m, m), INT32_MAX);
        FXT_CHECK_EQ_I(q16_vec3_dot(m, q16_vec3(INT32_MAX, INT32_MAX, INT32_MAX)), INT32_MIN);
    }
    tq_row_check(rd);
    tq_row_check(rc);
    tq_row_check(r4);
}

static int32_t tv_len_ref(const int32_t *c, int n)
{
    uint64_t s = 0, r;
    int i;
    for (i = 0; i < n; i++) {
        uint64_t a = c[i] < 0 ? (uint64_t)-(int64_t)c[i] : (uint64_t)c[i], t = s + a * a;
        if (t < s)
            return INT32_MAX;
        s = t;
    }
    r = tq_isqrt(s);
    r += s - r * r > r;
    return r > INT32_MAX ? INT32_MAX : (int32_t)r;
}

static void test_length(void)
{
    tq_row *r3 = tq_row_new("q16_vec3_length", 0.5, 1);
    tq_row *r4 = tq_row_new("q16_vec4_length", 0.5, 1);
    long i;
    for (i = 0; i < TQ_ITERS; i++) {
        int32_t c[4];
        int32_t got, ref;
        int k;
        for (k = 0; k < 4; k++)
            c[k] = tv_comp();
        got = q16_vec3_length(q16_vec3(c[0], c[1], c[2]));
        ref = tv_len_ref(c, 3);
        r3->mismatches += got != ref;
        if (ref != INT32_MAX)
            tq_err(r3, got, sqrt((double)c[0] * c[0] + (double)c[1] * c[1] + (double)c[2] * c[2]));
        else
            r3->samples++;
        tq_mix(got);
        got = q16_vec4_length(q16_vec4(c[0], c[1], c[2], c[3]));
        ref = tv_len_ref(c, 4);
        r4->mismatches += got != ref;
        if (ref != INT32_MAX)
            tq_err(r4, got, sqrt((double)c[0] * c[0] + (double)c[1] * c[1] + (double)c[2] * c[2]
                                 + (double)c[3] * c[3]));
        else
            r4->samples++;
    }
    FXT_CHECK_EQ_I(q16_vec3_length(q16_vec3(Q16(3), Q16(4), 0)), Q16(5));
    FXT_CHECK_EQ_I(q16_vec4_length(q16_vec4(INT32_MIN, INT32_MIN, INT32_MIN, INT32_MIN)), INT32_MAX);
    FXT_CHECK_EQ_I(q16_vec3_length(q16_vec3(1, 0, 0)), 1);
    tq_row_check(r3);
    tq_row_check(r4);
}

static void test_normalize(void)
{
    tq_row *rl = tq_row_new("q16_vec3_normalize |n|-1", 2.0, 0);
    tq_row *rc = tq_row_new("q16_vec3_normalize comp", 1.0, 0);
    tq_row *r4 = tq_row_new("q16_vec4_normalize |n|-1", 2.0, 0);
    long i;
    for (i = 0; i < TQ_ITERS; i++) {
        double x, y, z, L, nl, w;
        q16_vec3_t v = tv_dir3(&x, &y, &z), n;
        q16_vec4_t v4, n4;
        if (v.x == 0 && v.y == 0 && v.z == 0)
            v.x = 1;
        x = v.x; y = v.y; z = v.z;
        L = sqrt(x * x + y * y + z * z);
        n = q16_vec3_normalize(v);
        nl = sqrt((double)n.x * n.x + (double)n.y * n.y + (double)n.z * n.z);
        tq_err(rl, nl, 65536.0);
        tq_err(rc, n.x, x / L * 65536.0);
        tq_err(rc, n.y, y / L * 65536.0);
        tq_err(rc, n.z, z / L * 65536.0);
        rc->samples -= 2;
        tq_mix(n.x ^ n.y ^ n.z);
        w = tv_comp();
        v4 = q16_vec4(v.x, v.y, v.z, (q16_t)w);
        n4 = q16_vec4_normalize(v4);
        nl = sqrt((double)n4.x * n4.x + (double)n4.y * n4.y + (double)n4.z * n4.z
                  + (double)n4.w * n4.w);
        tq_err(r4, nl, 65536.0);
    }
    {   /* edges: zero stays zero, the largest and smallest vectors */
        q16_vec3_t z = q16_vec3_normalize(q16_vec3(0, 0, 0)), n;
        FXT_CHECK(z.x == 0 && z.y == 0 && z.z == 0);
        n = q16_vec3_normalize(q16_vec3(INT32_MIN, INT32_MIN, INT32_MIN));
        FXT_CHECK(n.x == -37837 && n.y == -37837 && n.z == -37837);   /* -1/sqrt 3 */
        n = q16_vec3_normalize(q16_vec3(0, -1, 0));
        FXT_CHECK(n.x == 0 && n.y == -Q16_ONE && n.z == 0);
        n = q16_vec3_normalize(q16_vec3(1, 1, 0));
        FXT_CHECK(n.x == 46341 && n.y == 46341);
    }
    tq_row_check(rl);
    tq_row_check(rc);
    tq_row_check(r4);
}

static void test_linear(void)
{
    long i;
    for (i = 0; i < TQ_ITERS / 4; i++) {
        q16_vec3_t a, b;
        a.x = tq_range(1 << 29); a.y = tq_range(1 << 29); a.z = tq_range(1 << 29);
        b.x = tq_range(1 << 29); b.y = tq_range(1 << 29); b.z = tq_range(1 << 29);
        q16_t s = tq_range(Q16_ONE * 2), t = tq_range(Q16_ONE);
        q16_vec3_t r = q16_vec3_add(a, b);
        FXT_CHECK(r.x == a.x + b.x && r.y == a.y + b.y && r.z == a.z + b.z);
        r = q16_vec3_sub(a, b);
        FXT_CHECK(r.x == a.x - b.x && r.y == a.y - b.y && r.z == a.z - b.z);
        r = q16_vec3_neg(a);
        FXT_CHECK(r.x == -a.x && r.y == -a.y && r.z == -a.z);
        r = q16_vec3_scale(a, s);
        FXT_CHECK(r.x == tq_round_shift((int64_t)a.x * s, 16) && r.z == tq_round_shift((int64_t)a.z * s, 16));
        r = q16_vec3_lerp(a, b, t);
        FXT_CHECK(r.y == tq_round_shift((int64_t)a.y * 65536 + ((int64_t)b.y - a.y) * t, 16));
        {
            q16_vec4_t a4 = q16_vec4(a.x, a.y, a.z, b.x), b4 = q16_vec4(b.z, b.y, a.x, a.z), r4;
            r4 = q16_vec4_add(a4, b4);
            FXT_CHECK(r4.w == a4.w + b4.w && r4.x == a4.x + b4.x);
            r4 = q16_vec4_sub(a4, b4);
            FXT_CHECK(r4.w == a4.w - b4.w && r4.y == a4.y - b4.y);
            r4 = q16_vec4_scale(a4, s);
            FXT_CHECK(r4.w == tq_round_shift((int64_t)a4.w * s, 16));
        }
    }
    {   /* -(-32768) does not fit: it saturates (as q16_abs), it must not overflow */
        q16_vec3_t r = q16_vec3_neg(q16_vec3(Q16_MIN, Q16_MAX, -1));
        FXT_CHECK(r.x == Q16_MAX && r.y == -Q16_MAX && r.z == 1);
    }
    {   /* results beyond the q16 range saturate per component; in range they are exact */
        q16_vec3_t a = q16_vec3(Q16_MAX, Q16_MIN, Q16(20000)), b = q16_vec3(1, -1, Q16(-20000)), r;
        q16_vec4_t a4 = q16_vec4(Q16_MAX, Q16_MIN, Q16(20000), 5), r4;
        r = q16_vec3_add(a, b);
        FXT_CHECK(r.x == Q16_MAX && r.y == Q16_MIN && r.z == 0);
        r = q16_vec3_sub(a, b);
        FXT_CHECK(r.x == Q16_MAX - 1 && r.y == Q16_MIN + 1 && r.z == Q16_MAX);
        r = q16_vec3_sub(b, a);
        FXT_CHECK(r.x == -Q16_MAX + 1 && r.y == Q16_MAX && r.z == Q16_MIN);
        r = q16_vec3_scale(a, Q16(2));
        FXT_CHECK(r.x == Q16_MAX && r.y == Q16_MIN && r.z == Q16_MAX);
        r = q16_vec3_scale(a, Q16(-1.5));
        FXT_CHECK(r.x == Q16_MIN && r.y == Q16_MAX && r.z == Q16(-30000));
        r4 = q16_vec4_add(a4, q16_vec4(1, -1, Q16(20000), -5));
        FXT_CHECK(r4.x == Q16_MAX && r4.y == Q16_MIN && r4.z == Q16_MAX && r4.w == 0);
        r4 = q16_vec4_sub(a4, q16_vec4(-1, 1, Q16(-20000), 5));
        FXT_CHECK(r4.x == Q16_MAX && r4.y == Q16_MIN && r4.z == Q16_MAX && r4.w == 0);
        r4 = q16_vec4_scale(a4, Q16(2));
        FXT_CHECK(r4.x == Q16_MAX && r4.y == Q16_MIN && r4.z == Q16_MAX && r4.w == 10);
    }
}

int main(int argc, char **argv)
{
    tq_json_path = argc > 1 ? argv[1] : NULL;
    tq_seed(0x5EED0002u);
    FXT_RUN(test_dot_cross);
    FXT_RUN(test_length);
    FXT_RUN(test_normalize);
    FXT_RUN(test_linear);
    tq_print_table("vec3 / vec4");
    printf("digest %016llx\n", (unsigned long long)tq_digest);
    return fxt_done("test_vec");
}

/* Numerical stability of the math core over long runs and at the edges of the range:
 *   1. 10^6 incremental rotations of a matrix, with and without re-orthonormalization
 *   2. the same for a quaternion, with and without renormalization
 *   3. normals under non-uniform scale: inverse transpose against the naive transform
 *   4. saturation near the range limit: never a wrap
 *   5. perspective matrices from near:far 1:10 to 1:10^5
 * Prints the figures and writes them as JSON lines to the file named by argv[1]. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "fxt.h"
#include "fixel/quat.h"

#define TS_STEPS 1000000L
#define TS_ULP (1.0 / 65536.0)
#define TS_RENORM 50

static FILE *ts_json;
static const char *ts_config;

static uint64_t ts_state = 0x243F6A8885A308D3ull;
static uint64_t ts_next(void)
{
    uint64_t z = (ts_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
static double ts_unit(void) { return (double)(ts_next() >> 11) * (2.0 / 9007199254740992.0) - 1.0; }

static void ts_emit(const char *test, const char *fmt, ...);

#include <stdarg.h>
static void ts_emit(const char *test, const char *fmt, ...)
{
    va_list ap;
    if (!ts_json)
        return;
    fprintf(ts_json, "{\"suite\": \"stress_math\", \"config\": \"%s\", \"test\": \"%s\", ", ts_config, test);
    va_start(ap, fmt);
    vfprintf(ts_json, fmt, ap);
    va_end(ap);
    fprintf(ts_json, "}\n");
    fflush(ts_json);
}

/* max |R^T R - I| of the upper 3x3, in real units */
static double ts_orth(const q16_mat4_t *m)
{
    double e = 0;
    int a, b, k;
    for (a = 0; a < 3; a++)
        for (b = 0; b < 3; b++) {
            double s = 0;
            for (k = 0; k < 3; k++)
                s += (Q16_M(*m, k, a) * TS_ULP) * (Q16_M(*m, k, b) * TS_ULP);
            s -= a == b;
            if (fabs(s) > e)
                e = fabs(s);
        }
    return e;
}

/* 1. R <- R * dR, 10^6 times; dR turns 0.2 degrees about a skew axis. The orthogonality
 * error is measured after every step: peak is the largest anywhere (just before a
 * re-orthonormalization), after the largest right after one. */
typedef struct { double end, peak, after; long first_beyond; } ts_orth_run;

static ts_orth_run ts_rotate_run(long renorm_every)
{
    q16_mat4_t r, dr;
    ts_orth_run o;
    long i;
    o.peak = o.after = 0;
    o.first_beyond = -1;
    q16_mat4_identity(&r);
    q16_mat4_rotate_axis(&dr, q16_vec3(Q16(1), Q16(2), Q16(3)), Q16_DEG(0.2));
    for (i = 1; i <= TS_STEPS; i++) {
        double e;
        int renormed = renorm_every && i % renorm_every == 0;
        q16_mat4_mul(&r, &r, &dr);
        if (renormed)
            q16_mat4_orthonormalize(&r);
        e = ts_orth(&r);
        if (e > o.peak)
            o.peak = e;
        if (renormed && e > o.after)
            o.after = e;
        if (e > ldexp(1.0, -12) && o.first_beyond < 0)
            o.first_beyond = i;
    }
    o.end = ts_orth(&r);
    return o;
}

static void test_matrix_rotations(void)
{
    ts_orth_run raw = ts_rotate_run(0), on = ts_rotate_run(TS_RENORM);
    double bound = ldexp(1.0, -12);
    printf("  1. %ld incremental rotations of a matrix by 0.2 deg (R = R dR):\n", TS_STEPS);
    printf("     without re-orthonormalization: max|R^T R - I| = %.3e at the end; beyond 2^-12 after\n"
           "       %ld steps (dR's rounding compounds: the matrix grows a little each step and ends\n"
           "       saturated)\n", raw.end, raw.first_beyond);
    printf("     orthonormalized every %d steps: %.3e at the end (%.1f ulp), %.3e at most right after\n"
           "       one, peak %.3e just before one; bound 2^-12 = %.3e\n", TS_RENORM, on.end,
           on.end * 65536, on.after, on.peak, bound);
    ts_emit("matrix_rotations", "\"steps\": %ld, \"angle_deg\": 0.2, \"orth_err_plain\": %.6e, "
            "\"plain_steps_to_exceed_bound\": %ld, \"renorm_every\": %d, \"orth_err_renorm\": %.6e, "
            "\"orth_err_after_renorm_max\": %.6e, \"orth_err_renorm_peak\": %.6e, \"bound\": %.6e",
            TS_STEPS, raw.end, raw.first_beyond, TS_RENORM, on.end, on.after, on.peak, bound);
    FXT_CHECK_MSG(on.end <= bound, "re-orthonormalized error %.3e > 2^-12", on.end);
    FXT_CHECK_MSG(on.after <= bound, "error right after re-orthonormalization %.3e > 2^-12", on.after);
    FXT_CHECK_MSG(raw.end > bound, "the plain run should drift beyond 2^-12, got %.3e", raw.end);
}

static double ts_qlen_err(q16_quat_t q)
{
    double w = q.w * TS_ULP, x = q.x * TS_ULP, y = q.y * TS_ULP, z = q.z * TS_ULP;
    return fabs(sqrt(w * w + x * x + y * y + z * z) - 1.0);
}

/* 2. q <- q * dq, 10^6 times. */
static double ts_quat_run(long renorm_every, double *worst, double *angle_err)
{
    q16_quat_t q = q16_quat_identity();
    q16_quat_t dq = q16_quat_from_axis_angle(q16_vec3(Q16(1), Q16(2), Q16(3)), Q16_DEG(0.2));
    long i;
    *worst = 0;
    for (i = 1; i <= TS_STEPS; i++) {
        q = q16_quat_mul(q, dq);
        if (renorm_every && i % renorm_every == 0)
            q = q16_quat_normalize(q);
        if (i % 1000 == 0 && ts_qlen_err(q) > *worst)
            *worst = ts_qlen_err(q);
    }
    {   /* how far the accumulated rotation is from 10^6 times dq's own angle, in degrees
         * (atan2 of the vector part: acos of w near 1 would lose the angle) */
        double pi = 3.14159265358979323846;
        double vd = sqrt((double)dq.x * dq.x + (double)dq.y * dq.y + (double)dq.z * dq.z);
        double vq = sqrt((double)q.x * q.x + (double)q.y * q.y + (double)q.z * q.z);
        double want = fmod(2 * atan2(vd, dq.w) * TS_STEPS, 4 * pi), got = 2 * atan2(vq, q.w);
        double d = fmod(fabs(got - want), 4 * pi);
        if (d > 2 * pi)
            d = 4 * pi - d;
        *angle_err = d * 180 / pi;
    }
    return ts_qlen_err(q);
}

static void test_quat_rotations(void)
{
    double w_raw, w_on, a_raw, a_on;
    double raw = ts_quat_run(0, &w_raw, &a_raw), on = ts_quat_run(TS_RENORM, &w_on, &a_on);
    printf("  2. %ld incremental rotations of a quaternion by 0.2 deg:\n", TS_STEPS);
    printf("     without renormalization: ||q| - 1| = %.3e at the end, worst %.3e\n", raw, w_raw);
    printf("     renormalized every %d steps: %.3e at the end, worst %.3e; bound 2^-14 = %.3e\n",
           TS_RENORM, on, w_on, ldexp(1.0, -14));
    printf("     accumulated angle off by %.1f deg (plain) and %.1f deg (renormalized) of the\n"
           "       200000 deg turned by 10^6 dq: the rounding of each product is correlated from\n"
           "       step to step, so the angle drifts by ~0.1%% (renormalizing fixes length, not angle)\n",
           a_raw, a_on);
    ts_emit("quat_rotations", "\"steps\": %ld, \"angle_deg\": 0.2, \"norm_err_plain\": %.6e, "
            "\"norm_err_plain_worst\": %.6e, \"renorm_every\": %d, \"norm_err_renorm\": %.6e, "
            "\"norm_err_renorm_worst\": %.6e, \"angle_drift_deg_renorm\": %.6f, \"bound\": %.6e",
            TS_STEPS, raw, w_raw, TS_RENORM, on, w_on, a_on, ldexp(1.0, -14));
    FXT_CHECK_MSG(on <= ldexp(1.0, -14), "renormalized ||q|-1| %.3e > 2^-14", on);
    FXT_CHECK_MSG(w_on <= ldexp(1.0, -14), "renormalized worst %.3e > 2^-14", w_on);
}

/* 3. Tangent t and normal n of random surfaces, transformed by M = R S(10, 0.1, 1) T. */
static void test_normals(void)
{
    q16_mat4_t r, s, t, m, nm;
    long i, n_pairs = 200000, naive_bad = 0;
    double worst_it = 0, worst_naive = 0, bound = ldexp(1.0, -10);
    q16_mat4_rotate_axis(&r, q16_vec3(Q16(0.3), Q16(-1), Q16(0.5)), Q16_DEG(37));
    q16_mat4_scale(&s, Q16(10), Q16(0.1), Q16(1));
    q16_mat4_translate(&t, Q16(5), Q16(-3), Q16(2));
    q16_mat4_mul(&m, &r, &s);
    q16_mat4_mul(&m, &t, &m);
    FXT_CHECK(q16_mat4_normal_matrix(&nm, &m) == 0);
    for (i = 0; i < n_pairs; i++) {
        double a[3], b[3], c[3], L;
        q16_vec3_t tq, nq, tt, nt, nn;
        int k;
        /* a random unit normal and a unit tangent perpendicular to it, in object space */
        do {
            for (k = 0; k < 3; k++) a[k] = ts_unit();
            L = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        } while (L < 0.1);
        for (k = 0; k < 3; k++) a[k] /= L;
        do {
            for (k = 0; k < 3; k++) c[k] = ts_unit();
            b[0] = a[1] * c[2] - a[2] * c[1]; b[1] = a[2] * c[0] - a[0] * c[2]; b[2] = a[0] * c[1] - a[1] * c[0];
            L = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
        } while (L < 0.1);
        for (k = 0; k < 3; k++) b[k] /= L;
        nq = q16_vec3((q16_t)lround(a[0] * 65536), (q16_t)lround(a[1] * 65536), (q16_t)lround(a[2] * 65536));
        tq = q16_vec3((q16_t)lround(b[0] * 65536), (q16_t)lround(b[1] * 65536), (q16_t)lround(b[2] * 65536));
        tt = q16_vec3_normalize(q16_mat4_transform_dir(&m, tq));
        nt = q16_vec3_normalize(q16_mat4_transform_dir(&nm, nq));
        nn = q16_vec3_normalize(q16_mat4_transform_dir(&m, nq));
        {
            double d_it = fabs(((double)tt.x * nt.x + (double)tt.y * nt.y + (double)tt.z * nt.z)) * TS_ULP * TS_ULP;
            double d_nv = fabs(((double)tt.x * nn.x + (double)tt.y * nn.y + (double)tt.z * nn.z)) * TS_ULP * TS_ULP;
            if (d_it > worst_it) worst_it = d_it;
            if (d_nv > worst_naive) worst_naive = d_nv;
            naive_bad += d_nv > bound;
        }
    }
    printf("  3. normals under scale (10, 0.1, 1), %ld random tangent/normal pairs:\n", n_pairs);
    printf("     inverse transpose: max |n'.t'| = %.3e (bound 2^-10 = %.3e)\n", worst_it, bound);
    printf("     naive M n:         max |n'.t'| = %.3e, %.1f%% of pairs beyond the bound\n",
           worst_naive, 100.0 * naive_bad / n_pairs);
    ts_emit("normals_nonuniform_scale", "\"pairs\": %ld, \"scale\": [10, 0.1, 1], \"max_dot_inverse_transpose\": %.6e, "
            "\"max_dot_naive\": %.6e, \"naive_fraction_beyond_bound\": %.4f, \"bound\": %.6e",
            n_pairs, worst_it, worst_naive, (double)naive_bad / n_pairs, bound);
    FXT_CHECK_MSG(worst_it <= bound, "inverse transpose: %.3e > 2^-10", worst_it);
    FXT_CHECK_MSG(worst_naive > bound, "the naive transform should fail, but gave %.3e", worst_naive);
}

/* 4. Near the range limit: each saturating operation against its exact value clamped. */
static int32_t ts_sat(double v) { return v >= 2147483647.0 ? INT32_MAX : v <= -2147483648.0 ? INT32_MIN : (int32_t)v; }
static int32_t ts_big(void)
{
    /* |v| in [2^28, 2^31): within a factor of 8 of the limit */
    int32_t v = (int32_t)((ts_next() >> 33) | 0x10000000u);
    return (ts_next() & 1) ? -v - (int32_t)(ts_next() & 1) : v;
}

static void test_saturation(void)
{
    long i, n = 1000000, sat[8] = { 0 }, wrong[8] = { 0 };
    static const char *names[8] = { "q16_mul_sat", "q16_add_sat", "q16_sub_sat", "q16_div",
                                    "q16_from_int", "q16_vec3_dot", "q16_mat4_transform_vec4", "q16_lerp" };
    int k;
    for (i = 0; i < n; i++) {
        int32_t a = ts_big(), b = ts_big(), got, want;
        double e;
        /* mul_sat: any magnitude; the exact product clamps */
        int32_t c = (i & 1) ? (int32_t)(ts_next() >> 40) : b;
        e = (double)a * c / 65536.0;
        got = q16_mul_sat(a, c);
        want = ts_sat(floor(fabs(e) + 0.5) * (e < 0 ? -1 : 1));
        sat[0] += want == INT32_MAX || want == INT32_MIN;
        wrong[0] += (fabs(e) < 2147483000.0) ? labs((long)got - want) > 1 : got != want;
        got = q16_add_sat(a, b);
        want = ts_sat((double)a + b);
        sat[1] += want == INT32_MAX || want == INT32_MIN;
        wrong[1] += got != want;
        got = q16_sub_sat(a, b);
        want = ts_sat((double)a - b);
        sat[2] += want == INT32_MAX || want == INT32_MIN;
        wrong[2] += got != want;
        /* div: big over small overflows; by zero saturates by the sign of a */
        c = (i % 3 == 0) ? 0 : (int32_t)(ts_next() % 0x40000) - 0x20000;
        got = q16_div(a, c);
        if (c == 0)
            want = a < 0 ? INT32_MIN : INT32_MAX;
        else {
            e = (double)a * 65536.0 / c;
            want = ts_sat(floor(fabs(e) + 0.5) * (e < 0 ? -1 : 1));
        }
        sat[3] += want == INT32_MAX || want == INT32_MIN;
        wrong[3] += (c != 0 && fabs(e) < 2147483000.0) ? labs((long)got - want) > 1 : got != want;
        /* from_int beyond +-32768 */
        c = (int32_t)(ts_next() % 200000) - 100000;
        got = q16_from_int(c);
        want = ts_sat((double)c * 65536.0);
        sat[4] += want == INT32_MAX || want == INT32_MIN;
        wrong[4] += got != want;
        {   /* dot of big vectors */
            q16_vec3_t u = q16_vec3(a, b, ts_big()), v = q16_vec3(ts_big(), ts_big(), ts_big());
            double d = ((double)u.x * v.x + (double)u.y * v.y + (double)u.z * v.z) / 65536.0;
            got = q16_vec3_dot(u, v);
            want = ts_sat(floor(fabs(d) + 0.5) * (d < 0 ? -1 : 1));
            sat[5] += want == INT32_MAX || want == INT32_MIN;
            wrong[5] += (fabs(d) < 2147483000.0) ? labs((long)got - want) > 1 : got != want;
        }
        {   /* transform with entries in range (< 16384) but results beyond the q16 range */
            q16_mat4_t m;
            q16_vec4_t v = q16_vec4(a, b, ts_big(), ts_big()), o;
            double d = 0;
            for (k = 0; k < 16; k++)
                m.m[k] = (int32_t)(ts_next() % 0x7FFFFFFF) - 0x3FFFFFFF;
            o = q16_mat4_transform_vec4(&m, v);
            d = ((double)m.m[0] * v.x + (double)m.m[4] * v.y + (double)m.m[8] * v.z + (double)m.m[12] * v.w) / 65536.0;
            want = ts_sat(floor(fabs(d) + 0.5) * (d < 0 ? -1 : 1));
            sat[6] += want == INT32_MAX || want == INT32_MIN;
            wrong[6] += (fabs(d) < 2147483000.0) ? labs((long)o.x - want) > 1 : o.x != want;
        }
        {   /* lerp between endpoints of opposite sign near the limits, t in [0, 1.5] */
            int32_t t = (int32_t)(ts_next() % 0x18000);
            double d = (double)a + ((double)b - a) * (t / 65536.0);
            got = q16_lerp(a, b, t);
            want = ts_sat(floor(fabs(d) + 0.5) * (d < 0 ? -1 : 1));
            sat[7] += want == INT32_MAX || want == INT32_MIN;
            wrong[7] += (fabs(d) < 2147483000.0) ? labs((long)got - want) > 1 : got != want;
        }
    }
    printf("  4. saturation near the range limit (%ld inputs each, |x| in [2^28, 2^31)):\n", n);
    for (k = 0; k < 8; k++) {
        printf("     %-26s saturated %6.2f%%, wrong or wrapped %ld\n", names[k], 100.0 * sat[k] / n, wrong[k]);
        ts_emit("saturation", "\"function\": \"%s\", \"inputs\": %ld, \"saturated\": %ld, \"wrong_or_wrapped\": %ld",
                names[k], n, sat[k], wrong[k]);
        FXT_CHECK_MSG(wrong[k] == 0, "%s: %ld results wrapped or differ from the clamped value", names[k], wrong[k]);
        FXT_CHECK_MSG(sat[k] > 0, "%s: no input reached saturation: the test proves nothing", names[k]);
    }
    /* the documented fixed points */
    FXT_CHECK_EQ_I(q16_div(0, 0), INT32_MAX);
    FXT_CHECK_EQ_I(q16_div(-5, 0), INT32_MIN);
    FXT_CHECK_EQ_I(q16_abs(INT32_MIN), INT32_MAX);
    FXT_CHECK_EQ_I(q16_mul_sat(INT32_MIN, INT32_MIN), INT32_MAX);
    FXT_CHECK_EQ_I(q16_sqrt(INT32_MAX), 11863283);
    FXT_CHECK_EQ_I(q16_rsqrt(0), INT32_MAX);
    FXT_CHECK_EQ_I(q16_vec3_length(q16_vec3(INT32_MIN, INT32_MIN, INT32_MIN)), INT32_MAX);
    FXT_CHECK_EQ_I(q16_round64_sat(INT64_MIN), INT32_MIN);
}

/* 5. Perspective with near:far 1:10 .. 1:10^5. */
static void test_perspective_range(void)
{
    static const double nears[] = { 0.01, 0.1, 0.25, 1.0, 3.0 };
    double worst = 0, bound = ldexp(1.0, -8);
    int i, k, built = 0;
    printf("  5. perspective (fovy 60 deg, aspect 4:3), NDC z of the near and far planes:\n");
    printf("     %8s %10s %14s %14s\n", "near", "far", "|z_near + 1|", "|z_far - 1|");
    for (i = 0; i < 5; i++)
        for (k = 1; k <= 5; k++) {
            double n = nears[i], f = n * pow(10.0, k), zn, zf;
            q16_mat4_t m;
            q16_vec4_t a, b;
            if (f > 32767)
                continue;
            FXT_CHECK_MSG(q16_mat4_perspective(&m, Q16_DEG(60), Q16(1.333333), (q16_t)lround(n * 65536),
                                               (q16_t)lround(f * 65536)) == 0, "near %g far %g does not build", n, f);
            built++;
            /* the points on the planes, also off axis, in clip space; NDC z in double */
            a = q16_mat4_transform_point4(&m, q16_vec3((q16_t)lround(n * 0.3 * 65536), 0, -(q16_t)lround(n * 65536)));
            b = q16_mat4_transform_point4(&m, q16_vec3(0, (q16_t)lround(f * 0.2 * 65536), -(q16_t)lround(f * 65536)));
            zn = fabs((double)a.z / a.w + 1);
            zf = fabs((double)b.z / b.w - 1);
            printf("     %8g %10g %14.3e %14.3e\n", n, f, zn, zf);
            ts_emit("perspective_range", "\"near\": %g, \"far\": %g, \"ratio\": %g, \"ndc_near_err\": %.6e, "
                    "\"ndc_far_err\": %.6e, \"bound\": %.6e", n, f, f / n, zn, zf, bound);
            if (zn > worst) worst = zn;
            if (zf > worst) worst = zf;
            FXT_CHECK_MSG(zn <= bound && zf <= bound, "near %g far %g: z errors %.3e %.3e", n, f, zn, zf);
            /* and the fixed-point divide agrees */
            FXT_CHECK(abs(q16_div(a.z, a.w) + Q16_ONE) <= 256 && abs(q16_div(b.z, b.w) - Q16_ONE) <= 256);
        }
    printf("     worst %.3e over %d matrices (bound 2^-8 = %.3e)\n", worst, built, bound);
    FXT_CHECK(built >= 20);
}

int main(int argc, char **argv)
{
    ts_config = argc > 2 ? argv[2] : "host";
    ts_json = argc > 1 ? fopen(argv[1], "w") : NULL;
    if (argc > 1 && !ts_json) {
        printf("cannot write %s\n", argv[1]);
        return 2;
    }
    printf("stress_math (FXL_MUL64=%d)\n", FXL_MUL64);
    FXT_RUN(test_matrix_rotations);
    FXT_RUN(test_quat_rotations);
    FXT_RUN(test_normals);
    FXT_RUN(test_saturation);
    FXT_RUN(test_perspective_range);
    if (ts_json)
        fclose(ts_json);
    return fxt_done("stress_math");
}

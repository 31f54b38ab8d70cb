/* q16_vec3_reflect against a double reference: r = v - 2 (n.v) n, within 2 ulp per
 * component over 10^6 random unit normals and vectors (and the normals of
 * q16_vec3_normalize), plus exact cases and saturation. */
#include <math.h>
#include "fxt.h"
#include "fixel/vec.h"

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint64_t rng_next(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}
static double rng_unit(void) { return (double)(rng_next() >> 11) / 9007199254740992.0; } /* [0,1) */
static double rng_range(double a, double b) { return a + (b - a) * rng_unit(); }

static q16_t to_q16(double x) { return (q16_t)llround(x * 65536.0); }
static double from_q16(q16_t x) { return (double)x / 65536.0; }

static void random_unit(double *x, double *y, double *z)
{
    double l;
    do {
        *x = rng_range(-1, 1); *y = rng_range(-1, 1); *z = rng_range(-1, 1);
        l = *x * *x + *y * *y + *z * *z;
    } while (l < 1e-6 || l > 1.0);
    l = sqrt(l);
    *x /= l; *y /= l; *z /= l;
}

/* Largest component error in ulp of q16_vec3_reflect(v, n) against the double formula
 * evaluated on the same (quantized) inputs. */
static double reflect_err(q16_vec3_t v, q16_vec3_t n)
{
    q16_vec3_t r = q16_vec3_reflect(v, n);
    double vx = from_q16(v.x), vy = from_q16(v.y), vz = from_q16(v.z);
    double nx = from_q16(n.x), ny = from_q16(n.y), nz = from_q16(n.z);
    double d = nx * vx + ny * vy + nz * vz;
    double ex = fabs(from_q16(r.x) - (vx - 2 * d * nx)) * 65536.0;
    double ey = fabs(from_q16(r.y) - (vy - 2 * d * ny)) * 65536.0;
    double ez = fabs(from_q16(r.z) - (vz - 2 * d * nz)) * 65536.0;
    return fmax(ex, fmax(ey, ez));
}

static void test_random_million(void)
{
    double worst = 0, sum = 0;
    long i, over = 0;
    const long n_cases = 1000000;
    for (i = 0; i < n_cases; i++) {
        double nx, ny, nz, vx, vy, vz, scale, e;
        q16_vec3_t n, v;
        random_unit(&nx, &ny, &nz);
        random_unit(&vx, &vy, &vz);
        /* unit vectors (lighting) and longer ones (view vectors, positions) */
        scale = (i & 3) == 0 ? rng_range(0.0, 2000.0) : 1.0;
        n = q16_vec3(to_q16(nx), to_q16(ny), to_q16(nz));
        v = q16_vec3(to_q16(vx * scale), to_q16(vy * scale), to_q16(vz * scale));
        e = reflect_err(v, n);
        sum += e;
        if (e > worst) worst = e;
        if (e > 2.0) over++;
    }
    printf("  reflect: %ld cases, max error %.3f ulp, mean %.3f ulp\n", n_cases, worst, sum / n_cases);
    FXT_CHECK_MSG(over == 0, "%ld of %ld cases beyond 2 ulp (max %.3f)", over, n_cases, worst);
}

static void test_normalized_normals(void)
{
    /* Normals straight from q16_vec3_normalize of arbitrary integer vectors. */
    double worst = 0;
    int i;
    for (i = 0; i < 100000; i++) {
        q16_vec3_t raw = q16_vec3((q16_t)(rng_next() % 2000001) - 1000000,
                                  (q16_t)(rng_next() % 2000001) - 1000000,
                                  (q16_t)(rng_next() % 2000001) - 1000000);
        q16_vec3_t n = q16_vec3_normalize(raw);
        q16_vec3_t v = q16_vec3((q16_t)(rng_next() % 20000001) - 10000000,
                                (q16_t)(rng_next() % 20000001) - 10000000,
                                (q16_t)(rng_next() % 20000001) - 10000000);
        double e;
        if (raw.x == 0 && raw.y == 0 && raw.z == 0)
            continue;
        e = reflect_err(v, n);
        if (e > worst) worst = e;
    }
    FXT_CHECK_MSG(worst <= 2.0, "max error %.3f ulp", worst);
}

static void test_exact_cases(void)
{
    q16_vec3_t up = q16_vec3(0, Q16_ONE, 0);
    q16_vec3_t r = q16_vec3_reflect(q16_vec3(Q16(0.5), -Q16(2), Q16(3)), up);
    FXT_CHECK_EQ_I(r.x, Q16(0.5));
    FXT_CHECK_EQ_I(r.y, Q16(2));
    FXT_CHECK_EQ_I(r.z, Q16(3));
    /* A vector along the normal flips; one in the plane is unchanged. */
    r = q16_vec3_reflect(q16_vec3(0, 0, -Q16(7)), q16_vec3(0, 0, Q16_ONE));
    FXT_CHECK_EQ_I(r.z, Q16(7));
    r = q16_vec3_reflect(q16_vec3(Q16(1.25), 0, 0), q16_vec3(0, 0, Q16_ONE));
    FXT_CHECK_EQ_I(r.x, Q16(1.25));
    FXT_CHECK_EQ_I(r.z, 0);
    /* Reflecting twice gives the vector back within rounding. */
    {
        q16_vec3_t n = q16_vec3_normalize(q16_vec3(Q16(1), Q16(2), Q16(-3)));
        q16_vec3_t v = q16_vec3(Q16(0.3), Q16(-0.7), Q16(0.2));
        q16_vec3_t rr = q16_vec3_reflect(q16_vec3_reflect(v, n), n);
        FXT_CHECK(abs(rr.x - v.x) <= 3 && abs(rr.y - v.y) <= 3 && abs(rr.z - v.z) <= 3);
    }
}

static void test_saturation(void)
{
    /* v near the top of the range reflected to beyond it saturates instead of wrapping. */
    q16_vec3_t n = q16_vec3(Q16_ONE, 0, 0);
    q16_vec3_t r = q16_vec3_reflect(q16_vec3(Q16_MIN, 0, 0), n);
    FXT_CHECK_EQ_I(r.x, Q16_MAX);
    r = q16_vec3_reflect(q16_vec3(Q16_MAX, Q16_MAX, Q16_MIN), q16_vec3(0, 0, Q16_ONE));
    FXT_CHECK_EQ_I(r.x, Q16_MAX);
    FXT_CHECK_EQ_I(r.y, Q16_MAX);
    FXT_CHECK_EQ_I(r.z, Q16_MAX);
}

int main(void)
{
    FXT_RUN(test_random_million);
    FXT_RUN(test_normalized_normals);
    FXT_RUN(test_exact_cases);
    FXT_RUN(test_saturation);
    return fxt_done("reflect");
}

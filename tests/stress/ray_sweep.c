/* Nearly parallel rays and planes: sweeps the angle between ray and plane from 0.1 rad down
 * to 1e-5 rad (and exactly 0) for ray directions of several lengths and 2000 random
 * orientations each, and records the error of t against the ideal (unquantized) geometry.
 *
 * Every result must be either "no hit" or a t within the error that rounding the inputs to
 * Q16.16 can cause (first-order bound, printed as "bound"), never a wild one; a ray that is
 * exactly parallel never hits. The table goes to stdout (and build/logs via the suite). */
#include <math.h>
#include "fxt.h"
#include "fixel/ray.h"

#define PI 3.14159265358979323846

static uint64_t rng_state = 0x13198A2E03707344ull;
static uint64_t rng_next(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}
static double rng_unit(void) { return (double)(rng_next() >> 11) / 9007199254740992.0; }
static q16_t to_q16(double x) { return (q16_t)llround(x * 65536.0); }
static double from_q16(q16_t x) { return (double)x / 65536.0; }

typedef struct { double m[3][3]; } rot3;
static rot3 random_rotation(void)
{
    /* from a random unit quaternion */
    double u1 = rng_unit(), u2 = rng_unit() * 2 * PI, u3 = rng_unit() * 2 * PI;
    double a = sqrt(1 - u1) * sin(u2), b = sqrt(1 - u1) * cos(u2);
    double c = sqrt(u1) * sin(u3), w = sqrt(u1) * cos(u3);
    rot3 r;
    r.m[0][0] = 1 - 2 * (b * b + c * c); r.m[0][1] = 2 * (a * b - c * w); r.m[0][2] = 2 * (a * c + b * w);
    r.m[1][0] = 2 * (a * b + c * w); r.m[1][1] = 1 - 2 * (a * a + c * c); r.m[1][2] = 2 * (b * c - a * w);
    r.m[2][0] = 2 * (a * c - b * w); r.m[2][1] = 2 * (b * c + a * w); r.m[2][2] = 1 - 2 * (a * a + b * b);
    return r;
}
static void rot_apply(const rot3 *r, const double v[3], double out[3])
{
    int i;
    for (i = 0; i < 3; i++)
        out[i] = r->m[i][0] * v[0] + r->m[i][1] * v[1] + r->m[i][2] * v[2];
}
static q16_vec3_t qv(const double v[3]) { return q16_vec3(to_q16(v[0]), to_q16(v[1]), to_q16(v[2])); }

static void test_sweep(void)
{
    static const double angles[] = { 1e-1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5 };
    /* |n| and |d|: a unit normal limits the resolution of the angle to about 2^-16 rad */
    static const double lengths[][2] = { { 1, 1 }, { 1, 64 }, { 1, 1024 }, { 256, 1024 } };
    const int orientations = 2000;
    const double height = 1.0;
    unsigned ai, li;
    double Ln;
    int wild_total = 0;
    printf("  ray/plane sweep: plane through p0 with normal n, ray from height %.1f at angle\n"
           "  a to the plane, normal and direction of lengths |n| and |d|, %d random orientations per row; t in units of d.\n"
           "  err = max |t - t_ideal| / t_ideal over the hits; bound = max first-order bound of\n"
           "  the input rounding; wild = hits beyond 1.5 x bound + 2 ulp (must be 0).\n",
           height, orientations);
    printf("  %-8s %-5s %-6s %12s %6s %6s %11s %11s %11s %5s\n", "angle", "|n|", "|d|", "t_ideal", "hits",
           "nohit", "err(rel)", "bound(rel)", "err(ulp)", "wild");
    for (li = 0; li < sizeof lengths / sizeof lengths[0]; li++) {
        Ln = lengths[li][0];
        for (ai = 0; ai < sizeof angles / sizeof angles[0]; ai++) {
            double a = angles[ai], L = lengths[li][1];
            double t_ideal = height / (L * sin(a));
            double max_rel = 0, max_bound = 0, max_ulp = 0;
            int hits = 0, nohit = 0, wild = 0, k;
            for (k = 0; k < orientations; k++) {
                rot3 R = random_rotation();
                double n0[3] = { 0, 0, Ln }, d0[3] = { L * cos(a), 0, -L * sin(a) };
                double o0[3] = { rng_unit() * 10 - 5, rng_unit() * 10 - 5, height };
                double p00[3] = { rng_unit() * 10 - 5, rng_unit() * 10 - 5, 0 };
                double n[3], d[3], o[3], p0[3];
                q16_ray_t r;
                q16_vec3_t qn, qp0;
                q16_t t;
                rot_apply(&R, n0, n); rot_apply(&R, d0, d);
                rot_apply(&R, o0, o); rot_apply(&R, p00, p0);
                r.o = qv(o); r.d = qv(d); qn = qv(n); qp0 = qv(p0);
                if (q16_ray_plane(&r, qn, qp0, &t)) {
                    /* first-order effect of rounding each input component by 2^-17 */
                    double e = ldexp(1.0, -17);
                    double den = Ln * L * sin(a), num = Ln * height;
                    double l1n = fabs(n[0]) + fabs(n[1]) + fabs(n[2]);
                    double l1d = fabs(d[0]) + fabs(d[1]) + fabs(d[2]);
                    double l1w = fabs(p0[0] - o[0]) + fabs(p0[1] - o[1]) + fabs(p0[2] - o[2]);
                    double bound = e * (l1n + l1d) / den + e * (2 * l1n + l1w) / num
                                 + e * e * l1n * l1d / den;
                    double rel = fabs(from_q16(t) - t_ideal) / t_ideal;
                    double ulp = fabs(from_q16(t) - t_ideal) * 65536.0;
                    hits++;
                    if (rel > max_rel) max_rel = rel;
                    if (bound > max_bound) max_bound = bound;
                    if (ulp > max_ulp) max_ulp = ulp;
                    if (from_q16(t) < 0 || rel > 1.5 * bound + 2.0 / (65536.0 * t_ideal))
                        wild++;
                } else {
                    nohit++;
                }
            }
            printf("  %-8.0e %-5.0f %-6.0f %12.4f %6d %6d %11.3e %11.3e %11.1f %5d\n", a, Ln, L, t_ideal,
                   hits, nohit, max_rel, max_bound, max_ulp, wild);
            wild_total += wild;
            /* Steep enough rays must be hits: the tolerance only removes noise. */
            if (Ln * L * sin(a) > 4 * ldexp(1.0, -17) * FXL_RAY_PARALLEL_K * 3 * (Ln + L)
                && t_ideal < 30000)
                FXT_CHECK_MSG(nohit == 0, "angle %g L %g: %d rays missed", a, L, nohit);
        }
    }
    FXT_CHECK_MSG(wild_total == 0, "%d wild t values", wild_total);
}

static void test_exactly_parallel(void)
{
    /* Axis-aligned and rotated exactly parallel rays (n.d == 0 exactly) never hit. */
    int k, hits = 0;
    for (k = 0; k < 10000; k++) {
        q16_ray_t r;
        q16_t t;
        q16_vec3_t n = q16_vec3((q16_t)(rng_next() % 131073) - 65536,
                                (q16_t)(rng_next() % 131073) - 65536, Q16_ONE);
        /* d = n x e with integer components: n.d = 0 exactly */
        q16_vec3_t e = q16_vec3((q16_t)(rng_next() % 2001) - 1000, (q16_t)(rng_next() % 2001) - 1000,
                                (q16_t)(rng_next() % 2001) - 1000);
        r.d = q16_vec3_cross(n, e);
        r.o = q16_vec3(to_q16(rng_unit() * 10), to_q16(rng_unit() * 10), to_q16(rng_unit() * 10));
        if (r.d.x == 0 && r.d.y == 0 && r.d.z == 0)
            continue;
        if ((int64_t)n.x * r.d.x + (int64_t)n.y * r.d.y + (int64_t)n.z * r.d.z != 0)
            continue;   /* cross product rounded: not exactly parallel */
        hits += q16_ray_plane(&r, n, q16_vec3(0, 0, 0), &t);
    }
    FXT_CHECK_EQ_I(hits, 0);
}

int main(void)
{
    FXT_RUN(test_sweep);
    FXT_RUN(test_exactly_parallel);
    return fxt_done("stress-ray-sweep");
}

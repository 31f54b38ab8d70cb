/* Rays against a double reference: plane t, conservative sphere rejection, the watertight
 * triangle test (t, barycentrics, facing, no cracks on shared edges). */
#include <math.h>
#include "fxt.h"
#include "fixel/ray.h"

static uint64_t rng_state = 0x243F6A8885A308D3ull;
static uint64_t rng_next(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}
static double rng_unit(void) { return (double)(rng_next() >> 11) / 9007199254740992.0; }
static double rng_range(double a, double b) { return a + (b - a) * rng_unit(); }
static q16_t to_q16(double x) { return (q16_t)llround(x * 65536.0); }
static double from_q16(q16_t x) { return (double)x / 65536.0; }

typedef struct { double x, y, z; } dv3;
static dv3 dv(q16_vec3_t v) { dv3 r = { from_q16(v.x), from_q16(v.y), from_q16(v.z) }; return r; }
static dv3 dsub(dv3 a, dv3 b) { dv3 r = { a.x - b.x, a.y - b.y, a.z - b.z }; return r; }
static double ddot(dv3 a, dv3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static dv3 dcross(dv3 a, dv3 b)
{
    dv3 r = { a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x };
    return r;
}
static q16_vec3_t qv(double x, double y, double z) { return q16_vec3(to_q16(x), to_q16(y), to_q16(z)); }
static q16_vec3_t qrand(double lo, double hi)
{
    return qv(rng_range(lo, hi), rng_range(lo, hi), rng_range(lo, hi));
}

/* Double Moller-Trumbore on the quantized inputs: returns 1 with t, b1, b2, det sign. */
static int ref_tri(dv3 o, dv3 d, dv3 a, dv3 b, dv3 c, double *t, double *b1, double *b2, double *det)
{
    dv3 e1 = dsub(b, a), e2 = dsub(c, a), p = dcross(d, e2), s, q;
    double inv;
    *det = ddot(e1, p);
    if (fabs(*det) < 1e-300)
        return 0;
    inv = 1.0 / *det;
    s = dsub(o, a);
    *b1 = ddot(s, p) * inv;
    q = dcross(s, e1);
    *b2 = ddot(d, q) * inv;
    *t = ddot(e2, q) * inv;
    return *b1 >= 0 && *b2 >= 0 && *b1 + *b2 <= 1 && *t >= 0;
}

static void test_plane_basic(void)
{
    q16_ray_t r = { { 0, Q16(5), 0 }, { 0, -Q16_ONE, 0 } };
    q16_t t = -1;
    FXT_CHECK(q16_ray_plane(&r, q16_vec3(0, Q16_ONE, 0), q16_vec3(Q16(3), 0, Q16(-2)), &t) == 1);
    FXT_CHECK_EQ_I(t, Q16(5));
    /* Pointing away: behind, no hit. */
    r.d.y = Q16_ONE;
    t = 123;
    FXT_CHECK(q16_ray_plane(&r, q16_vec3(0, Q16_ONE, 0), q16_vec3(0, 0, 0), &t) == 0);
    FXT_CHECK_EQ_I(t, 123);
    /* Exactly parallel: no hit, whatever the distance. */
    r.d = q16_vec3(Q16_ONE, 0, 0);
    FXT_CHECK(q16_ray_plane(&r, q16_vec3(0, Q16_ONE, 0), q16_vec3(0, 0, 0), &t) == 0);
    r.o.y = 0;   /* in the plane and parallel */
    FXT_CHECK(q16_ray_plane(&r, q16_vec3(0, Q16_ONE, 0), q16_vec3(0, 0, 0), &t) == 0);
    /* t too large to represent: no hit rather than a saturated value. */
    r.o = q16_vec3(0, Q16(10000), 0);
    r.d = q16_vec3(0, -Q16(0.25), 0);
    FXT_CHECK(q16_ray_plane(&r, q16_vec3(0, Q16_ONE, 0), q16_vec3(0, 0, 0), &t) == 0);
}

static void test_plane_random(void)
{
    int i, hits = 0;
    double worst = 0;
    for (i = 0; i < 200000; i++) {
        q16_ray_t r;
        q16_vec3_t n = q16_vec3_normalize(qrand(-1, 1)), p0 = qrand(-50, 50);
        q16_t t;
        double tr, den, num;
        r.o = qrand(-50, 50);
        r.d = qrand(-3, 3);
        den = ddot(dv(n), dv(r.d));
        num = ddot(dv(n), dsub(dv(p0), dv(r.o)));
        tr = num / den;
        if (q16_ray_plane(&r, n, p0, &t)) {
            double e = fabs(from_q16(t) - tr) * 65536.0;
            hits++;
            FXT_CHECK_MSG(tr >= 0 && e <= 0.5 + 1e-6 * fabs(tr) * 65536.0,
                          "t %f ref %f err %f ulp", from_q16(t), tr, e);
            if (e > worst) worst = e;
        } else {
            /* A miss must be justified: behind, out of range, or nearly parallel. */
            double l1 = fabs(dv(n).x) + fabs(dv(n).y) + fabs(dv(n).z)
                      + fabs(dv(r.d).x) + fabs(dv(r.d).y) + fabs(dv(r.d).z);
            double tol = (l1 * 65536.0 + 2) / 2 * FXL_RAY_PARALLEL_K / 4294967296.0;
            FXT_CHECK_MSG(tr < 0 || tr >= 32767.99 || fabs(den) <= tol * 1.0001,
                          "missed t %f den %g tol %g", tr, den, tol);
        }
    }
    printf("  plane: %d hits of 200000, max t error %.3f ulp\n", hits, worst);
    FXT_CHECK(hits > 50000);
}

static void test_sphere_conservative(void)
{
    int i, rejected = 0, accepted_miss = 0;
    for (i = 0; i < 200000; i++) {
        q16_ray_t r;
        q16_vec3_t c = qrand(-40, 40);
        q16_t rad = to_q16(rng_range(0.01, 10)), tn = -1;
        dv3 o, d, oc;
        double dd, s, dist2, ra = from_q16(rad), tmin;
        int truth, got;
        r.o = qrand(-40, 40);
        r.d = qrand(-2, 2);
        o = dv(r.o); d = dv(r.d); oc = dsub(dv(c), o);
        dd = ddot(d, d);
        if (dd < 1e-6)
            continue;
        s = ddot(d, oc) / dd;   /* closest t */
        dist2 = ddot(oc, oc) - s * s * dd;
        /* exact: the ray (t >= 0) meets the ball */
        truth = dist2 <= ra * ra && (s >= 0 || ddot(oc, oc) <= ra * ra);
        if (truth) {
            double h = sqrt(fmax(0, ra * ra - dist2) / dd);
            tmin = fmax(0, s - h);
        } else {
            tmin = 0;
        }
        got = q16_ray_sphere(&r, c, rad, &tn);
        if (truth) {
            FXT_CHECK_MSG(got == 1, "true hit rejected (case %d)", i);
            FXT_CHECK_MSG(got == 0 || from_q16(tn) <= tmin + 1e-4,
                          "t_near %f beyond the entry %f", from_q16(tn), tmin);
        } else if (got) {
            accepted_miss++;
        } else {
            rejected++;
        }
    }
    printf("  sphere: %d misses rejected, %d misses let through (conservative margin)\n",
           rejected, accepted_miss);
    FXT_CHECK(rejected > 10 * accepted_miss);
    {   /* origin and centre in range but 51962 apart along the diagonal: the distance along
         * the ray does not fit q16, and the ray still goes through the centre */
        q16_ray_t r;
        q16_t tn = -1;
        r.o = qv(-15000, -15000, -15000);
        r.d = qv(1, 1, 1);
        FXT_CHECK(q16_ray_sphere(&r, qv(15000, 15000, 15000), to_q16(1), &tn) == 1);
        FXT_CHECK(tn == Q16_MAX || from_q16(tn) <= 30000 - 1 / sqrt(3.0));
        r.d = qv(-1, -1, -1);   /* behind the origin */
        FXT_CHECK(q16_ray_sphere(&r, qv(15000, 15000, 15000), to_q16(1), &tn) == 0);
        /* the closest point is 40000 off the ray on x: a certain miss, and no overflow */
        r.o = qv(-15000, 15000, 15000);
        r.d = qv(1, 1, 1);
        FXT_CHECK(q16_ray_sphere(&r, qv(15000, -15000, -15000), to_q16(1), &tn) == 0);
    }
}

static void test_triangle_basic(void)
{
    /* Counter-clockwise seen from +z, the ray comes from +z looking down -z: front face. */
    q16_vec3_t a = qv(-1, -1, 0), b = qv(1, -1, 0), c = qv(0, 1, 0);
    q16_ray_t r = { { Q16(0.25), Q16(0), Q16(4) }, { 0, 0, -Q16_ONE } };
    q16_ray_prep_t p;
    q16_ray_hit_t h;
    q16_ray_prepare(&p, &r);
    FXT_CHECK(q16_ray_triangle(&p, a, b, c, Q16_RAY_CULL_BACK, Q16_MAX, &h) == 1);
    FXT_CHECK_EQ_I(h.t, Q16(4));
    FXT_CHECK_EQ_I(h.front, 1);
    FXT_CHECK_EQ_I(h.b0 + h.b1 + h.b2, Q16_ONE);
    /* p = 0.25 0: b2 (c) = 0.5, b1 (b) = 0.375, b0 = 0.125 */
    FXT_CHECK(abs(h.b2 - Q16(0.5)) <= 1 && abs(h.b1 - Q16(0.375)) <= 1);
    /* The same triangle wound the other way is a back face: culled, or hit with front 0. */
    FXT_CHECK(q16_ray_triangle(&p, a, c, b, Q16_RAY_CULL_BACK, Q16_MAX, &h) == 0);
    FXT_CHECK(q16_ray_triangle(&p, a, c, b, Q16_RAY_CULL_NONE, Q16_MAX, &h) == 1);
    FXT_CHECK_EQ_I(h.front, 0);
    FXT_CHECK(q16_ray_triangle(&p, a, b, c, Q16_RAY_CULL_FRONT, Q16_MAX, &h) == 0);
    /* t_max prunes; behind misses; outside misses; degenerate misses. */
    FXT_CHECK(q16_ray_triangle(&p, a, b, c, Q16_RAY_CULL_NONE, Q16(3.5), &h) == 0);
    r.d.z = Q16_ONE;
    q16_ray_prepare(&p, &r);
    FXT_CHECK(q16_ray_triangle(&p, a, b, c, Q16_RAY_CULL_NONE, Q16_MAX, &h) == 0);
    r.d.z = -Q16_ONE;
    r.o.x = Q16(2);
    q16_ray_prepare(&p, &r);
    FXT_CHECK(q16_ray_triangle(&p, a, b, c, Q16_RAY_CULL_NONE, Q16_MAX, &h) == 0);
    r.o.x = 0;
    q16_ray_prepare(&p, &r);
    FXT_CHECK(q16_ray_triangle(&p, a, b, qv(0, -1, 0), Q16_RAY_CULL_NONE, Q16_MAX, &h) == 0);
    /* zero direction: never hits */
    r.d = q16_vec3(0, 0, 0);
    q16_ray_prepare(&p, &r);
    FXT_CHECK(q16_ray_triangle(&p, a, b, c, Q16_RAY_CULL_NONE, Q16_MAX, &h) == 0);
}

static void test_triangle_random(void)
{
    int i, agree = 0, disagree_inner = 0, hits = 0;
    double worst_t = 0, worst_b = 0;
    for (i = 0; i < 200000; i++) {
        q16_vec3_t a = qrand(-20, 20), b = qrand(-20, 20), c = qrand(-20, 20);
        q16_ray_t r;
        q16_ray_prep_t p;
        q16_ray_hit_t h;
        double t = 0, b1 = 0, b2 = 0, det = 0;
        int ref, got;
        r.o = qrand(-30, 30);
        /* aim at a random point near the triangle so that about half the rays hit */
        {
            double u = rng_range(-0.2, 1.2), v = rng_range(-0.2, 1.2) * (1 - u);
            dv3 A = dv(a), B = dv(b), C = dv(c), o = dv(r.o);
            dv3 q = { A.x + u * (B.x - A.x) + v * (C.x - A.x), A.y + u * (B.y - A.y) + v * (C.y - A.y),
                      A.z + u * (B.z - A.z) + v * (C.z - A.z) };
            double s = rng_range(0.05, 2.0);
            r.d = qv((q.x - o.x) * s, (q.y - o.y) * s, (q.z - o.z) * s);
        }
        q16_ray_prepare(&p, &r);
        ref = ref_tri(dv(r.o), dv(r.d), dv(a), dv(b), dv(c), &t, &b1, &b2, &det);
        got = q16_ray_triangle(&p, a, b, c, Q16_RAY_CULL_NONE, Q16_MAX, &h);
        if (got == ref) {
            agree++;
        } else {
            /* Only rays within rounding of an edge may disagree. */
            double m = fmin(b1, fmin(b2, 1 - b1 - b2));
            if (fabs(m) > 1e-3 && fabs(det) > 1e-3)
                disagree_inner++;
        }
        if (got && ref) {
            /* Rounding the sheared vertices to Q16 moves them by 2^-17: t moves by that over
             * |d| cos(incidence), barycentrics by that over cos times the smallest altitude. */
            dv3 n = dcross(dsub(dv(b), dv(a)), dsub(dv(c), dv(a)));
            double dl = sqrt(ddot(dv(r.d), dv(r.d))), nl = sqrt(ddot(n, n));
            double cosi = fabs(det) / (dl * nl);
            double e_ab = sqrt(ddot(dsub(dv(b), dv(a)), dsub(dv(b), dv(a))));
            double e_bc = sqrt(ddot(dsub(dv(c), dv(b)), dsub(dv(c), dv(b))));
            double e_ca = sqrt(ddot(dsub(dv(a), dv(c)), dsub(dv(a), dv(c))));
            double alt = nl / fmax(e_ab, fmax(e_bc, e_ca));
            /* beyond the one ulp of t's and b's own rounding, in world units */
            double et = fmax(0, fabs(from_q16(h.t) - t) - 1 / 65536.0) * dl * cosi;
            double eb = fmax(0, fmax(fabs(from_q16(h.b1) - b1), fabs(from_q16(h.b2) - b2))
                                - 1 / 65536.0) * cosi * alt;
            hits++;
            if (et > worst_t) worst_t = et;
            if (eb > worst_b) worst_b = eb;
            FXT_CHECK_EQ_I(h.front, det > 0);
        }
    }
    printf("  triangle: %d agree of 200000, %d hits; error scaled by the condition: t %.2f ulp,"
           " barycentrics %.2f ulp\n", agree, hits, worst_t * 65536, worst_b * 65536);
    FXT_CHECK_EQ_I(disagree_inner, 0);
    FXT_CHECK_MSG(worst_t * 65536 < 4.0, "t error %.2f ulp / (|d| cos)", worst_t * 65536);
    FXT_CHECK_MSG(worst_b * 65536 < 4.0, "bary error %.2f ulp / (cos alt)", worst_b * 65536);
    FXT_CHECK(hits > 40000);
}

/* A grid of 2 x N x N triangles: every ray through the grid's interior, including rays
 * aimed exactly at shared edges and vertices, hits at least one triangle. */
static void test_watertight(void)
{
    enum { N = 8 };
    q16_vec3_t v[(N + 1) * (N + 1)];
    int i, j, k, holes = 0, rays = 0;
    for (j = 0; j <= N; j++)
        for (i = 0; i <= N; i++)
            v[j * (N + 1) + i] = qv(i - N / 2.0 + 0.013 * j, j - N / 2.0, 0.37 * sin(i * 1.3 + j));
    for (k = 0; k < 20000; k++) {
        q16_ray_t r;
        q16_ray_prep_t p;
        q16_ray_hit_t h;
        int hit = 0, gi, gj;
        double x, y;
        /* target: on a grid line (edge), a vertex, or anywhere */
        gi = (int)(rng_next() % (N - 2)) + 1;
        gj = (int)(rng_next() % (N - 2)) + 1;
        x = gi - N / 2.0 + 0.013 * gj + (k % 3 == 0 ? 0 : rng_range(0, 1));
        y = gj - N / 2.0 + (k % 3 == 1 ? 0 : rng_range(0, 1));
        r.o = qv(rng_range(-3, 3), rng_range(-3, 3), 10);
        {
            q16_vec3_t tgt = qv(x, y, 0.37 * sin(gi * 1.3 + gj));
            r.d = q16_vec3_sub(tgt, r.o);
        }
        q16_ray_prepare(&p, &r);
        for (j = 0; j < N && !hit; j++)
            for (i = 0; i < N && !hit; i++) {
                q16_vec3_t a = v[j * (N + 1) + i], b = v[j * (N + 1) + i + 1];
                q16_vec3_t c = v[(j + 1) * (N + 1) + i], d = v[(j + 1) * (N + 1) + i + 1];
                hit = q16_ray_triangle(&p, a, b, d, Q16_RAY_CULL_NONE, Q16_MAX, &h)
                   || q16_ray_triangle(&p, a, d, c, Q16_RAY_CULL_NONE, Q16_MAX, &h);
            }
        rays++;
        if (!hit)
            holes++;
    }
    printf("  watertight: %d rays through the grid, %d fell through\n", rays, holes);
    FXT_CHECK_EQ_I(holes, 0);
}

static void test_ray_at(void)
{
    q16_ray_t r = { { Q16(1), Q16(2), Q16(3) }, { Q16(0.5), -Q16(1), Q16(2) } };
    q16_vec3_t p = q16_ray_at(&r, Q16(2));
    FXT_CHECK_EQ_I(p.x, Q16(2));
    FXT_CHECK_EQ_I(p.y, 0);
    FXT_CHECK_EQ_I(p.z, Q16(7));
    r.d = q16_vec3(Q16(30000), 0, 0);
    p = q16_ray_at(&r, Q16(2));
    FXT_CHECK_EQ_I(p.x, Q16_MAX);   /* saturates */
}

int main(void)
{
    FXT_RUN(test_plane_basic);
    FXT_RUN(test_plane_random);
    FXT_RUN(test_sphere_conservative);
    FXT_RUN(test_triangle_basic);
    FXT_RUN(test_triangle_random);
    FXT_RUN(test_watertight);
    FXT_RUN(test_ray_at);
    return fxt_done("ray");
}

/* mat4 against exact integer references and double: products and transforms, rotations,
 * projections, look-at, inverses, normal matrix, orthonormalization. */
#include "test_q16_util.h"
#include "fixel/mat4.h"

typedef struct { double m[16]; } tm_d4;   /* column-major like q16_mat4_t, in real units */

static void tm_to_d(const q16_mat4_t *q, tm_d4 *d)
{
    int i;
    for (i = 0; i < 16; i++)
        d->m[i] = q->m[i] / 65536.0;
}
/* Gauss-Jordan with partial pivoting; returns 0 when singular. */
static int tm_inv_d(tm_d4 *o, const tm_d4 *a)
{
    double w[4][8];
    int r, c, k;
    for (r = 0; r < 4; r++)
        for (c = 0; c < 8; c++)
            w[r][c] = c < 4 ? a->m[c * 4 + r] : (c - 4 == r);
    for (k = 0; k < 4; k++) {
        int p = k;
        double piv;
        for (r = k + 1; r < 4; r++)
            if (fabs(w[r][k]) > fabs(w[p][k]))
                p = r;
        if (w[p][k] == 0)
            return 0;
        for (c = 0; c < 8; c++) {
            double t = w[k][c];
            w[k][c] = w[p][c];
            w[p][c] = t;
        }
        piv = w[k][k];
        for (c = 0; c < 8; c++)
            w[k][c] /= piv;
        for (r = 0; r < 4; r++)
            if (r != k) {
                double f = w[r][k];
                for (c = 0; c < 8; c++)
                    w[r][c] -= f * w[k][c];
            }
    }
    for (r = 0; r < 4; r++)
        for (c = 0; c < 4; c++)
            o->m[c * 4 + r] = w[r][c + 4];
    return 1;
}
/* max |q - d| over the 16 entries, in ulp */
static double tm_err(const q16_mat4_t *q, const tm_d4 *d)
{
    double e = 0;
    int i;
    for (i = 0; i < 16; i++)
        if (fabs(q->m[i] - d->m[i] * 65536.0) > e)
            e = fabs(q->m[i] - d->m[i] * 65536.0);
    return e;
}
static int tm_is_identity(const q16_mat4_t *m)
{
    int i;
    for (i = 0; i < 16; i++)
        if (m->m[i] != (i % 5 == 0 ? Q16_ONE : 0))
            return 0;
    return 1;
}

/* Entries in the documented range |m| < 2^30 raw, with varied magnitudes. */
static int32_t tm_entry(void)
{
    switch (tq_next() % 4) {
    case 0: return tq_range((1 << 30) - 1);
    case 1: { int32_t v = tq_logi(); return v / 2; }
    case 2: return tq_range(Q16_ONE * 4);
    default: return tq_edges[tq_next() % TQ_NEDGES] / 2;
    }
}
static int32_t tm_vcomp(void)
{
    switch (tq_next() % 3) {
    case 0: return tq_i32();
    case 1: return tq_logi();
    default: return tq_range(Q16_ONE * 100);
    }
}

static int32_t tm_row_ref(const q16_mat4_t *m, int r, const int32_t v[4])
{
    int64_t s = 0;
    int k;
    for (k = 0; k < 4; k++)
        s += (int64_t)m->m[k * 4 + r] * v[k];    /* < 4 * 2^30 * 2^31 = 2^63 */
    return tq_sat(tq_round_shift(s, 16));
}

static void test_transform(void)
{
    tq_row *r = tq_row_new("q16_mat4_transform_vec4", 1.0, 1);
    long i;
    for (i = 0; i < TQ_ITERS / 4; i++) {
        q16_mat4_t m;
        int32_t v[4];
        q16_vec4_t o, o2;
        q16_vec3_t p, d;
        int k;
        for (k = 0; k < 16; k++)
            m.m[k] = tm_entry();
        for (k = 0; k < 4; k++)
            v[k] = tm_vcomp();
        o = q16_mat4_transform_vec4(&m, q16_vec4(v[0], v[1], v[2], v[3]));
        for (k = 0; k < 4; k++) {
            int32_t got = k == 0 ? o.x : k == 1 ? o.y : k == 2 ? o.z : o.w;
            int32_t ref = tm_row_ref(&m, k, v);
            r->mismatches += got != ref;
            if (ref != INT32_MAX && ref != INT32_MIN) {
                double s = 0, rd;
                int j;
                for (j = 0; j < 4; j++)
                    s += (double)m.m[j * 4 + k] * v[j];
                rd = s / 65536.0;
                tq_err(r, got, rd);
                /* the form: within 1 ulp of the rounded double product */
                FXT_CHECK(fabs(got - round(rd)) <= 1.0);
            } else {
                r->samples++;
            }
            tq_mix(got);
        }
        /* point (w = 1), direction (w = 0) and point4 are the same rows */
        v[3] = Q16_ONE;
        p = q16_mat4_transform_point(&m, q16_vec3(v[0], v[1], v[2]));
        o2 = q16_mat4_transform_point4(&m, q16_vec3(v[0], v[1], v[2]));
        FXT_CHECK(p.x == tm_row_ref(&m, 0, v) && p.y == tm_row_ref(&m, 1, v) && p.z == tm_row_ref(&m, 2, v));
        FXT_CHECK(o2.x == p.x && o2.y == p.y && o2.z == p.z && o2.w == tm_row_ref(&m, 3, v));
        v[3] = 0;
        d = q16_mat4_transform_dir(&m, q16_vec3(v[0], v[1], v[2]));
        FXT_CHECK(d.x == tm_row_ref(&m, 0, v) && d.y == tm_row_ref(&m, 1, v) && d.z == tm_row_ref(&m, 2, v));
    }
    tq_row_check(r);
}

static void test_mul_transpose(void)
{
    tq_row *r = tq_row_new("q16_mat4_mul", 0.5, 1);
    long i;
    for (i = 0; i < TQ_ITERS / 16; i++) {
        q16_mat4_t a, b, o, t;
        int k, rr, c;
        for (k = 0; k < 16; k++) {
            a.m[k] = tm_entry();
            b.m[k] = tm_entry();
        }
        q16_mat4_mul(&o, &a, &b);
        for (c = 0; c < 4; c++)
            for (rr = 0; rr < 4; rr++) {
                int32_t col[4], ref;
                double s = 0;
                for (k = 0; k < 4; k++) {
                    col[k] = b.m[c * 4 + k];
                    s += (double)a.m[k * 4 + rr] * col[k];
                }
                ref = tm_row_ref(&a, rr, col);
                r->mismatches += o.m[c * 4 + rr] != ref;
                if (ref != INT32_MAX && ref != INT32_MIN)
                    tq_err(r, o.m[c * 4 + rr], s / 65536.0);
                else
                    r->samples++;
            }
        t = a;
        q16_mat4_mul(&t, &t, &b);   /* out aliases a */
        FXT_CHECK(memcmp(&t, &o, sizeof t) == 0);
        t = b;
        q16_mat4_mul(&t, &a, &t);   /* out aliases b */
        FXT_CHECK(memcmp(&t, &o, sizeof t) == 0);
        q16_mat4_transpose(&t, &a);
        for (c = 0; c < 4; c++)
            for (rr = 0; rr < 4; rr++)
                FXT_CHECK(Q16_M(t, rr, c) == Q16_M(a, c, rr));
        q16_mat4_transpose(&a, &a);
        FXT_CHECK(memcmp(&t, &a, sizeof t) == 0);
        tq_mix(o.m[0] ^ o.m[7] ^ o.m[15]);
    }
    tq_row_check(r);
}

static void test_basic_builders(void)
{
    q16_mat4_t m;
    q16_vec3_t p;
    q16_mat4_identity(&m);
    FXT_CHECK(tm_is_identity(&m));
    q16_mat4_translate(&m, Q16(1), Q16(-2), Q16(3));
    p = q16_mat4_transform_point(&m, q16_vec3(Q16(1), Q16(1), Q16(1)));
    FXT_CHECK(p.x == Q16(2) && p.y == Q16(-1) && p.z == Q16(4));
    p = q16_mat4_transform_dir(&m, q16_vec3(Q16(1), Q16(1), Q16(1)));
    FXT_CHECK(p.x == Q16(1) && p.y == Q16(1) && p.z == Q16(1));
    q16_mat4_scale(&m, Q16(2), Q16(0.5), Q16(-1));
    p = q16_mat4_transform_point(&m, q16_vec3(Q16(1), Q16(1), Q16(1)));
    FXT_CHECK(p.x == Q16(2) && p.y == Q16(0.5) && p.z == Q16(-1));
    /* column-major: the translation lives in m[12..14] */
    q16_mat4_translate(&m, 7, 8, 9);
    FXT_CHECK(m.m[12] == 7 && m.m[13] == 8 && m.m[14] == 9 && Q16_M(m, 0, 3) == 7);
}

static void tm_rot_d(tm_d4 *d, int axis, double ang)
{
    double c = cos(ang), s = sin(ang);
    int i;
    for (i = 0; i < 16; i++)
        d->m[i] = (i % 5 == 0);
    if (axis == 0) { d->m[5] = c; d->m[9] = -s; d->m[6] = s; d->m[10] = c; }
    if (axis == 1) { d->m[0] = c; d->m[8] = s; d->m[2] = -s; d->m[10] = c; }
    if (axis == 2) { d->m[0] = c; d->m[4] = -s; d->m[1] = s; d->m[5] = c; }
}

static void test_rotations(void)
{
    tq_row *r = tq_row_new("q16_mat4_rotate_x/y/z", 2.0, 0);
    tq_row *ra = tq_row_new("q16_mat4_rotate_axis", 4.0, 0);
    long i;
    for (i = 0; i < TQ_ITERS / 8; i++) {
        uint32_t a = tq_u32();
        double ang = (double)a * (2.0 * TQ_PI / 4294967296.0), ax, ay, az, L, c, s, t;
        q16_mat4_t m;
        tm_d4 d;
        int k;
        for (k = 0; k < 3; k++) {
            if (k == 0) q16_mat4_rotate_x(&m, a);
            if (k == 1) q16_mat4_rotate_y(&m, a);
            if (k == 2) q16_mat4_rotate_z(&m, a);
            tm_rot_d(&d, k, ang);
            tq_err_n(r, tm_err(&m, &d), 16);
        }
        /* arbitrary axis (any length) against Rodrigues in double */
        do {
            ax = tq_unit(); ay = tq_unit(); az = tq_unit();
        } while (ax * ax + ay * ay + az * az < 0.01);
        {
            double sc = ldexp(1.0, (int)(tq_next() % 20) - 4);
            q16_vec3_t axis = q16_vec3((q16_t)(ax * sc * 65536), (q16_t)(ay * sc * 65536),
                                       (q16_t)(az * sc * 65536));
            ax = axis.x; ay = axis.y; az = axis.z;
            L = sqrt(ax * ax + ay * ay + az * az);
            ax /= L; ay /= L; az /= L;
            q16_mat4_rotate_axis(&m, axis, a);
        }
        c = cos(ang); s = sin(ang); t = 1 - c;
        for (k = 0; k < 16; k++)
            d.m[k] = (k % 5 == 0);
        d.m[0] = t * ax * ax + c;      d.m[4] = t * ax * ay - s * az; d.m[8] = t * ax * az + s * ay;
        d.m[1] = t * ax * ay + s * az; d.m[5] = t * ay * ay + c;      d.m[9] = t * ay * az - s * ax;
        d.m[2] = t * ax * az - s * ay; d.m[6] = t * ay * az + s * ax; d.m[10] = t * az * az + c;
        tq_err_n(ra, tm_err(&m, &d), 16);
        tq_mix(m.m[1] ^ m.m[6]);
    }
    {
        q16_mat4_t m;
        q16_mat4_rotate_axis(&m, q16_vec3(0, 0, 0), Q16_DEG(30));
        FXT_CHECK(tm_is_identity(&m));
        q16_mat4_rotate_z(&m, Q16_TURN_QUARTER);   /* x axis to y axis */
        FXT_CHECK(Q16_M(m, 1, 0) == Q16_ONE && Q16_M(m, 0, 1) == -Q16_ONE && Q16_M(m, 0, 0) == 0);
    }
    tq_row_check(r);
    tq_row_check(ra);
}

static void test_projections(void)
{
    tq_row *rp = tq_row_new("q16_mat4_perspective", 8.0, 0);
    tq_row *ro = tq_row_new("q16_mat4_ortho", 1.0, 0);
    long i;
    q16_mat4_t m;
    for (i = 0; i < TQ_ITERS / 8; i++) {
        /* fovy 10..170 degrees, aspect 0.25..4, near 0.01..10, far up to 10^4 near */
        /* one random draw per statement: the order of draws is then the same everywhere */
        double fd = 10 + 160 * fabs(tq_unit());
        double asp = ldexp(1.0, (int)(tq_next() % 5) - 2);
        asp *= 1 + 0.5 * fabs(tq_unit());
        double n = 0.01 + 10 * fabs(tq_unit()), f = n * (1.5 + 1e4 * fabs(tq_unit()));
        q16_angle_t fov = (q16_angle_t)(fd / 360.0 * 4294967296.0);
        q16_t qa = (q16_t)(asp * 65536), qn = (q16_t)(n * 65536), qf = (q16_t)(f * 65536);
        double ff, e;
        tm_d4 d;
        int k, rc;
        if (f > 30000)
            qf = (q16_t)(30000 * 65536);
        if (qf <= qn)
            continue;
        rc = q16_mat4_perspective(&m, fov, qa, qn, qf);
        FXT_CHECK(rc == 0);
        fd = fov * (2.0 * TQ_PI / 4294967296.0);
        asp = qa / 65536.0; n = qn / 65536.0; f = qf / 65536.0;
        ff = 1.0 / tan(fd / 2);
        for (k = 0; k < 16; k++)
            d.m[k] = 0;
        d.m[0] = ff / asp; d.m[5] = ff; d.m[10] = (f + n) / (n - f); d.m[14] = 2 * f * n / (n - f);
        d.m[11] = -1;
        /* cot(fovy/2) from sin and cos of 1-ulp accuracy: relative error ~2^-15 / sin, so
         * the two scale terms are held to a relative bound, the depth terms to 1 ulp. */
        e = fabs(m.m[0] - d.m[0] * 65536) / (1.0 + fabs(d.m[0]) * 2.0);
        if (fabs(m.m[5] - d.m[5] * 65536) / (1.0 + fabs(d.m[5]) * 2.0) > e)
            e = fabs(m.m[5] - d.m[5] * 65536) / (1.0 + fabs(d.m[5]) * 2.0);
        tq_err_n(rp, e, 16);
        FXT_CHECK(fabs(m.m[10] - d.m[10] * 65536) <= 0.5 + 1e-6);
        FXT_CHECK(fabs(m.m[14] - d.m[14] * 65536) <= 0.5 + 1e-6);
        FXT_CHECK(m.m[11] == -Q16_ONE && m.m[15] == 0 && m.m[1] == 0 && m.m[12] == 0);
        {   /* ortho with random box */
            double l = tq_unit() * 100, r = l + 0.1 + 200 * fabs(tq_unit());
            double b = tq_unit() * 100, t = b + 0.1 + 200 * fabs(tq_unit());
            double zn = tq_unit() * 100, zf = zn + 0.1 + 200 * fabs(tq_unit());
            q16_t ql = (q16_t)(l * 65536), qr = (q16_t)(r * 65536), qb = (q16_t)(b * 65536);
            q16_t qt = (q16_t)(t * 65536), qzn = (q16_t)(zn * 65536), qzf = (q16_t)(zf * 65536);
            FXT_CHECK(q16_mat4_ortho(&m, ql, qr, qb, qt, qzn, qzf) == 0);
            l = ql / 65536.0; r = qr / 65536.0; b = qb / 65536.0; t = qt / 65536.0;
            zn = qzn / 65536.0; zf = qzf / 65536.0;
            for (k = 0; k < 16; k++)
                d.m[k] = 0;
            d.m[0] = 2 / (r - l); d.m[5] = 2 / (t - b); d.m[10] = -2 / (zf - zn);
            d.m[12] = -(r + l) / (r - l); d.m[13] = -(t + b) / (t - b); d.m[14] = -(zf + zn) / (zf - zn);
            d.m[15] = 1;
            tq_err_n(ro, tm_err(&m, &d), 16);
        }
    }
    FXT_CHECK(q16_mat4_perspective(&m, 0, Q16_ONE, Q16(1), Q16(10)) == -1 && tm_is_identity(&m));
    FXT_CHECK(q16_mat4_perspective(&m, Q16_TURN_HALF, Q16_ONE, Q16(1), Q16(10)) == -1);
    FXT_CHECK(q16_mat4_perspective(&m, Q16_DEG(60), 0, Q16(1), Q16(10)) == -1);
    FXT_CHECK(q16_mat4_perspective(&m, Q16_DEG(60), Q16_ONE, 0, Q16(10)) == -1);
    FXT_CHECK(q16_mat4_perspective(&m, Q16_DEG(60), Q16_ONE, Q16(10), Q16(10)) == -1);
    FXT_CHECK(q16_mat4_perspective(&m, Q16_DEG(60), 1, Q16(1), Q16(10)) == -1);   /* m00 too big */
    /* cot(fovy / 2) (/ aspect) rounding to 0 would flatten the scene: refused, not built */
    FXT_CHECK(q16_mat4_perspective(&m, Q16_TURN_HALF - 1, Q16_ONE, Q16(1), Q16(10)) == -1 &&
              tm_is_identity(&m));
    FXT_CHECK(q16_mat4_perspective(&m, Q16_DEG(170), Q16(30000), Q16(1), Q16(10)) == -1 &&
              tm_is_identity(&m));
    FXT_CHECK(q16_mat4_perspective(&m, Q16_DEG(179.99), Q16_ONE, Q16(1), Q16(10)) == 0 &&
              m.m[0] > 0 && m.m[5] > 0);
    FXT_CHECK(q16_mat4_ortho(&m, Q16(1), Q16(1), 0, Q16(1), 0, Q16(1)) == -1 && tm_is_identity(&m));
    FXT_CHECK(q16_mat4_ortho(&m, 0, Q16(1), 0, Q16(1), Q16(2), Q16(1)) == -1);
    tq_row_check(rp);
    tq_row_check(ro);
}

static void test_look_at(void)
{
    tq_row *r = tq_row_new("q16_mat4_look_at", 2.5, 0);
    long i;
    for (i = 0; i < TQ_ITERS / 6; i++) {
        double e[3], t[3], f[3] = { 0, 0, 0 }, s[3], u[3], up[3] = { 0, 1, 0 }, L;
        q16_vec3_t qe, qt, qu;
        q16_mat4_t m;
        tm_d4 d;
        int k;
        for (k = 0; k < 3; k++) {
            e[k] = tq_unit() * 1000;
            t[k] = e[k] + tq_unit() * 100;
        }
        if (i % 2)
            up[0] = tq_unit(), up[2] = tq_unit();
        qe = q16_vec3((q16_t)(e[0] * 65536), (q16_t)(e[1] * 65536), (q16_t)(e[2] * 65536));
        qt = q16_vec3((q16_t)(t[0] * 65536), (q16_t)(t[1] * 65536), (q16_t)(t[2] * 65536));
        qu = q16_vec3((q16_t)(up[0] * 65536), (q16_t)(up[1] * 65536), (q16_t)(up[2] * 65536));
        for (k = 0; k < 3; k++) {
            e[k] = (k == 0 ? qe.x : k == 1 ? qe.y : qe.z) / 65536.0;
            f[k] = (k == 0 ? qt.x : k == 1 ? qt.y : qt.z) / 65536.0 - e[k];
            up[k] = (k == 0 ? qu.x : k == 1 ? qu.y : qu.z) / 65536.0;
        }
        L = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
        for (k = 0; k < 3; k++) f[k] /= L;
        s[0] = f[1] * up[2] - f[2] * up[1]; s[1] = f[2] * up[0] - f[0] * up[2]; s[2] = f[0] * up[1] - f[1] * up[0];
        L = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
        if (L < 0.05)
            continue;   /* nearly parallel up: ill-conditioned by nature */
        /* The side vector's direction error is f's rounding over sin(f, up) = L; the table
         * holds L >= 0.5 to the bound, the rest to 2.5 / L. */
        for (k = 0; k < 3; k++) s[k] /= L;
        u[0] = s[1] * f[2] - s[2] * f[1]; u[1] = s[2] * f[0] - s[0] * f[2]; u[2] = s[0] * f[1] - s[1] * f[0];
        FXT_CHECK(q16_mat4_look_at(&m, qe, qt, qu) == 0);
        for (k = 0; k < 16; k++) d.m[k] = (k % 5 == 0);
        for (k = 0; k < 3; k++) {
            d.m[k * 4 + 0] = s[k];
            d.m[k * 4 + 1] = u[k];
            d.m[k * 4 + 2] = -f[k];
        }
        d.m[12] = -(s[0] * e[0] + s[1] * e[1] + s[2] * e[2]);
        d.m[13] = -(u[0] * e[0] + u[1] * e[1] + u[2] * e[2]);
        d.m[14] = f[0] * e[0] + f[1] * e[1] + f[2] * e[2];
        {   /* rotation part in ulp; the translation scales with |eye| (up to ~1700 here), so
             * it is held to the rotation error times |eye| + 1 */
            double er = 0, et = 0, ne = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
            for (k = 0; k < 12; k++)
                if (k % 4 != 3 && fabs(m.m[k] - d.m[k] * 65536) > er)
                    er = fabs(m.m[k] - d.m[k] * 65536);
            for (k = 12; k < 15; k++)
                if (fabs(m.m[k] - d.m[k] * 65536) > et)
                    et = fabs(m.m[k] - d.m[k] * 65536);
            if (L >= 0.5)
                tq_err_n(r, er, 16);
            else
                FXT_CHECK_MSG(er <= 2.5 / L, "look_at: %.2f ulp with sin(f, up) = %.3f", er, L);
            FXT_CHECK_MSG(et <= 4.0 * (ne + 1), "look_at translation error %.1f ulp, |eye| %.1f", et, ne);
        }
    }
    {
        q16_mat4_t m;
        q16_vec3_t e = q16_vec3(Q16(1), Q16(2), Q16(3));
        FXT_CHECK(q16_mat4_look_at(&m, e, e, q16_vec3(0, Q16_ONE, 0)) == -1 && tm_is_identity(&m));
        FXT_CHECK(q16_mat4_look_at(&m, e, q16_vec3(Q16(1), Q16(5), Q16(3)), q16_vec3(0, Q16_ONE, 0)) == -1);
        FXT_CHECK(q16_mat4_look_at(&m, q16_vec3(0, 0, 0), q16_vec3(0, 0, -Q16_ONE), q16_vec3(0, Q16_ONE, 0)) == 0);
        FXT_CHECK(tm_is_identity(&m));   /* the GL default camera */
    }
    tq_row_check(r);
}

/* A random well-conditioned matrix: rotation * scale (0.1 .. 10 per axis) + translation,
 * optionally with a projective bottom row. */
static void tm_rand_affine(q16_mat4_t *m, int projective)
{
    q16_mat4_t r, s, t;
    q16_t a[3], sc[3], tr[3];
    q16_angle_t ang;
    int k;
    /* one random draw per statement (argument evaluation order is unspecified) */
    for (k = 0; k < 3; k++)
        a[k] = tq_range(Q16_ONE);
    ang = tq_u32();
    for (k = 0; k < 3; k++) {
        double e = ldexp(1.0, (int)(tq_next() % 7) - 3);
        sc[k] = (q16_t)(e * 65536 * (1 + fabs(tq_unit())));
    }
    for (k = 0; k < 3; k++)
        tr[k] = tq_range(Q16_ONE * 100);
    q16_mat4_rotate_axis(&r, q16_vec3(a[0], a[1], a[2] + 1), ang);
    q16_mat4_scale(&s, sc[0], sc[1], sc[2]);
    q16_mat4_translate(&t, tr[0], tr[1], tr[2]);
    q16_mat4_mul(m, &r, &s);
    q16_mat4_mul(m, &t, m);
    if (projective) {
        m->m[3] = tq_range(Q16_ONE / 4);
        m->m[7] = tq_range(Q16_ONE / 4);
        m->m[11] = tq_range(Q16_ONE);
        m->m[15] = Q16_ONE + tq_range(Q16_ONE / 2);
    }
}

/* Inverse error relative to the entry size: |got - ref| / (1 + |ref|) in ulp (an entry of
 * 100 carries the input's half-ulp uncertainty times ~100). */
static double tm_rel_err(const q16_mat4_t *q, const tm_d4 *d)
{
    double e = 0;
    int i;
    for (i = 0; i < 16; i++) {
        double x = fabs(q->m[i] - d->m[i] * 65536.0) / (1.0 + fabs(d->m[i]));
        if (x > e)
            e = x;
    }
    return e;
}

static void test_inverses(void)
{
    tq_row *rg = tq_row_new("q16_mat4_inverse (rel)", 1.0, 0);
    tq_row *ra = tq_row_new("q16_mat4_inverse_affine (rel)", 1.0, 0);
    tq_row *rn = tq_row_new("q16_mat4_normal_matrix (rel)", 1.0, 0);
    long i;
    for (i = 0; i < TQ_ITERS / 16; i++) {
        q16_mat4_t m, inv;
        tm_d4 d, di;
        int k;
        tm_rand_affine(&m, 0);
        tm_to_d(&m, &d);
        FXT_CHECK(tm_inv_d(&di, &d));
        FXT_CHECK(q16_mat4_inverse_affine(&inv, &m) == 0);
        tq_err_n(ra, tm_rel_err(&inv, &di), 16);
        FXT_CHECK(q16_mat4_inverse(&inv, &m) == 0);
        tq_err_n(rg, tm_rel_err(&inv, &di), 16);
        FXT_CHECK(q16_mat4_normal_matrix(&inv, &m) == 0);
        {   /* the inverse transpose of the 3x3 in the 3x3, the rest identity */
            tm_d4 n;
            int r, c;
            for (k = 0; k < 16; k++) n.m[k] = (k % 5 == 0);
            for (r = 0; r < 3; r++)
                for (c = 0; c < 3; c++)
                    n.m[c * 4 + r] = di.m[r * 4 + c];
            tq_err_n(rn, tm_rel_err(&inv, &n), 16);
        }
        /* Projective: random bottom rows make some ill-conditioned; the error then grows
         * like cond * 2^-30 (the cofactor scaling), so the table holds cond < 10^4 to the
         * bound and the rest to that growth. */
        tm_rand_affine(&m, 1);
        tm_to_d(&m, &d);
        if (tm_inv_d(&di, &d) && q16_mat4_inverse(&inv, &m) == 0) {
            double na = 0, ni = 0, cond, e = tm_rel_err(&inv, &di);
            for (k = 0; k < 16; k++) {
                if (fabs(d.m[k]) > na) na = fabs(d.m[k]);
                if (fabs(di.m[k]) > ni) ni = fabs(di.m[k]);
            }
            cond = na * ni;
            if (cond < 1e4)
                tq_err_n(rg, e, 16);
            else
                FXT_CHECK_MSG(e <= 1.0 + cond * 65536.0 * ldexp(1.0, -28),
                              "ill-conditioned inverse: err %.2f ulp, cond %.3g", e, cond);
        }
        tq_mix(inv.m[0] ^ inv.m[5]);
    }
    {
        q16_mat4_t m, inv;
        int k;
        /* singular: two equal rows; a zero scale; all zero */
        for (k = 0; k < 16; k++) m.m[k] = tq_range(Q16_ONE);
        Q16_M(m, 1, 0) = Q16_M(m, 0, 0); Q16_M(m, 1, 1) = Q16_M(m, 0, 1);
        Q16_M(m, 1, 2) = Q16_M(m, 0, 2); Q16_M(m, 1, 3) = Q16_M(m, 0, 3);
        FXT_CHECK(q16_mat4_inverse(&inv, &m) == -1 && tm_is_identity(&inv));
        FXT_CHECK(q16_mat4_inverse_affine(&inv, &m) == -1 && tm_is_identity(&inv));
        FXT_CHECK(q16_mat4_normal_matrix(&inv, &m) == -1 && tm_is_identity(&inv));
        q16_mat4_scale(&m, Q16(2), 0, Q16(3));
        FXT_CHECK(q16_mat4_inverse(&inv, &m) == -1);
        FXT_CHECK(q16_mat4_inverse_affine(&inv, &m) == -1);
        /* not singular, but the inverse does not fit q16: scale 2^-16 inverts to 65536 */
        q16_mat4_scale(&m, 1, Q16_ONE, Q16_ONE);
        FXT_CHECK(q16_mat4_inverse(&inv, &m) == -1);
        FXT_CHECK(q16_mat4_inverse_affine(&inv, &m) == -1);
        /* exact cases */
        q16_mat4_scale(&m, Q16(2), Q16(4), Q16(0.5));
        FXT_CHECK(q16_mat4_inverse(&inv, &m) == 0 && inv.m[0] == Q16(0.5) && inv.m[5] == Q16(0.25) && inv.m[10] == Q16(2));
        q16_mat4_translate(&m, Q16(1), Q16(2), Q16(3));
        FXT_CHECK(q16_mat4_inverse_affine(&inv, &m) == 0 && inv.m[12] == -Q16(1) && inv.m[14] == -Q16(3));
        FXT_CHECK(q16_mat4_inverse(&inv, &m) == 0 && inv.m[12] == -Q16(1) && inv.m[13] == -Q16(2));
        /* a perspective matrix (projective) inverts as in double */
        {
            tm_d4 d, di;
            FXT_CHECK(q16_mat4_perspective(&m, Q16_DEG(60), Q16(1.5), Q16(0.5), Q16(200)) == 0);
            tm_to_d(&m, &d);
            FXT_CHECK(tm_inv_d(&di, &d));
            FXT_CHECK(q16_mat4_inverse(&inv, &m) == 0);
            FXT_CHECK_MSG(tm_rel_err(&inv, &di) <= 1.0, "perspective inverse err %.3f", tm_rel_err(&inv, &di));
        }
    }
    tq_row_check(rg);
    tq_row_check(ra);
    tq_row_check(rn);
}

static double tm_orth_err(const q16_mat4_t *m)
{
    double e = 0;
    int a, b, k;
    for (a = 0; a < 3; a++)
        for (b = 0; b < 3; b++) {
            double s = 0;
            for (k = 0; k < 3; k++)
                s += (Q16_M(*m, k, a) / 65536.0) * (Q16_M(*m, k, b) / 65536.0);
            s -= a == b;
            if (fabs(s) > e)
                e = fabs(s);
        }
    return e * 65536.0;
}

static void test_orthonormalize(void)
{
    tq_row *r = tq_row_new("q16_mat4_orthonormalize", 4.0, 0);
    long i;
    for (i = 0; i < TQ_ITERS / 8; i++) {
        q16_mat4_t m;
        q16_vec3_t x0;
        int k;
        double dotx;
        q16_t ax = tq_range(Q16_ONE), ay = tq_range(Q16_ONE);
        q16_angle_t ang = tq_u32();
        q16_mat4_rotate_axis(&m, q16_vec3(ax, ay, Q16_ONE), ang);
        for (k = 0; k < 11; k++)     /* perturb by up to ~2% */
            if (k % 4 != 3)
                m.m[k] += tq_range(1300);
        x0 = q16_vec3(m.m[0], m.m[1], m.m[2]);
        q16_mat4_orthonormalize(&m);
        tq_err_n(r, tm_orth_err(&m), 9);
        /* x keeps its direction */
        dotx = (x0.x * (double)m.m[0] + x0.y * (double)m.m[1] + x0.z * (double)m.m[2]) /
               sqrt((double)x0.x * x0.x + (double)x0.y * x0.y + (double)x0.z * x0.z);
        FXT_CHECK(fabs(dotx - 65536.0) <= 2.0);
        /* right-handed: det = +1 */
        FXT_CHECK(Q16_M(m, 2, 2) == q16_vec3_cross(q16_vec3(m.m[0], m.m[1], m.m[2]), q16_vec3(m.m[4], m.m[5], m.m[6])).z);
    }
    tq_row_check(r);
}

int main(int argc, char **argv)
{
    tq_json_path = argc > 1 ? argv[1] : NULL;
    tq_seed(0x5EED0003u);
    FXT_RUN(test_transform);
    FXT_RUN(test_mul_transpose);
    FXT_RUN(test_basic_builders);
    FXT_RUN(test_rotations);
    FXT_RUN(test_projections);
    FXT_RUN(test_look_at);
    FXT_RUN(test_inverses);
    FXT_RUN(test_orthonormalize);
    tq_print_table("mat4 (matrix entries |m| < 16384, the documented range)");
    printf("digest %016llx\n", (unsigned long long)tq_digest);
    return fxt_done("test_mat4");
}

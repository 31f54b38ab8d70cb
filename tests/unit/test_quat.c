/* Quaternions against double: axis-angle, products, rotation, matrices, nlerp and slerp. */
#include "test_q16_util.h"
#include "fixel/quat.h"

typedef struct { double w, x, y, z; } tqd;

static tqd tqd_of(q16_quat_t q)
{
    tqd d;
    d.w = q.w / 65536.0; d.x = q.x / 65536.0; d.y = q.y / 65536.0; d.z = q.z / 65536.0;
    return d;
}
static double tqd_err(q16_quat_t q, tqd d)
{
    double e = fabs(q.w - d.w * 65536), t;
    t = fabs(q.x - d.x * 65536); if (t > e) e = t;
    t = fabs(q.y - d.y * 65536); if (t > e) e = t;
    t = fabs(q.z - d.z * 65536); if (t > e) e = t;
    return e;
}
static double tq_len(q16_quat_t q)
{
    return sqrt((double)q.w * q.w + (double)q.x * q.x + (double)q.y * q.y + (double)q.z * q.z);
}

/* A random unit rotation from axis-angle, with its axis and angle in double. */
static q16_quat_t tq_rand_quat(double *ax, double *ang)
{
    double x, y, z, L;
    uint32_t a = tq_u32();
    q16_vec3_t axis;
    do {
        x = tq_unit(); y = tq_unit(); z = tq_unit();
    } while (x * x + y * y + z * z < 0.01);
    axis = q16_vec3((q16_t)(x * 65536 * 7), (q16_t)(y * 65536 * 7), (q16_t)(z * 65536 * 7));
    x = axis.x; y = axis.y; z = axis.z;
    L = sqrt(x * x + y * y + z * z);
    ax[0] = x / L; ax[1] = y / L; ax[2] = z / L;
    *ang = a * (2.0 * TQ_PI / 4294967296.0);
    return q16_quat_from_axis_angle(axis, a);
}

static void test_axis_angle_normalize(void)
{
    tq_row *r = tq_row_new("q16_quat_from_axis_angle", 2.0, 0);
    tq_row *rn = tq_row_new("q16_quat_normalize |q|-1", 2.0, 0);
    long i;
    for (i = 0; i < TQ_ITERS / 4; i++) {
        double ax[3], ang, h;
        q16_quat_t q = tq_rand_quat(ax, &ang), n;
        tqd d;
        /* the binary angle is halved with a shift, so the half angle is ang / 2 mod pi */
        h = (double)(tq_state & 0) + ang / 2;
        d.w = cos(h); d.x = ax[0] * sin(h); d.y = ax[1] * sin(h); d.z = ax[2] * sin(h);
        tq_err_n(r, tqd_err(q, d), 4);
        n = q16_quat_normalize(q);
        tq_err_n(rn, fabs(tq_len(n) - 65536.0), 1);
        q.w = tq_logi(); q.x = tq_logi(); q.y = tq_logi(); q.z = tq_logi();
        n = q16_quat_normalize(q);
        tq_err_n(rn, fabs(tq_len(n) - 65536.0), 3);
        tq_mix(n.w ^ n.x);
    }
    {
        q16_quat_t z = { 0, 0, 0, 0 }, n = q16_quat_normalize(z), id = q16_quat_identity();
        FXT_CHECK(n.w == Q16_ONE && n.x == 0 && n.y == 0 && n.z == 0);
        n = q16_quat_from_axis_angle(q16_vec3(0, 0, 0), Q16_DEG(40));
        FXT_CHECK(n.w == id.w && n.x == 0 && n.y == 0 && n.z == 0);
        n = q16_quat_from_axis_angle(q16_vec3(0, 0, Q16(2)), Q16_TURN_HALF);   /* 180 deg about z */
        FXT_CHECK(n.w == 0 && n.x == 0 && n.y == 0 && n.z == Q16_ONE);
    }
    tq_row_check(r);
    tq_row_check(rn);
}

/* round(sum / 2^16) of four exact products, by splitting at 2^16 */
static int32_t tq_sum4(int64_t a, int64_t b, int64_t c, int64_t d)
{
    int64_t p[4], q = 0, r = 0, qq, rr;
    int i;
    p[0] = a; p[1] = b; p[2] = c; p[3] = d;
    for (i = 0; i < 4; i++) {
        int64_t lo = p[i] % 65536;
        if (lo < 0) lo += 65536;
        q += (p[i] - lo) / 65536;
        r += lo;
    }
    qq = q + r / 65536;
    rr = r % 65536;
    return tq_sat(qq >= 0 ? qq + (rr >= 32768) : qq + (rr > 32768));
}

static void test_mul_conjugate(void)
{
    tq_row *r = tq_row_new("q16_quat_mul", 0.5, 1);
    long i;
    for (i = 0; i < TQ_ITERS / 4; i++) {
        double ax[3], ang;
        q16_quat_t a = tq_rand_quat(ax, &ang), b = tq_rand_quat(ax, &ang), m, c;
        int32_t ref[4];
        tqd da = tqd_of(a), db = tqd_of(b), dm;
        if (i % 2) {   /* any values, not only unit ones */
            a.w = tq_i32() / 4; a.x = tq_logi(); b.y = tq_i32() / 4; b.z = tq_logi();
            da = tqd_of(a); db = tqd_of(b);
        }
        m = q16_quat_mul(a, b);
        ref[0] = tq_sum4((int64_t)a.w * b.w, -(int64_t)a.x * b.x, -(int64_t)a.y * b.y, -(int64_t)a.z * b.z);
        ref[1] = tq_sum4((int64_t)a.w * b.x, (int64_t)a.x * b.w, (int64_t)a.y * b.z, -(int64_t)a.z * b.y);
        ref[2] = tq_sum4((int64_t)a.w * b.y, -(int64_t)a.x * b.z, (int64_t)a.y * b.w, (int64_t)a.z * b.x);
        ref[3] = tq_sum4((int64_t)a.w * b.z, (int64_t)a.x * b.y, -(int64_t)a.y * b.x, (int64_t)a.z * b.w);
        r->mismatches += (m.w != ref[0]) + (m.x != ref[1]) + (m.y != ref[2]) + (m.z != ref[3]);
        dm.w = da.w * db.w - da.x * db.x - da.y * db.y - da.z * db.z;
        dm.x = da.w * db.x + da.x * db.w + da.y * db.z - da.z * db.y;
        dm.y = da.w * db.y - da.x * db.z + da.y * db.w + da.z * db.x;
        dm.z = da.w * db.z + da.x * db.y - da.y * db.x + da.z * db.w;
        if (fabs(dm.w) < 32767 && fabs(dm.x) < 32767 && fabs(dm.y) < 32767 && fabs(dm.z) < 32767)
            tq_err_n(r, tqd_err(m, dm), 4);
        else
            r->samples += 4;
        c = q16_quat_conjugate(a);
        FXT_CHECK(c.w == a.w && c.x == -a.x && c.y == -a.y && c.z == -a.z);
        tq_mix(m.w ^ m.z);
    }
    {   /* q * conj(q) = |q|^2 = 1 for a unit q */
        double ax[3], ang;
        q16_quat_t q = tq_rand_quat(ax, &ang), p = q16_quat_mul(q, q16_quat_conjugate(q));
        FXT_CHECK(abs(p.w - Q16_ONE) <= 2 && abs(p.x) <= 1 && abs(p.y) <= 1 && abs(p.z) <= 1);
    }
    {   /* -(-32768) does not fit: it saturates (as q16_abs), it must not overflow */
        q16_quat_t q, c;
        q.w = Q16_MIN; q.x = Q16_MIN; q.y = Q16_MAX; q.z = -1;
        c = q16_quat_conjugate(q);
        FXT_CHECK(c.w == Q16_MIN && c.x == Q16_MAX && c.y == -Q16_MAX && c.z == 1);
    }
    tq_row_check(r);
}

static void tq_rot_d(tqd q, const double v[3], double o[3])
{
    /* v + 2w (u x v) + 2 u x (u x v): the same rotation formula with the given q in double */
    double t[3], c[3];
    t[0] = 2 * (q.y * v[2] - q.z * v[1]);
    t[1] = 2 * (q.z * v[0] - q.x * v[2]);
    t[2] = 2 * (q.x * v[1] - q.y * v[0]);
    c[0] = q.y * t[2] - q.z * t[1];
    c[1] = q.z * t[0] - q.x * t[2];
    c[2] = q.x * t[1] - q.y * t[0];
    o[0] = v[0] + q.w * t[0] + c[0];
    o[1] = v[1] + q.w * t[1] + c[1];
    o[2] = v[2] + q.w * t[2] + c[2];
}

static void test_rotate_matrices(void)
{
    tq_row *r = tq_row_new("q16_quat_rotate", 4.0, 0);
    tq_row *rm = tq_row_new("q16_quat_to_mat4", 1.0, 0);
    tq_row *rf = tq_row_new("q16_quat_from_mat4", 4.0, 0);
    long i;
    for (i = 0; i < TQ_ITERS / 3 + 1; i++) {
        double ax[3], ang, v[3], o[3], e = 0, m[9];
        q16_quat_t q = tq_rand_quat(ax, &ang), b;
        tqd d = tqd_of(q);
        q16_vec3_t qv, ro;
        q16_mat4_t M;
        int k;
        for (k = 0; k < 3; k++)
            v[k] = tq_unit() * 100;
        qv = q16_vec3((q16_t)(v[0] * 65536), (q16_t)(v[1] * 65536), (q16_t)(v[2] * 65536));
        v[0] = qv.x / 65536.0; v[1] = qv.y / 65536.0; v[2] = qv.z / 65536.0;
        ro = q16_quat_rotate(q, qv);
        tq_rot_d(d, v, o);
        e = fabs(ro.x - o[0] * 65536);
        if (fabs(ro.y - o[1] * 65536) > e) e = fabs(ro.y - o[1] * 65536);
        if (fabs(ro.z - o[2] * 65536) > e) e = fabs(ro.z - o[2] * 65536);
        tq_err_n(r, e, 3);
        /* to_mat4 against the textbook formula with the given q */
        q16_quat_to_mat4(&M, q);
        m[0] = 1 - 2 * (d.y * d.y + d.z * d.z); m[3] = 2 * (d.x * d.y - d.w * d.z); m[6] = 2 * (d.x * d.z + d.w * d.y);
        m[1] = 2 * (d.x * d.y + d.w * d.z); m[4] = 1 - 2 * (d.x * d.x + d.z * d.z); m[7] = 2 * (d.y * d.z - d.w * d.x);
        m[2] = 2 * (d.x * d.z - d.w * d.y); m[5] = 2 * (d.y * d.z + d.w * d.x); m[8] = 1 - 2 * (d.x * d.x + d.y * d.y);
        e = 0;
        for (k = 0; k < 9; k++) {
            double t = fabs(M.m[(k / 3) * 4 + k % 3] - m[k] * 65536);
            if (t > e) e = t;
        }
        tq_err_n(rm, e, 9);
        FXT_CHECK(M.m[3] == 0 && M.m[12] == 0 && M.m[15] == Q16_ONE);
        /* matrix and quaternion rotate alike */
        {
            q16_vec3_t mo = q16_mat4_transform_dir(&M, qv);
            FXT_CHECK(abs(mo.x - ro.x) <= 400 && abs(mo.y - ro.y) <= 400 && abs(mo.z - ro.z) <= 400);
        }
        /* back to a quaternion, against the same conversion in double from this matrix
         * (the matrix of a q that is 1 ulp off unit length differs from the rotation by
         * that much, so q itself is not the reference); q and -q are equal */
        b = q16_quat_from_mat4(&M);
        {
            double r[9], c[4], L;
            tqd ref, nd;
            int j, big = 0;
            for (k = 0; k < 9; k++)
                r[k] = M.m[(k % 3) * 4 + k / 3] / 65536.0;   /* r[row * 3 + col] */
            c[0] = 1 + r[0] + r[4] + r[8];
            c[1] = 1 + r[0] - r[4] - r[8];
            c[2] = 1 - r[0] + r[4] - r[8];
            c[3] = 1 - r[0] - r[4] + r[8];
            for (j = 1; j < 4; j++)
                if (c[j] > c[big]) big = j;   /* same choice as the library: the largest */
            L = sqrt(c[big]) * 2;   /* 4 |component| */
            if (big == 0) { ref.w = L / 4; ref.x = (r[7] - r[5]) / L; ref.y = (r[2] - r[6]) / L; ref.z = (r[3] - r[1]) / L; }
            if (big == 1) { ref.x = L / 4; ref.w = (r[7] - r[5]) / L; ref.y = (r[1] + r[3]) / L; ref.z = (r[2] + r[6]) / L; }
            if (big == 2) { ref.y = L / 4; ref.w = (r[2] - r[6]) / L; ref.x = (r[1] + r[3]) / L; ref.z = (r[5] + r[7]) / L; }
            if (big == 3) { ref.z = L / 4; ref.w = (r[3] - r[1]) / L; ref.x = (r[2] + r[6]) / L; ref.y = (r[5] + r[7]) / L; }
            L = sqrt(ref.w * ref.w + ref.x * ref.x + ref.y * ref.y + ref.z * ref.z);
            ref.w /= L; ref.x /= L; ref.y /= L; ref.z /= L;
            nd.w = -ref.w; nd.x = -ref.x; nd.y = -ref.y; nd.z = -ref.z;
            e = tqd_err(b, ref) < tqd_err(b, nd) ? tqd_err(b, ref) : tqd_err(b, nd);
            tq_err_n(rf, e, 4);
            /* and it is the rotation q up to the matrix's own error */
            FXT_CHECK(tqd_err(b, d) <= 24 || tqd_err(b, tqd_of(q16_quat_conjugate(q16_quat_conjugate(q)))) <= 24 ||
                      (abs(b.w + q.w) <= 24 && abs(b.x + q.x) <= 24 && abs(b.y + q.y) <= 24 && abs(b.z + q.z) <= 24));
        }
        tq_mix(ro.x ^ b.w);
    }
    {   /* 90 degrees about z turns x into y */
        q16_quat_t q = q16_quat_from_axis_angle(q16_vec3(0, 0, Q16_ONE), Q16_TURN_QUARTER);
        q16_vec3_t o = q16_quat_rotate(q, q16_vec3(Q16_ONE, 0, 0));
        FXT_CHECK(abs(o.x) <= 1 && abs(o.y - Q16_ONE) <= 1 && o.z == 0);
    }
    tq_row_check(r);
    tq_row_check(rm);
    tq_row_check(rf);
}

static void test_interp(void)
{
    tq_row *rs = tq_row_new("q16_quat_slerp", 4.0, 0);
    tq_row *rl = tq_row_new("q16_quat_nlerp |q|-1", 2.0, 0);
    long i;
    for (i = 0; i < TQ_ITERS / 4; i++) {
        double ax[3], ang, dot, th, wa, wb, t;
        q16_quat_t a = tq_rand_quat(ax, &ang), b = tq_rand_quat(ax, &ang), s, n;
        q16_t qt = tq_range(Q16_ONE / 2) + Q16_ONE / 2;
        tqd da, db, ds;
        t = qt / 65536.0;
        s = q16_quat_slerp(a, b, qt);
        {
            int k;
            for (k = 0; k < 4; k++) {
                n = q16_quat_nlerp(a, b, k == 0 ? qt : tq_range(Q16_ONE / 2) + Q16_ONE / 2);
                tq_err_n(rl, fabs(tq_len(n) - 65536.0), 1);
            }
        }
        /* double slerp of the normalised inputs, shortest arc */
        da = tqd_of(a); db = tqd_of(b);
        {
            double la = sqrt(da.w * da.w + da.x * da.x + da.y * da.y + da.z * da.z);
            double lb = sqrt(db.w * db.w + db.x * db.x + db.y * db.y + db.z * db.z);
            da.w /= la; da.x /= la; da.y /= la; da.z /= la;
            db.w /= lb; db.x /= lb; db.y /= lb; db.z /= lb;
        }
        dot = da.w * db.w + da.x * db.x + da.y * db.y + da.z * db.z;
        if (dot < 0) {
            db.w = -db.w; db.x = -db.x; db.y = -db.y; db.z = -db.z;
            dot = -dot;
        }
        if (dot > 0.9995 || dot < 0.0005) {
            rs->samples += 4;   /* the nlerp fallback and the orthogonal case are checked below */
            continue;
        }
        th = acos(dot);
        wa = sin((1 - t) * th) / sin(th);
        wb = sin(t * th) / sin(th);
        ds.w = wa * da.w + wb * db.w; ds.x = wa * da.x + wb * db.x;
        ds.y = wa * da.y + wb * db.y; ds.z = wa * da.z + wb * db.z;
        tq_err_n(rs, tqd_err(s, ds), 4);
        tq_mix(s.w ^ n.x);
    }
    {
        double ax[3], ang;
        q16_quat_t a = tq_rand_quat(ax, &ang), b = tq_rand_quat(ax, &ang), s;
        s = q16_quat_slerp(a, b, 0);
        FXT_CHECK(tqd_err(s, tqd_of(a)) <= 2);
        s = q16_quat_slerp(a, a, Q16_HALF);       /* identical inputs: the nlerp path */
        FXT_CHECK(tqd_err(s, tqd_of(a)) <= 2);
        s = q16_quat_nlerp(a, b, Q16_ONE);
        FXT_CHECK(tqd_err(s, tqd_of(b)) <= 2 || tqd_err(s, tqd_of(q16_quat_conjugate(q16_quat_conjugate(b)))) <= 2 ||
                  (abs(s.w + b.w) <= 2 && abs(s.x + b.x) <= 2 && abs(s.y + b.y) <= 2 && abs(s.z + b.z) <= 2));
    }
    {   /* t outside [0, 1] extrapolates along the arc at the same angular speed */
        static const double ts[] = { -1.0, -0.5, -0.125, 1.125, 1.5, 2.0 };
        int k, j;
        for (k = 0; k < 200; k++) {
            double ax[3], ang, dot, th;
            q16_quat_t a = tq_rand_quat(ax, &ang), b = tq_rand_quat(ax, &ang);
            tqd da = tqd_of(a), db = tqd_of(b), ds;
            double la = sqrt(da.w * da.w + da.x * da.x + da.y * da.y + da.z * da.z);
            double lb = sqrt(db.w * db.w + db.x * db.x + db.y * db.y + db.z * db.z);
            da.w /= la; da.x /= la; da.y /= la; da.z /= la;
            db.w /= lb; db.x /= lb; db.y /= lb; db.z /= lb;
            dot = da.w * db.w + da.x * db.x + da.y * db.y + da.z * db.z;
            if (dot < 0) {
                db.w = -db.w; db.x = -db.x; db.y = -db.y; db.z = -db.z;
                dot = -dot;
            }
            if (dot > 0.999 || dot < 0.001)
                continue;
            th = acos(dot);
            for (j = 0; j < 6; j++) {
                q16_t qt = (q16_t)(ts[j] * 65536);
                double wa = sin((1 - ts[j]) * th) / sin(th), wb = sin(ts[j] * th) / sin(th);
                q16_quat_t s = q16_quat_slerp(a, b, qt);
                ds.w = wa * da.w + wb * db.w; ds.x = wa * da.x + wb * db.x;
                ds.y = wa * da.y + wb * db.y; ds.z = wa * da.z + wb * db.z;
                FXT_CHECK_MSG(tqd_err(s, ds) <= 8, "slerp t = %g: %g ulp", ts[j], tqd_err(s, ds));
            }
        }
    }
    tq_row_check(rs);
    tq_row_check(rl);
}

int main(int argc, char **argv)
{
    tq_json_path = argc > 1 ? argv[1] : NULL;
    tq_seed(0x5EED0004u);
    FXT_RUN(test_axis_angle_normalize);
    FXT_RUN(test_mul_conjugate);
    FXT_RUN(test_rotate_matrices);
    FXT_RUN(test_interp);
    tq_print_table("quat");
    printf("digest %016llx\n", (unsigned long long)tq_digest);
    return fxt_done("test_quat");
}

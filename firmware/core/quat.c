/* Quaternions for rotations. Products sum their exact 64-bit terms and round once. */
#include "fixel/quat.h"
#include "q16_internal.h"

#define E(mp, r, c) ((mp)->m[(c) * 4 + (r)])

static q16_quat_t fxl__quat(q16_t w, q16_t x, q16_t y, q16_t z)
{
    q16_quat_t q;
    q.w = w; q.x = x; q.y = y; q.z = z;
    return q;
}

q16_quat_t q16_quat_identity(void)
{
    return fxl__quat(Q16_ONE, 0, 0, 0);
}

q16_quat_t q16_quat_from_axis_angle(q16_vec3_t axis, q16_angle_t a)
{
    q16_vec3_t n = q16_vec3_normalize(axis);
    q16_t s, c;
    if (n.x == 0 && n.y == 0 && n.z == 0)
        return q16_quat_identity();
    /* Half of the binary angle: a turn of 2^32 halves to 2^31, i.e. q and -q both arise for
     * the same rotation, which is fine. */
    fxl__sincos_unit(a >> 1, &s, &c);
    return fxl__quat(c, q16_mul(n.x, s), q16_mul(n.y, s), q16_mul(n.z, s));
}

q16_quat_t q16_quat_mul(q16_quat_t a, q16_quat_t b)
{
    int64_t p[4];
    q16_quat_t r;
    p[0] = fxl__mul64(a.w, b.w); p[1] = -fxl__mul64(a.x, b.x);
    p[2] = -fxl__mul64(a.y, b.y); p[3] = -fxl__mul64(a.z, b.z);
    r.w = fxl__sum_round_sat(p, 4);
    p[0] = fxl__mul64(a.w, b.x); p[1] = fxl__mul64(a.x, b.w);
    p[2] = fxl__mul64(a.y, b.z); p[3] = -fxl__mul64(a.z, b.y);
    r.x = fxl__sum_round_sat(p, 4);
    p[0] = fxl__mul64(a.w, b.y); p[1] = -fxl__mul64(a.x, b.z);
    p[2] = fxl__mul64(a.y, b.w); p[3] = fxl__mul64(a.z, b.x);
    r.y = fxl__sum_round_sat(p, 4);
    p[0] = fxl__mul64(a.w, b.z); p[1] = fxl__mul64(a.x, b.y);
    p[2] = -fxl__mul64(a.y, b.x); p[3] = fxl__mul64(a.z, b.w);
    r.z = fxl__sum_round_sat(p, 4);
    return r;
}

q16_quat_t q16_quat_conjugate(q16_quat_t q)
{
    return fxl__quat(q.w, fxl__neg_sat(q.x), fxl__neg_sat(q.y), fxl__neg_sat(q.z));
}

q16_quat_t q16_quat_normalize(q16_quat_t q)
{
    q16_vec4_t v = q16_vec4_normalize(q16_vec4(q.w, q.x, q.y, q.z));
    if (v.x == 0 && v.y == 0 && v.z == 0 && v.w == 0)
        return q16_quat_identity();
    return fxl__quat(v.x, v.y, v.z, v.w);
}

q16_vec3_t q16_quat_rotate(q16_quat_t q, q16_vec3_t v)
{
    /* v' = v + w t + u x t with t = 2 (u x v): two cross products instead of two quaternion
     * products. */
    q16_vec3_t u = q16_vec3(q.x, q.y, q.z);
    q16_vec3_t t = q16_vec3_cross(u, v), c;
    t = q16_vec3(q16_add_sat(t.x, t.x), q16_add_sat(t.y, t.y), q16_add_sat(t.z, t.z));
    c = q16_vec3_cross(u, t);
    return q16_vec3(q16_add_sat(q16_add_sat(v.x, q16_mul_sat(q.w, t.x)), c.x),
                    q16_add_sat(q16_add_sat(v.y, q16_mul_sat(q.w, t.y)), c.y),
                    q16_add_sat(q16_add_sat(v.z, q16_mul_sat(q.w, t.z)), c.z));
}

static q16_t fxl__qdot(q16_quat_t a, q16_quat_t b)
{
    return q16_vec4_dot(q16_vec4(a.w, a.x, a.y, a.z), q16_vec4(b.w, b.x, b.y, b.z));
}

q16_quat_t q16_quat_nlerp(q16_quat_t a, q16_quat_t b, q16_t t)
{
    if (fxl__qdot(a, b) < 0)
        b = fxl__quat(-b.w, -b.x, -b.y, -b.z);
    return q16_quat_normalize(fxl__quat(q16_lerp(a.w, b.w, t), q16_lerp(a.x, b.x, t),
                                        q16_lerp(a.y, b.y, t), q16_lerp(a.z, b.z, t)));
}

q16_quat_t q16_quat_slerp(q16_quat_t a, q16_quat_t b, q16_t t)
{
    q16_t d = fxl__qdot(a, b), s, wa, wb, sa, sb;
    q16_angle_t th;
    int64_t pt;
    if (d < 0) {
        b = fxl__quat(-b.w, -b.x, -b.y, -b.z);
        d = -d;
    }
    /* Nearly parallel: sin(theta) is too small to divide by, and nlerp differs from slerp by
     * far less than an ulp there. */
    if (d >= Q16(0.9995))
        return q16_quat_nlerp(a, b, t);
    if (d > Q16_ONE)
        d = Q16_ONE;
    s = q16_sqrt(Q16_ONE - q16_mul(d, d));                     /* sin(theta) */
    th = q16_angle_from_rad(q16_atan2(s, d));                  /* theta <= quarter turn */
    /* theta t and theta (1 - t) = theta + (-theta t), each floored, as signed binary angles:
     * a t outside [0, 1] extrapolates along the same arc (sin of a negative angle). */
    pt = fxl__mul64((int32_t)th, t);
    sa = q16_sin((q16_angle_t)(uint64_t)((int64_t)th + fxl__asr64(-pt, 16)));
    sb = q16_sin((q16_angle_t)(uint64_t)fxl__asr64(pt, 16));
    wa = q16_div(sa, s);
    wb = q16_div(sb, s);
    {
        int64_t p[2];
        q16_quat_t r;
        p[0] = fxl__mul64(wa, a.w); p[1] = fxl__mul64(wb, b.w); r.w = fxl__sum_round_sat(p, 2);
        p[0] = fxl__mul64(wa, a.x); p[1] = fxl__mul64(wb, b.x); r.x = fxl__sum_round_sat(p, 2);
        p[0] = fxl__mul64(wa, a.y); p[1] = fxl__mul64(wb, b.y); r.y = fxl__sum_round_sat(p, 2);
        p[0] = fxl__mul64(wa, a.z); p[1] = fxl__mul64(wb, b.z); r.z = fxl__sum_round_sat(p, 2);
        return q16_quat_normalize(r);
    }
}

/* round((p*q + r*s) * 2 / 2^16), used for the off-diagonal and diagonal terms. */
static q16_t fxl__two_sum(q16_t p, q16_t q, q16_t r, q16_t s)
{
    int64_t v[2];
    v[0] = fxl__shl64(fxl__mul64(p, q), 1);
    v[1] = fxl__shl64(fxl__mul64(r, s), 1);
    return fxl__sum_round_sat(v, 2);
}

void q16_quat_to_mat4(q16_mat4_t *out, q16_quat_t q)
{
    q16_mat4_identity(out);
    E(out, 0, 0) = Q16_ONE - fxl__two_sum(q.y, q.y, q.z, q.z);
    E(out, 0, 1) = fxl__two_sum(q.x, q.y, -q.w, q.z);
    E(out, 0, 2) = fxl__two_sum(q.x, q.z, q.w, q.y);
    E(out, 1, 0) = fxl__two_sum(q.x, q.y, q.w, q.z);
    E(out, 1, 1) = Q16_ONE - fxl__two_sum(q.x, q.x, q.z, q.z);
    E(out, 1, 2) = fxl__two_sum(q.y, q.z, -q.w, q.x);
    E(out, 2, 0) = fxl__two_sum(q.x, q.z, -q.w, q.y);
    E(out, 2, 1) = fxl__two_sum(q.y, q.z, q.w, q.x);
    E(out, 2, 2) = Q16_ONE - fxl__two_sum(q.x, q.x, q.y, q.y);
}

/* sqrt(v) / 2, correctly rounded: sqrt(v 2^14) in raw units, so that the halving does not
 * round a second time. */
static q16_t fxl__half_sqrt(q16_t v)
{
    uint64_t rem;
    uint32_t r;
    if (v <= 0)
        return 0;
    r = q16_isqrt64((uint64_t)(uint32_t)v << 14, &rem);
    return (q16_t)(r + (rem > r));
}

q16_quat_t q16_quat_from_mat4(const q16_mat4_t *m)
{
    /* Shepperd: the largest of |w|, |x|, |y|, |z| comes from a square root (it is at least
     * 1/2, so dividing by four times it is well conditioned) and the other three from sums
     * and differences of the off-diagonal pairs. For a matrix that is not exactly
     * orthogonal the four branches differ slightly; the largest component is the most
     * accurate choice. */
    q16_t m00 = E(m, 0, 0), m11 = E(m, 1, 1), m22 = E(m, 2, 2), h, d;
    q16_t tr = m00 + m11 + m22;
    q16_quat_t q;
    /* 1 + tr, 1 + m00 - m11 - m22 ... are 4w^2, 4x^2, ...: the largest of tr, m00, m11, m22
     * picks the largest component. */
    if (tr >= m00 && tr >= m11 && tr >= m22) {
        h = fxl__half_sqrt(Q16_ONE + tr);
        d = 4 * h;
        q = fxl__quat(h, q16_div(E(m, 2, 1) - E(m, 1, 2), d),
                      q16_div(E(m, 0, 2) - E(m, 2, 0), d), q16_div(E(m, 1, 0) - E(m, 0, 1), d));
    } else if (m00 >= m11 && m00 >= m22) {
        h = fxl__half_sqrt(Q16_ONE + m00 - m11 - m22);
        d = 4 * h;
        q = fxl__quat(q16_div(E(m, 2, 1) - E(m, 1, 2), d), h,
                      q16_div(E(m, 0, 1) + E(m, 1, 0), d), q16_div(E(m, 0, 2) + E(m, 2, 0), d));
    } else if (m11 >= m22) {
        h = fxl__half_sqrt(Q16_ONE + m11 - m00 - m22);
        d = 4 * h;
        q = fxl__quat(q16_div(E(m, 0, 2) - E(m, 2, 0), d), q16_div(E(m, 0, 1) + E(m, 1, 0), d),
                      h, q16_div(E(m, 1, 2) + E(m, 2, 1), d));
    } else {
        h = fxl__half_sqrt(Q16_ONE + m22 - m00 - m11);
        d = 4 * h;
        q = fxl__quat(q16_div(E(m, 1, 0) - E(m, 0, 1), d), q16_div(E(m, 0, 2) + E(m, 2, 0), d),
                      q16_div(E(m, 1, 2) + E(m, 2, 1), d), h);
    }
    return q16_quat_normalize(q);
}

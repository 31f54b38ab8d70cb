/* vec3 and vec4. Dot products and lengths use exact 64-bit products and round once; the
 * component-wise operations saturate like the q16 _sat forms. */
#include "fixel/vec.h"
#include "q16_internal.h"

q16_vec3_t q16_vec3(q16_t x, q16_t y, q16_t z)
{
    q16_vec3_t v;
    v.x = x; v.y = y; v.z = z;
    return v;
}
q16_vec3_t q16_vec3_add(q16_vec3_t a, q16_vec3_t b)
{
    return q16_vec3(q16_add_sat(a.x, b.x), q16_add_sat(a.y, b.y), q16_add_sat(a.z, b.z));
}
q16_vec3_t q16_vec3_sub(q16_vec3_t a, q16_vec3_t b)
{
    return q16_vec3(q16_sub_sat(a.x, b.x), q16_sub_sat(a.y, b.y), q16_sub_sat(a.z, b.z));
}
q16_vec3_t q16_vec3_neg(q16_vec3_t a)
{
    return q16_vec3(fxl__neg_sat(a.x), fxl__neg_sat(a.y), fxl__neg_sat(a.z));
}

q16_vec3_t q16_vec3_scale(q16_vec3_t a, q16_t s)
{
    return q16_vec3(q16_mul_sat(a.x, s), q16_mul_sat(a.y, s), q16_mul_sat(a.z, s));
}

q16_t q16_vec3_dot(q16_vec3_t a, q16_vec3_t b)
{
    int64_t p[3];
    p[0] = fxl__mul64(a.x, b.x);
    p[1] = fxl__mul64(a.y, b.y);
    p[2] = fxl__mul64(a.z, b.z);
    return fxl__sum_round_sat(p, 3);
}

q16_vec3_t q16_vec3_cross(q16_vec3_t a, q16_vec3_t b)
{
    int64_t p[2];
    q16_vec3_t r;
    p[0] = fxl__mul64(a.y, b.z); p[1] = -fxl__mul64(a.z, b.y); r.x = fxl__sum_round_sat(p, 2);
    p[0] = fxl__mul64(a.z, b.x); p[1] = -fxl__mul64(a.x, b.z); r.y = fxl__sum_round_sat(p, 2);
    p[0] = fxl__mul64(a.x, b.y); p[1] = -fxl__mul64(a.y, b.x); r.z = fxl__sum_round_sat(p, 2);
    return r;
}

/* Correctly rounded sqrt of a sum of squares (Q32), saturated. An exact half cannot occur. */
static q16_t fxl__sqrt_q32(uint64_t s)
{
    uint64_t rem;
    uint32_t r = q16_isqrt64(s, &rem);
    uint64_t rr = (uint64_t)r + (rem > r);
    return rr > (uint64_t)INT32_MAX ? Q16_MAX : (q16_t)rr;
}

q16_t q16_vec3_length(q16_vec3_t a)
{
    uint32_t x = fxl__uabs32(a.x), y = fxl__uabs32(a.y), z = fxl__uabs32(a.z);
    /* At most 3 * 2^62: fits unsigned 64 bits. */
    return fxl__sqrt_q32(fxl__umul64(x, x) + fxl__umul64(y, y) + fxl__umul64(z, z));
}

/* Unit vector of the n magnitudes u[] (signs in neg[]), written to out[]. The magnitudes are
 * first brought to [2^29, 2^30) so that the result keeps ~29 bits of precision for tiny
 * vectors too; then one reciprocal of the length and a multiply per component. */
static void fxl__normalize(const q16_t *in, q16_t *out, int n)
{
    uint32_t u[4], m = 0, L, R, rem32;
    uint64_t s = 0, rem;
    unsigned lz;
    int i;
    for (i = 0; i < n; i++) {
        u[i] = fxl__uabs32(in[i]);
        if (u[i] > m)
            m = u[i];
    }
    if (m == 0) {
        for (i = 0; i < n; i++)
            out[i] = 0;
        return;
    }
    lz = fxl__clz32(m);
    for (i = 0; i < n; i++) {
        u[i] = lz >= 2 ? u[i] << (lz - 2) : u[i] >> (2 - lz);
        s += fxl__umul64(u[i], u[i]);   /* < 4 * 2^60 */
    }
    L = q16_isqrt64(s, &rem);            /* in [2^29, 2^31) */
    R = fxl__udiv64_32(1u << 28, 0, L, &rem32);   /* 2^60 / L, in (2^29, 2^31] */
    for (i = 0; i < n; i++) {
        /* u * R / 2^44 = u / L * 2^16, rounded. */
        uint64_t p = fxl__umul64(u[i], R);
        q16_t v = (q16_t)((p + ((uint64_t)1 << 43)) >> 44);
        out[i] = in[i] < 0 ? -v : v;
    }
}

void fxl__normalize64(const int64_t *in, q16_t *out, int n)
{
    /* Exact right shift to 30 bits loses at most 2^-30 of the direction; fxl__normalize
     * then scales back up as it needs. */
    uint64_t m = 0;
    q16_t t[4];
    unsigned b, k;
    int i;
    for (i = 0; i < n; i++)
        if (fxl__uabs64(in[i]) > m)
            m = fxl__uabs64(in[i]);
    b = fxl__bits64(m);
    k = b > 30 ? b - 30 : 0;
    for (i = 0; i < n; i++)
        t[i] = (q16_t)fxl__asr64(in[i], k);
    fxl__normalize(t, out, n);
}

q16_vec3_t q16_vec3_normalize(q16_vec3_t a)
{
    q16_t in[3], out[3];
    in[0] = a.x; in[1] = a.y; in[2] = a.z;
    fxl__normalize(in, out, 3);
    return q16_vec3(out[0], out[1], out[2]);
}

q16_vec3_t q16_vec3_lerp(q16_vec3_t a, q16_vec3_t b, q16_t t)
{
    return q16_vec3(q16_lerp(a.x, b.x, t), q16_lerp(a.y, b.y, t), q16_lerp(a.z, b.z, t));
}

q16_vec4_t q16_vec4(q16_t x, q16_t y, q16_t z, q16_t w)
{
    q16_vec4_t v;
    v.x = x; v.y = y; v.z = z; v.w = w;
    return v;
}
q16_vec4_t q16_vec4_add(q16_vec4_t a, q16_vec4_t b)
{
    return q16_vec4(q16_add_sat(a.x, b.x), q16_add_sat(a.y, b.y), q16_add_sat(a.z, b.z),
                    q16_add_sat(a.w, b.w));
}
q16_vec4_t q16_vec4_sub(q16_vec4_t a, q16_vec4_t b)
{
    return q16_vec4(q16_sub_sat(a.x, b.x), q16_sub_sat(a.y, b.y), q16_sub_sat(a.z, b.z),
                    q16_sub_sat(a.w, b.w));
}
q16_vec4_t q16_vec4_scale(q16_vec4_t a, q16_t s)
{
    return q16_vec4(q16_mul_sat(a.x, s), q16_mul_sat(a.y, s), q16_mul_sat(a.z, s),
                    q16_mul_sat(a.w, s));
}

q16_t q16_vec4_dot(q16_vec4_t a, q16_vec4_t b)
{
    int64_t p[4];
    p[0] = fxl__mul64(a.x, b.x);
    p[1] = fxl__mul64(a.y, b.y);
    p[2] = fxl__mul64(a.z, b.z);
    p[3] = fxl__mul64(a.w, b.w);
    return fxl__sum_round_sat(p, 4);
}

q16_t q16_vec4_length(q16_vec4_t a)
{
    uint32_t c[4];
    uint64_t s = 0, t;
    int i;
    c[0] = fxl__uabs32(a.x); c[1] = fxl__uabs32(a.y); c[2] = fxl__uabs32(a.z); c[3] = fxl__uabs32(a.w);
    for (i = 0; i < 4; i++) {
        t = s + fxl__umul64(c[i], c[i]);
        if (t < s)          /* only four times 2^62 can carry out; sqrt of that saturates */
            return Q16_MAX;
        s = t;
    }
    return fxl__sqrt_q32(s);
}

q16_vec4_t q16_vec4_normalize(q16_vec4_t a)
{
    q16_t in[4], out[4];
    in[0] = a.x; in[1] = a.y; in[2] = a.z; in[3] = a.w;
    fxl__normalize(in, out, 4);
    return q16_vec4(out[0], out[1], out[2], out[3]);
}

/* Reflection of a vector about a unit normal: r = v - 2 (n.v) n.
 *
 * The dot product is exact in 64 bits (Q32). It is rounded once to Q24, which keeps the
 * error it contributes to r below 2^-24 per component, and multiplied by n exactly in 64
 * bits (Q40); each component of v is brought to Q40 and the difference is rounded once to
 * Q16. So r is within 0.5 ulp + 2^-8 ulp of the exact result for the given inputs.
 *
 * Ranges: n is (nearly) unit, |n_i| <= 2; v is any q16 vector. Then |n_i v_i| < 2^48,
 * |n.v| < 2^17 (real), |2 (n.v) n_i| * 2^40 < 2^59, and |v_i| * 2^24 < 2^55: nothing
 * wraps. A component whose result leaves the q16 range saturates. */
#include "fixel/vec.h"

/* round(v / 2^s), ties away from zero, on the magnitude so that no negative value is
 * shifted. */
static int64_t reflect_round_shift(int64_t v, unsigned s)
{
    uint64_t m = v < 0 ? 0u - (uint64_t)v : (uint64_t)v;
    m = (m + ((uint64_t)1 << (s - 1))) >> s;
    return v < 0 ? -(int64_t)m : (int64_t)m;
}

static q16_t reflect_component(q16_t v, int64_t d24, q16_t n)
{
    /* d24 (Q24, |d24| < 2^42) times n (Q16, |n| <= 2^17) splits into 32x32 products so
     * that q16_mul64 (no 64-bit multiply routine on cores without one) is enough. */
    int64_t dn;   /* (n.v) * n_i in Q40 */
    int32_t hi = (int32_t)(d24 / 65536);            /* truncates toward zero */
    int32_t lo = (int32_t)(d24 - (int64_t)hi * 65536); /* same sign as d24, |lo| < 2^16 */
    int64_t r;
    dn = q16_mul64(hi, n) * 65536 + q16_mul64(lo, n);
    r = q16_mul64(v, 65536) * 256 - 2 * dn;   /* v in Q40, minus 2 (n.v) n_i */
    r = reflect_round_shift(r, 24);
    if (r > Q16_MAX)
        return Q16_MAX;
    if (r < Q16_MIN)
        return Q16_MIN;
    return (q16_t)r;
}

q16_vec3_t q16_vec3_reflect(q16_vec3_t v, q16_vec3_t n)
{
    int64_t d32 = q16_mul64(n.x, v.x) + q16_mul64(n.y, v.y) + q16_mul64(n.z, v.z);
    int64_t d24 = reflect_round_shift(d32, 8);
    q16_vec3_t r;
    r.x = reflect_component(v.x, d24, n.x);
    r.y = reflect_component(v.y, d24, n.y);
    r.z = reflect_component(v.z, d24, n.z);
    return r;
}

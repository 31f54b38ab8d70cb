/* Ray intersections in Q16.16 with exact 64-bit products (see ray.h for the ranges). */
#include "fixel/ray.h"

/* Exact 32x32 -> 64 products: inline where the core multiplies in one instruction, the
 * library's limb multiply where it has no 64-bit multiply (FXL_MUL64 = 0, Cortex-M0). */
#if FXL_MUL64
#define RAY_MUL(a, b) ((int64_t)(a) * (int64_t)(b))
#else
#define RAY_MUL(a, b) q16_mul64((a), (b))
#endif

static uint64_t ray_uabs(int64_t v)
{
    return v < 0 ? 0u - (uint64_t)v : (uint64_t)v;
}

static unsigned ray_bitlen(uint64_t v)
{
    unsigned n = 0;
    while (v) {
        v >>= 1;
        n++;
    }
    return n;
}

/* *out = round(num / den * 2^16), ties away from zero, for den != 0. Returns 0 when the
 * quotient does not fit in q16 (|q| >= 32768). Numerators beyond 2^46 are shifted down
 * together with the denominator, which keeps at least 30 significant bits of it whenever
 * the quotient fits. */
static int ray_div_q16(int64_t num, int64_t den, q16_t *out)
{
    uint64_t un = ray_uabs(num), ud = ray_uabs(den), q;
    int neg = (num < 0) != (den < 0);
    if (ud == 0)
        return 0;
    if (ud < ((uint64_t)1 << 48) && un >= ud * 32768u)
        return 0;
    if (un >= ((uint64_t)1 << 46)) {
        unsigned s = ray_bitlen(un) - 46;
        un >>= s;
        ud >>= s;
        if (ud == 0)
            return 0;
    }
    if (ud > (un << 17))
        q = 0;
    else
        q = ((un << 17) + ud) / (2 * ud);
    if (q > (uint64_t)INT32_MAX)
        return 0;
    *out = neg ? -(q16_t)q : (q16_t)q;
    return 1;
}

int q16_ratio64(int64_t num, int64_t den, q16_t *out)
{
    return ray_div_q16(num, den, out);
}

static q16_t ray_sat(int64_t v)
{
    return v > Q16_MAX ? Q16_MAX : v < Q16_MIN ? Q16_MIN : (q16_t)v;
}

static q16_t ray_round16(int64_t v)   /* Q32 -> Q16, nearest, ties away, saturated */
{
    uint64_t m = (ray_uabs(v) + 0x8000u) >> 16;
    return ray_sat(v < 0 ? -(int64_t)m : (int64_t)m);
}

static int64_t ray_round64(int64_t v)   /* Q32 -> Q16, nearest, ties away, not saturated */
{
    uint64_t m = (ray_uabs(v) + 0x8000u) >> 16;
    return v < 0 ? -(int64_t)m : (int64_t)m;
}

/* o - round(s u / 2^16) for |s| < 2^33 (Q16) and |u| <= 2^17: s splits into two halves
 * that fit the 32x32 product, as q16_mul64 needs. Saturated, which only shortens the
 * component: a distance from it is never longer than the true one. */
static q16_t ray_perp(q16_t o, int64_t s, q16_t u)
{
    int32_t hi = (int32_t)(s / 65536), lo = (int32_t)(s - (int64_t)hi * 65536);
    int64_t p = RAY_MUL(hi, u) * 65536 + RAY_MUL(lo, u);   /* s u, Q32, < 2^50 */
    return ray_sat((int64_t)o - ray_round64(p));
}

static q16_t ray_comp(q16_vec3_t v, unsigned k)
{
    return k == 0 ? v.x : k == 1 ? v.y : v.z;
}

q16_vec3_t q16_ray_at(const q16_ray_t *r, q16_t t)
{
    q16_vec3_t p;
    p.x = ray_sat((int64_t)r->o.x + ray_round16(RAY_MUL(r->d.x, t)));
    p.y = ray_sat((int64_t)r->o.y + ray_round16(RAY_MUL(r->d.y, t)));
    p.z = ray_sat((int64_t)r->o.z + ray_round16(RAY_MUL(r->d.z, t)));
    return p;
}

static int64_t ray_dot64(q16_vec3_t a, q16_vec3_t b)
{
    /* |a_i|, |b_i| < 2^30 (raw) by the ranges of ray.h: each product < 2^60. */
    return RAY_MUL(a.x, b.x) + RAY_MUL(a.y, b.y) + RAY_MUL(a.z, b.z);
}

static int ray_in_range(q16_vec3_t v, q16_t lim)
{
    return v.x > -lim && v.x < lim && v.y > -lim && v.y < lim && v.z > -lim && v.z < lim;
}

int q16_ray_plane(const q16_ray_t *r, q16_vec3_t n, q16_vec3_t p0, q16_t *t)
{
    const q16_t lim = Q16(16384);
    q16_vec3_t w;
    int64_t num, den;
    uint64_t l1, tol;
    if (!ray_in_range(r->o, lim) || !ray_in_range(p0, lim) || !ray_in_range(r->d, lim)
        || !ray_in_range(n, lim))
        return 0;
    w = q16_vec3_sub(p0, r->o);   /* |w_i| < 2^31 raw */
    num = RAY_MUL(n.x, w.x) + RAY_MUL(n.y, w.y) + RAY_MUL(n.z, w.z);
    den = ray_dot64(n, r->d);
    /* Q32 tolerance: 2^-17 (|n|_1 + |d|_1) is (|n|_1 + |d|_1)_raw / 2 in Q32 units. */
    l1 = ray_uabs(n.x) + ray_uabs(n.y) + ray_uabs(n.z)
       + ray_uabs(r->d.x) + ray_uabs(r->d.y) + ray_uabs(r->d.z);
    tol = (l1 + 1) / 2 * (uint64_t)FXL_RAY_PARALLEL_K;
    if (ray_uabs(den) <= tol)
        return 0;
    if (num != 0 && (num < 0) != (den < 0))
        return 0;   /* behind the origin */
    return ray_div_q16(num, den, t);
}

int q16_ray_sphere(const q16_ray_t *r, q16_vec3_t c, q16_t radius, q16_t *t_near)
{
    const q16_t lim = Q16(16384);
    q16_vec3_t oc, u, perp;
    q16_t len, dist, margin, inf, reach, tn;
    int64_t s;
    if (radius < 0 || !ray_in_range(r->o, lim) || !ray_in_range(c, lim))
        return 0;
    oc = q16_vec3_sub(c, r->o);
    len = q16_vec3_length(r->d);
    if (len == 0)
        return 0;
    u = q16_vec3_normalize(r->d);            /* within 2 ulp of unit */
    /* Distance of the closest point along u, unsaturated: |oc| reaches 32768 sqrt 3, and
     * a saturated s would put the closest point short of the centre and reject a hit. */
    s = ray_round64(ray_dot64(u, oc));
    perp.x = ray_perp(oc.x, s, u.x);
    perp.y = ray_perp(oc.y, s, u.y);
    perp.z = ray_perp(oc.z, s, u.z);
    dist = q16_vec3_length(perp);
    /* Rounding of u (2 ulp per component, relative 2^-15) moves s and perp by at most
     * about 6 |oc| 2^-16 plus a few ulp: a margin of |oc|_inf / 2^12 + 8 ulp covers it. */
    inf = q16_max(q16_abs(oc.x), q16_max(q16_abs(oc.y), q16_abs(oc.z)));
    margin = (q16_t)((uint32_t)inf >> 12) + 8;
    reach = q16_add_sat(radius, margin);
    if (dist > reach)
        return 0;
    if (s + reach < 0)
        return 0;   /* wholly behind the origin */
    if (t_near) {
        /* Entry along u is at least s - radius - margin; in units of d divide by |d|. */
        int64_t e = s - reach;
        if (e <= 0 || !ray_div_q16(e * 65536, (int64_t)len * 65536, &tn))
            tn = e <= 0 ? 0 : Q16_MAX;
        *t_near = tn;
    }
    return 1;
}

/* round(a / b * 2^30) for |a| <= |b|, b != 0: the shear keeps 30 fraction bits so that it
 * moves the ray by less than 2^-31 per unit of depth. */
static int32_t ray_ratio30(q16_t a, q16_t b)
{
    uint64_t ua = ray_uabs(a), ub = ray_uabs(b);
    uint64_t q = ((ua << 31) + ub) / (2 * ub);
    return (a < 0) != (b < 0) ? -(int32_t)q : (int32_t)q;
}

/* round(s z / 2^30): the sheared offset of a vertex, |s| <= 2^30, |z| < 2^29. */
static q16_t ray_shear(int32_t s, q16_t z)
{
    int64_t v = RAY_MUL(s, z);
    uint64_t m = (ray_uabs(v) + ((uint64_t)1 << 29)) >> 30;
    return v < 0 ? -(q16_t)m : (q16_t)m;
}

void q16_ray_prepare(q16_ray_prep_t *p, const q16_ray_t *r)
{
    uint32_t ax = ray_uabs(r->d.x), ay = ray_uabs(r->d.y), az = ray_uabs(r->d.z);
    unsigned kz = ax >= ay ? (ax >= az ? 0u : 2u) : (ay >= az ? 1u : 2u);
    unsigned kx = (kz + 1) % 3, ky = (kx + 1) % 3;
    q16_t dz = ray_comp(r->d, kz);
    p->o = r->o;
    p->valid = dz != 0;
    if (dz < 0) {             /* keep the winding: a mirrored frame swaps x and y */
        unsigned k = kx;
        kx = ky;
        ky = k;
    }
    p->kx = (uint8_t)kx;
    p->ky = (uint8_t)ky;
    p->kz = (uint8_t)kz;
    p->dz = dz;
    p->sx = dz ? ray_ratio30(ray_comp(r->d, kx), dz) : 0;
    p->sy = dz ? ray_ratio30(ray_comp(r->d, ky), dz) : 0;
}

int q16_ray_triangle(const q16_ray_prep_t *p, q16_vec3_t a, q16_vec3_t b, q16_vec3_t c,
                     q16_ray_cull_t cull, q16_t t_max, q16_ray_hit_t *hit)
{
    const q16_t lim = Q16(8192);
    q16_vec3_t A, B, C;
    q16_t ax, ay, bx, by, cx, cy, az, bz, cz, t, b1, b2;
    int64_t U, V, W, det, num, den;
    uint64_t m;
    int32_t u3, v3, w3, d3;
    unsigned s;
    int front;
    if (!p->valid)
        return 0;
    A = q16_vec3_sub(a, p->o);
    B = q16_vec3_sub(b, p->o);
    C = q16_vec3_sub(c, p->o);
    if (!ray_in_range(A, lim) || !ray_in_range(B, lim) || !ray_in_range(C, lim))
        return 0;
    az = ray_comp(A, p->kz);
    bz = ray_comp(B, p->kz);
    cz = ray_comp(C, p->kz);
    /* Shear: |x - s z| < 2^14 (real) since |s| <= 1, so every product below is < 2^60. */
    ax = ray_comp(A, p->kx) - ray_shear(p->sx, az);
    ay = ray_comp(A, p->ky) - ray_shear(p->sy, az);
    bx = ray_comp(B, p->kx) - ray_shear(p->sx, bz);
    by = ray_comp(B, p->ky) - ray_shear(p->sy, bz);
    cx = ray_comp(C, p->kx) - ray_shear(p->sx, cz);
    cy = ray_comp(C, p->ky) - ray_shear(p->sy, cz);
    U = RAY_MUL(cx, by) - RAY_MUL(cy, bx);
    V = RAY_MUL(ax, cy) - RAY_MUL(ay, cx);
    W = RAY_MUL(bx, ay) - RAY_MUL(by, ax);
    if ((U < 0 || V < 0 || W < 0) && (U > 0 || V > 0 || W > 0))
        return 0;
    det = U + V + W;          /* same signs, each < 2^61: no wrap */
    if (det == 0)
        return 0;
    front = det > 0;
    if ((cull == Q16_RAY_CULL_BACK && !front) || (cull == Q16_RAY_CULL_FRONT && front))
        return 0;
    /* Keep 29 bits of the edge functions so that the products below fit in 64 bits. */
    m = ray_uabs(U);
    if (ray_uabs(V) > m) m = ray_uabs(V);
    if (ray_uabs(W) > m) m = ray_uabs(W);
    s = ray_bitlen(m) > 29 ? ray_bitlen(m) - 29 : 0;
    if (det < 0) {            /* work with positive values, so shifts are plain */
        U = -U; V = -V; W = -W;
    }
    u3 = (int32_t)((uint64_t)U >> s);
    v3 = (int32_t)((uint64_t)V >> s);
    w3 = (int32_t)((uint64_t)W >> s);
    d3 = u3 + v3 + w3;        /* < 3 * 2^29 */
    if (d3 == 0)
        return 0;
    /* t = sum(U z) / (det d_kz): with the sheared ray z = t d_kz. */
    num = RAY_MUL(u3, az) + RAY_MUL(v3, bz) + RAY_MUL(w3, cz);
    den = RAY_MUL(d3, p->dz);
    if (num != 0 && (num < 0) != (den < 0))
        return 0;             /* behind the origin */
    if (!ray_div_q16(num, den, &t) || t >= t_max)
        return 0;
    if (!ray_div_q16((int64_t)v3, (int64_t)d3, &b1) || !ray_div_q16((int64_t)w3, (int64_t)d3, &b2))
        return 0;
    hit->t = t;
    hit->b1 = b1;
    hit->b2 = b2;
    hit->b0 = Q16_ONE - b1 - b2;
    hit->front = (uint8_t)front;
    return 1;
}

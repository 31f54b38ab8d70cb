/* 4x4 matrices, column-major, column vectors. */
#include "fixel/mat4.h"
#include "q16_internal.h"

#define E(mp, r, c) ((mp)->m[(c) * 4 + (r)])

void q16_mat4_identity(q16_mat4_t *out)
{
    int i;
    for (i = 0; i < 16; i++)
        out->m[i] = 0;
    out->m[0] = out->m[5] = out->m[10] = out->m[15] = Q16_ONE;
}

/* Row r of a times the vector (x, y, z, w): four exact products summed before one rounding.
 * Within the range documented in mat4.h the sum cannot overflow; outside it the unsigned sum
 * keeps the behaviour defined (the value is then meaningless, not undefined). */
static q16_t fxl__row_dot(const q16_t *m, int r, q16_t x, q16_t y, q16_t z, q16_t w)
{
    uint64_t s = (uint64_t)fxl__mul64(m[r], x) + (uint64_t)fxl__mul64(m[4 + r], y)
               + (uint64_t)fxl__mul64(m[8 + r], z) + (uint64_t)fxl__mul64(m[12 + r], w);
    return q16_round64_sat(fxl__s64(s));
}

/* Same with w = 1: the translation enters unmultiplied, as an exact shifted term. */
static q16_t fxl__row_point(const q16_t *m, int r, q16_t x, q16_t y, q16_t z)
{
    uint64_t s = (uint64_t)fxl__mul64(m[r], x) + (uint64_t)fxl__mul64(m[4 + r], y)
               + (uint64_t)fxl__mul64(m[8 + r], z) + ((uint64_t)(int64_t)m[12 + r] << 16);
    return q16_round64_sat(fxl__s64(s));
}

void q16_mat4_mul(q16_mat4_t *out, const q16_mat4_t *a, const q16_mat4_t *b)
{
    q16_mat4_t t;
    int r, c;
#if defined(__OPTIMIZE_SIZE__)
    volatile q16_t *o = out->m;
    int k;
#endif
    for (c = 0; c < 4; c++)
        for (r = 0; r < 4; r++)
            t.m[c * 4 + r] = fxl__row_dot(a->m, r, b->m[c * 4], b->m[c * 4 + 1],
                                          b->m[c * 4 + 2], b->m[c * 4 + 3]);
#if defined(__OPTIMIZE_SIZE__)
    /* Built for size, copied out one element at a time: `*out = t` or a plain loop is
     * compiled into a call to memcpy (140 bytes of libc on the Cortex-M0, which Fixel's
     * smallest renderer configuration has no other use for); volatile stores keep a loop. */
    for (k = 0; k < 16; k++)
        o[k] = t.m[k];
#else
    *out = t;
#endif
}

void q16_mat4_translate(q16_mat4_t *out, q16_t x, q16_t y, q16_t z)
{
    q16_mat4_identity(out);
    out->m[12] = x;
    out->m[13] = y;
    out->m[14] = z;
}

void q16_mat4_scale(q16_mat4_t *out, q16_t x, q16_t y, q16_t z)
{
    q16_mat4_identity(out);
    out->m[0] = x;
    out->m[5] = y;
    out->m[10] = z;
}

void q16_mat4_rotate_x(q16_mat4_t *out, q16_angle_t a)
{
    q16_t s, c;
    fxl__sincos_unit(a, &s, &c);
    q16_mat4_identity(out);
    E(out, 1, 1) = c; E(out, 1, 2) = -s;
    E(out, 2, 1) = s; E(out, 2, 2) = c;
}

void q16_mat4_rotate_y(q16_mat4_t *out, q16_angle_t a)
{
    q16_t s, c;
    fxl__sincos_unit(a, &s, &c);
    q16_mat4_identity(out);
    E(out, 0, 0) = c;  E(out, 0, 2) = s;
    E(out, 2, 0) = -s; E(out, 2, 2) = c;
}

void q16_mat4_rotate_z(q16_mat4_t *out, q16_angle_t a)
{
    q16_t s, c;
    fxl__sincos_unit(a, &s, &c);
    q16_mat4_identity(out);
    E(out, 0, 0) = c; E(out, 0, 1) = -s;
    E(out, 1, 0) = s; E(out, 1, 1) = c;
}

void q16_mat4_rotate_axis(q16_mat4_t *out, q16_vec3_t axis, q16_angle_t a)
{
    q16_vec3_t n = q16_vec3_normalize(axis);
    q16_t s, c, t, x = n.x, y = n.y, z = n.z;
    q16_mat4_identity(out);
    if (x == 0 && y == 0 && z == 0)
        return;
    fxl__sincos_unit(a, &s, &c);
    t = Q16_ONE - c;
    /* Rodrigues: c I + s [n]x + (1 - c) n n^T; every term is at most 2 in magnitude. */
    E(out, 0, 0) = q16_mul(q16_mul(t, x), x) + c;
    E(out, 0, 1) = q16_mul(q16_mul(t, x), y) - q16_mul(s, z);
    E(out, 0, 2) = q16_mul(q16_mul(t, x), z) + q16_mul(s, y);
    E(out, 1, 0) = q16_mul(q16_mul(t, x), y) + q16_mul(s, z);
    E(out, 1, 1) = q16_mul(q16_mul(t, y), y) + c;
    E(out, 1, 2) = q16_mul(q16_mul(t, y), z) - q16_mul(s, x);
    E(out, 2, 0) = q16_mul(q16_mul(t, x), z) - q16_mul(s, y);
    E(out, 2, 1) = q16_mul(q16_mul(t, y), z) + q16_mul(s, x);
    E(out, 2, 2) = q16_mul(q16_mul(t, z), z) + c;
}

int q16_mat4_look_at(q16_mat4_t *out, q16_vec3_t eye, q16_vec3_t target, q16_vec3_t up)
{
    q16_vec3_t d = q16_vec3_sub(target, eye), f, s, u;
    int64_t w[3];
    q16_t sv[3], uv[3], um;
    unsigned k;
    q16_mat4_identity(out);
    f = q16_vec3_normalize(d);
    if (f.x == 0 && f.y == 0 && f.z == 0)
        return -1;
    /* s from the exact cross product of the unrounded direction and up, normalised once:
     * rounding f first would tilt s by f's error over sin(f, up). up is only scaled, by an
     * exact shift, to 29 bits so that the products and their difference fit 64 bits. */
    um = q16_max(q16_abs(up.x), q16_max(q16_abs(up.y), q16_abs(up.z)));
    k = 32 - fxl__clz32((uint32_t)um);
    k = k > 29 ? k - 29 : 0;
    uv[0] = fxl__asr32(up.x, k); uv[1] = fxl__asr32(up.y, k); uv[2] = fxl__asr32(up.z, k);
    w[0] = fxl__mul64(d.y, uv[2]) - fxl__mul64(d.z, uv[1]);
    w[1] = fxl__mul64(d.z, uv[0]) - fxl__mul64(d.x, uv[2]);
    w[2] = fxl__mul64(d.x, uv[1]) - fxl__mul64(d.y, uv[0]);
    fxl__normalize64(w, sv, 3);
    s = q16_vec3(sv[0], sv[1], sv[2]);
    if (s.x == 0 && s.y == 0 && s.z == 0)
        return -1;
    u = q16_vec3_cross(s, f);
    E(out, 0, 0) = s.x;  E(out, 0, 1) = s.y;  E(out, 0, 2) = s.z;
    E(out, 1, 0) = u.x;  E(out, 1, 1) = u.y;  E(out, 1, 2) = u.z;
    E(out, 2, 0) = -f.x; E(out, 2, 1) = -f.y; E(out, 2, 2) = -f.z;
    E(out, 0, 3) = -q16_vec3_dot(s, eye);
    E(out, 1, 3) = -q16_vec3_dot(u, eye);
    E(out, 2, 3) = q16_vec3_dot(f, eye);
    return 0;
}

int q16_mat4_perspective(q16_mat4_t *out, q16_angle_t fovy, q16_t aspect, q16_t znear, q16_t zfar)
{
    q16_t s, c, f, sx, a22, a23;
    int64_t n = znear, fa = zfar;
    int bad = 0;
    q16_mat4_identity(out);
    if (fovy == 0 || fovy >= Q16_TURN_HALF || aspect <= 0 || znear <= 0 || zfar <= znear)
        return -1;
    q16_sincos(fovy / 2, &s, &c);
    if (s == 0)
        return -1;
    f = q16_div(c, s);                                   /* cot(fovy / 2) */
    bad |= fxl__div_round(fxl__shl64(f, 16), aspect, &sx);
    /* (f + n) / (n - f) and 2 f n / (n - f) straight from the raw values in 64 bits: near
     * and far of any size in range give no intermediate overflow. */
    bad |= fxl__div_round(fxl__shl64(fa + n, 16), n - fa, &a22);
    bad |= fxl__div_round(fxl__shl64(fxl__mul64(znear, zfar), 1), n - fa, &a23);
    /* f or f / aspect rounded to zero (fovy within ~2^-16 rad of a half turn, or a huge
     * aspect) would flatten every point onto one line or point: not a projection. */
    if (bad || f == Q16_MAX || sx == 0)
        return -1;
    out->m[0] = sx;
    out->m[5] = f;
    E(out, 2, 2) = a22;
    E(out, 2, 3) = a23;
    E(out, 3, 2) = -Q16_ONE;
    E(out, 3, 3) = 0;
    return 0;
}

int q16_mat4_ortho(q16_mat4_t *out, q16_t left, q16_t right, q16_t bottom, q16_t top,
                   q16_t znear, q16_t zfar)
{
    int64_t w = (int64_t)right - left, h = (int64_t)top - bottom, d = (int64_t)zfar - znear;
    q16_t v[6];
    int bad = 0;
    q16_mat4_identity(out);
    if (w <= 0 || h <= 0 || d <= 0)
        return -1;
    bad |= fxl__div_round((int64_t)1 << 33, w, &v[0]);
    bad |= fxl__div_round((int64_t)1 << 33, h, &v[1]);
    bad |= fxl__div_round(-((int64_t)1 << 33), d, &v[2]);
    bad |= fxl__div_round(-fxl__shl64((int64_t)right + left, 16), w, &v[3]);
    bad |= fxl__div_round(-fxl__shl64((int64_t)top + bottom, 16), h, &v[4]);
    bad |= fxl__div_round(-fxl__shl64((int64_t)zfar + znear, 16), d, &v[5]);
    if (bad)
        return -1;
    E(out, 0, 0) = v[0];
    E(out, 1, 1) = v[1];
    E(out, 2, 2) = v[2];
    E(out, 0, 3) = v[3];
    E(out, 1, 3) = v[4];
    E(out, 2, 3) = v[5];
    return 0;
}

void q16_mat4_transpose(q16_mat4_t *out, const q16_mat4_t *a)
{
    q16_mat4_t t;
    int r, c;
    for (c = 0; c < 4; c++)
        for (r = 0; r < 4; r++)
            t.m[r * 4 + c] = a->m[c * 4 + r];
    *out = t;
}

q16_vec3_t q16_mat4_transform_point(const q16_mat4_t *m, q16_vec3_t p)
{
    q16_vec3_t r;
    r.x = fxl__row_point(m->m, 0, p.x, p.y, p.z);
    r.y = fxl__row_point(m->m, 1, p.x, p.y, p.z);
    r.z = fxl__row_point(m->m, 2, p.x, p.y, p.z);
    return r;
}

q16_vec3_t q16_mat4_transform_dir(const q16_mat4_t *m, q16_vec3_t d)
{
    q16_vec3_t r;
    r.x = fxl__row_dot(m->m, 0, d.x, d.y, d.z, 0);
    r.y = fxl__row_dot(m->m, 1, d.x, d.y, d.z, 0);
    r.z = fxl__row_dot(m->m, 2, d.x, d.y, d.z, 0);
    return r;
}

q16_vec4_t q16_mat4_transform_vec4(const q16_mat4_t *m, q16_vec4_t v)
{
    q16_vec4_t r;
    r.x = fxl__row_dot(m->m, 0, v.x, v.y, v.z, v.w);
    r.y = fxl__row_dot(m->m, 1, v.x, v.y, v.z, v.w);
    r.z = fxl__row_dot(m->m, 2, v.x, v.y, v.z, v.w);
    r.w = fxl__row_dot(m->m, 3, v.x, v.y, v.z, v.w);
    return r;
}

q16_vec4_t q16_mat4_transform_point4(const q16_mat4_t *m, q16_vec3_t p)
{
    q16_vec4_t r;
    r.x = fxl__row_point(m->m, 0, p.x, p.y, p.z);
    r.y = fxl__row_point(m->m, 1, p.x, p.y, p.z);
    r.z = fxl__row_point(m->m, 2, p.x, p.y, p.z);
    r.w = fxl__row_point(m->m, 3, p.x, p.y, p.z);
    return r;
}

/* a*b - c*d exact; within the documented range (|entries| < 2^30 raw) it is below 2^61.
 * The unsigned difference keeps larger inputs defined. */
static int64_t fxl__det2(q16_t a, q16_t b, q16_t c, q16_t d)
{
    return fxl__s64((uint64_t)fxl__mul64(a, b) - (uint64_t)fxl__mul64(c, d));
}

/* Signed 128-bit values for determinants: a cofactor sum of products of exact 2x2 minors
 * (61 bits each) needs ~125 bits, and keeping all of them means an inverse is limited only
 * by its final rounding, whatever the spread of magnitudes in the matrix (a translation of
 * 100 beside a scale of 0.01). Two's complement in two words. */
typedef struct { uint64_t hi, lo; } fxl__w128;

static fxl__w128 fxl__w_neg(fxl__w128 a)
{
    fxl__w128 r;
    r.lo = ~a.lo + 1u;
    r.hi = ~a.hi + (r.lo == 0);
    return r;
}

static fxl__w128 fxl__w_add(fxl__w128 a, fxl__w128 b)
{
    fxl__w128 r;
    r.lo = a.lo + b.lo;
    r.hi = a.hi + b.hi + (r.lo < a.lo);
    return r;
}

/* a * b exactly, from four 32x32 products (no 64-bit multiply routine). */
static fxl__w128 fxl__w_mul(int64_t a, int64_t b)
{
    uint64_t ua = fxl__uabs64(a), ub = fxl__uabs64(b);
    uint32_t a0 = (uint32_t)ua, a1 = (uint32_t)(ua >> 32), b0 = (uint32_t)ub, b1 = (uint32_t)(ub >> 32);
    uint64_t p00 = fxl__umul64(a0, b0), p01 = fxl__umul64(a0, b1);
    uint64_t p10 = fxl__umul64(a1, b0), p11 = fxl__umul64(a1, b1);
    uint64_t mid = (p00 >> 32) + (uint32_t)p01 + (uint32_t)p10;
    fxl__w128 r;
    r.lo = (mid << 32) | (uint32_t)p00;
    r.hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
    return ((a < 0) != (b < 0)) ? fxl__w_neg(r) : r;
}

/* v = t * 2^e with |t| < 2^62: the leading bits for a ratio. */
static int64_t fxl__w_top(fxl__w128 v, int *e)
{
    int neg = (v.hi >> 63) != 0;
    fxl__w128 m = neg ? fxl__w_neg(v) : v;
    unsigned len = m.hi ? 64 + fxl__bits64(m.hi) : fxl__bits64(m.lo), j = len > 62 ? len - 62 : 0;
    uint64_t t;
    if (j == 0)
        t = m.lo;
    else if (j < 64)
        t = (m.lo >> j) | (m.hi << (64 - j));
    else
        t = m.hi >> (j - 64);
    *e = (int)j;
    return neg ? -(int64_t)t : (int64_t)t;
}

static int fxl__w_is_zero(fxl__w128 v)
{
    return v.hi == 0 && v.lo == 0;
}

/* round(n * 2^sh / d) saturated, for wide n and d. */
static int fxl__w_ratio(fxl__w128 n, int sh, fxl__w128 d, q16_t *out)
{
    int en, ed;
    int64_t tn = fxl__w_top(n, &en), td = fxl__w_top(d, &ed);
    return fxl__ratio(tn, sh + en - ed, td, out);
}

/* Exact cofactors of the upper 3x3 of a, c[r * 3 + col] for element (r, col), Q32, and
 * the exact determinant (Q48). Returns -1 when it is zero. */
static int fxl__cof3(const q16_mat4_t *a, int64_t c[9], fxl__w128 *det)
{
    int col;
#define A(r_, c_) E(a, r_, c_)
    c[0] = fxl__det2(A(1, 1), A(2, 2), A(1, 2), A(2, 1));
    c[1] = fxl__det2(A(1, 2), A(2, 0), A(1, 0), A(2, 2));
    c[2] = fxl__det2(A(1, 0), A(2, 1), A(1, 1), A(2, 0));
    c[3] = fxl__det2(A(0, 2), A(2, 1), A(0, 1), A(2, 2));
    c[4] = fxl__det2(A(0, 0), A(2, 2), A(0, 2), A(2, 0));
    c[5] = fxl__det2(A(0, 1), A(2, 0), A(0, 0), A(2, 1));
    c[6] = fxl__det2(A(0, 1), A(1, 2), A(0, 2), A(1, 1));
    c[7] = fxl__det2(A(0, 2), A(1, 0), A(0, 0), A(1, 2));
    c[8] = fxl__det2(A(0, 0), A(1, 1), A(0, 1), A(1, 0));
    det->hi = det->lo = 0;
    for (col = 0; col < 3; col++)
        *det = fxl__w_add(*det, fxl__w_mul(A(0, col), c[col]));
#undef A
    return fxl__w_is_zero(*det) ? -1 : 0;
}

/* inv[r][col] = adj / det with adj (r, col) = cofactor (col, r): Q32 over Q48, so the raw
 * q16 value is c * 2^32 / det. */
static int fxl__inv3(const int64_t c[9], fxl__w128 det, q16_t inv[3][3])
{
    int r, col, bad = 0;
    for (r = 0; r < 3; r++)
        for (col = 0; col < 3; col++) {
            fxl__w128 n;
            n.lo = (uint64_t)c[col * 3 + r];
            n.hi = c[col * 3 + r] < 0 ? ~(uint64_t)0 : 0;
            bad |= fxl__w_ratio(n, 32, det, &inv[r][col]);
        }
    return bad ? -1 : 0;
}

int q16_mat4_inverse_affine(q16_mat4_t *out, const q16_mat4_t *a)
{
    int64_t c[9];
    fxl__w128 det;
    q16_t inv[3][3];
    q16_mat4_t t;
    int r, col, bad = 0;
    if (fxl__cof3(a, c, &det) != 0 || fxl__inv3(c, det, inv) != 0) {
        q16_mat4_identity(out);
        return -1;
    }
    q16_mat4_identity(&t);
    for (r = 0; r < 3; r++) {
        /* translation -inv * t from the exact cofactors (Q32 * Q16 over Q48: raw = -n 2^16 /
         * det); rounding inv first would multiply its half-ulp errors by |t|. */
        fxl__w128 n;
        n.hi = n.lo = 0;
        for (col = 0; col < 3; col++) {
            E(&t, r, col) = inv[r][col];
            n = fxl__w_add(n, fxl__w_mul(c[col * 3 + r], E(a, col, 3)));
        }
        bad |= fxl__w_ratio(fxl__w_neg(n), 16, det, &E(&t, r, 3));
    }
    if (bad) {
        q16_mat4_identity(out);
        return -1;
    }
    *out = t;
    return 0;
}

int q16_mat4_normal_matrix(q16_mat4_t *out, const q16_mat4_t *a)
{
    int64_t cof[9];
    fxl__w128 det;
    q16_t inv[3][3];
    int r, c;
    q16_mat4_identity(out);
    if (fxl__cof3(a, cof, &det) != 0 || fxl__inv3(cof, det, inv) != 0)
        return -1;
    for (r = 0; r < 3; r++)
        for (c = 0; c < 3; c++)
            E(out, r, c) = inv[c][r];
    return 0;
}

/* sum of x_i * y_i for three q16 entries (widened, so a negated -2^31 is defined) and
 * exact minors */
static fxl__w128 fxl__w_dot3(int64_t x0, int64_t y0, int64_t x1, int64_t y1, int64_t x2, int64_t y2)
{
    return fxl__w_add(fxl__w_add(fxl__w_mul(x0, y0), fxl__w_mul(x1, y1)), fxl__w_mul(x2, y2));
}

int q16_mat4_inverse(q16_mat4_t *out, const q16_mat4_t *a)
{
    /* Laplace expansion by the exact 2x2 minors of the top two rows (s) and of the bottom
     * two (c), all sums kept exact in 128 bits: det is Q64, each cofactor Q48, and the raw
     * q16 entry is cofactor * 2^32 / det, one ratio rounded once. */
    int64_t s[6], c[6];
    fxl__w128 det, n[16];
    q16_mat4_t t;
    int i, bad = 0;
#define A(r_, c_) E(a, r_, c_)
#define W(x_, y_) fxl__w_mul((x_), (y_))
    s[0] = fxl__det2(A(0, 0), A(1, 1), A(1, 0), A(0, 1));
    s[1] = fxl__det2(A(0, 0), A(1, 2), A(1, 0), A(0, 2));
    s[2] = fxl__det2(A(0, 0), A(1, 3), A(1, 0), A(0, 3));
    s[3] = fxl__det2(A(0, 1), A(1, 2), A(1, 1), A(0, 2));
    s[4] = fxl__det2(A(0, 1), A(1, 3), A(1, 1), A(0, 3));
    s[5] = fxl__det2(A(0, 2), A(1, 3), A(1, 2), A(0, 3));
    c[5] = fxl__det2(A(2, 2), A(3, 3), A(3, 2), A(2, 3));
    c[4] = fxl__det2(A(2, 1), A(3, 3), A(3, 1), A(2, 3));
    c[3] = fxl__det2(A(2, 1), A(3, 2), A(3, 1), A(2, 2));
    c[2] = fxl__det2(A(2, 0), A(3, 3), A(3, 0), A(2, 3));
    c[1] = fxl__det2(A(2, 0), A(3, 2), A(3, 0), A(2, 2));
    c[0] = fxl__det2(A(2, 0), A(3, 1), A(3, 0), A(2, 1));
    det = fxl__w_add(fxl__w_add(W(s[0], c[5]), fxl__w_neg(W(s[1], c[4]))),
                     fxl__w_add(W(s[2], c[3]), W(s[3], c[2])));
    det = fxl__w_add(det, fxl__w_add(fxl__w_neg(W(s[4], c[1])), W(s[5], c[0])));
    if (fxl__w_is_zero(det)) {
        q16_mat4_identity(out);
        return -1;
    }
    /* n[r * 4 + col]: cofactor numerator of inverse element (r, col). The entries are
     * widened before they are negated: -A() of an entry of -2^31 would overflow. */
#undef A
#define A(r_, c_) ((int64_t)E(a, r_, c_))
    n[0]  = fxl__w_dot3( A(1, 1), c[5], -A(1, 2), c[4],  A(1, 3), c[3]);
    n[1]  = fxl__w_dot3(-A(0, 1), c[5],  A(0, 2), c[4], -A(0, 3), c[3]);
    n[2]  = fxl__w_dot3( A(3, 1), s[5], -A(3, 2), s[4],  A(3, 3), s[3]);
    n[3]  = fxl__w_dot3(-A(2, 1), s[5],  A(2, 2), s[4], -A(2, 3), s[3]);
    n[4]  = fxl__w_dot3(-A(1, 0), c[5],  A(1, 2), c[2], -A(1, 3), c[1]);
    n[5]  = fxl__w_dot3( A(0, 0), c[5], -A(0, 2), c[2],  A(0, 3), c[1]);
    n[6]  = fxl__w_dot3(-A(3, 0), s[5],  A(3, 2), s[2], -A(3, 3), s[1]);
    n[7]  = fxl__w_dot3( A(2, 0), s[5], -A(2, 2), s[2],  A(2, 3), s[1]);
    n[8]  = fxl__w_dot3( A(1, 0), c[4], -A(1, 1), c[2],  A(1, 3), c[0]);
    n[9]  = fxl__w_dot3(-A(0, 0), c[4],  A(0, 1), c[2], -A(0, 3), c[0]);
    n[10] = fxl__w_dot3( A(3, 0), s[4], -A(3, 1), s[2],  A(3, 3), s[0]);
    n[11] = fxl__w_dot3(-A(2, 0), s[4],  A(2, 1), s[2], -A(2, 3), s[0]);
    n[12] = fxl__w_dot3(-A(1, 0), c[3],  A(1, 1), c[1], -A(1, 2), c[0]);
    n[13] = fxl__w_dot3( A(0, 0), c[3], -A(0, 1), c[1],  A(0, 2), c[0]);
    n[14] = fxl__w_dot3(-A(3, 0), s[3],  A(3, 1), s[1], -A(3, 2), s[0]);
    n[15] = fxl__w_dot3( A(2, 0), s[3], -A(2, 1), s[1],  A(2, 2), s[0]);
#undef W
#undef A
    for (i = 0; i < 16; i++)
        bad |= fxl__w_ratio(n[i], 32, det, &E(&t, i / 4, i % 4));
    if (bad) {
        q16_mat4_identity(out);
        return -1;
    }
    *out = t;
    return 0;
}

void q16_mat4_orthonormalize(q16_mat4_t *m)
{
    q16_vec3_t x = q16_vec3(E(m, 0, 0), E(m, 1, 0), E(m, 2, 0));
    q16_vec3_t y = q16_vec3(E(m, 0, 1), E(m, 1, 1), E(m, 2, 1));
    q16_vec3_t z;
    x = q16_vec3_normalize(x);
    /* y minus its component along x, then z from the two: z keeps the handedness. */
    y = q16_vec3_normalize(q16_vec3_sub(y, q16_vec3_scale(x, q16_vec3_dot(x, y))));
    z = q16_vec3_cross(x, y);
    E(m, 0, 0) = x.x; E(m, 1, 0) = x.y; E(m, 2, 0) = x.z;
    E(m, 0, 1) = y.x; E(m, 1, 1) = y.y; E(m, 2, 1) = y.z;
    E(m, 0, 2) = z.x; E(m, 1, 2) = z.y; E(m, 2, 2) = z.z;
}

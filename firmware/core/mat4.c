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
    uint64_t s = (uint64_t)q16_mul64(m[r], x) + (uint64_t)q16_mul64(m[4 + r], y)
               + (uint64_t)q16_mul64(m[8 + r], z) + (uint64_t)q16_mul64(m[12 + r], w);
    return q16_round64_sat(fxl__s64(s));
}

/* Same with w = 1: the translation enters unmultiplied, as an exact shifted term. */
static q16_t fxl__row_point(const q16_t *m, int r, q16_t x, q16_t y, q16_t z)
{
    uint64_t s = (uint64_t)q16_mul64(m[r], x) + (uint64_t)q16_mul64(m[4 + r], y)
               + (uint64_t)q16_mul64(m[8 + r], z) + ((uint64_t)(int64_t)m[12 + r] << 16);
    return q16_round64_sat(fxl__s64(s));
}

void q16_mat4_mul(q16_mat4_t *out, const q16_mat4_t *a, const q16_mat4_t *b)
{
    q16_mat4_t t;
    int r, c;
    for (c = 0; c < 4; c++)
        for (r = 0; r < 4; r++)
            t.m[c * 4 + r] = fxl__row_dot(a->m, r, b->m[c * 4], b->m[c * 4 + 1],
                                          b->m[c * 4 + 2], b->m[c * 4 + 3]);
    *out = t;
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
    q16_sincos(a, &s, &c);
    q16_mat4_identity(out);
    E(out, 1, 1) = c; E(out, 1, 2) = -s;
    E(out, 2, 1) = s; E(out, 2, 2) = c;
}

void q16_mat4_rotate_y(q16_mat4_t *out, q16_angle_t a)
{
    q16_t s, c;
    q16_sincos(a, &s, &c);
    q16_mat4_identity(out);
    E(out, 0, 0) = c;  E(out, 0, 2) = s;
    E(out, 2, 0) = -s; E(out, 2, 2) = c;
}

void q16_mat4_rotate_z(q16_mat4_t *out, q16_angle_t a)
{
    q16_t s, c;
    q16_sincos(a, &s, &c);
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
    q16_sincos(a, &s, &c);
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
    q16_vec3_t f, s, u;
    q16_mat4_identity(out);
    f = q16_vec3_normalize(q16_vec3_sub(target, eye));
    if (f.x == 0 && f.y == 0 && f.z == 0)
        return -1;
    /* Normalising up first keeps the cross product within range for any up vector. */
    s = q16_vec3_normalize(q16_vec3_cross(f, q16_vec3_normalize(up)));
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
    bad |= fxl__div_round(fxl__shl64(q16_mul64(znear, zfar), 1), n - fa, &a23);
    if (bad || f == Q16_MAX)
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
    return fxl__s64((uint64_t)q16_mul64(a, b) - (uint64_t)q16_mul64(c, d));
}

/* Shift k that brings the largest |v[i]| below 2^30, so that products with q16 values
 * (|x| < 2^30) and sums of a few of them stay inside 64 bits. */
static unsigned fxl__norm_shift(const int64_t *v, int n)
{
    uint64_t m = 0;
    unsigned b;
    int i;
    for (i = 0; i < n; i++)
        if (fxl__uabs64(v[i]) > m)
            m = fxl__uabs64(v[i]);
    b = fxl__bits64(m);
    return b > 30 ? b - 30 : 0;
}

static void fxl__shift_all(int64_t *v, int n, unsigned k)
{
    int i;
    if (k)
        for (i = 0; i < n; i++)
            v[i] = fxl__asr64(v[i] + ((int64_t)1 << (k - 1)), k);
}

/* Inverse of the upper 3x3 of a into inv[row][col]. The cofactors are exact (Q32), scaled
 * together to 30 bits; the determinant of the scaled cofactors is then exact, and each
 * entry is one ratio, so the result is good to ~2^-30 before its final rounding. */
static int fxl__inv3(const q16_mat4_t *a, q16_t inv[3][3])
{
    int64_t c[9], det = 0;   /* c[r * 3 + col]: cofactor of element (r, col) */
    unsigned k;
    int r, col, bad = 0;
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
    k = fxl__norm_shift(c, 9);
    fxl__shift_all(c, 9, k);
    for (col = 0; col < 3; col++)
        det += q16_mul64(A(0, col), (int32_t)c[col]);
#undef A
    if (det == 0)
        return -1;
    /* inverse = adj / det with adj[r][col] = cofactor (col, r); c / det carries 2^-16, so
     * the raw q16 value is c * 2^32 / det. */
    for (r = 0; r < 3; r++)
        for (col = 0; col < 3; col++)
            bad |= fxl__ratio(c[col * 3 + r], 32, det, &inv[r][col]);
    return bad ? -1 : 0;
}

int q16_mat4_inverse_affine(q16_mat4_t *out, const q16_mat4_t *a)
{
    q16_t inv[3][3];
    q16_mat4_t t;
    int r, c;
    if (fxl__inv3(a, inv) != 0) {
        q16_mat4_identity(out);
        return -1;
    }
    q16_mat4_identity(&t);
    for (r = 0; r < 3; r++) {
        int64_t p[3];
        for (c = 0; c < 3; c++) {
            E(&t, r, c) = inv[r][c];
            p[c] = -q16_mul64(inv[r][c], E(a, c, 3));
        }
        /* translation: -inv3 * t, summed exactly and rounded once */
        E(&t, r, 3) = fxl__sum_round_sat(p, 3);
        if (E(&t, r, 3) == Q16_MAX || E(&t, r, 3) == Q16_MIN) {
            q16_mat4_identity(out);
            return -1;
        }
    }
    *out = t;
    return 0;
}

int q16_mat4_normal_matrix(q16_mat4_t *out, const q16_mat4_t *a)
{
    q16_t inv[3][3];
    int r, c;
    int rc = fxl__inv3(a, inv);
    q16_mat4_identity(out);
    if (rc != 0)
        return -1;
    for (r = 0; r < 3; r++)
        for (c = 0; c < 3; c++)
            E(out, r, c) = inv[c][r];
    return 0;
}

int q16_mat4_inverse(q16_mat4_t *out, const q16_mat4_t *a)
{
    /* Laplace expansion by 2x2 minors of the top two rows (s) and the bottom two (c). Each
     * group is exact, then scaled to 30 bits on its own; every cofactor is a sum of three
     * q16 * minor products of one group, and the determinant a sum of six s * c products. */
    int64_t s[6], c[6], det, n[16];
    unsigned ks, kc;
    q16_mat4_t t;
    int i, bad = 0;
#define A(r_, c_) E(a, r_, c_)
#define P(x_, y_) q16_mul64((x_), (int32_t)(y_))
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
    ks = fxl__norm_shift(s, 6);
    kc = fxl__norm_shift(c, 6);
    fxl__shift_all(s, 6, ks);
    fxl__shift_all(c, 6, kc);
    det = P(s[0], c[5]) - P(s[1], c[4]) + P(s[2], c[3]) + P(s[3], c[2]) - P(s[4], c[1])
        + P(s[5], c[0]);
    if (det == 0) {
        q16_mat4_identity(out);
        return -1;
    }
    /* n[r * 4 + col]: numerator of inverse element (r, col); s and c are below 2^30 and so
     * are the entries in range, so these sums of three products stay below 2^62. */
    n[0]  =  P(A(1, 1), c[5]) - P(A(1, 2), c[4]) + P(A(1, 3), c[3]);
    n[1]  = -P(A(0, 1), c[5]) + P(A(0, 2), c[4]) - P(A(0, 3), c[3]);
    n[2]  =  P(A(3, 1), s[5]) - P(A(3, 2), s[4]) + P(A(3, 3), s[3]);
    n[3]  = -P(A(2, 1), s[5]) + P(A(2, 2), s[4]) - P(A(2, 3), s[3]);
    n[4]  = -P(A(1, 0), c[5]) + P(A(1, 2), c[2]) - P(A(1, 3), c[1]);
    n[5]  =  P(A(0, 0), c[5]) - P(A(0, 2), c[2]) + P(A(0, 3), c[1]);
    n[6]  = -P(A(3, 0), s[5]) + P(A(3, 2), s[2]) - P(A(3, 3), s[1]);
    n[7]  =  P(A(2, 0), s[5]) - P(A(2, 2), s[2]) + P(A(2, 3), s[1]);
    n[8]  =  P(A(1, 0), c[4]) - P(A(1, 1), c[2]) + P(A(1, 3), c[0]);
    n[9]  = -P(A(0, 0), c[4]) + P(A(0, 1), c[2]) - P(A(0, 3), c[0]);
    n[10] =  P(A(3, 0), s[4]) - P(A(3, 1), s[2]) + P(A(3, 3), s[0]);
    n[11] = -P(A(2, 0), s[4]) + P(A(2, 1), s[2]) - P(A(2, 3), s[0]);
    n[12] = -P(A(1, 0), c[3]) + P(A(1, 1), c[1]) - P(A(1, 2), c[0]);
    n[13] =  P(A(0, 0), c[3]) - P(A(0, 1), c[1]) + P(A(0, 2), c[0]);
    n[14] = -P(A(3, 0), s[3]) + P(A(3, 1), s[1]) - P(A(3, 2), s[0]);
    n[15] =  P(A(2, 0), s[3]) - P(A(2, 1), s[1]) + P(A(2, 2), s[0]);
#undef P
#undef A
    /* Real scales: minors are Q32 / 2^k, so det is Q64 / 2^(ks + kc) and a numerator built
     * from c is Q48 / 2^kc (from s: / 2^ks). The raw q16 ratio is n 2^(32 - k_other) / det. */
    for (i = 0; i < 16; i++) {
        int r = i / 4, col = i % 4;
        unsigned k = (col < 2) ? ks : kc;
        bad |= fxl__ratio(n[i], 32 - (int)k, det, &E(&t, r, col));
    }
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

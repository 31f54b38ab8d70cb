/* Q16.16 scalar arithmetic. Rounding is to nearest with ties away from zero throughout, so
 * results are symmetric under negation and a test can compare against a single rule. */
#include "fixel/q16.h"
#include "q16_internal.h"

q16_t q16_from_int(int32_t i)
{
    if (i > 32767)
        return Q16_MAX;
    if (i < -32768)
        return Q16_MIN;
    return (q16_t)(i * 65536);
}

int32_t q16_floor_int(q16_t a)
{
    return fxl__asr32(a, 16);
}

int32_t q16_round_int(q16_t a)
{
    /* Negative: floor((a + 0x7FFF) / 2^16) rounds a tie down, i.e. away from zero. */
    if (a >= 0)
        return (int32_t)(((uint32_t)a + 0x8000u) >> 16);
    return fxl__asr32(a + 0x7FFF, 16);
}

int32_t q16_ceil_int(q16_t a)
{
    return (int32_t)fxl__asr64((int64_t)a + 0xFFFF, 16);
}

q16_t q16_add(q16_t a, q16_t b) { return a + b; }
q16_t q16_sub(q16_t a, q16_t b) { return a - b; }

q16_t q16_add_sat(q16_t a, q16_t b)
{
    int64_t s = (int64_t)a + b;
    return s > Q16_MAX ? Q16_MAX : s < Q16_MIN ? Q16_MIN : (q16_t)s;
}

q16_t q16_sub_sat(q16_t a, q16_t b)
{
    int64_t s = (int64_t)a - b;
    return s > Q16_MAX ? Q16_MAX : s < Q16_MIN ? Q16_MIN : (q16_t)s;
}

#if !FXL_MUL64
int64_t fxl__mul64_limbs(int32_t a, int32_t b)
{
    /* Signed from unsigned: a = ua - 2^32 [a < 0], so a*b = ua*ub - 2^32 (ub [a<0] + ua [b<0])
     * modulo 2^64, which only touches the high word. */
    uint32_t ua = (uint32_t)a, ub = (uint32_t)b;
    uint64_t u = fxl__umul64(ua, ub);
    uint32_t hi = (uint32_t)(u >> 32), lo = (uint32_t)u;
    if (a < 0)
        hi -= ub;
    if (b < 0)
        hi -= ua;
    return fxl__s64(((uint64_t)hi << 32) | lo);
}
#endif

int64_t q16_mul64(int32_t a, int32_t b)
{
    return fxl__mul64(a, b);
}

q16_t q16_round64_sat(int64_t v)
{
    /* The bounds are the exact inputs whose rounded value still fits. */
    if (v >= ((int64_t)Q16_MAX << 16) + 0x8000)
        return Q16_MAX;
    if (v < -((int64_t)1 << 47) - 0x7FFF)
        return Q16_MIN;
    return (q16_t)fxl__asr64(v + (v < 0 ? 0x7FFF : 0x8000), 16);
}

q16_t q16_mul(q16_t a, q16_t b)
{
    int64_t p = fxl__mul64(a, b);
    /* The caller guarantees the result fits, so only the narrowing remains. */
    return fxl__s32((uint32_t)(uint64_t)fxl__asr64(p + (p < 0 ? 0x7FFF : 0x8000), 16));
}

q16_t q16_mul_sat(q16_t a, q16_t b)
{
    return q16_round64_sat(fxl__mul64(a, b));
}

uint32_t fxl__udiv64_32(uint32_t hi, uint32_t lo, uint32_t d, uint32_t *rem)
{
    uint32_t q = 0;
    int i;
    if (hi == 0) {
        *rem = lo % d;
        return lo / d;
    }
    for (i = 0; i < 32; i++) {
        /* The remainder stays below d, so 2*rem + bit < 2d: one carry bit is all the
         * extra precision the comparison needs. */
        uint32_t top = hi >> 31;
        hi = (hi << 1) | (lo >> 31);
        lo <<= 1;
        q <<= 1;
        if (top || hi >= d) {
            hi -= d;
            q |= 1;
        }
    }
    *rem = hi;
    return q;
}

int fxl__div_round(int64_t n, int64_t d, q16_t *out)
{
    int neg = (n < 0) != (d < 0);
    uint64_t un = fxl__uabs64(n), ud = fxl__uabs64(d);
    uint32_t hi = (uint32_t)(un >> 32), lo = (uint32_t)un, d32 = (uint32_t)ud, r;
    uint64_t q;
    if (hi >= d32) {
        *out = neg ? Q16_MIN : Q16_MAX;
        return 1;
    }
    q = fxl__udiv64_32(hi, lo, d32, &r);
    if (r >= d32 - r)   /* 2r >= d without overflow: round half away from zero */
        q++;
    if (neg) {
        if (q > (uint64_t)1 << 31) { *out = Q16_MIN; return 1; }
        *out = fxl__s32((uint32_t)(0u - (uint32_t)q));
    } else {
        if (q > (uint64_t)INT32_MAX) { *out = Q16_MAX; return 1; }
        *out = (q16_t)q;
    }
    return 0;
}

q16_t q16_div(q16_t a, q16_t b)
{
    int neg = (a < 0) != (b < 0);
    uint32_t ua = fxl__uabs32(a), ub = fxl__uabs32(b), qi, r, qf, m;
    int i;
    if (b == 0)
        return a < 0 ? Q16_MIN : Q16_MAX;
    /* Integer part by one 32-bit divide, then the 16 fraction bits from the remainder:
     * exact, and only 32-bit operations. */
    qi = ua / ub;
    r = ua % ub;
    if (qi > 32768u)
        return neg ? Q16_MIN : Q16_MAX;
    if (ub <= 0xFFFFu) {
        uint32_t n = r << 16;   /* r < ub < 2^16 */
        qf = n / ub;
        r = n % ub;
    } else {
        qf = 0;
        for (i = 0; i < 16; i++) {
            uint32_t top = r >> 31;
            r <<= 1;
            qf <<= 1;
            if (top || r >= ub) {
                r -= ub;
                qf |= 1;
            }
        }
    }
    m = (qi << 16) + qf + (r >= ub - r);
    if (neg)
        return m > 0x80000000u ? Q16_MIN : fxl__s32(0u - m);
    return m > (uint32_t)INT32_MAX ? Q16_MAX : (q16_t)m;
}

#if FXL_RECIP_METHOD == 0
q16_t q16_recip(q16_t a)
{
    return q16_div(Q16_ONE, a);
}
#else
q16_t q16_recip(q16_t a)
{
    uint32_t ua = fxl__uabs32(a), d, x;
    unsigned lz;
    int64_t r;
    uint64_t q;
    int i;
    if (ua <= 1u)
        return a < 0 ? Q16_MIN : Q16_MAX;   /* 0 as q16_div; 1/(+-2^-16) is out of range */
    /* d = ua normalised to [2^31, 2^32), i.e. D = d / 2^32 in [1/2, 1); x = 1/D in Q2.30. */
    lz = fxl__clz32(ua);
    d = ua << lz;
    /* Linear seed 48/17 - 32/17 D (relative error <= 1/17), then three Newton steps
     * x += x (1 - D x), each squaring the error: 17^-8 is below the 2^-30 resolution. */
    x = 3031741621u - (uint32_t)(fxl__umul64(2021161081u, d) >> 32);
    for (i = 0; i < 3; i++) {
        int64_t e62 = ((int64_t)1 << 62) - (int64_t)fxl__umul64(d, x);   /* 1 - D x, Q62 */
        int32_t e31 = (int32_t)fxl__asr64(e62, 31);
        uint32_t dx = (uint32_t)(fxl__umul64(x, fxl__uabs32(e31)) >> 31);
        x = e31 < 0 ? x - dx : x + dx;
    }
    /* 1/a in raw units is 2^32 / ua = x * 2^lz / 2^30. */
    q = lz >= 30 ? (uint64_t)x << (lz - 30) : ((uint64_t)x + (1u << (29 - lz))) >> (30 - lz);
    /* The estimate is within a few units; the exact remainder 2^32 - q ua (a multiply, no
     * divide) moves it to the correctly rounded value, so both methods agree bit for bit. */
    r = ((int64_t)1 << 32) - (int64_t)fxl__umul64((uint32_t)q, ua);   /* q < 2^32 since ua >= 2 */
    while (r >= (int64_t)ua - r) { q++; r -= ua; }
    while (-r > (int64_t)ua + r) { q--; r += ua; }
    if (a < 0)
        return q > 0x80000000u ? Q16_MIN : fxl__s32(0u - (uint32_t)q);
    return q > (uint64_t)INT32_MAX ? Q16_MAX : (q16_t)q;
}
#endif

uint32_t q16_isqrt64(uint64_t n, uint64_t *rem)
{
    uint64_t res = 0, bit = (uint64_t)1 << 62;
    while (bit > n)
        bit >>= 2;
    while (bit) {
        if (n >= res + bit) {
            n -= res + bit;
            res = (res >> 1) + bit;
        } else {
            res >>= 1;
        }
        bit >>= 2;
    }
    if (rem)
        *rem = n;
    return (uint32_t)res;
}

q16_t q16_sqrt(q16_t a)
{
    /* Digit by digit on n = a * 2^16, two bits of n per result bit. The remainder stays
     * below 2r + 1 < 2^25, so everything is 32-bit even though n has 47 bits: the 16 low
     * bits of n are zero and only shift in as zero pairs. */
    uint32_t ua = (uint32_t)a, r = 0, rem = 0, trial;
    int i;
    if (a <= 0)
        return 0;
    /* start at the highest non-zero pair of a (pair i of n is bits 2i - 16 .. 2i - 15 of a) */
    i = (int)((31 - fxl__clz32(ua)) / 2) + 8;
    for (; i >= 8; i--) {
        rem = (rem << 2) | ((ua >> (2 * i - 16)) & 3u);
        trial = (r << 2) | 1u;
        r <<= 1;
        if (rem >= trial) {
            rem -= trial;
            r |= 1u;
        }
    }
    for (; i >= 0; i--) {
        rem <<= 2;
        trial = (r << 2) | 1u;
        r <<= 1;
        if (rem >= trial) {
            rem -= trial;
            r |= 1u;
        }
    }
    /* sqrt(n) >= r + 1/2  <=>  n >= r^2 + r + 1/4  <=>  n - r^2 > r for integers; an exact
     * half never occurs, so there is no tie to break. */
    return (q16_t)(r + (rem > r));
}

q16_t q16_rsqrt(q16_t a)
{
    uint32_t ua = (uint32_t)a, s, q, rem32;
    uint64_t rem;
    unsigned b, t;
    if (a <= 0)
        return Q16_MAX;
    /* Scale by an even power 2^t (t = 2e) into [2^62, 2^64): s = floor(sqrt) then has 32
     * bits, and 1/sqrt(a) in raw units, 2^24 / sqrt(ua), is 2^(24 + e) / s to 2^-31. */
    b = 32 - fxl__clz32(ua);
    t = (64 - b) & ~1u;
    s = q16_isqrt64((uint64_t)ua << t, &rem);
    q = fxl__udiv64_32(1u << (t / 2 - 8), 0, s, &rem32);   /* 2^(24 + t/2) / s */
    q += rem32 >= s - rem32;
    return (q16_t)q;
}

q16_t q16_abs(q16_t a)
{
    return a >= 0 ? a : a == Q16_MIN ? Q16_MAX : -a;
}
q16_t q16_min(q16_t a, q16_t b) { return a < b ? a : b; }
q16_t q16_max(q16_t a, q16_t b) { return a > b ? a : b; }
q16_t q16_clamp(q16_t a, q16_t lo, q16_t hi) { return a < lo ? lo : a > hi ? hi : a; }

q16_t q16_lerp(q16_t a, q16_t b, q16_t t)
{
    /* b - a in 64 bits so that endpoints of opposite sign cannot wrap; one rounding. */
    int64_t d = (int64_t)b - a;
    int64_t p = (int64_t)fxl__umul64((uint32_t)fxl__uabs64(d), fxl__uabs32(t));
    if ((d < 0) != (t < 0))
        p = -p;
    return q16_round64_sat(fxl__shl64(a, 16) + p);
}

q16_t fxl__sum_round_sat(const int64_t *p, int n)
{
    int64_t hi = 0, s;
    uint32_t lo = 0;
    int i;
    for (i = 0; i < n; i++) {
        hi += fxl__asr64(p[i], 2);
        lo += (uint32_t)((uint64_t)p[i] & 3u);
    }
    /* Beyond 2^46 quarters the sum is far outside what rounds into the q16 range. */
    if (hi > ((int64_t)1 << 46))
        return Q16_MAX;
    if (hi < -((int64_t)1 << 46))
        return Q16_MIN;
    s = hi * 4 + (int64_t)lo;
    return q16_round64_sat(s);
}

int fxl__ratio(int64_t n, int sh, int64_t d, q16_t *out)
{
    uint64_t ud = fxl__uabs64(d), un = fxl__uabs64(n);
    unsigned j = fxl__bits64(ud), bn;
    int neg = (n < 0) != (d < 0);
    int64_t dd, m;
    if (n == 0) {
        *out = 0;
        return 0;
    }
    /* d to below 2^31 (rounded), moving the dropped scale into the exponent. */
    j = j > 31 ? j - 31 : 0;
    if (j)
        ud = (ud + ((uint64_t)1 << (j - 1))) >> j;
    sh -= (int)j;
    dd = (int64_t)ud;
    bn = fxl__bits64(un);
    if (sh >= 0) {
        /* |n| 2^sh >= 2^62 over |d| < 2^31 is at least 2^31: out of range. */
        if (bn + (unsigned)sh > 62) {
            *out = neg ? Q16_MIN : Q16_MAX;
            return 1;
        }
        m = (int64_t)(un << sh);
    } else if (-sh >= 63) {
        m = 0;
    } else {
        m = (int64_t)((un + ((uint64_t)1 << (-sh - 1))) >> -sh);
    }
    return fxl__div_round(neg ? -m : m, dd, out);
}

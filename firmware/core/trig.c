/* Trigonometry on binary angles (one turn = 2^32) and atan2 in Q16.16 radians. */
#include "fixel/q16.h"
#include "q16_internal.h"
#include "trig_table.h"

#define FXL__SEG_SHIFT (30 - FXL_TRIG_TABLE_BITS)

/* sin of the position p in [0, 2^30] of a quarter turn, Q2.30. Interpolating in Q2.30 keeps
 * the table and interpolation errors far below the final rounding to Q16.16. */
static int32_t fxl__sin_quarter(uint32_t p)
{
    uint32_t i = p >> FXL__SEG_SHIFT;
    int32_t f = (int32_t)(p & ((1u << FXL__SEG_SHIFT) - 1));
    int32_t t0 = fxl__sin_tab[i], d = fxl__sin_tab[i + 1] - t0;
    return t0 + (int32_t)fxl__asr64(fxl__mul64(d, f) + ((int64_t)1 << (FXL__SEG_SHIFT - 1)),
                                    FXL__SEG_SHIFT);
}

q16_t q16_sin(q16_angle_t a)
{
    uint32_t q = a >> 30, p = a & 0x3FFFFFFFu;
    int32_t v;
    /* Odd quadrants run the quarter wave backwards; the mirrored position is in (0, 2^30]. */
    if (q & 1u)
        p = 0x40000000u - p;
    v = (int32_t)(((uint32_t)fxl__sin_quarter(p) + 0x2000u) >> 14);
    if (v > Q16_ONE)   /* the raised nodes (tests/unit/gen_trig_table.py) must not push |sin| past 1 */
        v = Q16_ONE;
    return q & 2u ? -v : v;
}

q16_t q16_cos(q16_angle_t a)
{
    return q16_sin(a + Q16_TURN_QUARTER);
}

void q16_sincos(q16_angle_t a, q16_t *s, q16_t *c)
{
    *s = q16_sin(a);
    *c = q16_sin(a + Q16_TURN_QUARTER);
}

void fxl__sincos_unit(q16_angle_t a, q16_t *s, q16_t *c)
{
    int64_t v[2];
    q16_t o[2];
    v[0] = q16_sin(a);
    v[1] = q16_sin(a + Q16_TURN_QUARTER);
    fxl__normalize64(v, o, 2);
    *s = o[0];
    *c = o[1];
}

q16_t q16_atan2(q16_t y, q16_t x)
{
    uint32_t ux = fxl__uabs32(x), uy = fxl__uabs32(y), m;
    int32_t X, Y, t;
    int64_t z = 0, r;
    unsigned lz;
    int i;
    if (x == 0 && y == 0)
        return 0;
    /* Scale both to a common magnitude just below 2^29: the shifts of CORDIC then keep ~29
     * bits whatever the input size, and X (growing by 1.65 * sqrt 2) stays below 2^31. */
    m = ux > uy ? ux : uy;
    lz = fxl__clz32(m);
    if (lz >= 3) {
        X = (int32_t)(ux << (lz - 3));
        Y = (int32_t)(uy << (lz - 3));
    } else {
        X = (int32_t)(ux >> (3 - lz));
        Y = (int32_t)(uy >> (3 - lz));
    }
    /* Vectoring in the first quadrant: drive Y to zero, summing the rotation angles. */
    for (i = 0; i < FXL__ATAN_STEPS; i++) {
        int32_t xs = fxl__asr32(X, (unsigned)i), ys = fxl__asr32(Y, (unsigned)i);
        if (Y > 0) {
            X += ys;
            Y -= xs;
            z += fxl__atan_tab[i];
        } else {
            X -= ys;
            Y += xs;
            z -= fxl__atan_tab[i];
        }
    }
    r = x < 0 ? FXL__PI_Q30 - z : z;
    /* One rounding from Q2.30 to Q16.16, after the quadrant fix-up. */
    t = (int32_t)(((uint64_t)r + 0x2000u) >> 14);
    return y < 0 ? -t : t;
}

q16_angle_t q16_angle_from_rad(q16_t rad)
{
    /* 2^32 / (2 pi) per radian = 10430.378... per raw unit; the constant is that times 2^17. */
    int64_t p = fxl__mul64(rad, 1367130551);
    return (q16_angle_t)(uint64_t)fxl__asr64(p + (1 << 16), 17);
}

q16_t q16_angle_to_rad(q16_angle_t a)
{
    /* Signed turn fraction times 2 pi, i.e. raw = s * 2 pi / 2^16; constant 2 pi * 2^28. */
    int64_t p = fxl__mul64(fxl__s32(a), 1686629713);
    return (q16_t)fxl__asr64(p + ((int64_t)1 << 43), 44);
}

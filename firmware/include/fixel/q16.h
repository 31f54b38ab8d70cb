/* Q16.16 fixed-point scalar arithmetic: the number type of everything Fixel computes.
 *
 * q16_t is int32_t holding value * 2^16: range [-32768, 32768 - 2^-16], resolution 2^-16
 * (one "ulp"). Products are formed in 64 bits and rounded once, to nearest, ties away from
 * zero. Nothing here wraps: where a result can leave the range the function either
 * saturates on purpose (its name or comment says so) or states the input range in which it
 * cannot overflow.
 *
 * Build option FXL_MUL64 (fixel_config.h): 1 uses the compiler's 32x32->64 multiply,
 * 0 uses a 16-bit-limb multiply for cores without one (Cortex-M0). Both give identical
 * results; the tests run both.
 */
#ifndef FIXEL_Q16_H
#define FIXEL_Q16_H

#include <stdint.h>
#include "fixel/fixel_config.h"

typedef int32_t q16_t;

#define Q16_SHIFT 16
#define Q16_ONE   ((q16_t)0x10000)
#define Q16_HALF  ((q16_t)0x8000)
#define Q16_MAX   ((q16_t)INT32_MAX)
#define Q16_MIN   ((q16_t)INT32_MIN)
/* A constant from a decimal literal, rounded to nearest; folded by the compiler, so no
 * floating-point code is emitted. Only for constant arguments. */
#define Q16(x) ((q16_t)((x) >= 0 ? (x) * 65536.0 + 0.5 : (x) * 65536.0 - 0.5))

/* Binary angle: one full turn is 2^32, so angles wrap by unsigned arithmetic. */
typedef uint32_t q16_angle_t;
#define Q16_TURN_HALF    ((q16_angle_t)0x80000000u)
#define Q16_TURN_QUARTER ((q16_angle_t)0x40000000u)
/* Constant degrees to a binary angle (constant arguments only). */
#define Q16_DEG(d) ((q16_angle_t)(int64_t)((d) / 360.0 * 4294967296.0 + ((d) >= 0 ? 0.5 : -0.5)))

/* Conversions. q16_from_int saturates outside [-32768, 32767]. */
q16_t   q16_from_int(int32_t i);
int32_t q16_floor_int(q16_t a);   /* floor(a) */
int32_t q16_round_int(q16_t a);   /* nearest, ties away from zero */
int32_t q16_ceil_int(q16_t a);

/* Add and sub: exact and cannot wrap while |a|, |b| < 2^30 (16384.0), or in general while
 * the true result is in range; outside it they are undefined (UBSan traps in the tests).
 * The _sat forms saturate to [Q16_MIN, Q16_MAX] for any input. */
q16_t q16_add(q16_t a, q16_t b);
q16_t q16_sub(q16_t a, q16_t b);
q16_t q16_add_sat(q16_t a, q16_t b);
q16_t q16_sub_sat(q16_t a, q16_t b);

/* Multiply, rounded to nearest from the exact 64-bit product. q16_mul requires the true
 * result to fit (|a*b| < 32768); q16_mul_sat saturates it for any input. */
q16_t q16_mul(q16_t a, q16_t b);
q16_t q16_mul_sat(q16_t a, q16_t b);

/* Divide, correctly rounded. Saturates when the quotient is out of range; divide-by-zero
 * saturates to Q16_MAX for a >= 0 (0/0 included) and Q16_MIN for a < 0.
 * q16_recip(a) = q16_div(Q16_ONE, a), bit for bit in both FXL_RECIP_METHOD modes. */
q16_t q16_div(q16_t a, q16_t b);
q16_t q16_recip(q16_t a);

/* Square root, correctly rounded; a < 0 gives 0. q16_rsqrt(a) = 1/sqrt(a) within 1 ulp
 * (at most 256.0, for a = 2^-16); a <= 0 gives Q16_MAX. */
q16_t q16_sqrt(q16_t a);
q16_t q16_rsqrt(q16_t a);
/* floor(sqrt(n)) of an unsigned 64-bit integer, and the remainder n - r^2 in *rem unless
 * rem is NULL. */
uint32_t q16_isqrt64(uint64_t n, uint64_t *rem);

/* Trig on binary angles, within 2 ulp of the exact value (FXL_TRIG_TABLE_BITS >= 7; the
 * default 8 is within 0.75 ulp). sin(-a) = -sin(a), sin(half turn - a) = sin(a) and
 * |sin| <= 1 exactly. */
q16_t q16_sin(q16_angle_t a);
q16_t q16_cos(q16_angle_t a);
void  q16_sincos(q16_angle_t a, q16_t *s, q16_t *c);
/* atan2 in radians (Q16.16, in [-pi, pi]) within 4 ulp; atan2(0, 0) = 0. */
q16_t q16_atan2(q16_t y, q16_t x);
/* Radians (Q16.16) to binary angle (modulo one turn) and back (to [-pi, pi)). */
q16_angle_t q16_angle_from_rad(q16_t rad);
q16_t       q16_angle_to_rad(q16_angle_t a);

/* a + (b - a) * t, t in [0, 1], rounded once (saturates; b - a is formed in 64 bits). */
q16_t q16_lerp(q16_t a, q16_t b, q16_t t);

q16_t q16_abs(q16_t a);   /* saturates Q16_MIN to Q16_MAX */
q16_t q16_min(q16_t a, q16_t b);
q16_t q16_max(q16_t a, q16_t b);
q16_t q16_clamp(q16_t a, q16_t lo, q16_t hi);

/* 32x32 -> 64 signed multiply, the primitive under every product (FXL_MUL64 selects it). */
int64_t q16_mul64(int32_t a, int32_t b);
/* Round a 64-bit value with 16 fraction bits to q16 (nearest, ties away from zero),
 * saturating when it does not fit. */
q16_t q16_round64_sat(int64_t v);

#endif

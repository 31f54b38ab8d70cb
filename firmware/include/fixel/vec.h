/* vec3 and vec4 of Q16.16. Dot products accumulate exact 64-bit products and round once.
 * add, sub, neg and scale work per component and saturate to [Q16_MIN, Q16_MAX] (scale
 * rounds as q16_mul); they never wrap, whatever the input. */
#ifndef FIXEL_VEC_H
#define FIXEL_VEC_H

#include "fixel/q16.h"

typedef struct { q16_t x, y, z; } q16_vec3_t;
typedef struct { q16_t x, y, z, w; } q16_vec4_t;

q16_vec3_t q16_vec3(q16_t x, q16_t y, q16_t z);
q16_vec3_t q16_vec3_add(q16_vec3_t a, q16_vec3_t b);
q16_vec3_t q16_vec3_sub(q16_vec3_t a, q16_vec3_t b);
q16_vec3_t q16_vec3_scale(q16_vec3_t a, q16_t s);
q16_vec3_t q16_vec3_neg(q16_vec3_t a);                  /* -(-32768) saturates to Q16_MAX */
q16_t      q16_vec3_dot(q16_vec3_t a, q16_vec3_t b);   /* saturates */
q16_vec3_t q16_vec3_cross(q16_vec3_t a, q16_vec3_t b);
q16_t      q16_vec3_length(q16_vec3_t a);              /* exact for any input, saturates */
/* Unit vector within 2 ulp of length one; the zero vector stays zero. */
q16_vec3_t q16_vec3_normalize(q16_vec3_t a);
q16_vec3_t q16_vec3_lerp(q16_vec3_t a, q16_vec3_t b, q16_t t);
/* Reflection of v about unit normal n: v - 2 (n.v) n. */
q16_vec3_t q16_vec3_reflect(q16_vec3_t v, q16_vec3_t n);

q16_vec4_t q16_vec4(q16_t x, q16_t y, q16_t z, q16_t w);
q16_vec4_t q16_vec4_add(q16_vec4_t a, q16_vec4_t b);
q16_vec4_t q16_vec4_sub(q16_vec4_t a, q16_vec4_t b);
q16_vec4_t q16_vec4_scale(q16_vec4_t a, q16_t s);
q16_t      q16_vec4_dot(q16_vec4_t a, q16_vec4_t b);
q16_t      q16_vec4_length(q16_vec4_t a);
q16_vec4_t q16_vec4_normalize(q16_vec4_t a);

#endif

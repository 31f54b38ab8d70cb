/* Entry points of the math benchmark image (tests/bench/bench_math_target.c), called one at
 * a time by tests/bench/bench_math.py under unicorn. Pointer arguments point into scratch
 * memory that the counter fills. */
#ifndef BENCH_MATH_H
#define BENCH_MATH_H

#include "fixel/fixel.h"

/* q16_mat4_transform_vec4 takes and returns structs by value; this wrapper passes pointers
 * and the counter measures only the instructions inside q16_mat4_transform_vec4. */
void bench_q16_mat4_vec4(const q16_mat4_t *m, const q16_vec4_t *v, q16_vec4_t *out);

float bench_f_mul(float a, float b);
float bench_f_div(float a, float b);
float bench_f_sqrt(float a);
float bench_f_sin(float a);
void bench_f_mat4_vec4(const float *m, const float *v, float *out);
void bench_f_mat4_mul(float *out, const float *a, const float *b);

#endif

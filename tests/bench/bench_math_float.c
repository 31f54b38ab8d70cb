/* The same operations as the Q16.16 math, in single-precision float: the baseline for the
 * math benchmark. Built soft-float for Cortex-M0 (and M3), so each float operation is a
 * libgcc or newlib call, which is what a core without an FPU pays. Test code: never linked
 * into firmware. Matrices are column-major like q16_mat4_t. */
#include <math.h>
#include "bench_math.h"

float bench_f_mul(float a, float b) { return a * b; }
float bench_f_div(float a, float b) { return a / b; }
float bench_f_sqrt(float a) { return sqrtf(a); }
float bench_f_sin(float a) { return sinf(a); }

void bench_f_mat4_vec4(const float *m, const float *v, float *out)
{
    for (int r = 0; r < 4; r++)
        out[r] = m[r] * v[0] + m[4 + r] * v[1] + m[8 + r] * v[2] + m[12 + r] * v[3];
}

void bench_f_mat4_mul(float *out, const float *a, const float *b)
{
    float t[16];
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++)
            t[c * 4 + r] = a[r] * b[c * 4] + a[4 + r] * b[c * 4 + 1] + a[8 + r] * b[c * 4 + 2]
                         + a[12 + r] * b[c * 4 + 3];
    for (int i = 0; i < 16; i++)
        out[i] = t[i];
}

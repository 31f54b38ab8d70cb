/* The math benchmark image: every measured function is referenced from a table that main()
 * reads, so --gc-sections keeps it. Nothing runs on a board: tests/bench/bench_math.py loads
 * the ELF into unicorn and calls the functions one by one. */
#include "bench_math.h"

void bench_q16_mat4_vec4(const q16_mat4_t *m, const q16_vec4_t *v, q16_vec4_t *out)
{
    *out = q16_mat4_transform_vec4(m, *v);
}


/* Typed pointers to every measured function, so that they are kept; the counter calls
 * them by name. */
static const volatile struct {
    q16_t (*mul)(q16_t, q16_t), (*div)(q16_t, q16_t), (*sqrt)(q16_t);
    q16_t (*sin)(q16_angle_t);
    void (*mat4_mul)(q16_mat4_t *, const q16_mat4_t *, const q16_mat4_t *);
    void (*mat4_vec4)(const q16_mat4_t *, const q16_vec4_t *, q16_vec4_t *);
    float (*f_mul)(float, float), (*f_div)(float, float), (*f_sqrt)(float), (*f_sin)(float);
    void (*f_mat4_vec4)(const float *, const float *, float *);
    void (*f_mat4_mul)(float *, const float *, const float *);
} bench_math_table = {
    q16_mul, q16_div, q16_sqrt, q16_sin, q16_mat4_mul, bench_q16_mat4_vec4,
    bench_f_mul, bench_f_div, bench_f_sqrt, bench_f_sin, bench_f_mat4_vec4, bench_f_mat4_mul,
};

int main(void)
{
    return bench_math_table.mul != 0 && bench_math_table.f_mat4_mul != 0 && bench_math_table.div
        && bench_math_table.sqrt && bench_math_table.sin && bench_math_table.mat4_mul
        && bench_math_table.mat4_vec4 && bench_math_table.f_mul && bench_math_table.f_div
        && bench_math_table.f_sqrt && bench_math_table.f_sin && bench_math_table.f_mat4_vec4;
}

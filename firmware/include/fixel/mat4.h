/* 4x4 Q16.16 matrices: column-major storage, column vectors (p' = M p).
 * Element (row r, column c) is m[c * 4 + r]; the translation is m[12], m[13], m[14].
 * A matrix-vector product sums its four exact 64-bit products before one rounding shift.
 *
 * RANGE: every function here is exact to its stated rounding for matrix entries with
 * |m| < 16384.0 (2^30 raw) and any q16 vector: four products of at most 2^30 * 2^31 sum
 * below 2^63. Products and transforms then equal the correctly rounded sum (ties away from
 * zero), saturated to the q16 range when the result itself does not fit. Outside that
 * range the behaviour stays defined but the value is meaningless. Inverses need the same
 * range and report -1 when the inverse is singular or has an entry that does not fit. */
#ifndef FIXEL_MAT4_H
#define FIXEL_MAT4_H

#include "fixel/vec.h"

typedef struct { q16_t m[16]; } q16_mat4_t;

#define Q16_M(mat, row, col) ((mat).m[(col) * 4 + (row)])

void q16_mat4_identity(q16_mat4_t *out);
/* out = a * b (b acts first). out may alias a or b. */
void q16_mat4_mul(q16_mat4_t *out, const q16_mat4_t *a, const q16_mat4_t *b);
void q16_mat4_translate(q16_mat4_t *out, q16_t x, q16_t y, q16_t z);
void q16_mat4_scale(q16_mat4_t *out, q16_t x, q16_t y, q16_t z);
void q16_mat4_rotate_x(q16_mat4_t *out, q16_angle_t a);
void q16_mat4_rotate_y(q16_mat4_t *out, q16_angle_t a);
void q16_mat4_rotate_z(q16_mat4_t *out, q16_angle_t a);
/* Rotation by angle a about axis (need not be unit; zero axis gives identity). */
void q16_mat4_rotate_axis(q16_mat4_t *out, q16_vec3_t axis, q16_angle_t a);

/* View matrix as gluLookAt. Returns 0, or -1 when eye == target or up is parallel to the
 * view direction (out is then identity). eye and target within +-16384 (their difference
 * must not wrap); up may have any length. */
int  q16_mat4_look_at(q16_mat4_t *out, q16_vec3_t eye, q16_vec3_t target, q16_vec3_t up);
/* Projection as gluPerspective / glOrtho: GL clip space, near maps to z_ndc = -1 and far to +1.
 * Return 0, or -1 (out = identity) on invalid arguments (perspective: fovy not in (0, half
 * turn), aspect <= 0, near <= 0, far <= near; ortho: zero or negative extents) or when an
 * element does not fit q16 (perspective: also when cot(fovy / 2) / aspect rounds to 0,
 * which a fovy within ~2^-16 rad of the half turn does). Every element is computed from the raw arguments in 64 bits and
 * rounded once, so any near:far ratio that fits q16 (1:10^5 and beyond) builds. */
int  q16_mat4_perspective(q16_mat4_t *out, q16_angle_t fovy, q16_t aspect, q16_t znear, q16_t zfar);
int  q16_mat4_ortho(q16_mat4_t *out, q16_t left, q16_t right, q16_t bottom, q16_t top,
                    q16_t znear, q16_t zfar);

void q16_mat4_transpose(q16_mat4_t *out, const q16_mat4_t *a);
/* Inverse of an affine matrix (last row 0 0 0 1). Returns -1 if the 3x3 part is singular. */
int  q16_mat4_inverse_affine(q16_mat4_t *out, const q16_mat4_t *a);
/* General inverse; returns -1 (out = identity) when singular or not representable. */
int  q16_mat4_inverse(q16_mat4_t *out, const q16_mat4_t *a);
/* Normal matrix: inverse transpose of the upper 3x3, in the upper 3x3 of out (rest identity).
 * Returns -1 when singular. */
int  q16_mat4_normal_matrix(q16_mat4_t *out, const q16_mat4_t *a);

q16_vec3_t q16_mat4_transform_point(const q16_mat4_t *m, q16_vec3_t p);  /* w = 1, no divide */
q16_vec3_t q16_mat4_transform_dir(const q16_mat4_t *m, q16_vec3_t d);    /* w = 0 */
q16_vec4_t q16_mat4_transform_vec4(const q16_mat4_t *m, q16_vec4_t v);
/* Point with w = 1 to homogeneous clip coordinates (all four rows). */
q16_vec4_t q16_mat4_transform_point4(const q16_mat4_t *m, q16_vec3_t p);

/* Re-orthonormalize the upper 3x3 rotation (Gram-Schmidt on columns, x then y; z = x cross y).
 * Afterwards max|R^T R - I| is a few ulp. */
void q16_mat4_orthonormalize(q16_mat4_t *m);

#endif

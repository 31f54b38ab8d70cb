/* Unit quaternions of Q16.16 for rotations: q = w + xi + yj + zk. */
#ifndef FIXEL_QUAT_H
#define FIXEL_QUAT_H

#include "fixel/mat4.h"

typedef struct { q16_t w, x, y, z; } q16_quat_t;

q16_quat_t q16_quat_identity(void);
q16_quat_t q16_quat_from_axis_angle(q16_vec3_t axis, q16_angle_t a);
q16_quat_t q16_quat_mul(q16_quat_t a, q16_quat_t b);    /* a then... : a * b, b acts first */
q16_quat_t q16_quat_conjugate(q16_quat_t q);                /* -(-32768) saturates to Q16_MAX */
q16_quat_t q16_quat_normalize(q16_quat_t q);                /* zero gives identity */
/* q must be unit; v within +-8192 (2 (u x v) must fit). Saturates beyond that. */
q16_vec3_t q16_quat_rotate(q16_quat_t q, q16_vec3_t v);
/* a and b unit; t = 0 gives a and 1 gives b or -b (the same rotation), within 2 ulp. For t
 * outside [0, 1] slerp extrapolates along the arc at the same angular speed; nlerp
 * extrapolates too, but not at constant speed. */
q16_quat_t q16_quat_nlerp(q16_quat_t a, q16_quat_t b, q16_t t);   /* shortest arc */
q16_quat_t q16_quat_slerp(q16_quat_t a, q16_quat_t b, q16_t t);   /* shortest arc */
void       q16_quat_to_mat4(q16_mat4_t *out, q16_quat_t q);       /* q unit */
q16_quat_t q16_quat_from_mat4(const q16_mat4_t *m);                /* upper 3x3 rotation */
/* slerp falls back to nlerp when the inputs are within ~1.8 degrees (cos >= 0.9995). */

#endif

/* Rays of Q16.16 and their intersections with planes, spheres and triangles.
 *
 * A ray is r(t) = o + t d for t >= 0; d need not be unit (t is in units of |d|).
 * Every product is exact in 64 bits; each function says where it rounds.
 *
 * Ranges (what the overflow analysis assumes; outside them a function reports a miss, it
 * never wraps): components of o, of plane points and of triangle vertices have |x| < 16384,
 * and a triangle's vertices lie within 8192 of o on every axis; components of d and of a
 * plane normal have |x| < 16384.
 */
#ifndef FIXEL_RAY_H
#define FIXEL_RAY_H

#include "fixel/vec.h"

typedef struct { q16_vec3_t o, d; } q16_ray_t;

/* FXL_RAY_PARALLEL_K: a plane is "parallel" (no hit) when |n.d| <= K * e, where
 * e = 2^-17 (|n|_1 + |d|_1) bounds how much rounding n and d to Q16.16 (half an ulp per
 * component) can move n.d. Below that the sign and size of n.d are noise; above it the
 * relative error of t that input rounding can cause is at most 1/K. Default 16 (6.25 %). */
#ifndef FXL_RAY_PARALLEL_K
#define FXL_RAY_PARALLEL_K 16
#endif

/* *out = num / den as q16 (round to nearest, ties away from zero) for two 64-bit integers
 * with the same scale (Q32 / Q32, Q16 / Q16, ...). Returns 0 when den is 0 or the quotient
 * is not representable (|q| >= 32768); *out is then unchanged. */
int q16_ratio64(int64_t num, int64_t den, q16_t *out);

/* o + t d, each component rounded once and saturated. */
q16_vec3_t q16_ray_at(const q16_ray_t *r, q16_t t);

/* Plane through p0 with normal n (any length). Returns 1 and *t (t >= 0, rounded to
 * nearest from the exact quotient of the inputs) on a hit; 0 when the ray is parallel
 * within the tolerance above, the plane is behind the origin, or t is not representable
 * (t >= 32768). *t is written only on a hit. */
int q16_ray_plane(const q16_ray_t *r, q16_vec3_t n, q16_vec3_t p0, q16_t *t);

/* Conservative sphere test for early rejection: returns 0 only when the ray certainly
 * misses the sphere (centre c, radius) or the sphere lies wholly behind the origin.
 * On 1, *t_near (may be NULL) is a lower bound >= 0 of the t where the ray enters it,
 * so an object whose *t_near exceeds the nearest hit so far can be skipped. */
int q16_ray_sphere(const q16_ray_t *r, q16_vec3_t c, q16_t radius, q16_t *t_near);

/* Per-ray constants of the watertight triangle test (Woop, Benthin and Wald 2013):
 * the dominant axis of d becomes z and x, y are sheared so that the ray is the z axis. */
typedef struct {
    q16_vec3_t o;
    int32_t sx, sy;     /* d[kx] / d[kz], d[ky] / d[kz] with 30 fraction bits, |s| <= 1 */
    q16_t  dz;          /* d[kz], nonzero once prepared */
    uint8_t kx, ky, kz;
    uint8_t valid;      /* 0 when d is the zero vector: every test misses */
} q16_ray_prep_t;

void q16_ray_prepare(q16_ray_prep_t *p, const q16_ray_t *r);

typedef enum {
    Q16_RAY_CULL_NONE = 0,   /* both faces hit */
    Q16_RAY_CULL_BACK = 1,   /* only faces counter-clockwise as seen from the origin */
    Q16_RAY_CULL_FRONT = 2   /* only clockwise faces */
} q16_ray_cull_t;

typedef struct {
    q16_t t;              /* ray parameter of the hit */
    q16_t b0, b1, b2;     /* barycentrics of a, b, c; b0 + b1 + b2 == Q16_ONE exactly */
    uint8_t front;        /* 1 when the face is counter-clockwise seen from the origin */
} q16_ray_hit_t;

/* Triangle a, b, c. Returns 1 and fills *hit when the ray hits it with 0 <= t < t_max and
 * the face is not culled; 0 otherwise. Watertight: the edge functions are exact 64-bit
 * products of the sheared vertices, so a ray through a shared edge of two triangles hits
 * at least one of them and a ray through the inside of a mesh never falls through a crack.
 * Zero-area triangles and triangles seen edge-on never hit. t is rounded to nearest from
 * a quotient kept to 29 significant bits. */
int q16_ray_triangle(const q16_ray_prep_t *p, q16_vec3_t a, q16_vec3_t b, q16_vec3_t c,
                     q16_ray_cull_t cull, q16_t t_max, q16_ray_hit_t *hit);

#endif

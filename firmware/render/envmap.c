/* Sphere-map environment mapping (GL_SPHERE_MAP texture generation).
 *
 * For a vertex at eye-space position p with unit eye-space normal n, the view vector is
 * e = p / |p| (from the eye, at the origin, towards the vertex), its reflection
 * r = e - 2 (n.e) n (q16_vec3_reflect), and with m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2)
 *     u = 1/2 + rx / m,   v = 1/2 - ry / m
 * (v = 0 is the top texel row, so the map is stored as photographed: up is up). Since
 * rx^2 + ry^2 <= m^2 / 4, u and v lie in [0, 1]. */
#include <stddef.h>
#include "fixel/render.h"
#include "fixel/ray.h"

void fxl_envmap_sphere_uv(q16_vec3_t eye_pos, q16_vec3_t eye_normal, q16_t *u, q16_t *v)
{
    q16_vec3_t e = q16_vec3_normalize(eye_pos), r;
    int64_t zp, s2;
    uint64_t sq;
    q16_t m, fu, fv;
    if (e.x == 0 && e.y == 0 && e.z == 0)
        e = q16_vec3(0, 0, -Q16_ONE);   /* vertex at the eye: look straight ahead */
    r = q16_vec3_reflect(e, eye_normal);
    zp = (int64_t)r.z + Q16_ONE;
    /* |r| <= about 1 (unit e, unit n): squares below 2^34 in Q32, the sum below 2^36. */
    s2 = q16_mul64(r.x, r.x) + q16_mul64(r.y, r.y) + (int64_t)zp * zp;
    /* The square root of a Q32 value is Q16, so m = 2 sqrt(s2) is isqrt(4 s2) in Q16
     * (truncated: under one ulp). */
    sq = q16_isqrt64((uint64_t)s2 * 4u, NULL);
    m = (q16_t)sq;
    if (m == 0 || !q16_ratio64(r.x, m, &fu) || !q16_ratio64(r.y, m, &fv)) {
        /* r = (0, 0, -1): straight back, the rim of the map */
        *u = Q16_ONE;
        *v = Q16_HALF;
        return;
    }
    *u = q16_clamp(Q16_HALF + fu, 0, Q16_ONE);
    *v = q16_clamp(Q16_HALF - fv, 0, Q16_ONE);
}

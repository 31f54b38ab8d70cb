/* Picking: which object, triangle and point of a scene a screen pixel shows.
 *
 * The ray is built from the inverse of the camera's view-projection: the pixel's NDC point
 * on the near plane (z_ndc = -1) is the origin, and the direction runs towards its point at
 * z_ndc = 0, formed from exact homogeneous products so that neither the far plane's poorly
 * conditioned w nor the short distance between the two points costs precision. The ray is
 * then taken into each object's space (inverse of the model matrix), so the mesh is read
 * as stored, with no second copy; skinned objects are skinned vertex by vertex.
 *
 * The nearest hit wins, as with a depth test; faces are culled as the object's material
 * culls them (none when it has no material); hits beyond the far plane do not count.
 * Objects whose bounding sphere the ray misses, or enters only beyond the nearest hit so
 * far, are skipped without looking at their triangles (unless FXL_PICK_NO_SPHERE). */
#ifndef FIXEL_PICK_H
#define FIXEL_PICK_H

#include "fixel/render.h"
#include "fixel/ray.h"

typedef struct {
    int32_t    object;     /* index into scene->objects, -1 for no hit */
    uint32_t   triangle;   /* triangle index in the object's mesh */
    q16_t      b0, b1, b2; /* barycentrics of the triangle's vertices 0, 1, 2 (sum one) */
    q16_t      t;          /* distance from the near plane along the ray, world units */
    q16_t      depth;      /* eye-space depth of the hit (-z_eye), world units */
    q16_vec3_t point;      /* world position of the hit */
} fxl_pick_hit_t;

/* Options (flags) */
#define FXL_PICK_NO_SPHERE 1u   /* test every triangle (for measurement) */

/* The world-space ray through screen point (sx, sy), in pixels with 16 fraction bits
 * (the centre of pixel (x, y) is ((x << 16) + 0x8000, (y << 16) + 0x8000)), on a target of
 * width x height. o lies on the near plane; d has length FXL_PICK_DIR_LEN world units
 * (within rounding), long enough to keep its direction precise in the space of an object
 * scaled up to about 100 times. Returns FXL_OK, or FXL_ERR_ARG when the view-projection
 * is singular or the point is not representable. */
#define FXL_PICK_DIR_LEN 16
int fxl_pick_ray(const fxl_camera_t *cam, uint16_t width, uint16_t height, q16_t sx, q16_t sy,
                 q16_ray_t *ray);

/* Nearest hit at the centre of pixel (x, y). Returns FXL_OK (hit->object is -1 when
 * nothing is hit) or FXL_ERR_ARG (NULL, empty target, pixel outside it, singular camera).
 * Computes the inverse view-projection and every object's inverse model matrix on the
 * way; to pick many pixels of one scene, prepare once with fxl_pick_prepare. */
int fxl_pick(const fxl_scene_t *scene, uint16_t width, uint16_t height, int x, int y,
             uint32_t flags, fxl_pick_hit_t *hit);

/* Per-object state of a prepared pick: the inverse model matrix. */
typedef struct {
    q16_mat4_t inv;
    uint8_t    ok;         /* 0: the model matrix is singular, the object is never hit */
    uint8_t    mirrored;   /* the model matrix flips the winding */
} fxl_pick_obj_t;

typedef struct {
    const fxl_scene_t *scene;
    uint16_t width, height;
    q16_mat4_t vp, inv_vp;
    fxl_pick_obj_t *objs;  /* caller memory, scene->object_count entries */
} fxl_pick_ctx_t;

/* Prepares picking of scene on a width x height target with objs (object_count entries,
 * caller memory). The scene must not change while the context is used (matrices, meshes).
 * Returns FXL_OK or FXL_ERR_ARG (NULL, empty target, singular camera). */
int fxl_pick_prepare(fxl_pick_ctx_t *ctx, const fxl_scene_t *scene, uint16_t width,
                     uint16_t height, fxl_pick_obj_t *objs);
/* As fxl_pick, with the prepared context. */
int fxl_pick_at(const fxl_pick_ctx_t *ctx, int x, int y, uint32_t flags, fxl_pick_hit_t *hit);

#endif

/* Linear blend skinning and bone hierarchies in Q16.16.
 *
 * A skinned vertex is p' = sum_i w_i M_i p over up to four bones, where M_i is the skin
 * matrix of bone i (its posed transform times the inverse of its bind transform) and the
 * weights sum to exactly one in fixed point. Normals use the linear part of the same
 * blended matrix, then are renormalized.
 *
 * A skeleton is a parent index per bone (-1 for a root); fxl_skel_init checks it (range,
 * cycles) and orders the bones root to leaf once, so composing a frame is one pass.
 */
#ifndef FIXEL_SKIN_H
#define FIXEL_SKIN_H

#include "fixel/quat.h"

/* FXL_SKIN_MAX_BONES: bones per skeleton, 1..127 (parent indices are int8_t). Costs
 * 2 bytes per bone in each fxl_skeleton_t and in the stack of fxl_skel_init. */
#ifndef FXL_SKIN_MAX_BONES
#define FXL_SKIN_MAX_BONES 32
#endif
#if FXL_SKIN_MAX_BONES < 1 || FXL_SKIN_MAX_BONES > 127
#error "FXL_SKIN_MAX_BONES must be 1..127"
#endif

/* FXL_SKINNING: the renderer's and the picker's skinned-object path.
 *   1 (default) objects with a skin are blended vertex by vertex as they are transformed;
 *   0 the path is compiled out (no skinning code in a renderer build) and an object with a
 *     skin is refused by fxl_render_frame (FXL_ERR_ARG) and never hit by fxl_pick.
 * The functions below stay available either way. */
#ifndef FXL_SKINNING
#define FXL_SKINNING 1
#endif
#if FXL_SKINNING != 0 && FXL_SKINNING != 1
#error "FXL_SKINNING must be 0 or 1"
#endif

#define FXL_SKIN_INFLUENCES 4

/* Status codes (distinct from the renderer's). */
#define FXL_SKIN_OK            0
#define FXL_SKIN_ERR_ARG     -20   /* NULL pointer or zero count */
#define FXL_SKIN_ERR_WEIGHTS -21   /* weights do not sum to one (beyond rounding) or are all 0 */
#define FXL_SKIN_ERR_BONE    -22   /* a bone index with nonzero weight is >= the bone count */
#define FXL_SKIN_ERR_PARENT  -23   /* a parent index is not -1 and not a bone of the skeleton */
#define FXL_SKIN_ERR_CYCLE   -24   /* following parents from some bone never reaches a root */
#define FXL_SKIN_ERR_COUNT   -25   /* more bones than FXL_SKIN_MAX_BONES */
const char *fxl_skin_status_str(int status);

/* Normalized influences of one vertex: bone[0] carries the largest weight, which is not
 * stored but implied, 65536 - w[0] - w[1] - w[2], so the sum is one by construction.
 * Unused slots have weight 0 (and bone 0). count is 1..4, the slots in use (0 counts as 1):
 * the weights and bones of the slots past it are never read. */
typedef struct {
    uint8_t  bone[FXL_SKIN_INFLUENCES];
    uint16_t w[FXL_SKIN_INFLUENCES - 1];   /* Q0.16 weights of bone[1..3], each <= 0.5 */
    uint8_t  count;
    uint8_t  pad;
} fxl_skin_weights_t;

/* Loads one vertex's four (bone, weight) pairs. Weights are unsigned normalized integers:
 * 255 (u8) or 65535 (u16) is one. The sum must be one within 2 (rounding of four weights);
 * it is then renormalized so that the fixed-point weights sum to exactly 65536 / 65536.
 * A bone index >= bone_count is an error when its weight is nonzero. Returns FXL_SKIN_OK,
 * FXL_SKIN_ERR_WEIGHTS or FXL_SKIN_ERR_BONE (out is then unchanged). */
int fxl_skin_load_u8(fxl_skin_weights_t *out, const uint8_t bone[4], const uint8_t w[4],
                     uint8_t bone_count);
int fxl_skin_load_u16(fxl_skin_weights_t *out, const uint8_t bone[4], const uint16_t w[4],
                      uint8_t bone_count);
/* The Q0.16 weight of slot k (0..3) as stored, bone[0]'s implied weight included; 0 for a
 * slot past count. */
uint32_t fxl_skin_weight(const fxl_skin_weights_t *w, unsigned k);

/* Blended matrix sum_i w_i M_i: each entry is one sum of exact 64-bit products, rounded
 * once. Only the upper 3x4 is blended; the last row is 0 0 0 1. */
void fxl_skin_blend(q16_mat4_t *out, const q16_mat4_t *bones, const fxl_skin_weights_t *w);
/* Skinned position, and (when n and n_out are not NULL) the normal through the linear part
 * of the blended matrix, renormalized. One bone skips the blend. */
q16_vec3_t fxl_skin_vertex(const q16_mat4_t *bones, const fxl_skin_weights_t *w, q16_vec3_t p,
                           const q16_vec3_t *n, q16_vec3_t *n_out);
/* As fxl_skin_vertex, but the normal is left as the linear part makes it (not unit): for a
 * caller that normalizes anyway, as the renderer does after its normal matrix. */
q16_vec3_t fxl_skin_vertex_raw(const q16_mat4_t *bones, const fxl_skin_weights_t *w,
                               q16_vec3_t p, const q16_vec3_t *n, q16_vec3_t *n_out);

/* What the renderer needs to skin a mesh as it transforms it: one weights entry per mesh
 * vertex and the current skin matrices (bone_count of them). */
typedef struct {
    const fxl_skin_weights_t *weights;
    const q16_mat4_t         *bones;
    uint16_t                  vertex_count;
    uint8_t                   bone_count;
} fxl_skin_t;

/* Checks that every weights entry names bones < bone_count in the slots in use and that
 * their stored weights leave bone[0] a weight of 0 or more. Returns FXL_SKIN_OK or
 * FXL_SKIN_ERR_BONE / FXL_SKIN_ERR_WEIGHTS / FXL_SKIN_ERR_ARG. */
int fxl_skin_check(const fxl_skin_t *skin);

/* ---------------------------------------------------------------- bone hierarchy */
/* A local pose: rotation then translation, relative to the parent bone. */
typedef struct {
    q16_quat_t rot;
    q16_vec3_t pos;
} fxl_pose_t;

typedef struct {
    const int8_t     *parent;     /* count entries: -1 root, else the parent's index */
    const q16_mat4_t *inv_bind;   /* count entries, or NULL for identity */
    uint8_t count;
    uint8_t order[FXL_SKIN_MAX_BONES];   /* root to leaf */
} fxl_skeleton_t;

/* Checks the hierarchy and orders it. Returns FXL_SKIN_OK, FXL_SKIN_ERR_ARG,
 * FXL_SKIN_ERR_COUNT, FXL_SKIN_ERR_PARENT or FXL_SKIN_ERR_CYCLE. */
int fxl_skel_init(fxl_skeleton_t *s, const int8_t *parent, uint8_t count,
                  const q16_mat4_t *inv_bind);

/* Local pose to matrix: T(pos) R(rot). A rot further from unit length than rounding each
 * component of a unit quaternion to Q16.16 explains (|rot|^2 outside 1 - 2^-15 .. 1 + 2^-15
 * + 2^-32) is normalized first; any other rot is used exactly as given. */
void fxl_pose_to_mat4(q16_mat4_t *out, const fxl_pose_t *pose);

/* One frame: world[i] = world[parent[i]] * local_i (root to leaf), and
 * skin[i] = world[i] * inv_bind[i]. world may be NULL when only the skin matrices are
 * wanted, and then skin holds the world matrices until the last step. */
void fxl_skel_compose(const fxl_skeleton_t *s, const fxl_pose_t *local, q16_mat4_t *world,
                      q16_mat4_t *skin);

#endif

/* Skinned animation and picking over the wire: the device side of messages 0x50-0x5F,
 * plugged into the device loop as an extra handler range.
 *
 *   static fxl_app_anim_t anim;                    // FXL_APP_ANIM_* below size it
 *   fxl_app_anim_attach(&anim, &app);              // after fxl_app_init
 *
 * Messages (payloads little-endian; q16 values are int32; a field given as 0 is reserved and
 * must be 0, or the request is refused with PROTO_E_ARG naming it, nothing applied):
 *   0x50 SET_SKELETON  u16 object, u8 bone_count (1..FXL_SKIN_MAX_BONES), u8 0,
 *                      bone_count x i8 parent (-1 = root). Checked at once: a parent out of
 *                      range or a cycle is an ERROR reply (PROTO_E_ARG, the reason in the
 *                      text). Resets the bind matrices and poses to identity and forgets the
 *                      weights: the object draws rigid until its weights are complete.
 *   0x51 SET_BIND      u16 object, u8 first, u8 count, count x 12 q16: inverse bind matrix
 *                      of bones first.., upper 3x4 in column-major order (m[0..2], m[4..6],
 *                      m[8..10], m[12..14]).
 *   0x52 SET_WEIGHTS   u16 object, u8 format (0: u8 weights, 255 = one; 1: u16, 65535 =
 *                      one), u8 0, u16 first vertex, u16 count, count x (u8 bone[4], then
 *                      4 weights of the format). Each vertex is checked and normalized
 *                      (fxl_skin_load_u8/u16): weights not summing to one within rounding,
 *                      or a bone index >= bone_count with nonzero weight, is an ERROR reply
 *                      naming the vertex. When vertices 0..n-1 of the object's n-vertex mesh
 *                      are loaded, the object is drawn skinned.
 *   0x53 SET_BONES     u16 object, u8 first, u8 count, u8 mode, u8 0, u8 0, u8 0, then
 *                      mode 0: count x (quat w x y z, translation x y z: 7 q16) local poses;
 *                      composed root to leaf when the message holds the last bone. Each
 *                      rotation must be unit within 1 % (|q|^2 within 2 %); one further from
 *                      unit than Q16.16 rounding explains is normalized as it is composed
 *                      (fxl_pose_to_mat4), so the bone turns and does not scale;
 *                      mode 1: count x 12 q16: skin matrices as SET_BIND, used as given.
 *   0x54 PICK          u16 x, u16 y, u32 flags (0, or 1 = no bounding-sphere rejection)
 *                      -> reply 0xD4: i16 object id (-1: nothing), u16 0, u32 triangle,
 *                      q16 b0, b1, b2, q16 t (world units from the near plane), q16 depth
 *                      (eye space), q16 point x, y, z: 40 bytes.
 * A skinned object's skeleton and weights live here, not in the mesh store (RESET and a
 * restart forget them with the rest of the scene); the skinned positions are computed as
 * the renderer transforms the mesh, into its post-transform buffer. They belong to the mesh
 * the object had at SET_SKELETON: SET_OBJECT onto another mesh draws and picks it rigid (and
 * SET_WEIGHTS wants a new SET_SKELETON) until it is bound to that mesh again; a new
 * SET_SKELETON replaces the object's skeleton whatever mesh it was for. */
#ifndef FIXEL_APP_ANIM_H
#define FIXEL_APP_ANIM_H

#include "fixel/app.h"
#include "fixel/pick.h"
#include "fixel/skin.h"

#define PROTO_SET_SKELETON  0x50u
#define PROTO_SET_BIND      0x51u
#define PROTO_SET_WEIGHTS   0x52u
#define PROTO_SET_BONES     0x53u
#define PROTO_PICK          0x54u
#define PROTO_PICK_REPLY    (PROTO_PICK | PROTO_REPLY)
#define PROTO_PICK_REPLY_BYTES 40u

/* FXL_APP_ANIM_SKINS: skinned objects at once (1..8, default 2). Each costs about
 * 150 bytes per bone (FXL_SKIN_MAX_BONES) plus 12 bytes per vertex below. */
#ifndef FXL_APP_ANIM_SKINS
#define FXL_APP_ANIM_SKINS 2
#endif
/* FXL_APP_ANIM_VERTS: vertices of a skinned object's mesh (default 1024). */
#ifndef FXL_APP_ANIM_VERTS
#define FXL_APP_ANIM_VERTS 1024
#endif
#if FXL_APP_ANIM_SKINS < 1 || FXL_APP_ANIM_SKINS > 8
#error "FXL_APP_ANIM_SKINS must be 1..8"
#endif

typedef struct {
    uint8_t  used;
    uint8_t  bone_count;
    uint16_t object_id;
    uint16_t weights_loaded;   /* vertices 0 .. weights_loaded-1 hold checked weights */
    uint16_t mesh_id;          /* the object's mesh at SET_SKELETON: the slot holds the skin of
                                * the object with that mesh (bound to another, it is rigid) */
    uint32_t scene_gen;        /* the loop's scene_gen at SET_SKELETON: a reset voids the slot */
    int8_t   parent[FXL_SKIN_MAX_BONES];
    fxl_skeleton_t skel;
    q16_mat4_t inv_bind[FXL_SKIN_MAX_BONES];
    fxl_pose_t pose[FXL_SKIN_MAX_BONES];
    q16_mat4_t bones[FXL_SKIN_MAX_BONES];     /* skin matrices of the current pose */
    fxl_skin_weights_t weights[FXL_APP_ANIM_VERTS];
    fxl_skin_t skin;
} fxl_app_skin_slot_t;

typedef struct fxl_app_anim {
    fxl_app_skin_slot_t slot[FXL_APP_ANIM_SKINS];
    char msg[PROTO_MAX_MSG + 1];   /* text of the last ERROR reply */
} fxl_app_anim_t;

/* Registers the handler of 0x50..0x5F with the loop (PROTO_FEAT_ANIM in HELLO_INFO).
 * Returns fxl_app_add_handler's status. */
int fxl_app_anim_attach(fxl_app_anim_t *anim, fxl_app_t *app);

/* The handler itself (for loops that dispatch on their own). */
proto_err_t fxl_app_anim_handler(void *user, fxl_app_t *app, const proto_header_t *h,
                                 const uint8_t *payload, fxl_app_reply_t *reply);

/* Picking of the device's current scene at pixel (x, y) (what PICK answers): hit->object is
 * the object id, or -1. Uses the loop's draw list as scratch (it is rebuilt every frame).
 * Returns FXL_OK or FXL_ERR_ARG (pixel outside the panel, no valid camera). */
int fxl_app_pick(fxl_app_t *app, const fxl_app_anim_t *anim, int x, int y, uint32_t flags,
                 fxl_pick_hit_t *hit);
/* The skin of object_id when it is complete (skeleton, poses and every vertex's weights for
 * its current mesh), else NULL. */
const fxl_skin_t *fxl_app_anim_skin(const fxl_app_anim_t *anim, const fxl_app_t *app,
                                    uint16_t object_id);

#endif

/* Keyframed bone animation: per bone a track of (time, rotation, translation) keys,
 * sampled with nlerp or slerp for the rotation and lerp for the translation. */
#ifndef FIXEL_ANIM_H
#define FIXEL_ANIM_H

#include "fixel/skin.h"

typedef struct {
    q16_t      time;   /* seconds, strictly increasing within a track */
    q16_quat_t rot;    /* unit */
    q16_vec3_t pos;
} fxl_key_t;

typedef struct {
    const fxl_key_t *keys;
    uint16_t count;    /* 0: the bone keeps its rest pose (identity) */
} fxl_track_t;

typedef enum {
    FXL_INTERP_NLERP = 0,  /* normalized lerp: cheap, nearly constant speed for small steps */
    FXL_INTERP_SLERP = 1,  /* constant angular speed */
    FXL_INTERP_STEP  = 2   /* the previous key */
} fxl_interp_t;

/* Pose of one track at time (clamped to the first and last key). */
void fxl_track_sample(const fxl_track_t *track, q16_t time, fxl_interp_t mode, fxl_pose_t *out);
/* Poses of count tracks at time. */
void fxl_anim_sample(const fxl_track_t *tracks, uint8_t count, q16_t time, fxl_interp_t mode,
                     fxl_pose_t *out);
/* Time of frame number frame at dt seconds per frame in a loop of duration seconds:
 * (frame * dt) mod duration, computed exactly in integers, so it never drifts however long
 * the loop runs. duration <= 0 gives 0. */
q16_t fxl_anim_loop_time(uint32_t frame, q16_t dt, q16_t duration);
/* Checks a track: keys strictly increasing in time. Returns FXL_SKIN_OK or FXL_SKIN_ERR_ARG. */
int fxl_track_check(const fxl_track_t *track);

#endif

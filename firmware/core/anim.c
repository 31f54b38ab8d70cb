/* Keyframe sampling (see anim.h). */
#include "fixel/anim.h"
#include "q16_internal.h"

void fxl_track_sample(const fxl_track_t *track, q16_t time, fxl_interp_t mode, fxl_pose_t *out)
{
    const fxl_key_t *k = track->keys;
    uint16_t n = track->count, lo, hi;
    q16_t f;
    if (n == 0) {
        out->rot = q16_quat_identity();
        out->pos = q16_vec3(0, 0, 0);
        return;
    }
    if (n == 1 || time <= k[0].time) {
        out->rot = k[0].rot;
        out->pos = k[0].pos;
        return;
    }
    if (time >= k[n - 1].time) {
        out->rot = k[n - 1].rot;
        out->pos = k[n - 1].pos;
        return;
    }
    /* Binary search for k[lo].time <= time < k[hi].time, hi = lo + 1. */
    lo = 0;
    hi = (uint16_t)(n - 1);
    while (hi - lo > 1) {
        uint16_t mid = (uint16_t)((lo + hi) / 2);
        if (k[mid].time <= time)
            lo = mid;
        else
            hi = mid;
    }
    if (mode == FXL_INTERP_STEP) {
        out->rot = k[lo].rot;
        out->pos = k[lo].pos;
        return;
    }
    /* The fraction is in [0, 1]. Both differences are formed in 64 bits: keys at -20000 and
     * 20000 s are 40000 s apart, more than q16 holds, and a saturated span skews f. */
    fxl__div_round(fxl__shl64((int64_t)time - k[lo].time, 16),
                   (int64_t)k[hi].time - k[lo].time, &f);   /* 0 < span < 2^32 */
    out->rot = mode == FXL_INTERP_SLERP ? q16_quat_slerp(k[lo].rot, k[hi].rot, f)
                                        : q16_quat_nlerp(k[lo].rot, k[hi].rot, f);
    out->pos = q16_vec3_lerp(k[lo].pos, k[hi].pos, f);
}

void fxl_anim_sample(const fxl_track_t *tracks, uint8_t count, q16_t time, fxl_interp_t mode,
                     fxl_pose_t *out)
{
    unsigned i;
    for (i = 0; i < count; i++)
        fxl_track_sample(&tracks[i], time, mode, &out[i]);
}

q16_t fxl_anim_loop_time(uint32_t frame, q16_t dt, q16_t duration)
{
    uint64_t t;
    if (duration <= 0 || dt <= 0)
        return 0;
    t = (uint64_t)frame * (uint32_t)dt;   /* < 2^63: no wrap */
    return (q16_t)(t % (uint32_t)duration);
}

int fxl_track_check(const fxl_track_t *track)
{
    uint16_t i;
    if (!track || (track->count && !track->keys))
        return FXL_SKIN_ERR_ARG;
    for (i = 1; i < track->count; i++)
        if (track->keys[i].time <= track->keys[i - 1].time)
            return FXL_SKIN_ERR_ARG;
    return FXL_SKIN_OK;
}

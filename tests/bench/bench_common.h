/* Shared core of the renderer benchmarks: the host program (render_bench.c) and the
 * Cortex-M image counted under unicorn (arm/arm_bench.c) set up the same scene with the same
 * options and time the same call, fxl_render_frame() (or fxf_render_frame() for the float
 * baseline). Buffers are static: 320x240 is the largest benchmark target. */
#ifndef BENCH_COMMON_H
#define BENCH_COMMON_H

#include <stdint.h>
#include "fixel/render.h"

#define BENCH_MAX_W 320
#define BENCH_MAX_H 240

/* Options, as an array of int32 so that the Cortex-M image can take them from the counter
 * (which writes the array before calling bench_setup). -1 keeps the scene's own setting. */
enum {
    BO_SCENE = 0,     /* index into bench_scene_names */
    BO_W, BO_H,
    BO_FORMAT,        /* fxl_format_t */
    BO_BAND,          /* band rows, 0 = full height */
    BO_PERSP,         /* fxl_persp_t or -1 */
    BO_CULL,          /* fxl_cull_t or -1 */
    BO_SHADE,         /* fxl_shade_t or -1 */
    BO_DEPTH,         /* 0 = depth test and write off, 1 = on, -1 = scene */
    BO_TEXTURE,       /* 0 = drop textures, -1 = scene */
    BO_MOVE,          /* 1: small moving object mode (frame n places the object at step n) */
    BO_FLOAT,         /* 1: the float baseline instead of Fixel */
    BO_GHOSTS,        /* 1: add a copy of every object 60 units behind the camera (their
                       * bounding spheres are outside the frustum: object culling cost) */
    BO_COUNT = 16
};

extern const char *const bench_scene_names[];
extern const int bench_scene_count;
int bench_scene_index(const char *name);
/* 1 for the scene whose object moves from frame to frame ("move"). */
int bench_scene_is_move(int idx);

void bench_default_opts(int32_t *opts);
/* Builds the scene and the renderer; returns 0 or a negative status. */
int bench_init(const int32_t *opts);
/* Renders frame number n (n selects the object's position in move mode). Returns the
 * renderer's status. */
int bench_frame(int n);
/* Forces the next frame to redraw everything (fxl_renderer_invalidate). */
void bench_invalidate(void);

/* The last frame's statistics, target and vertex buffer. */
const fxl_renderer_t *bench_renderer(void);
const fxl_scene_t *bench_scene(void);
/* Full-frame image of the last frame, assembled by the flush callback when capture is on
 * (RGB888, BENCH_MAX_W * BENCH_MAX_H * 3 bytes, row stride width * 3). */
void bench_set_capture(int on);
const uint8_t *bench_image(void);
uint32_t bench_flushed_bytes(void);
/* FNV-1a of the colour band buffer (the whole frame when the band is the full height). */
uint32_t bench_checksum(void);

#endif

/* The test and benchmark scene set. Each scene is built into a caller-provided scene_buf_t
 * (large: allocate it statically or on the heap), with its camera set for a w x h target.
 *
 *   static scene_buf_t sb;
 *   scene_build(&sb, SCENE_CUBE, 320, 240, 0);
 *   fxl_render_frame(&renderer, &sb.scene);
 *
 * frame animates the scenes that move (cube, spheres, demo): frame 0 is the golden pose.
 */
#ifndef SCENES_H
#define SCENES_H

#include "fixel/fixel.h"

enum {
    SCENE_CUBE = 0,      /* one lit, vertex-coloured cube, 12 triangles */
    SCENE_SPHERES,       /* 20 lit spheres of 400 triangles: 8000 triangles */
    SCENE_FAN48,         /* 48 triangles around one shared vertex, irregular angles */
    SCENE_NEEDLES,       /* 80 needle-thin triangles around one vertex */
    SCENE_HEIGHTFIELD,   /* 40x40 heightfield from a low camera, crossing the near plane */
    SCENE_TEXTURED,      /* textured floor and walls (RGB565 repeat, PAL8 clamp, GRAY8
                          * bilinear), perspective-correct */
    SCENE_BIG12,         /* 12 large Gouraud triangles facing the camera at six depths,
                          * covering half the screen (depth test, some overlap) */
    SCENE_FAR,           /* huge triangles reaching ~10^4 px off screen and through the
                          * near plane */
    SCENE_DEMO,          /* the demo: lit, textured and Gouraud geometry, intersecting */
    SCENE_SPHERES_GOURAUD, /* the 20 spheres (8000 triangles) with vertex colours, unlit */
    SCENE_BIG12_TILTED,  /* the 12 large triangles folded in depth (perspective-correct) */
    SCENE_COUNT
};

#define SCENE_MAX_OBJECTS 32
#define SCENE_MAX_VERTS   9000
#define SCENE_MAX_INDICES 27000

typedef struct {
    fxl_scene_t    scene;
    fxl_object_t   objects[SCENE_MAX_OBJECTS];
    fxl_mesh_t     meshes[SCENE_MAX_OBJECTS];
    fxl_material_t materials[SCENE_MAX_OBJECTS];
    fxl_light_t    lights[2];
    fxl_texture_t  textures[3];
    q16_vec3_t     pos[SCENE_MAX_VERTS];
    q16_vec3_t     nrm[SCENE_MAX_VERTS];
    fxl_color_t    col[SCENE_MAX_VERTS];
    fxl_uv_t       uv[SCENE_MAX_VERTS];
    uint16_t       idx[SCENE_MAX_INDICES];
    uint16_t       tex565[64 * 64];
    uint8_t        texpal[32 * 32];
    fxl_color_t    palette[16];
    uint8_t        texgray[64 * 64];
    uint32_t       nv, ni;
    const char    *name;
} scene_buf_t;

/* Builds scene `which` for a w x h target. Returns 0, or -1 for an unknown scene. */
int scene_build(scene_buf_t *sb, int which, int w, int h, int frame);
const char *scene_name(int which);
/* Scene index by name, or -1. */
int scene_find(const char *name);

/* Caller buffers sized for a scene: vertex count (with clip reserve) and triangles. */
uint32_t scene_vert_cap(const scene_buf_t *sb);
uint32_t scene_tri_cap(const scene_buf_t *sb);

#endif

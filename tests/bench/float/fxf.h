/* fxf: the float baseline of the benchmarks. NOT the Fixel renderer: a float implementation
 * of the same pipeline stages (vertex transform with per-vertex diffuse lighting, near-plane
 * clipping, perspective division, viewport, backface culling, scanline setup with the
 * top-left rule and a prestep to pixel centres, Gouraud spans with a 16-bit depth buffer
 * into RGB565), written so that the same scene can be timed with float arithmetic:
 * hardware float on the host and on a Cortex-M4F, soft-float helpers on a Cortex-M0.
 *
 * FXF_PERSP (compile time): 1 interpolates colour perspective-correct (c/w and 1/w, one
 * divide per pixel), 0 affine. Depth is z/w, linear in screen space, in both modes.
 *
 * Conventions as fixel.h: column-major matrices, column vectors, GL clip space, screen y
 * down, pixel centres at +0.5, counter-clockwise front faces. */
#ifndef FXF_H
#define FXF_H

#include <stdint.h>

#ifndef FXF_PERSP
#define FXF_PERSP 1
#endif

typedef struct {
    int nverts, ntris;
    const float *pos;      /* 3 per vertex */
    const float *nrm;      /* 3 per vertex, or NULL (no lighting) */
    const uint8_t *rgb;    /* 3 per vertex, or NULL (object colour) */
    const uint16_t *idx;   /* 3 per triangle, counter-clockwise front faces */
} fxf_mesh_t;

typedef struct {
    const fxf_mesh_t *mesh;
    float model[16];
    uint8_t rgb[3];        /* used when the mesh has no colours */
} fxf_object_t;

/* Post-transform vertex: clip coordinates, then screen position and lit colour. */
typedef struct {
    float cx, cy, cz, cw;
    float r, g, b;
} fxf_vert_t;

typedef struct {
    int width, height;
    uint16_t *color;       /* width * height RGB565 */
    uint16_t *depth;       /* width * height, or NULL when depth_test is 0 */
    uint16_t clear_color;
    int depth_test;
    int cull_back;
    float view[16], proj[16];
    float light_dir[3];    /* towards the light, world space, unit */
    float ambient;         /* 0..1 */
    int lighting;
    fxf_vert_t *verts;     /* scratch, at least the largest mesh's vertex count */
    int max_verts;
} fxf_frame_t;

/* Clears colour (and depth) and draws every object. Returns triangles drawn, or -1 when the
 * scratch buffer is too small. */
int fxf_render_frame(fxf_frame_t *f, const fxf_object_t *objs, int nobjs);

#endif

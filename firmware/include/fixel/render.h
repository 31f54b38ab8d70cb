/* Fixel renderer: scene description, caller-owned targets and buffers, and the frame call.
 *
 * Conventions are those of fixel.h (GL clip space, screen y down, pixel centres at +0.5,
 * top-left fill rule, counter-clockwise front faces).
 *
 * A frame:
 *   1. the caller describes a scene (objects = mesh + model matrix + material, a camera,
 *      lights) in plain structs, all of it caller memory (flash is fine for meshes/textures);
 *   2. fxl_render_frame() culls each object by its bounding sphere, transforms every vertex
 *      once into the caller's post-transform buffer (fxl_vertex_t), clips, culls and bins the
 *      triangles by rows (fxl_tri_t buffer), then draws the frame in bands of band_rows rows
 *      into the caller's colour (and depth) band buffer and hands each band to the flush
 *      callback, LVGL style;
 *   3. only the dirty rectangles (union of this frame's and the last frame's geometry) are
 *      cleared, drawn and flushed; fxl_renderer_invalidate() forces a full redraw.
 *
 * Nothing here allocates and there is no global state: two renderers (two displays) can run
 * side by side. All sizes come from the queries below.
 */
#ifndef FIXEL_RENDER_H
#define FIXEL_RENDER_H

#include <stdint.h>
#include "fixel/fixel_config.h"
#include "fixel/mat4.h"
#include "fixel/skin.h"

/* FXL_SPECULAR_PHONG: the specular model of FXL_SHADE_LIT.
 *   0 (default) Blinn-Phong, (n.h)^shininess with the half vector h of light and eye;
 *   1 Phong, (r.e)^shininess with r = reflect(-l, n) (q16_vec3_reflect) and e towards the eye:
 *     the same cost, a tighter highlight for the same exponent. */
#ifndef FXL_SPECULAR_PHONG
#define FXL_SPECULAR_PHONG 0
#endif
#if FXL_SPECULAR_PHONG != 0 && FXL_SPECULAR_PHONG != 1
#error "FXL_SPECULAR_PHONG must be 0 or 1"
#endif

/* ------------------------------------------------------------------ status codes */
#define FXL_OK               0
#define FXL_ERR_ARG         -1   /* NULL pointer, zero size, bad enum value */
#define FXL_ERR_SIZE        -2   /* target larger than FXL_MAX_DIM, band rows invalid */
#define FXL_ERR_FORMAT      -3   /* pixel format compiled out (fixel_config.h) */
#define FXL_ERR_NO_DEPTH    -4   /* depth buffer needed but NULL or compiled out */
#define FXL_ERR_VERTS_FULL  -5   /* post-transform buffer too small: some triangles dropped */
#define FXL_ERR_TRIS_FULL   -6   /* triangle buffer too small: some triangles dropped */
#define FXL_ERR_MESH        -7   /* index out of range, mesh without positions, bad skin */
#define FXL_ERR_TEXTURE     -8   /* texture size not a power of two, or > 1024, or no data */
const char *fxl_status_str(int status);

/* ------------------------------------------------------------------ colours */
/* 0x00RRGGBB. */
typedef uint32_t fxl_color_t;
#define FXL_RGB(r, g, b) ((fxl_color_t)(((uint32_t)(r) << 16) | ((uint32_t)(g) << 8) | (uint32_t)(b)))
#define FXL_RED(c)   ((uint8_t)((c) >> 16))
#define FXL_GREEN(c) ((uint8_t)((c) >> 8))
#define FXL_BLUE(c)  ((uint8_t)(c))

/* ------------------------------------------------------------------ pixel formats */
typedef enum {
    FXL_FMT_RGB565_LE = 0, /* 2 bytes/pixel, low byte first (GGGBBBBB RRRRRGGG) */
    FXL_FMT_RGB565_BE = 1, /* 2 bytes/pixel, high byte first (RRRRRGGG GGGBBBBB): SPI panels */
    FXL_FMT_RGB888    = 2, /* 3 bytes/pixel: R, G, B */
    FXL_FMT_GRAY8     = 3, /* 1 byte/pixel, luma (77 R + 150 G + 29 B) / 256 */
    FXL_FMT_GRAY4     = 4, /* 2 pixels/byte, high nibble = left pixel; rows padded to a byte */
    FXL_FMT_MONO1     = 5, /* SSD1306 pages: byte [page * width + x] holds rows 8*page..+7,
                            * bit n = row 8*page + n (LSB on top), 1 = lit; ordered dither.
                            * Band rows and flushed rectangles are whole pages (8 rows). */
    FXL_FMT_COUNT     = 6
} fxl_format_t;

/* 1 if the format is compiled in (fixel_config.h FXL_ENABLE_*). */
int fxl_format_enabled(fxl_format_t fmt);
/* Bytes from one row to the next in a buffer of this width (for MONO1: one page of 8 rows).
 * This is the stride the flush callback receives. 0 for a bad format. */
uint32_t fxl_row_bytes(uint16_t width, fxl_format_t fmt);
/* Bytes of a colour band buffer of width x rows (MONO1: rows rounded up to whole pages). */
uint32_t fxl_band_bytes(uint16_t width, uint16_t rows, fxl_format_t fmt);
/* Bytes of a depth band buffer (FXL_DEPTH_BITS / 8 per pixel); 0 when depth is compiled out. */
uint32_t fxl_depth_band_bytes(uint16_t width, uint16_t rows);

/* ------------------------------------------------------------------ geometry */
typedef struct { int16_t x, y, w, h; } fxl_rect_t;      /* pixels; empty when w or h <= 0 */
typedef struct { q16_t u, v; } fxl_uv_t;                 /* texture coordinates, 1.0 = size */

/* A triangle mesh, read only, may live in flash. Triangles are index triples (counter-
 * clockwise = front). colors, normals and uvs are optional (NULL). The bounding sphere is in
 * object space; fxl_mesh_compute_bounds() fills it, and it must cover every vertex: the
 * renderer culls by it, and an object whose sphere leaves the q16 range in clip space has
 * its clip coordinates scaled down by it (a mesh left with a zero sphere may be culled or
 * clipped wrongly). A skinned object's pose may leave it: there the renderer does not cull
 * and takes the sphere's images under the bones. Ranges: |position| < 16384 and the object
 * must stay within |view-space coordinate| < 16384 after its model and view matrices. */
typedef struct {
    const q16_vec3_t  *positions;
    const fxl_color_t *colors;    /* per vertex, for FXL_SHADE_GOURAUD and as lit base colour */
    const q16_vec3_t  *normals;   /* per vertex, unit length, for FXL_SHADE_LIT */
    const fxl_uv_t    *uvs;       /* per vertex, for textured materials */
    const uint16_t    *indices;   /* 3 * tri_count */
    uint16_t vertex_count;
    uint16_t tri_count;
    q16_vec3_t bound_center;
    q16_t      bound_radius;
} fxl_mesh_t;

/* Sets bound_center (box centre) and bound_radius (covers every vertex). */
void fxl_mesh_compute_bounds(fxl_mesh_t *mesh);

/* ------------------------------------------------------------------ textures */
typedef enum { FXL_TEX_RGB565 = 0, FXL_TEX_PAL8 = 1, FXL_TEX_GRAY8 = 2 } fxl_texfmt_t;
typedef enum { FXL_FILTER_NEAREST = 0, FXL_FILTER_BILINEAR = 1 } fxl_filter_t;
typedef enum { FXL_WRAP_REPEAT = 0, FXL_WRAP_CLAMP = 1 } fxl_wrap_t;

/* Texels row by row from the top (v = 0). Width and height are powers of two, 1..1024.
 * RGB565 texels are uint16_t values (native order); PAL8 texels are indices into palette
 * (0x00RRGGBB entries, palette_count of them; larger indices read entry 0); GRAY8 bytes. */
typedef struct {
    const void        *texels;
    const fxl_color_t *palette;
    uint16_t width, height;
    uint16_t palette_count;
    uint8_t  format;   /* fxl_texfmt_t */
    uint8_t  filter;   /* fxl_filter_t; bilinear needs FXL_TEXTURE_BILINEAR */
    uint8_t  wrap;     /* fxl_wrap_t, both axes */
} fxl_texture_t;

/* ------------------------------------------------------------------ render state, material */
typedef enum { FXL_CULL_NONE = 0, FXL_CULL_BACK = 1, FXL_CULL_FRONT = 2 } fxl_cull_t;
typedef enum {
    FXL_SHADE_FLAT    = 0, /* one colour: the material colour */
    FXL_SHADE_GOURAUD = 1, /* per-vertex colours interpolated (material colour without them) */
    FXL_SHADE_LIT     = 2, /* per-vertex lighting (ambient + diffuse max(0, n.l), optional
                            * Blinn-Phong specular) of the vertex or material colour, then
                            * interpolated; needs normals and FXL_LIGHTING */
    FXL_SHADE_ENVMAP  = 3  /* sphere-map environment mapping: colours as FXL_SHADE_GOURAUD,
                            * texture coordinates generated per vertex from the eye-space
                            * reflection vector (fxl_envmap_sphere_uv), for a textured
                            * material whose texture is a sphere map; needs normals */
} fxl_shade_t;

/* Sphere-map coordinates (as GL_SPHERE_MAP, v = 0 at the top row) of a vertex at eye-space
 * position eye_pos with unit eye-space normal eye_normal: r = reflect(eye_pos / |eye_pos|,
 * n), m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2), u = 1/2 + rx / m, v = 1/2 - ry / m, in [0, 1]. */
void fxl_envmap_sphere_uv(q16_vec3_t eye_pos, q16_vec3_t eye_normal, q16_t *u, q16_t *v);

typedef enum {
    FXL_PERSP_EXACT  = 0,  /* per-pixel 1/(1/w): every attribute perspective-correct */
    FXL_PERSP_SUBDIV = 1,  /* exact every FXL_SUBDIV_SPAN pixels, linear in between */
    FXL_PERSP_AFFINE = 2   /* screen-linear attributes: cheapest, swims on large tilted faces */
} fxl_persp_t;

typedef struct {
    uint8_t depth_test;    /* 1: draw only where nearer (z_ndc less) than the depth buffer */
    uint8_t depth_write;   /* 1: store the depth of drawn pixels */
    uint8_t cull;          /* fxl_cull_t */
    uint8_t shade;         /* fxl_shade_t */
    uint8_t persp;         /* fxl_persp_t */
} fxl_state_t;

typedef struct {
    fxl_color_t color;             /* base colour (used when the mesh has no colours) */
    fxl_color_t specular;          /* specular colour; 0 = no specular term */
    uint8_t     shininess;         /* Blinn-Phong exponent, 1..255 */
    const fxl_texture_t *texture;  /* NULL = untextured; texel colour modulates the colour */
    fxl_state_t state;
} fxl_material_t;

typedef struct {
    const fxl_mesh_t     *mesh;
    q16_mat4_t            model;     /* object to world */
    const fxl_material_t *material;
    const fxl_skin_t     *skin;      /* NULL for a rigid mesh; else positions and normals are
                                      * skinned (skin.h) as they are transformed, straight
                                      * into the post-transform buffer. Its weights must
                                      * cover the mesh's vertices (fxl_skin_check). */
} fxl_object_t;

typedef struct {
    q16_mat4_t view;   /* world to eye (camera looks down -z) */
    q16_mat4_t proj;   /* eye to GL clip space (q16_mat4_perspective / q16_mat4_ortho) */
} fxl_camera_t;

/* Directional light: dir points from the surface towards the light, in world space. */
typedef struct {
    q16_vec3_t  dir;
    fxl_color_t color;
} fxl_light_t;

typedef struct {
    const fxl_object_t *objects;
    uint16_t            object_count;
    fxl_camera_t        camera;
    const fxl_light_t  *lights;        /* up to FXL_MAX_LIGHTS used */
    uint8_t             light_count;
    fxl_color_t         ambient;
    fxl_color_t         clear_color;
} fxl_scene_t;

/* ------------------------------------------------------------------ caller work buffers */
/* FXL_VERTEX_PAD: 1 pads the textured vertex below from 28 to 32 bytes. On by default where
 * pointers are 64-bit (hosts), where the renderer indexes vertex arrays in its per-triangle
 * loops and a power-of-two size saves an instruction per vertex fetched; off on 32-bit cores,
 * where the 4 bytes per vertex are RAM. The values stored are the same either way. */
#ifndef FXL_VERTEX_PAD
#if FXL_TEXTURE && UINTPTR_MAX > 0xFFFFFFFFu
#define FXL_VERTEX_PAD 1
#else
#define FXL_VERTEX_PAD 0
#endif
#endif
/* One post-transform vertex. The caller provides an array: fxl_scene_vertex_count(scene)
 * entries for the mesh vertices plus a reserve for vertices made by clipping (each clipped
 * triangle needs at most 6; FXL_CLIP_RESERVE_DEFAULT is a reasonable start).
 * 20 bytes, 28 with FXL_TEXTURE (32 where pointers are 64-bit: FXL_VERTEX_PAD; the check in
 * pipeline.c keeps these sizes). A vertex inside the
 * near and far planes and the guard band holds its screen position and depth in sx, sy, sz;
 * one outside (clip & FXL__OC_CLIP, render_int.h) is never drawn and holds its clip-space
 * x, y, z there instead. The clipper rebuilds the clip coordinates of the inside vertices of
 * a clipped triangle from the mesh, exactly as they were first computed. */
typedef struct {
    int32_t sx, sy;           /* screen position, FXL_SUBPIXEL_BITS fraction bits (or clip x, y) */
    int32_t sz;               /* depth z_ndc mapped to [0, 2^30] (near..far) (or clip z) */
    q16_t   cw;               /* clip-space w */
#if FXL_TEXTURE
    q16_t   u, v;             /* texture coordinates */
#endif
    uint8_t r, g, b;          /* shaded colour, rounded to 0..255 */
    uint8_t clip;             /* outcode (internal) */
#if FXL_VERTEX_PAD
    uint32_t pad_;            /* unused: 32 bytes, so that an index scales by a shift */
#endif
} fxl_vertex_t;

/* One binned triangle (internal layout; the caller only provides the array). */
typedef struct {
    uint32_t v[3];            /* indices into the vertex buffer, screen order top first */
    uint32_t next;            /* bin link, then the active list of the band being drawn */
    uint16_t obj;             /* object index in the scene */
    int16_t  y0, y1;          /* pixel rows [y0, y1) */
    int16_t  x0, x1;          /* pixel columns [x0, x1) */
    uint16_t band_last;       /* last band index it touches (not set on 64-bit hosts at -O2,
                               * whose band walk tests y1 instead) */
} fxl_tri_t;

#define FXL_CLIP_RESERVE_DEFAULT 256u
uint32_t fxl_scene_vertex_count(const fxl_scene_t *scene);
uint32_t fxl_scene_tri_count(const fxl_scene_t *scene);

/* ------------------------------------------------------------------ target */
typedef void (*fxl_flush_fn)(void *user, const fxl_rect_t *rect, const uint8_t *pixels,
                             uint32_t stride);
/* Optional tick counter (a board's cycle or microsecond counter); differences are taken
 * with unsigned wrap-around. */
typedef uint32_t (*fxl_clock_fn)(void *user);

typedef struct {
    uint16_t width, height;   /* 1..FXL_MAX_DIM */
    uint8_t  format;          /* fxl_format_t */
    uint16_t band_rows;       /* rows per band, 1..height (MONO1: a multiple of 8 or height);
                               * with FXL_BANDS 0 it must be height */
    uint8_t *color;           /* fxl_band_bytes(width, band_rows, format) bytes */
    void    *depth;           /* fxl_depth_band_bytes(width, band_rows) bytes, or NULL when no
                               * material uses depth */
    fxl_flush_fn flush;       /* called per band for each dirty rectangle; may be NULL */
    void        *flush_user;
} fxl_target_t;

/* ------------------------------------------------------------------ statistics */
enum {
    FXL_STAGE_TRANSFORM = 0,  /* object culling, vertex transform and lighting */
    FXL_STAGE_SETUP     = 1,  /* clipping, triangle culling, binning */
    FXL_STAGE_RASTER    = 2,  /* clears and spans */
    FXL_STAGE_FLUSH     = 3,  /* time inside the flush callback */
    FXL_STAGE_COUNT     = 4
};
typedef struct {
    uint32_t objects_drawn;
    uint32_t objects_culled;        /* bounding sphere outside the frustum */
    uint32_t vertices_transformed;
    uint32_t tris_in;               /* triangles of the non-culled objects */
    uint32_t tris_culled_backface;
    uint32_t tris_culled_zero_area; /* zero area, or no pixel centre covered */
    uint32_t tris_culled_frustum;   /* trivial reject: all vertices outside one plane */
    uint32_t tris_clipped;          /* crossed the near/far plane or the guard band */
    uint32_t tris_dropped;          /* buffer full (see the status code) */
    uint32_t tris_binned;           /* screen triangles stored for rasterization */
    uint32_t tris_drawn;            /* triangle x band visits that drew */
    uint32_t pixels_tested;         /* pixels inside triangles (before the depth test) */
    uint32_t pixels_written;        /* pixels that passed and were written */
    uint32_t pixels_cleared;
    uint32_t bytes_flushed;
    uint32_t flush_calls;
    uint32_t bands;
    uint32_t time[FXL_STAGE_COUNT]; /* clock ticks per stage, when a clock is set */
} fxl_stats_t;

/* ------------------------------------------------------------------ renderer */
typedef struct {
    fxl_target_t  target;
    fxl_vertex_t *verts;
    uint32_t      vert_cap;
    fxl_tri_t    *tris;
    uint32_t      tri_cap;
    fxl_clock_fn  clock;
    void         *clock_user;

    /* Dirty rectangles of this frame (after fxl_render_frame): the union of this frame's
     * and the last frame's geometry, disjoint. */
    fxl_rect_t dirty[FXL_DIRTY_MAX];
    uint8_t    dirty_count;
    fxl_stats_t stats;

    /* internal */
    fxl_rect_t prev[FXL_DIRTY_MAX];   /* last frame's rectangles of untracked objects */
    uint8_t    prev_count;
#if FXL_TRACK_OBJECTS
    uint8_t    track_count;           /* objects tracked last frame */
    struct {
        uint32_t sig[2];              /* two 32-bit hashes of the object's frame state */
        fxl_rect_t rect;              /* its pixels last frame (empty: none) */
    } track[FXL_TRACK_OBJECTS];
#endif
    uint8_t    full_redraw;
    fxl_color_t prev_clear;
#if FXL_OVERDRAW_COUNT
    uint8_t    *overdraw;             /* test hook: width*height counters, or NULL */
#endif
} fxl_renderer_t;

/* Checks the target (sizes, format, band rows) and stores the buffers. Returns FXL_OK or an
 * error; on error the renderer must not be used. The first frame redraws everything. */
int fxl_renderer_init(fxl_renderer_t *r, const fxl_target_t *target,
                      fxl_vertex_t *verts, uint32_t vert_cap,
                      fxl_tri_t *tris, uint32_t tri_cap);
/* Sets the optional clock for stats.time (NULL to disable). */
void fxl_renderer_set_clock(fxl_renderer_t *r, fxl_clock_fn clock, void *user);
/* The next frame clears, draws and flushes the whole screen. Call it after changing, in
 * place, data the scene points to: vertex data of a mesh, texels or a palette (a changed
 * model matrix, material, mesh or texture struct, camera, light or ambient is seen). */
void fxl_renderer_invalidate(fxl_renderer_t *r);

/* Renders one frame of scene into r's target. Returns FXL_OK, or an error. A scene that fails
 * the check before drawing draws nothing, and its stats are zero: FXL_ERR_ARG (a NULL pointer,
 * an out-of-range render state, a skin with skinning compiled out) and FXL_ERR_MESH for a mesh
 * without positions or indices or a skin fxl_skin_check refuses. FXL_ERR_VERTS_FULL /
 * FXL_ERR_TRIS_FULL / FXL_ERR_MESH (an index out of range) / FXL_ERR_TEXTURE draw the frame
 * without the affected triangles or objects and say so in stats. */
int fxl_render_frame(fxl_renderer_t *r, const fxl_scene_t *scene);

/* Packs an 0xRRGGBB colour into the pixel at (x, y) of a band buffer (top row = band row 0).
 * For tests and tools; the renderer uses its own specialized span writers. MONO1 uses the
 * same ordered dither as the renderer. */
void fxl_put_pixel(uint8_t *band, uint16_t width, fxl_format_t fmt, int x, int y,
                   fxl_color_t c);
/* Reads back a pixel as 0xRRGGBB (gray formats expand to r = g = b). */
fxl_color_t fxl_get_pixel(const uint8_t *band, uint16_t width, fxl_format_t fmt, int x, int y);

#endif

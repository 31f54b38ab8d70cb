/* The program `make size` links for each renderer configuration: one scene rendered into a
 * 128x64 target in 8-row bands (one band with FXL_BANDS 0), using only what that configuration offers. It never runs;
 * its linked size (with --gc-sections) is what a firmware pays for the renderer. The
 * configuration comes from -D flags (tests/emu/size.mk):
 *   SIZE_FMT      target format (fxl_format_t)
 *   SIZE_DEPTH    1: 16-bit depth band and depth-tested materials
 *   SIZE_SHADE    fxl_shade_t of the material
 *   SIZE_TEXTURE  1: a textured material
 * The buffers are named so that the report can read their sizes from the symbol table. */
#include <stddef.h>
#include <stdint.h>

#include "fixel/fixel.h"
#include "fixel/render.h"

#define W 128
#define H 64
#if FXL_BANDS
#define BAND 8
#else
#define BAND H   /* one band: the whole frame */
#endif
#define VERTS 256
#define TRIS 256

#if SIZE_FMT == 5   /* MONO1: pages of 8 rows */
#define BAND_BYTES (W * BAND / 8)
#elif SIZE_FMT == 4 /* GRAY4 */
#define BAND_BYTES (W / 2 * BAND)
#elif SIZE_FMT == 3 /* GRAY8 */
#define BAND_BYTES (W * BAND)
#elif SIZE_FMT == 2
#define BAND_BYTES (W * 3 * BAND)
#else
#define BAND_BYTES (W * 2 * BAND)
#endif

uint8_t size_band_color[BAND_BYTES];
#if SIZE_DEPTH
uint16_t size_band_depth[W * BAND];
#endif
fxl_vertex_t size_verts[VERTS];
fxl_tri_t size_tris[TRIS];
fxl_renderer_t size_renderer;

static const q16_vec3_t positions[3] = {
    {-Q16_ONE, -Q16_ONE, 0}, {Q16_ONE, -Q16_ONE, 0}, {0, Q16_ONE, 0}};
static const fxl_color_t colors[3] = {0xFF0000u, 0x00FF00u, 0x0000FFu};
static const q16_vec3_t normals[3] = {{0, 0, Q16_ONE}, {0, 0, Q16_ONE}, {0, 0, Q16_ONE}};
static const fxl_uv_t uvs[3] = {{0, 0}, {Q16_ONE, 0}, {0, Q16_ONE}};
static const uint16_t indices[3] = {0, 1, 2};
#if SIZE_TEXTURE
static const uint16_t texels[4] = {0xF800u, 0x07E0u, 0x001Fu, 0xFFFFu};
static const fxl_texture_t texture = {texels, NULL, 2, 2, 0, FXL_TEX_RGB565,
                                      FXL_FILTER_NEAREST, FXL_WRAP_REPEAT};
#endif

static void flush(void *user, const fxl_rect_t *rect, const uint8_t *pixels, uint32_t stride)
{
    /* Stands in for a panel driver: touch the pixels so nothing is optimised away. */
    volatile uint8_t *sink = user;
    *sink = (uint8_t)(pixels[0] + stride + (uint32_t)rect->w);
}

int main(void)
{
    static volatile uint8_t sink;
    fxl_mesh_t mesh = {positions, colors, normals, uvs, indices, 3, 1, {0, 0, 0}, 0};
    fxl_mesh_compute_bounds(&mesh);
    fxl_material_t mat = {0xFFFFFFu, 0, 1, NULL,
                          {SIZE_DEPTH, SIZE_DEPTH, FXL_CULL_BACK, SIZE_SHADE, FXL_PERSP_AFFINE}};
#if SIZE_TEXTURE
    mat.texture = &texture;
    mat.state.persp = FXL_PERSP_SUBDIV;
#endif
    fxl_object_t obj;
    obj.mesh = &mesh;
    obj.material = &mat;
    obj.skin = NULL;
    q16_mat4_translate(&obj.model, 0, 0, -Q16(3.0));
    fxl_light_t light = {{0, 0, Q16_ONE}, 0xFFFFFFu};
    fxl_scene_t scene;
    scene.objects = &obj;
    scene.object_count = 1;
    q16_mat4_identity(&scene.camera.view);
    q16_mat4_perspective(&scene.camera.proj, Q16_DEG(60.0), Q16(2.0), Q16(0.5), Q16(50.0));
    scene.lights = &light;
    scene.light_count = 1;
    scene.ambient = 0x202020u;
    scene.clear_color = 0;
    fxl_target_t target = {W, H, SIZE_FMT, BAND, size_band_color,
#if SIZE_DEPTH
                           size_band_depth,
#else
                           NULL,
#endif
                           flush, (void *)&sink};
    if (fxl_renderer_init(&size_renderer, &target, size_verts, VERTS, size_tris, TRIS) != FXL_OK)
        return 1;
    return fxl_render_frame(&size_renderer, &scene);
}

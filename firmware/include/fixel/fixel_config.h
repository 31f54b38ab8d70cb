/* Fixel compile-time configuration. Each option is a documented mode with its cost;
 * override with -DFXL_...=N or by providing FXL_USER_CONFIG (a header included first).
 * Dependent options are forced and impossible combinations stop the build with #error. */
#ifndef FIXEL_CONFIG_H
#define FIXEL_CONFIG_H

#ifdef FXL_USER_CONFIG
#include FXL_USER_CONFIG
#endif

/* FXL_MUL64: how 32x32->64 products are formed.
 *   1 (default) the compiler's 64-bit multiply (SMULL on Cortex-M3/M4, one instruction).
 *   0 four 16x16->32 partial products, for cores whose 64-bit multiply is a libgcc call
 *     (Cortex-M0: __aeabi_lmul). Same results, bit for bit. */
#ifndef FXL_MUL64
#define FXL_MUL64 1
#endif
#if FXL_MUL64 != 0 && FXL_MUL64 != 1
#error "FXL_MUL64 must be 0 or 1"
#endif

/* FXL_TRIG_TABLE_BITS: sin/cos come from a quarter-wave table of 2^N + 2 Q2.30 entries with
 * linear interpolation, nodes raised to centre the chord error (tests/unit/gen_trig_table.py).
 * Flash cost 4 * (2^N + 2) bytes; the interpolation error falls 4x per step (h^2/16 with
 * h = pi/2^(N+1)), on top of the final half-ulp rounding. Bounds the tests hold each size to
 * (measured max):
 *   6   264 B  3.5 ulp (2.97)      7   520 B  1.5 ulp (1.12)
 *   8  1032 B  0.75 ulp (0.65), the default      9  2056 B, 10  4104 B  0.6 ulp (0.54, 0.51) */
#ifndef FXL_TRIG_TABLE_BITS
#define FXL_TRIG_TABLE_BITS 8
#endif
#if FXL_TRIG_TABLE_BITS < 6 || FXL_TRIG_TABLE_BITS > 10
#error "FXL_TRIG_TABLE_BITS must be 6..10"
#endif

/* FXL_RECIP_METHOD: how q16_recip forms 1/a.
 *   0 (default) exact: q16_div(Q16_ONE, a), correctly rounded (a 32-bit divide plus a
 *     16-step shift-subtract loop on cores without a divide instruction).
 *   1 Newton-Raphson: a linear seed on the normalised divisor, three multiply-only steps
 *     and an exact remainder check that fixes the last unit: no divide instruction or
 *     routine at all, and the same correctly rounded result as mode 0. */
#ifndef FXL_RECIP_METHOD
#define FXL_RECIP_METHOD 0
#endif
#if FXL_RECIP_METHOD != 0 && FXL_RECIP_METHOD != 1
#error "FXL_RECIP_METHOD must be 0 or 1"
#endif

/* ======================================================================== renderer
 * Every switch below removes its code with #if (never a runtime flag): `make size` shows it. */

/* FXL_DEPTH_BITS: depth buffer element.
 *   16 (default) uint16_t per pixel: z_ndc in 65536 steps (analysis in firmware/render/DEPTH.md).
 *   32 uint32_t per pixel: the full 30-bit interpolated z_ndc; twice the RAM.
 *    0 no depth buffer: depth test and write are compiled out (painter's order only). */
#ifndef FXL_DEPTH_BITS
#define FXL_DEPTH_BITS 16
#endif
#if FXL_DEPTH_BITS != 0 && FXL_DEPTH_BITS != 16 && FXL_DEPTH_BITS != 32
#error "FXL_DEPTH_BITS must be 0, 16 or 32"
#endif

/* FXL_TEXTURE: 1 (default) textured materials (RGB565, PAL8, GRAY8; nearest; repeat/clamp);
 * 0 removes texturing (materials' texture pointers are ignored).
 * FXL_TEXTURE_BILINEAR: 1 (default) bilinear filtering on request (4 texel reads per pixel);
 * 0 removes it (bilinear textures sample nearest). Needs FXL_TEXTURE. */
#ifndef FXL_TEXTURE
#define FXL_TEXTURE 1
#endif
#ifndef FXL_TEXTURE_BILINEAR
#define FXL_TEXTURE_BILINEAR FXL_TEXTURE
#endif
#if FXL_TEXTURE != 0 && FXL_TEXTURE != 1
#error "FXL_TEXTURE must be 0 or 1"
#endif
#if FXL_TEXTURE_BILINEAR && !FXL_TEXTURE
#error "FXL_TEXTURE_BILINEAR needs FXL_TEXTURE"
#endif

/* FXL_GOURAUD: 1 (default) interpolated vertex colours (FXL_SHADE_GOURAUD, and the colours
 * FXL_SHADE_LIT computes); 0 removes them: every triangle is drawn flat in its material's
 * colour (GOURAUD and LIT shade FLAT). Without depth and textures a triangle then has no
 * attribute planes at all: no gradient divisions, no perspective correction (which only
 * matters for interpolated values), no colour interpolation in the clipper. */
#ifndef FXL_GOURAUD
#define FXL_GOURAUD 1
#endif
#if FXL_GOURAUD != 0 && FXL_GOURAUD != 1
#error "FXL_GOURAUD must be 0 or 1"
#endif

/* FXL_LIGHTING: 1 (default) per-vertex lighting (FXL_SHADE_LIT): ambient + directional
 * diffuse via the normal matrix; a normalize per vertex. 0 removes it (LIT shades GOURAUD).
 * Needs FXL_GOURAUD (its default).
 * FXL_SPECULAR: 1 (default) Blinn-Phong specular for materials with a specular colour
 * (a second normalize and a power per vertex and light); needs FXL_LIGHTING.
 * FXL_MAX_LIGHTS: directional lights used per frame (1..8, default 4). */
#ifndef FXL_LIGHTING
#define FXL_LIGHTING FXL_GOURAUD
#endif
#ifndef FXL_SPECULAR
#define FXL_SPECULAR FXL_LIGHTING
#endif
#ifndef FXL_MAX_LIGHTS
#define FXL_MAX_LIGHTS 4
#endif
#if FXL_LIGHTING && !FXL_GOURAUD
#error "FXL_LIGHTING needs FXL_GOURAUD (lit colours are interpolated)"
#endif
#if FXL_SPECULAR && !FXL_LIGHTING
#error "FXL_SPECULAR needs FXL_LIGHTING"
#endif
#if FXL_MAX_LIGHTS < 1 || FXL_MAX_LIGHTS > 8
#error "FXL_MAX_LIGHTS must be 1..8"
#endif

/* Pixel formats: each 1 (default) compiles its span writer in; 0 removes it.
 * At least one must stay. */
#ifndef FXL_ENABLE_RGB565
#define FXL_ENABLE_RGB565 1      /* both byte orders */
#endif
#ifndef FXL_ENABLE_RGB888
#define FXL_ENABLE_RGB888 1
#endif
#ifndef FXL_ENABLE_GRAY8
#define FXL_ENABLE_GRAY8 1
#endif
#ifndef FXL_ENABLE_GRAY4
#define FXL_ENABLE_GRAY4 1
#endif
#ifndef FXL_ENABLE_MONO1
#define FXL_ENABLE_MONO1 1
#endif
#if !FXL_ENABLE_RGB565 && !FXL_ENABLE_RGB888 && !FXL_ENABLE_GRAY8 && !FXL_ENABLE_GRAY4 && \
    !FXL_ENABLE_MONO1
#error "at least one FXL_ENABLE_<format> must be 1"
#endif

/* FXL_BANDS: 1 (default) the frame may be drawn in bands of band_rows rows (triangles binned
 * by rows once per frame); 0 removes banding: band_rows must equal the height. */
#ifndef FXL_BANDS
#define FXL_BANDS 1
#endif
#if FXL_BANDS != 0 && FXL_BANDS != 1
#error "FXL_BANDS must be 0 or 1"
#endif

/* FXL_SUBPIXEL_BITS: fraction bits of screen positions (0..8, default 8 = 1/256 px).
 * Fewer bits snap vertices harder; more bits shrink the guard band (FXL_GUARD_PX). The
 * default is the point of `make bench`'s grid that dominates the others in every scene:
 * the bits cost no instructions within 0.5 %, and 4 bits mismatch 13.8 % of the dense
 * 8,000-triangle scene at 128x64 where 8 bits mismatch none. */
#ifndef FXL_SUBPIXEL_BITS
#define FXL_SUBPIXEL_BITS 8
#endif
#if FXL_SUBPIXEL_BITS < 0 || FXL_SUBPIXEL_BITS > 8
#error "FXL_SUBPIXEL_BITS must be 0..8"
#endif

/* FXL_MAX_DIM: largest target width or height (default 2048, at most 4096). Every screen
 * position the rasterizer sees lies within 8192 px of the origin: the guard band reaches
 * FXL_GUARD_PX = 8192 - FXL_MAX_DIM pixels beyond the screen edges, and triangles reaching
 * past it are clipped exactly in clip space. With FXL_SUBPIXEL_BITS <= 8 coordinates then
 * fit 2^21 subpixels, which bounds every product in setup to 64 bits (firmware/render). */
#ifndef FXL_MAX_DIM
#define FXL_MAX_DIM 2048
#endif
#if FXL_MAX_DIM < 8 || FXL_MAX_DIM > 4096
#error "FXL_MAX_DIM must be 8..4096"
#endif
#define FXL_GUARD_PX (8192 - FXL_MAX_DIM)

/* FXL_SUBDIV_SPAN: pixels between exact perspective divisions in FXL_PERSP_SUBDIV mode
 * (power of two, 4..64, default 16). */
#ifndef FXL_SUBDIV_SPAN
#define FXL_SUBDIV_SPAN 16
#endif
#if FXL_SUBDIV_SPAN != 4 && FXL_SUBDIV_SPAN != 8 && FXL_SUBDIV_SPAN != 16 && \
    FXL_SUBDIV_SPAN != 32 && FXL_SUBDIV_SPAN != 64
#error "FXL_SUBDIV_SPAN must be 4, 8, 16, 32 or 64"
#endif

/* FXL_CLIP: 1 (default) a triangle crossing the near or far plane or the guard band (a vertex
 * beyond FXL_GUARD_PX of the screen) is clipped exactly in clip space. 0 removes the clipper:
 * such a triangle is not drawn (counted in stats.tris_culled_frustum), as renderers without
 * a clipper do (small3dlib's S3L_NEAR_CROSS_STRATEGY 0). Fine for scenes kept in front of
 * the camera (an object on a small panel); geometry reaching behind the camera loses whole
 * triangles. */
#ifndef FXL_CLIP
#define FXL_CLIP 1
#endif
#if FXL_CLIP != 0 && FXL_CLIP != 1
#error "FXL_CLIP must be 0 or 1"
#endif

/* FXL_CULL_OBJECTS: 1 (default) an object whose bounding sphere lies outside the view
 * frustum is skipped before its vertices are transformed (stats.objects_culled); 0 removes
 * the test: every object is transformed and its triangles are culled one by one, which gives
 * the same pixels in more time (for scenes of a few objects that are mostly in view). */
#ifndef FXL_CULL_OBJECTS
#define FXL_CULL_OBJECTS 1
#endif
#if FXL_CULL_OBJECTS != 0 && FXL_CULL_OBJECTS != 1
#error "FXL_CULL_OBJECTS must be 0 or 1"
#endif

/* FXL_DIRTY_MAX: dirty rectangles tracked per frame (1..16, default 8); geometry beyond the
 * count is merged into the nearest rectangle. */
#ifndef FXL_DIRTY_MAX
#define FXL_DIRTY_MAX 8
#endif
#if FXL_DIRTY_MAX < 1 || FXL_DIRTY_MAX > 16
#error "FXL_DIRTY_MAX must be 1..16"
#endif

/* FXL_TRACK_OBJECTS: objects whose state the renderer remembers from frame to frame (0..255,
 * default 8). An object among the first FXL_TRACK_OBJECTS of the scene whose mesh, model
 * matrix, material and skin are unchanged (and camera, lights and ambient too) makes no region
 * dirty: only the regions of objects that moved, changed, appeared or vanished are cleared,
 * redrawn and flushed. Objects past that count, and skinned objects, are dirty every frame.
 * 16 bytes of fxl_renderer_t per tracked object; 0 turns the tracking off. */
#ifndef FXL_TRACK_OBJECTS
#define FXL_TRACK_OBJECTS 8
#endif
#if FXL_TRACK_OBJECTS < 0 || FXL_TRACK_OBJECTS > 255
#error "FXL_TRACK_OBJECTS must be 0..255"
#endif

/* FXL_OVERDRAW_COUNT: test hook. 1 counts draws per pixel into renderer.overdraw (a
 * width*height byte array the test provides); 0 (default) removes it. */
#ifndef FXL_OVERDRAW_COUNT
#define FXL_OVERDRAW_COUNT 0
#endif

#endif

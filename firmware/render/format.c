/* Pixel formats: size queries, single-pixel access for tools and tests, and region clears. */
#include "render_int.h"

#if defined(__OPTIMIZE_SIZE__)
const uint8_t fxl__bayer[16] = FXL__BAYER_INIT;   /* fxl__dither's one table (render_int.h) */
#endif

#if defined(__OPTIMIZE_SIZE__) && FXL_ENABLE_MONO1
void fxl__mono_span(uint8_t *p, int x, int xend, int y, unsigned luma)
{
    const unsigned bit = 1u << (y & 7);
    for (; x < xend; x++)
        p[x] = luma >= fxl__dither(x, y) ? (uint8_t)(p[x] | bit) : (uint8_t)(p[x] & ~bit);
}
#endif

int fxl_format_enabled(fxl_format_t fmt)
{
    switch (fmt) {
#if FXL_ENABLE_RGB565
    case FXL_FMT_RGB565_LE: case FXL_FMT_RGB565_BE: return 1;
#endif
#if FXL_ENABLE_RGB888
    case FXL_FMT_RGB888: return 1;
#endif
#if FXL_ENABLE_GRAY8
    case FXL_FMT_GRAY8: return 1;
#endif
#if FXL_ENABLE_GRAY4
    case FXL_FMT_GRAY4: return 1;
#endif
#if FXL_ENABLE_MONO1
    case FXL_FMT_MONO1: return 1;
#endif
    default: return 0;
    }
}

uint32_t fxl_row_bytes(uint16_t width, fxl_format_t fmt)
{
    switch (fmt) {
    case FXL_FMT_RGB565_LE: case FXL_FMT_RGB565_BE: return 2u * width;
    case FXL_FMT_RGB888: return 3u * width;
    case FXL_FMT_GRAY8:  return width;
    case FXL_FMT_GRAY4:  return (width + 1u) / 2u;
    case FXL_FMT_MONO1:  return width;   /* one page of 8 rows */
    default: return 0;
    }
}

uint32_t fxl_band_bytes(uint16_t width, uint16_t rows, fxl_format_t fmt)
{
    if (fmt == FXL_FMT_MONO1)
        return fxl_row_bytes(width, fmt) * ((rows + 7u) / 8u);
    return fxl_row_bytes(width, fmt) * rows;
}

uint32_t fxl_depth_band_bytes(uint16_t width, uint16_t rows)
{
    return (uint32_t)width * rows * (FXL_DEPTH_BITS / 8u);
}

const char *fxl_status_str(int status)
{
    switch (status) {
    case FXL_OK: return "ok";
    case FXL_ERR_ARG: return "invalid argument";
    case FXL_ERR_SIZE: return "target size or band rows invalid";
    case FXL_ERR_FORMAT: return "pixel format not compiled in";
    case FXL_ERR_NO_DEPTH: return "depth buffer missing or compiled out";
    case FXL_ERR_VERTS_FULL: return "post-transform vertex buffer full";
    case FXL_ERR_TRIS_FULL: return "triangle buffer full";
    case FXL_ERR_MESH: return "invalid mesh";
    case FXL_ERR_TEXTURE: return "invalid texture";
    default: return "unknown status";
    }
}

void fxl_put_pixel(uint8_t *band, uint16_t width, fxl_format_t fmt, int x, int y, fxl_color_t c)
{
    unsigned r = FXL_RED(c), g = FXL_GREEN(c), b = FXL_BLUE(c);
    uint32_t stride = fxl_row_bytes(width, fmt);
    uint8_t *p;
    unsigned v;
    if (x < 0 || y < 0 || x >= width)
        return;
    switch (fmt) {
    case FXL_FMT_RGB565_LE: case FXL_FMT_RGB565_BE:
        v = ((r & 0xF8u) << 8) | ((g & 0xFCu) << 3) | (b >> 3);
        p = band + (uint32_t)y * stride + 2u * (uint32_t)x;
        if (fmt == FXL_FMT_RGB565_LE) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); }
        else { p[0] = (uint8_t)(v >> 8); p[1] = (uint8_t)v; }
        break;
    case FXL_FMT_RGB888:
        p = band + (uint32_t)y * stride + 3u * (uint32_t)x;
        p[0] = (uint8_t)r; p[1] = (uint8_t)g; p[2] = (uint8_t)b;
        break;
    case FXL_FMT_GRAY8:
        band[(uint32_t)y * stride + (uint32_t)x] = (uint8_t)fxl__luma(r, g, b);
        break;
    case FXL_FMT_GRAY4:
        v = fxl__luma(r, g, b) >> 4;
        p = band + (uint32_t)y * stride + (uint32_t)x / 2u;
        *p = (x & 1) ? (uint8_t)((*p & 0xF0u) | v) : (uint8_t)((*p & 0x0Fu) | (v << 4));
        break;
    case FXL_FMT_MONO1:
        p = band + (uint32_t)(y >> 3) * stride + (uint32_t)x;
        if (fxl__luma(r, g, b) >= fxl__dither(x, y))
            *p = (uint8_t)(*p | (1u << (y & 7)));
        else
            *p = (uint8_t)(*p & ~(1u << (y & 7)));
        break;
    default:
        break;
    }
}

fxl_color_t fxl_get_pixel(const uint8_t *band, uint16_t width, fxl_format_t fmt, int x, int y)
{
    uint32_t stride = fxl_row_bytes(width, fmt);
    const uint8_t *p;
    unsigned v, r, g, b;
    if (x < 0 || y < 0 || x >= width)
        return 0;
    switch (fmt) {
    case FXL_FMT_RGB565_LE: case FXL_FMT_RGB565_BE:
        p = band + (uint32_t)y * stride + 2u * (uint32_t)x;
        v = fmt == FXL_FMT_RGB565_LE ? (unsigned)p[0] | ((unsigned)p[1] << 8)
                                     : (unsigned)p[1] | ((unsigned)p[0] << 8);
        r = (v >> 11) & 31u; g = (v >> 5) & 63u; b = v & 31u;
        return FXL_RGB((r << 3) | (r >> 2), (g << 2) | (g >> 4), (b << 3) | (b >> 2));
    case FXL_FMT_RGB888:
        p = band + (uint32_t)y * stride + 3u * (uint32_t)x;
        return FXL_RGB(p[0], p[1], p[2]);
    case FXL_FMT_GRAY8:
        v = band[(uint32_t)y * stride + (uint32_t)x];
        return FXL_RGB(v, v, v);
    case FXL_FMT_GRAY4:
        v = band[(uint32_t)y * stride + (uint32_t)x / 2u];
        v = (x & 1) ? (v & 15u) : (v >> 4);
        v *= 17u;
        return FXL_RGB(v, v, v);
    case FXL_FMT_MONO1:
        v = (band[(uint32_t)(y >> 3) * stride + (uint32_t)x] >> (y & 7)) & 1u;
        return v ? 0xFFFFFFu : 0;
    default:
        return 0;
    }
}

#if FXL_ENABLE_RGB565
/* Fills n 2-byte pixels from p with the bytes (a, b): memset when they are equal, else up to
 * a 4-byte boundary by bytes, then 32-bit stores of the replicated pattern (four per loop
 * turn), then the tail. The word is assembled from the bytes as they lie in memory, so the
 * result does not depend on the byte order. */
static void fxl__fill2(uint8_t *p, int n, uint8_t a, uint8_t b)
{
    union { uint32_t w; uint8_t c[4]; } pat;
    uint8_t *w;
    int k, nw;
    if (a == b) {
        memset(p, a, (size_t)n * 2u);
        return;
    }
    if ((uintptr_t)p & 1u) {                   /* odd address: bytes */
        for (k = 0; k < n; k++) {
            p[2 * k] = a;
            p[2 * k + 1] = b;
        }
        return;
    }
    if (n > 0 && ((uintptr_t)p & 2u)) {
        p[0] = a;
        p[1] = b;
        p += 2;
        n--;
    }
    pat.c[0] = a; pat.c[1] = b; pat.c[2] = a; pat.c[3] = b;
    /* 4-byte aligned here. The words are stored with memcpy, which is what C allows into a
     * byte buffer; told the alignment, gcc and clang make each one a single word store. */
#if defined(__GNUC__)
    w = (uint8_t *)__builtin_assume_aligned(p, 4);
#else
    w = p;
#endif
    nw = n / 2;
    for (k = 0; k + 4 <= nw; k += 4) {
        memcpy(w + 4 * k, &pat.w, 4);
        memcpy(w + 4 * k + 4, &pat.w, 4);
        memcpy(w + 4 * k + 8, &pat.w, 4);
        memcpy(w + 4 * k + 12, &pat.w, 4);
    }
    for (; k < nw; k++)
        memcpy(w + 4 * k, &pat.w, 4);
    if (n & 1) {
        p[4 * nw] = a;
        p[4 * nw + 1] = b;
    }
}
#endif

/* Rows after the first: a copy of the first row where the C library's memcpy is faster than
 * a word loop (64-bit hosts), the fill again elsewhere (32-bit cores: one store per 4 bytes
 * against a load and a store). */
#if UINTPTR_MAX > 0xFFFFFFFFu
#define FXL__CLEAR_COPY 1
#else
#define FXL__CLEAR_COPY 0
#endif

void fxl__clear_region(fxl__region_t *rg, fxl_color_t c, int with_depth)
{
    unsigned r = FXL_RED(c), g = FXL_GREEN(c), b = FXL_BLUE(c);
    int y, w = rg->x1 - rg->x0;
#if FXL_ENABLE_RGB565 || FXL_ENABLE_GRAY4
    unsigned v;
#endif
#if FXL_ENABLE_RGB888 || FXL_ENABLE_MONO1
    int x;
#endif
    if (w <= 0 || rg->y1 <= rg->y0)
        return;
    rg->r->stats.pixels_cleared += (uint32_t)w * (uint32_t)(rg->y1 - rg->y0);
    for (y = rg->y0; y < rg->y1; y++) {
        uint8_t *row = rg->color + (uint32_t)(y - rg->band_y0) * rg->stride;
        /* Colour formats: fill the first row, copy it to the others. */
        if (y > rg->y0 && ((FXL__CLEAR_COPY && (FXL__FMT_IS(rg->format, FXL_FMT_RGB565_LE, FXL_ENABLE_RGB565) ||
                                                FXL__FMT_IS(rg->format, FXL_FMT_RGB565_BE, FXL_ENABLE_RGB565))) ||
                           FXL__FMT_IS(rg->format, FXL_FMT_RGB888, FXL_ENABLE_RGB888))) {
            uint32_t bpp = rg->format == FXL_FMT_RGB888 ? 3u : 2u;
            memcpy(row + bpp * (uint32_t)rg->x0,
                   rg->color + (uint32_t)(rg->y0 - rg->band_y0) * rg->stride + bpp * (uint32_t)rg->x0,
                   (size_t)w * bpp);
        } else
        switch (rg->format) {
#if FXL_ENABLE_RGB565
        case FXL_FMT_RGB565_LE: case FXL_FMT_RGB565_BE:
            v = ((r & 0xF8u) << 8) | ((g & 0xFCu) << 3) | (b >> 3);
            if (rg->format == FXL_FMT_RGB565_LE)
                fxl__fill2(row + 2 * rg->x0, w, (uint8_t)v, (uint8_t)(v >> 8));
            else
                fxl__fill2(row + 2 * rg->x0, w, (uint8_t)(v >> 8), (uint8_t)v);
            break;
#endif
#if FXL_ENABLE_RGB888
        case FXL_FMT_RGB888:
            if (r == g && g == b) {
                memset(row + 3 * rg->x0, (int)r, (size_t)w * 3u);
            } else {
                uint8_t *p = row + 3 * rg->x0;
                for (x = 0; x < w; x++) {
                    p[3 * x] = (uint8_t)r; p[3 * x + 1] = (uint8_t)g; p[3 * x + 2] = (uint8_t)b;
                }
            }
            break;
#endif
#if FXL_ENABLE_GRAY8
        case FXL_FMT_GRAY8:
            memset(row + rg->x0, (int)fxl__luma(r, g, b), (size_t)w);
            break;
#endif
#if FXL_ENABLE_GRAY4
        case FXL_FMT_GRAY4:
            /* Regions are aligned to even x (pipeline.c), the last may end on an odd width. */
            v = fxl__luma(r, g, b) >> 4;
            memset(row + rg->x0 / 2, (int)(v | (v << 4)), (size_t)(w + 1) / 2u);
            break;
#endif
#if FXL_ENABLE_MONO1
        case FXL_FMT_MONO1: {
            /* Regions are whole pages: handle 8 rows at once. */
            unsigned luma = fxl__luma(r, g, b);
            uint8_t *p;
            if ((y & 7) != 0)
                break;
            p = rg->color + (uint32_t)((y - rg->band_y0) >> 3) * rg->stride;
#if defined(__OPTIMIZE_SIZE__)
            for (x = 0; x < 8; x++)   /* the page row by row: every bit of it, as below */
                fxl__mono_span(p, rg->x0, rg->x1, y + x, luma);
#else
            for (x = rg->x0; x < rg->x1; x++) {
                unsigned bits = 0, k;
                for (k = 0; k < 8; k++)
                    if (luma >= fxl__dither(x, y + (int)k))
                        bits |= 1u << k;
                p[x] = (uint8_t)bits;
            }
#endif
            break;
        }
#endif
        default:
            break;
        }
#if FXL_DEPTH_BITS
        if (with_depth && rg->depth) {
            uint8_t *d = (uint8_t *)rg->depth +
                ((uint32_t)(y - rg->band_y0) * rg->width + (uint32_t)rg->x0) * (FXL_DEPTH_BITS / 8u);
            memset(d, 0xFF, (size_t)w * (FXL_DEPTH_BITS / 8u));
        }
#else
        (void)with_depth;
#endif
    }
}

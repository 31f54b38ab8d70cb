/* The scene set: see scenes.h. Geometry is generated in double and quantized to Q16.16;
 * the camera uses the math core (q16_mat4_perspective, q16_mat4_look_at). */
#include "scenes.h"

#include <math.h>
#include <string.h>

#define PI 3.14159265358979323846

static const char *const names[SCENE_COUNT] = {
    "cube", "spheres", "fan48", "needles", "heightfield", "textured", "big12", "far", "demo",
    "spheres_gouraud", "big12_tilted"
};

const char *scene_name(int which)
{
    return which >= 0 && which < SCENE_COUNT ? names[which] : "?";
}

int scene_find(const char *name)
{
    int i;
    for (i = 0; i < SCENE_COUNT; i++)
        if (strcmp(name, names[i]) == 0)
            return i;
    return -1;
}

static q16_t q(double x) { return (q16_t)floor(x * 65536.0 + 0.5); }
static q16_vec3_t qv(double x, double y, double z) { return q16_vec3(q(x), q(y), q(z)); }

/* model = T(tx,ty,tz) * Ry(ay) * Rx(ax) * S(s), angles in degrees. */
static void model_matrix(q16_mat4_t *m, double tx, double ty, double tz, double ay, double ax, double s)
{
    double cy = cos(ay * PI / 180), sy = sin(ay * PI / 180);
    double cx = cos(ax * PI / 180), sx = sin(ax * PI / 180);
    /* R = Ry * Rx, columns */
    double r[3][3];
    int c, k;
    r[0][0] = cy;  r[0][1] = 0;   r[0][2] = -sy;          /* column 0 (x axis) */
    r[1][0] = sy * sx; r[1][1] = cx; r[1][2] = cy * sx;   /* column 1 */
    r[2][0] = sy * cx; r[2][1] = -sx; r[2][2] = cy * cx;  /* column 2 */
    memset(m, 0, sizeof *m);
    for (c = 0; c < 3; c++)
        for (k = 0; k < 3; k++)
            m->m[c * 4 + k] = q(r[c][k] * s);
    m->m[12] = q(tx); m->m[13] = q(ty); m->m[14] = q(tz); m->m[15] = Q16_ONE;
}

static void camera(scene_buf_t *sb, int w, int h, double fovy, double zn, double zf,
                   double ex, double ey, double ez, double tx, double ty, double tz)
{
    q16_mat4_perspective(&sb->scene.camera.proj, (q16_angle_t)(fovy / 360.0 * 4294967296.0),
                         q((double)w / h), q(zn), q(zf));
    q16_mat4_look_at(&sb->scene.camera.view, qv(ex, ey, ez), qv(tx, ty, tz), qv(0, 1, 0));
}

static fxl_material_t *new_material(scene_buf_t *sb, int obj, fxl_color_t c, int shade)
{
    fxl_material_t *m = &sb->materials[obj];
    memset(m, 0, sizeof *m);
    m->color = c;
    m->state.depth_test = 1;
    m->state.depth_write = 1;
    m->state.cull = FXL_CULL_BACK;
    m->state.shade = (uint8_t)shade;
    m->state.persp = FXL_PERSP_EXACT;
    return m;
}

/* Starts object number sb->scene.object_count with its mesh at the current buffer ends. */
static int begin(scene_buf_t *sb, fxl_color_t c, int shade)
{
    int o = sb->scene.object_count++;
    fxl_mesh_t *me = &sb->meshes[o];
    memset(me, 0, sizeof *me);
    memset(&sb->objects[o], 0, sizeof sb->objects[o]);
    me->positions = &sb->pos[sb->nv];
    me->normals = &sb->nrm[sb->nv];
    me->colors = &sb->col[sb->nv];
    me->uvs = &sb->uv[sb->nv];
    me->indices = &sb->idx[sb->ni];
    sb->objects[o].mesh = me;
    sb->objects[o].material = new_material(sb, o, c, shade);
    q16_mat4_identity(&sb->objects[o].model);
    return o;
}

static int vtx(scene_buf_t *sb, int o, double x, double y, double z, double nx, double ny, double nz,
               fxl_color_t c, double u, double v)
{
    fxl_mesh_t *me = &sb->meshes[o];
    uint32_t i = sb->nv++;
    double l = sqrt(nx * nx + ny * ny + nz * nz);
    if (l == 0) l = 1;
    sb->pos[i] = qv(x, y, z);
    sb->nrm[i] = qv(nx / l, ny / l, nz / l);
    sb->col[i] = c;
    sb->uv[i].u = q(u);
    sb->uv[i].v = q(v);
    return me->vertex_count++;
}

static void tri(scene_buf_t *sb, int o, int a, int b, int c)
{
    fxl_mesh_t *me = &sb->meshes[o];
    sb->idx[sb->ni++] = (uint16_t)a;
    sb->idx[sb->ni++] = (uint16_t)b;
    sb->idx[sb->ni++] = (uint16_t)c;
    me->tri_count++;
}

static void end(scene_buf_t *sb, int o)
{
    fxl_mesh_compute_bounds(&sb->meshes[o]);
}

static fxl_color_t rgb(double r, double g, double b)
{
    return FXL_RGB((unsigned)(r * 255 + 0.5), (unsigned)(g * 255 + 0.5), (unsigned)(b * 255 + 0.5));
}

/* A box of half sizes (hx, hy, hz): 24 vertices with face normals and uvs. */
static int box(scene_buf_t *sb, fxl_color_t c, int shade, double hx, double hy, double hz, int corner_colors)
{
    static const int faces[6][4][3] = {
        { {1, -1, -1}, {1, 1, -1}, {1, 1, 1}, {1, -1, 1} },      /* +x */
        { {-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}, {-1, -1, -1} },  /* -x */
        { {-1, 1, -1}, {-1, 1, 1}, {1, 1, 1}, {1, 1, -1} },      /* +y */
        { {-1, -1, 1}, {-1, -1, -1}, {1, -1, -1}, {1, -1, 1} },  /* -y */
        { {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1} },      /* +z */
        { {1, -1, -1}, {-1, -1, -1}, {-1, 1, -1}, {1, 1, -1} },  /* -z */
    };
    static const double normals[6][3] = { {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1} };
    static const double uvs[4][2] = { {0, 1}, {1, 1}, {1, 0}, {0, 0} };
    int o = begin(sb, c, shade), f, k;
    for (f = 0; f < 6; f++) {
        int v[4];
        for (k = 0; k < 4; k++) {
            const int *p = faces[f][k];
            fxl_color_t cc = corner_colors
                ? rgb(0.25 + 0.7 * (p[0] > 0), 0.2 + 0.75 * (p[1] > 0), 0.3 + 0.6 * (p[2] > 0)) : c;
            v[k] = vtx(sb, o, p[0] * hx, p[1] * hy, p[2] * hz, normals[f][0], normals[f][1],
                       normals[f][2], cc, uvs[k][0], uvs[k][1]);
        }
        tri(sb, o, v[0], v[1], v[2]);
        tri(sb, o, v[0], v[2], v[3]);
    }
    end(sb, o);
    return o;
}

/* UV sphere: slices x stacks gives 2 * slices * (stacks - 1) triangles. */
static int sphere(scene_buf_t *sb, fxl_color_t c, int shade, double r, int slices, int stacks)
{
    int o = begin(sb, c, shade), i, j, top, bot, base;
    top = vtx(sb, o, 0, r, 0, 0, 1, 0, c, 0.5, 0);
    base = top + 1;
    for (j = 1; j < stacks; j++) {
        double th = PI * j / stacks;
        for (i = 0; i < slices; i++) {
            double ph = 2 * PI * i / slices;
            double x = sin(th) * cos(ph), y = cos(th), z = -sin(th) * sin(ph);
            fxl_color_t cc = rgb(FXL_RED(c) / 255.0 * (0.75 + 0.25 * x), FXL_GREEN(c) / 255.0 * (0.8 + 0.2 * y),
                                 FXL_BLUE(c) / 255.0 * (0.85 + 0.15 * z));
            vtx(sb, o, r * x, r * y, r * z, x, y, z, cc, (double)i / slices, (double)j / stacks);
        }
    }
    bot = vtx(sb, o, 0, -r, 0, 0, -1, 0, c, 0.5, 1);
    for (i = 0; i < slices; i++) {
        int i2 = (i + 1) % slices;
        tri(sb, o, top, base + i, base + i2);
        tri(sb, o, bot, base + (stacks - 2) * slices + i2, base + (stacks - 2) * slices + i);
    }
    for (j = 0; j + 1 < stacks - 1; j++)
        for (i = 0; i < slices; i++) {
            int i2 = (i + 1) % slices;
            int a = base + j * slices + i, b = base + j * slices + i2;
            int cc = base + (j + 1) * slices + i, d = base + (j + 1) * slices + i2;
            tri(sb, o, a, cc, d);
            tri(sb, o, a, d, b);
        }
    end(sb, o);
    return o;
}

static void textures(scene_buf_t *sb)
{
    int x, y;
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++) {
            /* checker with a colour ramp and an 'F' glyph in the top-left cell */
            int chk = ((x >> 3) ^ (y >> 3)) & 1;
            unsigned r = chk ? 26u : 10u + (unsigned)(x >> 3), g = chk ? 46u + (unsigned)(y >> 3) : 26u,
                     b = chk ? 18u : 21u;
            int fx = x - 1, fy = y - 1;
            if (fx >= 0 && fx < 6 && fy >= 0 && fy < 7 && (fx == 0 || fy == 0 || (fy == 3 && fx < 4))) {
                r = 31; g = 63; b = 0;
            }
            sb->tex565[y * 64 + x] = (uint16_t)((r << 11) | (g << 5) | b);
            {
                int d = ((x - 20) * (x - 20) + (y - 40) * (y - 40)) / 16;
                sb->texgray[y * 64 + x] = (uint8_t)(d > 255 ? 0 : 255 - d);
            }
        }
    for (x = 0; x < 16; x++)
        sb->palette[x] = rgb(0.5 + 0.5 * sin(x * 0.7), 0.5 + 0.5 * sin(x * 1.3 + 1), 0.5 + 0.5 * sin(x * 0.4 + 2));
    for (y = 0; y < 32; y++)
        for (x = 0; x < 32; x++)
            sb->texpal[y * 32 + x] = (uint8_t)(((x + 2 * y) / 5) % 16);
    sb->texpal[3 * 32 + 3] = 15;
    memset(sb->textures, 0, sizeof sb->textures);
    sb->textures[0].texels = sb->tex565;
    sb->textures[0].width = 64; sb->textures[0].height = 64;
    sb->textures[0].format = FXL_TEX_RGB565;
    sb->textures[0].wrap = FXL_WRAP_REPEAT;
    sb->textures[1].texels = sb->texpal;
    sb->textures[1].palette = sb->palette;
    sb->textures[1].palette_count = 16;
    sb->textures[1].width = 32; sb->textures[1].height = 32;
    sb->textures[1].format = FXL_TEX_PAL8;
    sb->textures[1].wrap = FXL_WRAP_CLAMP;
    sb->textures[2].texels = sb->texgray;
    sb->textures[2].width = 64; sb->textures[2].height = 64;
    sb->textures[2].format = FXL_TEX_GRAY8;
    sb->textures[2].wrap = FXL_WRAP_REPEAT;
    sb->textures[2].filter = FXL_FILTER_BILINEAR;
}

static void lights(scene_buf_t *sb, int n)
{
    sb->lights[0].dir = qv(0.48, 0.78, 0.40);
    sb->lights[0].color = FXL_RGB(230, 220, 200);
    sb->lights[1].dir = qv(-0.7, 0.2, -0.68);
    sb->lights[1].color = FXL_RGB(60, 70, 110);
    sb->scene.lights = sb->lights;
    sb->scene.light_count = (uint8_t)n;
    sb->scene.ambient = FXL_RGB(40, 40, 48);
}

static double hf(double x, double z)
{
    return 0.45 * sin(0.9 * x + 0.3) * cos(0.7 * z - 0.2) + 0.2 * sin(2.1 * x - 1.3 * z) + 0.05 * x;
}

int scene_build(scene_buf_t *sb, int which, int w, int h, int frame)
{
    int o, i, j, k;
    double t = frame * 0.05;
    memset(&sb->scene, 0, sizeof sb->scene);
    sb->nv = sb->ni = 0;
    sb->scene.objects = sb->objects;
    sb->scene.clear_color = FXL_RGB(20, 30, 60);
    sb->name = scene_name(which);
    textures(sb);
    lights(sb, 0);
    switch (which) {
    case SCENE_CUBE:
        lights(sb, 2);
        camera(sb, w, h, 50, 0.5, 20, 0.9, 1.3, 3.4, 0, 0, 0);
        o = box(sb, 0, FXL_SHADE_LIT, 0.8, 0.8, 0.8, 1);
        model_matrix(&sb->objects[o].model, 0.1, 0, 0, 25 + 40 * t, 10 + 15 * t, 1.0);
        break;
    case SCENE_SPHERES:
    case SCENE_SPHERES_GOURAUD:
        lights(sb, 2);
        camera(sb, w, h, 55, 0.5, 40, 0.4, 1.8, 5.6, 0, -0.2, 0);
        for (i = 0; i < 20; i++) {
            double x = (i % 5) * 1.25 - 2.5 + 0.2 * sin(i * 2.3), z = (i / 5) * -1.4 + 1.6 + 0.3 * cos(i * 1.1);
            double y = 0.3 * sin(i * 0.9 + t);
            fxl_color_t c = rgb(0.4 + 0.6 * ((i * 37) % 11) / 10.0, 0.3 + 0.7 * ((i * 53) % 7) / 6.0,
                                0.3 + 0.7 * ((i * 29) % 5) / 4.0);
            o = sphere(sb, c, which == SCENE_SPHERES ? FXL_SHADE_LIT : FXL_SHADE_GOURAUD, 0.55, 20, 11);
            if (i % 3 == 0) {
                sb->materials[o].specular = FXL_RGB(200, 200, 200);
                sb->materials[o].shininess = 24;
            }
            model_matrix(&sb->objects[o].model, x, y, z, i * 17.0, i * 9.0, 1.0);
        }
        break;
    case SCENE_FAN48:
    case SCENE_NEEDLES: {
        int n = which == SCENE_FAN48 ? 48 : 80;
        int c;
        camera(sb, w, h, 45, 0.5, 20, 0.3, -0.2, 4.0, 0.1, 0.05, 0);
        o = begin(sb, 0, FXL_SHADE_GOURAUD);
        sb->materials[o].state.cull = FXL_CULL_NONE;
        c = vtx(sb, o, 0.13, 0.07, 0, 0, 0, 1, FXL_RGB(255, 255, 255), 0, 0);
        for (i = 0; i <= n; i++) {
            double a, r;
            if (which == SCENE_FAN48) {
                a = 2 * PI * (i + 0.3 * sin(i * 1.7)) / n + 0.1;
                r = 1.1 + 0.25 * sin(i * 2.9);
                if (i == n) { a = 2 * PI * (0 + 0.3 * sin(0.0)) / n + 0.1 + 2 * PI; r = 1.1; }
            } else {
                a = 0.35 + i * 0.0045 + 0.0015 * sin(i * 3.1);
                r = 1.9 + 0.1 * sin(i * 1.3);
            }
            vtx(sb, o, 0.13 + r * cos(a), 0.07 + r * sin(a), 0.2 * sin(a * 1.5), 0, 0, 1,
                rgb(0.5 + 0.5 * cos(a), 0.5 + 0.5 * sin(a * 1.3), (double)i / n), 0, 0);
        }
        for (i = 0; i < n; i++) {
            int a = c + 1 + i, b = c + 2 + i;
            if (which == SCENE_FAN48 && i == n - 1)
                b = c + 1;          /* close the fan on the first rim vertex */
            tri(sb, o, c, a, b);
        }
        end(sb, o);
        break;
    }
    case SCENE_HEIGHTFIELD: {
        const int N = 41;
        /* eye 4 cm above the ground with a 5 cm near plane: the nearest triangles cross it */
        camera(sb, w, h, 70, 0.05, 30, 0.35, hf(0.35, 5.2) + 0.1, 5.2, -0.6, -0.3, 2);
        o = begin(sb, 0, FXL_SHADE_GOURAUD);
        for (j = 0; j < N; j++)
            for (i = 0; i < N; i++) {
                double x = -8 + 16.0 * i / (N - 1), z = -8 + 16.0 * j / (N - 1), y = hf(x, z);
                vtx(sb, o, x, y, z, 0, 1, 0,
                    rgb(0.2 + 0.5 * (y + 0.7), 0.35 + 0.3 * sin(x * 0.5), 0.25 + 0.2 * cos(z * 0.7)), 0, 0);
            }
        for (j = 0; j + 1 < N; j++)
            for (i = 0; i + 1 < N; i++) {
                int a = j * N + i, b = a + 1, c = a + N, d = c + 1;
                tri(sb, o, a, c, d);
                tri(sb, o, a, d, b);
            }
        end(sb, o);
        break;
    }
    case SCENE_TEXTURED: {
        camera(sb, w, h, 60, 0.3, 40, -1.2, 2.4, 4.0, 0.4, 0.0, -2);
        /* floor, RGB565 repeated 6 x 6 */
        o = begin(sb, FXL_RGB(255, 255, 255), FXL_SHADE_GOURAUD);
        sb->materials[o].texture = &sb->textures[0];
        k = vtx(sb, o, -5, 0, 4, 0, 1, 0, FXL_RGB(255, 255, 255), 0, 2.5);
        vtx(sb, o, 5, 0, 4, 0, 1, 0, FXL_RGB(255, 240, 220), 2.5, 2.5);
        vtx(sb, o, 5, 0, -6, 0, 1, 0, FXL_RGB(200, 220, 255), 2.5, 0);
        vtx(sb, o, -5, 0, -6, 0, 1, 0, FXL_RGB(255, 255, 255), 0, 0);
        tri(sb, o, k, k + 1, k + 2);
        tri(sb, o, k, k + 2, k + 3);
        end(sb, o);
        /* wall, PAL8 clamped, uv beyond 0..1 */
        o = begin(sb, FXL_RGB(255, 255, 255), FXL_SHADE_GOURAUD);
        sb->materials[o].texture = &sb->textures[1];
        k = vtx(sb, o, -3, 0, -4, 0, 0, 1, FXL_RGB(255, 255, 255), -0.2, 1.1);
        vtx(sb, o, 2.5, 0, -5.5, 0, 0, 1, FXL_RGB(255, 255, 255), 1.2, 1.1);
        vtx(sb, o, 2.5, 3, -5.5, 0, 0, 1, FXL_RGB(255, 255, 200), 1.2, -0.1);
        vtx(sb, o, -3, 3, -4, 0, 0, 1, FXL_RGB(255, 255, 255), -0.2, -0.1);
        tri(sb, o, k, k + 1, k + 2);
        tri(sb, o, k, k + 2, k + 3);
        end(sb, o);
        /* box, GRAY8 bilinear */
        o = box(sb, FXL_RGB(255, 210, 160), FXL_SHADE_GOURAUD, 0.6, 0.6, 0.6, 0);
        sb->materials[o].texture = &sb->textures[2];
        model_matrix(&sb->objects[o].model, 1.3, 0.6, -1.5, 33, 0, 1.0);
        break;
    }
    case SCENE_BIG12: {
        /* 6 camera-facing quads (12 triangles) tiling the middle half of the screen, each at
         * its own depth, with a slight overlap where neighbours meet. */
        double hw = 3.0 * tan(30 * PI / 180) * w / h, hh = 3.0 * tan(30 * PI / 180) * 0.5;
        camera(sb, w, h, 60, 0.5, 20, 0, 0, 3, 0, 0, 0);
        o = begin(sb, 0, FXL_SHADE_GOURAUD);
        sb->materials[o].state.cull = FXL_CULL_NONE;
        for (i = 0; i < 6; i++) {
            double z = -0.3 * (i % 3), sc = (3.0 - z) / 3.0;   /* same screen size at depth z */
            double x0 = (-hw + 2 * hw * i / 6 - 0.02) * sc, x1 = (-hw + 2 * hw * (i + 1) / 6 + 0.02) * sc;
            k = vtx(sb, o, x0, -hh * sc, z, 0, 0, 1, rgb(0.1 + 0.13 * i, 0.9 - 0.1 * i, 0.3), 0, 0);
            vtx(sb, o, x1, -hh * sc, z, 0, 0, 1, rgb(0.2 + 0.12 * i, 0.8 - 0.1 * i, 0.5), 0, 0);
            vtx(sb, o, x1, hh * sc, z, 0, 0, 1, rgb(0.9 - 0.1 * i, 0.3 + 0.1 * i, 0.95 - 0.1 * i), 0, 0);
            vtx(sb, o, x0, hh * sc, z, 0, 0, 1, rgb(0.8 - 0.1 * i, 0.2 + 0.1 * i, 0.85 - 0.1 * i), 0, 0);
            tri(sb, o, k, k + 1, k + 2);
            tri(sb, o, k, k + 2, k + 3);
        }
        end(sb, o);
        break;
    }
    case SCENE_BIG12_TILTED: {
        /* A slightly folded strip of 6 quads across the middle half of the screen. */
        camera(sb, w, h, 60, 0.5, 20, 0, 0, 3, 0, 0, 0);
        o = begin(sb, 0, FXL_SHADE_GOURAUD);
        sb->materials[o].state.cull = FXL_CULL_NONE;
        {
            double hw = 3.0 * tan(30 * PI / 180) * w / h, hh = 3.0 * tan(30 * PI / 180) * 0.5;
            for (i = 0; i <= 6; i++) {
                double x = -hw + 2 * hw * i / 6, z = (i % 2) ? -0.15 : 0.0;
                vtx(sb, o, x, -hh, z, 0, 0, 1, rgb(0.1 + 0.8 * i / 6.0, 0.9 - 0.7 * i / 6.0, 0.3), 0, 0);
                vtx(sb, o, x, hh, z, 0, 0, 1, rgb(0.9 - 0.5 * i / 6.0, 0.2 + 0.1 * i, 0.95 - 0.1 * i), 0, 0);
            }
            for (i = 0; i < 6; i++) {
                int a = 2 * i, b = 2 * i + 1, c = 2 * i + 2, d = 2 * i + 3;
                tri(sb, o, a, c, d);
                tri(sb, o, a, d, b);
            }
        }
        end(sb, o);
        break;
    }
    case SCENE_FAR: {
        camera(sb, w, h, 60, 0.1, 100, 0, 0.6, 0, 0.2, 0.4, -5);
        /* ground reaching far behind and beside the camera */
        o = begin(sb, 0, FXL_SHADE_GOURAUD);
        sb->materials[o].state.cull = FXL_CULL_NONE;
        k = vtx(sb, o, -300, 0, 50, 0, 1, 0, FXL_RGB(170, 100, 60), 0, 0);
        vtx(sb, o, 250, 0, 40, 0, 1, 0, FXL_RGB(100, 170, 70), 0, 0);
        vtx(sb, o, 20, -0.1, -90, 0, 1, 0, FXL_RGB(120, 120, 130), 0, 0);
        tri(sb, o, k, k + 1, k + 2);
        end(sb, o);
        /* a triangle with corners ~10^4 px off screen at moderate depth */
        o = begin(sb, 0, FXL_SHADE_GOURAUD);
        sb->materials[o].state.cull = FXL_CULL_NONE;
        k = vtx(sb, o, -200, -3, -6, 0, 0, 1, FXL_RGB(250, 250, 60), 0, 0);
        vtx(sb, o, 150, 20, -6.5, 0, 0, 1, FXL_RGB(60, 250, 250), 0, 0);
        vtx(sb, o, 0.4, 180, -5.5, 0, 0, 1, FXL_RGB(250, 60, 250), 0, 0);
        tri(sb, o, k, k + 1, k + 2);
        end(sb, o);
        /* and a sliver crossing the near plane right in front of the eye */
        o = begin(sb, 0, FXL_SHADE_GOURAUD);
        sb->materials[o].state.cull = FXL_CULL_NONE;
        /* (moderate colours: across a 2-px sliver, 1/16-px vertex snapping alone moves a
         * steep gradient by several levels, which is not what this scene tests) */
        k = vtx(sb, o, -0.3, 0.5, 1.0, 0, 0, 1, FXL_RGB(230, 200, 250), 0, 0);
        vtx(sb, o, 0.9, 0.45, -3.0, 0, 0, 1, FXL_RGB(150, 110, 200), 0, 0);
        vtx(sb, o, 0.5, 0.9, -2.0, 0, 0, 1, FXL_RGB(128, 40, 255), 0, 0);
        tri(sb, o, k, k + 1, k + 2);
        end(sb, o);
        break;
    }
    case SCENE_DEMO:
    default:
        if (which != SCENE_DEMO)
            return -1;
        lights(sb, 2);
        camera(sb, w, h, 55, 0.3, 30, -1.6, 1.9, 4.6, 0.3, 0.3, -1.0);
        /* textured floor */
        o = begin(sb, FXL_RGB(255, 255, 255), FXL_SHADE_GOURAUD);
        sb->materials[o].texture = &sb->textures[0];
        k = vtx(sb, o, -5, 0, 3, 0, 1, 0, FXL_RGB(255, 255, 255), 0, 4);
        vtx(sb, o, 5, 0, 3, 0, 1, 0, FXL_RGB(255, 230, 200), 4, 4);
        vtx(sb, o, 5, 0, -7, 0, 1, 0, FXL_RGB(150, 170, 230), 4, 0);
        vtx(sb, o, -5, 0, -7, 0, 1, 0, FXL_RGB(220, 220, 220), 0, 0);
        tri(sb, o, k, k + 1, k + 2);
        tri(sb, o, k, k + 2, k + 3);
        end(sb, o);
        /* lit sphere with specular */
        o = sphere(sb, FXL_RGB(220, 80, 60), FXL_SHADE_LIT, 0.9, 24, 14);
        sb->materials[o].specular = FXL_RGB(255, 255, 255);
        sb->materials[o].shininess = 20;
        model_matrix(&sb->objects[o].model, -1.2, 0.9, -1.8, 20 * t, 0, 1.0);
        /* textured (palette) cube, rotated, sunk into the floor */
        o = box(sb, FXL_RGB(255, 255, 255), FXL_SHADE_GOURAUD, 0.7, 0.7, 0.7, 1);
        sb->materials[o].texture = &sb->textures[1];
        model_matrix(&sb->objects[o].model, 0.7, 0.45, -0.9, 35 + 30 * t, 12, 1.0);
        /* Gouraud pyramid piercing the cube's right side */
        o = begin(sb, 0, FXL_SHADE_GOURAUD);
        k = vtx(sb, o, 0, 1.6, 0, 0, 1, 0, FXL_RGB(255, 255, 80), 0, 0);
        vtx(sb, o, -0.8, 0, 0.6, 0, 1, 0, FXL_RGB(255, 40, 40), 0, 0);
        vtx(sb, o, 0.9, 0, 0.5, 0, 1, 0, FXL_RGB(40, 255, 40), 0, 0);
        vtx(sb, o, 0.1, 0, -0.9, 0, 1, 0, FXL_RGB(40, 80, 255), 0, 0);
        tri(sb, o, k, k + 1, k + 2);
        tri(sb, o, k, k + 2, k + 3);
        tri(sb, o, k, k + 3, k + 1);
        tri(sb, o, k + 1, k + 3, k + 2);
        end(sb, o);
        model_matrix(&sb->objects[o].model, 1.6, 0.0, -0.5, -15, 0, 1.1);
        /* lit slab behind, at a distance, crossing the sphere's shadow side */
        o = box(sb, FXL_RGB(120, 220, 190), FXL_SHADE_LIT, 1.8, 0.35, 0.25, 0);
        sb->materials[o].specular = FXL_RGB(120, 120, 120);
        sb->materials[o].shininess = 12;
        model_matrix(&sb->objects[o].model, -0.2, 1.3, -3.6, 28, 8, 1.0);
        break;
    }
    return 0;
}

uint32_t scene_vert_cap(const scene_buf_t *sb)
{
    return fxl_scene_vertex_count(&sb->scene) + 4096u;
}

uint32_t scene_tri_cap(const scene_buf_t *sb)
{
    return fxl_scene_tri_count(&sb->scene) * 2u + 1024u;
}

#include "ppm.h"

#include <stdio.h>

int fxl_sim_write_ppm(const char *path, const uint8_t *rgb, int w, int h)
{
    FILE *f = fopen(path, "wb");
    size_t n = (size_t)w * (size_t)h;
    int ok;
    if (!f)
        return -1;
    ok = fprintf(f, "P6\n%d %d\n255\n", w, h) > 0 && fwrite(rgb, 3, n, f) == n;
    if (fclose(f) != 0)
        ok = 0;
    return ok ? 0 : -1;
}

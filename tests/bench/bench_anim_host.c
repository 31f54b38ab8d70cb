/* Host driver of the skinning and picking benchmark: runs one measured call so that
 * callgrind (--toggle-collect=bench_skin etc.) counts it.
 *   bench_anim_host skin BONES N | skinr BONES N | pick FLAGS N | pickp FLAGS N */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>

int bench_anim_setup(void);
uint32_t bench_skin(uint32_t bones, uint32_t n);
uint32_t bench_skin_raw(uint32_t bones, uint32_t n);
uint32_t bench_pick(uint32_t flags, uint32_t n);
uint32_t bench_pick_prepared(uint32_t flags, uint32_t n);

int main(int argc, char **argv)
{
    uint32_t a, n, r;
    if (argc != 4) {
        fprintf(stderr, "usage: %s skin BONES N | pick FLAGS N | pickp FLAGS N\n", argv[0]);
        return 2;
    }
    a = (uint32_t)strtoul(argv[2], NULL, 10);
    n = (uint32_t)strtoul(argv[3], NULL, 10);
    bench_anim_setup();
    if (strcmp(argv[1], "skin") == 0)
        r = bench_skin(a, n);
    else if (strcmp(argv[1], "skinr") == 0)
        r = bench_skin_raw(a, n);
    else if (strcmp(argv[1], "pick") == 0)
        r = bench_pick(a, n);
    else if (strcmp(argv[1], "pickp") == 0)
        r = bench_pick_prepared(a, n);
    else
        return 2;
    printf("%u\n", (unsigned)r);
    return 0;
}

/* The renderer benchmark as a bare-metal Cortex-M image, counted under unicorn by
 * tests/bench/run_bench.py (with tests/emu/ucount.py). The counter writes bench_args (the
 * options of bench_common.h) and calls arm_setup(), then arm_frame(n) for each frame; the
 * instructions of one arm_frame() call are the frame's cost (fxl_render_frame() or the float
 * baseline, plus a call of a few instructions). arm_checksum() hashes the colour buffer so
 * the host can check that the image is the same as on the host.
 *
 * For the per-stage profile, fxl_renderer_set_clock() gets arm_clock(), which returns
 * bench_ticks: the counter stores its running instruction count there whenever arm_clock()
 * is entered. */
#include "../bench_common.h"

#include <string.h>

int32_t bench_args[BO_COUNT] = { 0, 320, 240, FXL_FMT_RGB565_BE, 0, -1, -1, -1, -1, -1, 0, 0,
                                 0, 0, 0, 0 };   /* bench_default_opts(), scene 0 */
volatile uint32_t bench_ticks;
volatile int32_t bench_profile;
/* The last frame's fxl_stats_t (all of its fields are uint32_t), copied after each frame. */
uint32_t bench_stats[sizeof(fxl_stats_t) / 4];

int arm_setup(void);
int arm_frame(int n);
uint32_t arm_checksum(void);
void arm_invalidate(void);
uint32_t arm_clock(void *user);

uint32_t arm_clock(void *user)
{
    (void)user;
    return bench_ticks;
}

int arm_setup(void)
{
    int rc = bench_init(bench_args);
    if (rc == 0 && bench_profile && !bench_args[BO_FLOAT])
        fxl_renderer_set_clock((fxl_renderer_t *)bench_renderer(), arm_clock, 0);
    return rc;
}

int arm_frame(int n)
{
    int rc = bench_frame(n);
    memcpy(bench_stats, &bench_renderer()->stats, sizeof bench_stats);
    return rc;
}

void arm_invalidate(void)
{
    bench_invalidate();
}

uint32_t arm_checksum(void)
{
    return bench_checksum();
}

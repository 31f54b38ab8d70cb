/* The simulator's hal_clock: CLOCK_MONOTONIC in microseconds, or a stepped clock for tests. */
#define _POSIX_C_SOURCE 200809L
#include <time.h>

#include "sim_clock.h"

static uint32_t ticks_us(void *ctx)
{
    struct timespec ts;
    (void)ctx;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint32_t)((uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u);
}

void sim_clock_init(hal_clock_t *clock)
{
    clock->ctx = 0;
    clock->ticks = ticks_us;
    clock->hz = 1000000u;
}

/* serve --clock-step: the time runs `step` ticks from one read to the next, whatever the host
 * does, so stage times are counts of clock reads and pass 2^32 in a few frames. */
static uint32_t g_step_now, g_step;

static uint32_t ticks_step(void *ctx)
{
    (void)ctx;
    return g_step_now += g_step;
}

void sim_clock_init_step(hal_clock_t *clock, uint32_t step)
{
    g_step_now = 0;
    g_step = step;
    clock->ctx = 0;
    clock->ticks = ticks_step;
    clock->hz = 1000000u;
}

/* The simulator's hal_clock: CLOCK_MONOTONIC in microseconds. */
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

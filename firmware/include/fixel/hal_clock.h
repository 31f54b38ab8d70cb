/* hal_clock: a free-running tick counter (a cycle counter, SysTick, a microsecond timer).
 *
 * ticks() returns a 32-bit count that wraps; take differences with unsigned subtraction
 * (now - then), which is right across one wrap. hz says how many ticks make a second, so
 * stage times in STATS can be read as time; 0 when unknown. */
#ifndef FIXEL_HAL_CLOCK_H
#define FIXEL_HAL_CLOCK_H

#include <stdint.h>

typedef struct hal_clock {
    void *ctx;
    uint32_t (*ticks)(void *ctx);
    uint32_t hz;
} hal_clock_t;

#endif

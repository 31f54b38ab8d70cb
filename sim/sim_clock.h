/* The simulator's hal_clock: microseconds since an arbitrary start. */
#ifndef SIM_CLOCK_H
#define SIM_CLOCK_H

#include "fixel/hal_clock.h"

void sim_clock_init(hal_clock_t *clock);
/* A clock that advances `step` ticks at each read (1 MHz nominal): deterministic stage times. */
void sim_clock_init_step(hal_clock_t *clock, uint32_t step);

#endif

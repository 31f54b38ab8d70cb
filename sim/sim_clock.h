/* The simulator's hal_clock: microseconds since an arbitrary start. */
#ifndef SIM_CLOCK_H
#define SIM_CLOCK_H

#include "fixel/hal_clock.h"

void sim_clock_init(hal_clock_t *clock);

#endif

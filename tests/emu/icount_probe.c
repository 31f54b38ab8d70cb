/* SysTick under QEMU -icount against the exact instruction count: times probe_loop(N)
 * (tests/emu/count_probe.S, 3N + 3 instructions) with board_cycles() and prints the ticks;
 * host/tests/test_fw_icount.py compares ticks x (1e9 / cpu_hz) with the unicorn count. */
#include <stdint.h>
#include <stdio.h>

#include "cortexm.h"

uint32_t probe_loop(uint32_t n);

#define N 400000u

int main(void)
{
    board_systick_start();
    board_irq_on();
    uint32_t t0 = board_cycles();
    uint32_t r = probe_loop(N);
    uint32_t t1 = board_cycles();
    uint32_t e0 = board_cycles();
    uint32_t e1 = board_cycles();
    printf("probe_loop %u -> %u ticks %u empty %u\n", (unsigned)N, (unsigned)r,
           (unsigned)(t1 - t0), (unsigned)(e1 - e0));
    return r == 2u * N ? 0 : 1;
}

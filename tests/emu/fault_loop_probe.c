/* The lm3s6965evb firmware, made to fault on every start: linked with
 * -Wl,--wrap=ssd0323_init, its panel bring-up executes an undefined instruction each time.
 * After BOARD_FAULT_SAFE_AFTER faults in a row the board starts in safe mode, which skips the
 * panel, and the host reads the record (host/tests/test_qemu_fault.py). Built by
 * tests/emu/emu.mk. */
#include "fixel/drivers/ssd0323.h"

int __wrap_ssd0323_init(ssd0323_t *oled, hal_bus_t *bus);
void fault_loop_probe_fault(void);

__attribute__((noinline)) void fault_loop_probe_fault(void)
{
    __asm__ volatile(".inst.n 0xde00" ::: "memory");
}

int __wrap_ssd0323_init(ssd0323_t *oled, hal_bus_t *bus)
{
    (void)oled;
    (void)bus;
    fault_loop_probe_fault();
    return 0;
}

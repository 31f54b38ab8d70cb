/* The lm3s6965evb firmware with a panel whose bus wedges after its bring-up: linked with
 * -Wl,--wrap=ssd0323_init, the driver's init runs (the OLED is cleared and on), then SSI0 is
 * disabled, so QEMU's PL022 takes bytes but never shifts them (RNE stays clear) and every
 * flush fails in the board's bounded send loop. The board must keep answering and report the
 * failed flushes in STATS panel_errors (host/tests/test_qemu_fault.py). Built by
 * tests/emu/emu.mk. */
#include <stdint.h>

#include "fixel/drivers/ssd0323.h"

#define SSI0_CR1 (*(volatile uint32_t *)0x40008004u)

int __real_ssd0323_init(ssd0323_t *oled, hal_bus_t *bus);
int __wrap_ssd0323_init(ssd0323_t *oled, hal_bus_t *bus);

int __wrap_ssd0323_init(ssd0323_t *oled, hal_bus_t *bus)
{
    int rc = __real_ssd0323_init(oled, bus);
    SSI0_CR1 = 0;                          /* SSE off: the bus never completes a byte */
    return rc;
}

/* The lm3s6965evb firmware with a panel that fails its bring-up: linked with
 * -Wl,--wrap=ssd0323_init, the driver's init runs (the OLED is cleared and on) and then
 * reports a bus error. The board must not drive the panel and must tell the host so
 * (FAULT_RECORD mode bit 1: host/tests/test_qemu_fault.py). Built by tests/emu/emu.mk. */
#include "fixel/drivers/ssd0323.h"

int __real_ssd0323_init(ssd0323_t *oled, hal_bus_t *bus);
int __wrap_ssd0323_init(ssd0323_t *oled, hal_bus_t *bus);

int __wrap_ssd0323_init(ssd0323_t *oled, hal_bus_t *bus)
{
    (void)__real_ssd0323_init(oled, bus);
    return HAL_BUS_EIO;
}

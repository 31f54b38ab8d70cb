/* The end of every board's main(): the device loop started over the board's configuration
 * and polled for ever. */
#ifndef BOARD_APP_H
#define BOARD_APP_H

#include <stddef.h>
#include <stdint.h>

#include "fixel/app.h"

/* Starts app over cfg in mem (mem_bytes, 8-byte aligned) and polls it for ever. When the
 * device loop does not fit (fxl_app_mem_bytes is 0 or over mem_bytes, or fxl_app_init fails)
 * it answers each byte the link receives with "fixel: device loop does not fit\r\n" instead,
 * so that whoever talks to the board is told why. It adds FAULT_RECORD (0x60, PROTOCOL.md:
 * the last HardFault, cortexm.h board_fault_t) to the loop's messages. In safe mode
 * (board_fault_safe_mode: faults in a row) the loop runs with the panel flush left out;
 * otherwise the first frame it handles ends the streak of fault resets. The session comes
 * from cfg's session_seed mixed with the boot record (cortexm.h board_boot_t) and differs
 * from the session recorded before a reset; the new one is recorded. Never returns. */
void board_run_app(fxl_app_t *app, const fxl_app_config_t *cfg, uint8_t *mem, size_t mem_bytes);

/* A port hands its panel driver's init result (st7789_init, ssd0323_init: HAL_BUS_OK or an
 * error) to this before board_run_app. After an error the panel is not driven: board_run_app
 * runs the device loop with the panel flush left out, as in safe mode, and FAULT_RECORD's
 * long reply sets mode bit 1 (PROTOCOL.md), so a host is told why the panel stays dark. */
void board_panel_init_result(int rc);

#endif

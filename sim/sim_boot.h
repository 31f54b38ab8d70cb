/* The bootloader in the simulator: `fixel-sim serve --flash FILE` keeps the flash in FILE
 * (sim/flash_file.c) and serves IMAGE_* and REBOOT through the device loop's handler hook.
 * REBOOT re-reads the flash (the bootable image is chosen again) and starts a new session,
 * as a board's reset would. */
#ifndef SIM_BOOT_H
#define SIM_BOOT_H

#include "fixel/app.h"
#include "fixel/boot_proto.h"
#include "flash_file.h"

/* The simulator's board id: IMAGE_BEGIN must name it ("SIM1"). */
#define SIM_BOARD_ID 0x314D4953u

typedef struct sim_boot {
    sim_flash_file_t file;
    hal_flash_t flash;
    fxl_boot_t boot;
    fxl_boot_proto_t proto;
    int open;
    uint16_t boots;
    uint16_t session;   /* the device loop's session when the flash was last read */
} sim_boot_t;

/* Opens the flash file (created erased if missing) and adds the bootloader handler to app.
 * Returns 0, or -1 with a message on stderr. */
int sim_boot_attach(sim_boot_t *sb, fxl_app_t *app, const char *path);

/* Call after each fxl_app_poll: carries out a requested REBOOT, and after any reset of the
 * device loop (a new session) reads the bootloader's state from flash again. */
void sim_boot_poll(sim_boot_t *sb, fxl_app_t *app);

void sim_boot_close(sim_boot_t *sb);

#endif

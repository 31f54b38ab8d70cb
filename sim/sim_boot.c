/* The bootloader in the simulator (see sim_boot.h). */
#include "sim_boot.h"

#include <stdio.h>
#include <string.h>

int sim_boot_attach(sim_boot_t *sb, fxl_app_t *app, const char *path)
{
    int rc;
    memset(sb, 0, sizeof *sb);
    if (sim_flash_file_open(&sb->file, &sb->flash, path, SIM_FLASH_PAGE_SIZE, SIM_FLASH_PAGE_COUNT) != 0)
        return -1;
    rc = fxl_boot_open(&sb->boot, &sb->flash, SIM_BOARD_ID);
    if (rc != FXL_BOOT_OK) {
        fprintf(stderr, "fixel-sim: bootloader cannot use %s (status %d)\n", path, rc);
        sim_flash_file_close(&sb->file);
        return -1;
    }
    sb->proto.boot = &sb->boot;
    sb->proto.reboot_requested = 0;
    if (fxl_app_add_handler(app, PROTO_BOOT_FIRST, PROTO_BOOT_LAST, fxl_boot_handler, &sb->proto,
                            PROTO_FEAT_BOOT) != FXL_OK) {
        fprintf(stderr, "fixel-sim: cannot add the bootloader handler\n");
        sim_flash_file_close(&sb->file);
        return -1;
    }
    sb->open = 1;
    sb->session = fxl_app_session(app);
    return 0;
}

void sim_boot_poll(sim_boot_t *sb, fxl_app_t *app)
{
    if (!sb->open)
        return;
    if (sb->proto.reboot_requested) {
        sb->proto.reboot_requested = 0;
        sb->boots++;
        fxl_app_restart(app, (uint16_t)(0x5A00u + sb->boots));
    }
    if (fxl_app_session(app) != sb->session) {
        /* A reset (REBOOT, or one the simulator injected): what the bootloader knows is
         * read again from flash, as after power on; the host sees a new session. When that
         * read fails the bootloader knows no image and refuses uploads (IMAGE_STATUS flag
         * FXL_BOOT_F_FAULT) until a later reset reads the flash. */
        int rc = fxl_boot_open(&sb->boot, &sb->flash, SIM_BOARD_ID);
        if (rc != FXL_BOOT_OK)
            fprintf(stderr, "fixel-sim: bootloader cannot read the flash after a reset (status %d); "
                    "uploads are refused until the next reset reads it\n", rc);
        else if (sb->boot.session_lost)
            fprintf(stderr, "fixel-sim: bootloader cannot read the upload in progress after a "
                    "reset; the next upload starts from 0 (IMAGE_STATUS flag 0x10)\n");
        sb->session = fxl_app_session(app);
    }
}

void sim_boot_close(sim_boot_t *sb)
{
    if (sb->open)
        sim_flash_file_close(&sb->file);
    sb->open = 0;
}

/* The simulator's flash: a hal_flash_t backed by a file, with NOR rules (erase to 0xFF,
 * program can only clear bits), so the bootloader runs against the same contract as on a
 * board and its state survives the simulator being killed.
 *
 * Power loss on demand: with cut_after = N > 0 the N-th erase or program is torn (half
 * done) and the process exits at once with status 137, as if power were cut mid-operation. */
#ifndef SIM_FLASH_FILE_H
#define SIM_FLASH_FILE_H

#include <stdint.h>

#include "fixel/hal_flash.h"

typedef struct sim_flash_file {
    int fd;
    uint32_t page_size, page_count;
    long ops;
    long cut_after;     /* 0: never */
} sim_flash_file_t;

/* Opens (or creates, erased) a flash file of page_count pages of page_size bytes and fills
 * *hal. An existing file must have exactly that size. Returns 0, or -1 with a message on
 * stderr. */
int sim_flash_file_open(sim_flash_file_t *f, hal_flash_t *hal, const char *path,
                        uint32_t page_size, uint32_t page_count);
void sim_flash_file_close(sim_flash_file_t *f);

/* Default geometry of the simulator's flash: 1 KiB pages, 3 + 2 x 60 pages (two 60 KiB slots). */
#define SIM_FLASH_PAGE_SIZE  1024u
#define SIM_FLASH_PAGE_COUNT 123u

#endif

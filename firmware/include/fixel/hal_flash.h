/* hal_flash: the contract for a NOR flash region, as the bootloader sees it.
 *
 * The region is page_count pages of page_size bytes, addressed from 0. Its rules are those of
 * real NOR flash, and every implementation (the board's flash controller, the simulator's
 * file, the tests' RAM fake) must keep them, since the bootloader's power-loss safety rests
 * on them:
 *   - erase(page) sets every byte of one page to 0xFF;
 *   - program(addr, data, len) can only clear bits: the flash becomes (old & data). A byte is
 *     programmed at most once between erases (some flash with ECC forbids a second program);
 *     addr and len are multiples of prog_align (1, 2, 4 or 8) and stay inside one page;
 *   - read(addr, out, len) copies any range.
 * Each returns HAL_FLASH_OK or a negative HAL_FLASH_E* code; a failed operation may have
 * changed part of what it was asked to change (power loss in the middle), never anything else.
 *
 * This is an operations table, not a set of global functions, so one program can hold two
 * flashes (a test keeps a reference copy) and the simulator can back one with a file.
 */
#ifndef FIXEL_HAL_FLASH_H
#define FIXEL_HAL_FLASH_H

#include <stdint.h>

#define HAL_FLASH_OK      0
#define HAL_FLASH_EINVAL (-1) /* out of range, misaligned, or crossing a page */
#define HAL_FLASH_EIO    (-2) /* the device failed (or lost power) */

typedef struct hal_flash {
    void *ctx;             /* the implementation's own state */
    uint32_t page_size;    /* bytes per erase page: a power of two, at least 64 */
    uint32_t page_count;   /* pages in the region */
    uint32_t prog_align;   /* program granularity in bytes: 1, 2, 4 or 8 */
    int (*erase)(void *ctx, uint32_t page);
    int (*program)(void *ctx, uint32_t addr, const uint8_t *data, uint32_t len);
    int (*read)(void *ctx, uint32_t addr, uint8_t *out, uint32_t len);
} hal_flash_t;

/* The region's size in bytes (page_size * page_count). */
static inline uint32_t hal_flash_size(const hal_flash_t *f)
{
    return f->page_size * f->page_count;
}

#endif

/* A RAM flash for tests: keeps the hal_flash rules strictly and can lose power.
 *
 * Rules checked: erase sets a page to 0xFF; program ANDs bits in, must be aligned to the
 * program unit and stay inside a page; a byte programmed twice between erases is counted in
 * `reprograms` (real flash with ECC forbids it; tests assert it stays 0).
 *
 * Power loss: set cut_at = n and the n-th operation from now (0-based, reads included) is
 * torn: an erase leaves some bytes erased and others not, a program leaves a prefix
 * programmed and one byte half done. That and every later operation fail with
 * HAL_FLASH_EIO until flash_ram_power_on(). */
#ifndef FLASH_RAM_H
#define FLASH_RAM_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fixel/hal_flash.h"

#ifndef FLASH_RAM_MAX
#define FLASH_RAM_MAX (64u * 1024u)
#endif

typedef struct flash_ram {
    uint8_t mem[FLASH_RAM_MAX];
    uint8_t programmed[FLASH_RAM_MAX];
    uint32_t page_size, page_count, align;
    long ops;          /* operations since power on */
    long cut_at;       /* -1: never */
    int dead;
    uint32_t seed;     /* varies how an operation tears */
    long reprograms;
    long erases, programs;
} flash_ram_t;

static inline uint32_t flash_ram_rand(flash_ram_t *f)
{
    f->seed = f->seed * 1103515245u + 12345u;
    return f->seed >> 8;
}

/* Returns 1 when this operation is the one that loses power (and marks the device dead). */
static int flash_ram_tick(flash_ram_t *f, int *dead)
{
    *dead = f->dead;
    if (f->dead)
        return 0;
    if (f->cut_at >= 0 && f->ops == f->cut_at) {
        f->dead = 1;
        f->ops++;
        return 1;
    }
    f->ops++;
    return 0;
}

static int flash_ram_erase(void *ctx, uint32_t page)
{
    flash_ram_t *f = (flash_ram_t *)ctx;
    uint32_t i, base = page * f->page_size;
    int dead, cut;
    if (page >= f->page_count)
        return HAL_FLASH_EINVAL;
    cut = flash_ram_tick(f, &dead);
    if (dead)
        return HAL_FLASH_EIO;
    f->erases++;
    for (i = 0; i < f->page_size; i++) {
        if (cut) {
            /* Torn erase: erasing only sets bits, some bytes made it and some did not. */
            uint32_t r = flash_ram_rand(f);
            if (r & 1u)
                f->mem[base + i] = 0xFF;
            else if (r & 2u)
                f->mem[base + i] |= (uint8_t)(r >> 4);
        } else {
            f->mem[base + i] = 0xFF;
            f->programmed[base + i] = 0;
        }
    }
    return cut ? HAL_FLASH_EIO : HAL_FLASH_OK;
}

static int flash_ram_program(void *ctx, uint32_t addr, const uint8_t *data, uint32_t len)
{
    flash_ram_t *f = (flash_ram_t *)ctx;
    uint32_t i, stop;
    int dead, cut;
    if (addr % f->align || len % f->align || len == 0 || addr + len > f->page_size * f->page_count ||
        addr / f->page_size != (addr + len - 1) / f->page_size)
        return HAL_FLASH_EINVAL;
    cut = flash_ram_tick(f, &dead);
    if (dead)
        return HAL_FLASH_EIO;
    f->programs++;
    stop = cut ? flash_ram_rand(f) % len : len;
    for (i = 0; i < stop; i++) {
        if (f->programmed[addr + i])
            f->reprograms++;
        f->programmed[addr + i] = 1;
        f->mem[addr + i] &= data[i];
    }
    if (cut) { /* the byte being programmed when power went: some of its bits */
        f->programmed[addr + stop] = 1;
        f->mem[addr + stop] &= (uint8_t)(data[stop] | (uint8_t)flash_ram_rand(f));
    }
    return cut ? HAL_FLASH_EIO : HAL_FLASH_OK;
}

static int flash_ram_read(void *ctx, uint32_t addr, uint8_t *out, uint32_t len)
{
    flash_ram_t *f = (flash_ram_t *)ctx;
    int dead;
    if (addr > f->page_size * f->page_count || len > f->page_size * f->page_count - addr)
        return HAL_FLASH_EINVAL;
    (void)flash_ram_tick(f, &dead);
    if (dead || f->dead)
        return HAL_FLASH_EIO;
    memcpy(out, f->mem + addr, len);
    return HAL_FLASH_OK;
}

/* Fills *hal; the region is page_size * page_count <= FLASH_RAM_MAX bytes, erased. */
static void flash_ram_init(flash_ram_t *f, hal_flash_t *hal, uint32_t page_size,
                           uint32_t page_count, uint32_t align)
{
    if ((uint64_t)page_size * page_count > FLASH_RAM_MAX) {
        printf("flash_ram: %u x %u bytes exceed FLASH_RAM_MAX\n", (unsigned)page_count,
               (unsigned)page_size);
        exit(1);
    }
    memset(f, 0, sizeof *f);
    memset(f->mem, 0xFF, sizeof f->mem);
    f->page_size = page_size;
    f->page_count = page_count;
    f->align = align;
    f->cut_at = -1;
    f->seed = 1;
    hal->ctx = f;
    hal->page_size = page_size;
    hal->page_count = page_count;
    hal->prog_align = align;
    hal->erase = flash_ram_erase;
    hal->program = flash_ram_program;
    hal->read = flash_ram_read;
}

static inline void flash_ram_power_on(flash_ram_t *f)
{
    f->dead = 0;
    f->ops = 0;
    f->cut_at = -1;
}

#endif

/* A native basic-block hook for unicorn that counts executed Thumb instructions, for the
 * benchmark's Cortex-M counts (run_bench.py loads it with ctypes and registers ucfast_block
 * with uc_hook_add). It counts exactly what tests/emu/ucount.py's Python hook counts (each
 * block's instructions decoded once for their length: a halfword whose top five bits are
 * 0b11101, 0b11110 or 0b11111 starts a 32-bit instruction), without a Python call per block;
 * run_bench.py checks the two agree before it trusts it.
 *
 * Build: cc -O2 -shared -fPIC tests/bench/ucfast.c -o build/bench/ucfast.so */
#include <stdint.h>
#include <string.h>

/* uc_mem_read(uc, address, bytes, size), passed in by the caller so that this file needs
 * neither unicorn's headers nor its library at link time. */
typedef int (*ucfast_read_fn)(void *uc, uint64_t address, void *bytes, uint64_t size);

#define UCFAST_SLOTS (1u << 16)

typedef struct {
    ucfast_read_fn read;
    uint64_t count;
    uint64_t key[UCFAST_SLOTS];    /* address << 16 | size, 0 = empty */
    uint32_t n[UCFAST_SLOTS];
} ucfast_t;

static ucfast_t g_ctx;

void *ucfast_init(ucfast_read_fn read);
uint64_t ucfast_count(void);
void ucfast_reset(void);
void ucfast_block(void *uc, uint64_t address, uint32_t size, void *user);

void *ucfast_init(ucfast_read_fn read)
{
    memset(&g_ctx, 0, sizeof g_ctx);
    g_ctx.read = read;
    return &g_ctx;
}

uint64_t ucfast_count(void) { return g_ctx.count; }
void ucfast_reset(void) { g_ctx.count = 0; }

static uint32_t decode(void *uc, uint64_t address, uint32_t size)
{
    uint8_t buf[4096];
    uint32_t i = 0, n = 0;
    if (size > sizeof buf || g_ctx.read(uc, address, buf, size) != 0)
        return 0;
    while (i + 2 <= size) {
        uint32_t hw = (uint32_t)buf[i] | ((uint32_t)buf[i + 1] << 8);
        uint32_t top = hw >> 11;
        i += (top == 0x1Du || top == 0x1Eu || top == 0x1Fu) ? 4u : 2u;
        n++;
    }
    return n;
}

void ucfast_block(void *uc, uint64_t address, uint32_t size, void *user)
{
    ucfast_t *c = (ucfast_t *)user;
    uint64_t key = (address << 16) | (size & 0xFFFFu);
    uint32_t h = (uint32_t)((key * 0x9E3779B97F4A7C15ull) >> 48) & (UCFAST_SLOTS - 1u);
    uint32_t probes;
    for (probes = 0; probes < UCFAST_SLOTS; probes++) {
        if (c->key[h] == key) {
            c->count += c->n[h];
            return;
        }
        if (c->key[h] == 0) {
            c->key[h] = key;
            c->n[h] = decode(uc, address, size);
            c->count += c->n[h];
            return;
        }
        h = (h + 1u) & (UCFAST_SLOTS - 1u);
    }
    c->count += decode(uc, address, size);   /* table full: still exact, just slower */
}

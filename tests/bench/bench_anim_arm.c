/* The skinning and picking benchmark image for Cortex-M: every measured function is kept
 * through this table; tests/bench/bench_anim.py loads the ELF into unicorn and calls them. */
#include <stdint.h>

int bench_anim_setup(void);
uint32_t bench_skin(uint32_t bones, uint32_t n);
uint32_t bench_skin_raw(uint32_t bones, uint32_t n);
uint32_t bench_pick(uint32_t flags, uint32_t n);
uint32_t bench_pick_prepared(uint32_t flags, uint32_t n);

static const volatile struct {
    int (*setup)(void);
    uint32_t (*skin)(uint32_t, uint32_t), (*skinr)(uint32_t, uint32_t), (*pick)(uint32_t, uint32_t),
        (*pickp)(uint32_t, uint32_t);
} bench_anim_table = { bench_anim_setup, bench_skin, bench_skin_raw, bench_pick, bench_pick_prepared };

int main(void)
{
    return bench_anim_table.setup != 0 && bench_anim_table.skin != 0 && bench_anim_table.skinr != 0
        && bench_anim_table.pick != 0
        && bench_anim_table.pickp != 0;
}

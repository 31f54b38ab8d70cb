/* ARM semihosting: SYS_OPEN (0x01), SYS_WRITE (0x05) and SYS_EXIT_EXTENDED (0x20). */
#include "cortexm.h"

static uint32_t board_semihost_call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

/* The console is opened by name (":tt", mode "w"): handle numbers are not fixed. */
void board_semihost_write(const char *buf, uint32_t len)
{
    static int32_t handle = -1;
    if (handle < 0) {
        static const char tt[] = ":tt";
        uint32_t open_block[3] = {(uint32_t)(uintptr_t)tt, 4u, 3u};
        handle = (int32_t)board_semihost_call(0x01u, open_block);
        if (handle < 0)
            return;
    }
    uint32_t block[3] = {(uint32_t)handle, (uint32_t)(uintptr_t)buf, len};
    board_semihost_call(0x05u, block);
}

void board_semihost_exit(int code)
{
    uint32_t block[2] = {0x20026u /* ADP_Stopped_ApplicationExit */, (uint32_t)code};
    board_semihost_call(0x20u, block);
    for (;;) {
    }
}

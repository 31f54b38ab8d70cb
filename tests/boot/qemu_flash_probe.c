/* Can the lm3s6965evb's flash be written under QEMU? This program asks the board the way
 * firmware would: through the Stellaris flash controller (FMA/FMD/FMC at 0x400FD000, write
 * key 0xA442), and by a plain store. It exits through semihosting with a bit set per fact:
 *   1  the controller's WRITE left the flash word unchanged
 *   2  a plain store to flash left it unchanged (and did not fault)
 *   4  FMC read back 0 after the write (no controller state: an unimplemented device)
 *   64 a fault was taken (HardFault handler)
 * Run by tests/boot/boot.mk (test-qemu-flash); the finding is in tests/boot/QEMU-FLASH.md. */
#include <stdint.h>

#define FMA (*(volatile uint32_t *)0x400FD000u)
#define FMD (*(volatile uint32_t *)0x400FD004u)
#define FMC (*(volatile uint32_t *)0x400FD008u)
#define FMC_WRKEY 0xA4420000u
#define FMC_WRITE 0x1u
#define TARGET 0x0003F000u

extern uint32_t __stack_top;
void reset(void);
void fault(void);

__attribute__((section(".vectors"), used)) static const uintptr_t vectors[] = {
    0x20008000u, (uintptr_t)reset, (uintptr_t)fault, (uintptr_t)fault,
    (uintptr_t)fault, (uintptr_t)fault, (uintptr_t)fault};

static void semihost_exit(uint32_t code)
{
    static uint32_t block[2];
    block[0] = 0x20026u; /* ADP_Stopped_ApplicationExit */
    block[1] = code;
    register uint32_t r0 __asm__("r0") = 0x20u; /* SYS_EXIT_EXTENDED */
    register uint32_t r1 __asm__("r1") = (uint32_t)block;
    __asm__ volatile("bkpt 0xab" : : "r"(r0), "r"(r1) : "memory");
    for (;;) {
    }
}

void fault(void)
{
    semihost_exit(64);
}

void reset(void)
{
    volatile uint32_t *word = (volatile uint32_t *)TARGET;
    uint32_t before = word[0], after, fmc, code = 0, spin = 0;

    FMA = TARGET;
    FMD = ~before ^ 0x5A5A5A5Au; /* a value that differs from what is there */
    FMC = FMC_WRKEY | FMC_WRITE;
    while ((FMC & FMC_WRITE) && ++spin < 100000u) {
    }
    fmc = FMC;
    after = word[0];
    if (after == before)
        code |= 1;
    if (fmc == 0)
        code |= 4;

    before = word[1];
    word[1] = ~before;
    if (word[1] == before)
        code |= 2;
    semihost_exit(code);
}

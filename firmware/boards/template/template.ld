/* PORT: the board's flash and RAM. The template links the whole device loop with the default
 * configuration (every format, textures, lighting; no bootloader), about 39 KB of text at -Os
 * on a Cortex-M0 (arm-none-eabi-size build/arm/m0-os/boards/template.elf): a part with 32 KB
 * of flash needs a smaller fixel_config.h (see `make size`). */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 128K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 20K
}
BOARD_STACK_SIZE = 2K;
INCLUDE sections.ld

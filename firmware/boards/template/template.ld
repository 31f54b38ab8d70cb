/* PORT: the board's flash and RAM. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 64K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 20K
}
BOARD_STACK_SIZE = 2K;
INCLUDE sections.ld

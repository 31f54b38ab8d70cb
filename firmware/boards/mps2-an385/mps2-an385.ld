/* ARM MPS2 AN385 (QEMU -M mps2-an385): 4 MB SSRAM1 at 0 for code, 4 MB SSRAM2/3 at
 * 0x20000000 for data. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
BOARD_STACK_SIZE = 16K;
INCLUDE sections.ld

# ARM MPS2 AN385 under QEMU (Cortex-M3, 4 MB RAM): 320x240 RGB565 into a RAM framebuffer,
# read back over the protocol. Linked by firmware/firmware.mk.
FXL_BOARDS += mps2-an385@m3-o2
FXL_BOARD_SRCS_mps2-an385 := firmware/boards/mps2-an385/board.c firmware/boards/common/board_app.c
FXL_BOARD_LD_mps2-an385   := firmware/boards/mps2-an385/mps2-an385.ld
FXL_BOARD_INC_mps2-an385  := firmware/boards/mps2-an385

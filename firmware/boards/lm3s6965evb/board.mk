# Stellaris LM3S6965 EVB under QEMU: the Cortex-M3 build (-Os) and the Cortex-M0 build (-Os,
# run with -cpu cortex-m0 on the same board). Linked by firmware/firmware.mk.
FXL_BOARDS += lm3s6965evb@m3-os lm3s6965evb@m0-os
FXL_BOARD_SRCS_lm3s6965evb := firmware/boards/lm3s6965evb/board.c firmware/boards/common/board_app.c
FXL_BOARD_LD_lm3s6965evb   := firmware/boards/lm3s6965evb/lm3s6965evb.ld
FXL_BOARD_INC_lm3s6965evb  := firmware/boards/lm3s6965evb

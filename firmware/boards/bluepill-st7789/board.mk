# STM32F103C8 "Blue Pill" + ST7789 240x240: built for Cortex-M3 at -Os with the typical
# renderer configuration (Gouraud, 16-bit depth, RGB565; no textures or lighting) so that it
# fits 64 KB of flash with room to spare. Not runnable here.
FXL_BOARDS += bluepill-st7789@m3-os-typical
FXL_BOARD_SRCS_bluepill-st7789 := firmware/boards/bluepill-st7789/board.c firmware/boards/common/board_app.c
FXL_BOARD_LD_bluepill-st7789   := firmware/boards/bluepill-st7789/stm32f103c8.ld
FXL_BOARD_INC_bluepill-st7789  := firmware/boards/bluepill-st7789

# The empty port template, built for Cortex-M0 so that it keeps compiling against the
# current hal and app headers. A new board copies this folder and changes these lines.
FXL_BOARDS += template@m0-os
FXL_BOARD_SRCS_template := firmware/boards/template/board.c firmware/boards/common/board_app.c
FXL_BOARD_LD_template   := firmware/boards/template/template.ld
FXL_BOARD_INC_template  := firmware/boards/template

/* The simulator as a board: `fixel-sim serve` runs firmware/app's device loop over a pty or a
 * TCP socket; `fixel-sim play` (and `fixel-sim render FILE.fxs`) runs a recorded host->device
 * byte stream through the same loop and writes the panel as a PPM. */
#ifndef FXL_SIM_SERVE_H
#define FXL_SIM_SERVE_H

#include "fixel/render.h"

/* argv[0] is the subcommand name. Return the process exit code. */
int fxl_sim_serve_main(int argc, char **argv);
int fxl_sim_play_main(int argc, char **argv);

/* 1 (after a message naming OPT) when V, the word after OPT, starts with '-': the value was
 * left out and V is the next option (render -o --width 64 wrote a file named "--width"). No
 * option takes a negative number, so for a number option (NUMERIC) "-1" is left to its parser's
 * "bad value"; a file whose name starts with '-' is given as ./-NAME. An empty V is refused too
 * for a word option (-o '', --record '', --flash '', --tcp ''): no file or name is empty.
 * Exactly "-" is a value of the image options (-o, --output, --out): standard output.
 * 0 when V may be a value. */
int fxl_sim_dash_value(const char *cmd, const char *opt, const char *v, int numeric);

/* 1 when the image may go to OUT: a file, or "-" (standard output) when that is not a
 * terminal; 0 after a message (status 2: the image is binary and would garble the screen, as
 * gzip and fixel render --record - refuse it). */
int fxl_sim_stdout_ok(const char *cmd, const char *out);

/* OUT as a message names it: "standard output" for "-" */
const char *fxl_sim_out_name(const char *out);

/* The fxl_format_t of a --format name (rgb565 or rgb565le, rgb565be, rgb888, gray8, gray4,
 * mono1), or -1 when unknown or compiled out; render, serve and play take the same names. */
/* Pixel format names by fxl_format_t ("rgb565" is taken for rgb565le too). */
extern const char *const fxl_sim_format_names[FXL_FMT_COUNT];
int fxl_sim_parse_format(const char *s);

#endif

/* The simulator as a board: `fixel-sim serve` runs firmware/app's device loop over a pty or a
 * TCP socket; `fixel-sim play` (and `fixel-sim render FILE.fxs`) runs a recorded host->device
 * byte stream through the same loop and writes the panel as a PPM. */
#ifndef FXL_SIM_SERVE_H
#define FXL_SIM_SERVE_H

/* argv[0] is the subcommand name. Return the process exit code. */
int fxl_sim_serve_main(int argc, char **argv);
int fxl_sim_play_main(int argc, char **argv);

#endif

/* `fixel-sim render`: renders the built-in demo or a scene of the scene set to a PPM. */
#ifndef FXL_SIM_RENDER_CLI_H
#define FXL_SIM_RENDER_CLI_H

/* argv[0] is the subcommand name. Returns the process exit code. */
int fxl_sim_render_main(int argc, char **argv);

#endif

/* fixel-sim: the host simulator. One binary, one subcommand per task:
 *   fixel-sim render ...   render the demo or a test scene to a PPM (render_cli.c)
 * Subcommands live in their own files; add one with a line in the table below. */
#include <stdio.h>
#include <string.h>

#include "render_cli.h"
#include "serve.h"

typedef struct {
    const char *name;
    int (*run)(int argc, char **argv);   /* argv[0] is the subcommand */
    const char *help;
} fxl_sim_cmd_t;

static const fxl_sim_cmd_t commands[] = {
    { "render", fxl_sim_render_main, "render the demo or a scene to a PPM (--demo, --scene NAME), or a recorded stream: render FILE" },
    { "serve",  fxl_sim_serve_main,  "be a board: serve the protocol on a pty (--pty) or TCP (--tcp HOST:PORT)" },
    { "play",   fxl_sim_play_main,   "render a recorded host->device stream: play FILE -o out.ppm (FILE - for stdin)" },
};

static int usage(FILE *f)
{
    size_t i;
    fprintf(f, "usage: fixel-sim COMMAND [ARGS]\ncommands:\n");
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(f, "  %-8s %s\n", commands[i].name, commands[i].help);
    fprintf(f, "exit status: 0 ok, 1 the frame could not be rendered, 2 a bad argument or input,\n"
               "  3 the board could not be set up (pty, TCP, flash file, memory), 4 an output file\n"
               "  (-o, --record) could not be written; outputs go to a temporary file beside the\n"
               "  target, renamed over it once complete, so an older file keeps what it held\n"
               "an option's value never starts with '-' (-o --width is refused, not a file named\n"
               "  --width): give such a file as ./-NAME; nor is it empty (-o '' is refused);\n"
               "  -o - is standard output (render, play; refused when it is a terminal)\n");
    return f == stdout ? 0 : 2;
}

int main(int argc, char **argv)
{
    size_t i;
    if (argc < 2)
        return usage(stderr);
    if (strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "help") == 0)
        return usage(stdout);
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0)
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "fixel-sim: unknown command '%s'\n", argv[1]);
    return usage(stderr);
}

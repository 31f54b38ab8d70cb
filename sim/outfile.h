/* Output files of the simulator written whole or not at all (as host/fixel/outfile.py does for
 * the host tool): the bytes go to a new file beside the target, renamed over it once complete.
 * A write that fails part way (a full disk, an I/O error, a kill) leaves an older file as it
 * was; a failed one leaves no temporary behind (a killed one does: .NAME.PID.K.tmp).
 *
 *   sim_out_t o;
 *   if (sim_out_open(&o, path) != 0) ...errno...;
 *   fwrite(..., o.f); ...
 *   if (sim_out_commit(&o) != 0) ...errno...;     or sim_out_discard(&o) to give up
 *
 * A target that exists and is not a regular file (a device such as /dev/null or /dev/stdout,
 * a FIFO) is written as it is: there is nothing to replace. A symlink is followed, as fopen
 * would follow it, also a dangling one (its target is created, the link kept); one whose target
 * does not fit in PATH_MAX (4096 bytes with its NUL) is refused with ENAMETOOLONG, as is a path
 * whose symlinks cannot be followed: the link is never replaced by a file. A file replaced
 * keeps its rwx permission bits (set-id bits are dropped).
 *
 * The path "-" is standard output, written in place: commit flushes it and reports a write
 * error (a full disk behind a redirection, a closed pipe) but does not close it; discard
 * leaves what was already written. Refusing a terminal is the caller's (fxl_sim_stdout_ok). */
#ifndef SIM_OUTFILE_H
#define SIM_OUTFILE_H

#include <stdio.h>

typedef struct sim_out {
    FILE *f;        /* write here */
    char *tmp;      /* the temporary beside the target; NULL when writing the target itself */
    char *target;
} sim_out_t;

/* 0, or -1 with errno set (nothing created). */
int sim_out_open(sim_out_t *o, const char *path);
/* Flushes, syncs and renames the temporary over the target. 0, or -1 with errno set: the
 * temporary is removed and the target keeps what it held. */
int sim_out_commit(sim_out_t *o);
/* Closes and removes the temporary; the target keeps what it held. */
void sim_out_discard(sim_out_t *o);

#endif

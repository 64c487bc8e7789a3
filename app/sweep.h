/* anguilla sweep and anguilla optimize: many runs of one configuration
 * (app/sweep.c, app/optimize.c; docs/sweeps.md). */
#ifndef ANGUILLA_APP_SWEEP_H
#define ANGUILLA_APP_SWEEP_H

#include "signals.h" /* app_stop: SIGINT and SIGTERM */

/* `anguilla sweep SWEEP.yaml [-o OUTDIR] [--jobs J] [--quiet] [--show INDEX]`. */
int sweep_command(int argc, char **argv);
/* `anguilla optimize OPT.yaml [-o OUTDIR] [--jobs J] [--quiet]`. */
int optimize_command(int argc, char **argv);

/* Seconds on a monotonic clock. */
double sweep_now(void);
/* The processors online (the default of --jobs). */
int sweep_cores(void);
/* Keep freed memory for the next run (malloc's trim and mmap thresholds). */
void sweep_keep_memory(void);
/* Read the value of --jobs; -1 with a message when it is not a count >= 1. */
int sweep_jobs_arg(const char *cmd, const char *v);

#endif

/* anguilla plot: PNG figures of a run's files, drawn by gnuplot (app/plot.c). */
#ifndef ANGUILLA_PLOT_H
#define ANGUILLA_PLOT_H

#include <stddef.h>

/* The usage and options of `anguilla plot`, for the help texts. */
extern const char *const PLOT_HELP;

/* 0 when an executable `gnuplot` is on PATH, else -1 with one line in err
 * (app/gnuplot.c, as the rest of this block). */
int plot_check_gnuplot(char *err, size_t errlen);
/* The time limit of one gnuplot child, seconds: $ANGUILLA_GNUPLOT_TIMEOUT
 * when it is a number > 0, else 60. */
double plot_gnuplot_timeout(void);
/* Run gnuplot on the script in folder dir (output into dir/gnuplot.log) for
 * the figure named figure, killed past plot_gnuplot_timeout(); 0, or -1 with
 * one line naming the figure in err (gnuplot's text never raw). */
int plot_gnuplot(const char *dir, const char *script, const char *figure, char *err,
                 size_t errlen);
/* Create directory path and its missing parents; 0, or -1 with one line. */
int plot_make_dirs(const char *path, char *err, size_t errlen);
/* Create the hidden work directory dir/.anguilla-TAG-XXXXXX, its path into
 * work (n bytes); 0, or -1 with one line. */
int plot_work_dir(const char *dir, const char *tag, char *work, size_t n, char *err,
                  size_t errlen);
/* Remove a work directory and the files in it. */
void plot_remove_work(const char *work);

/* Draw the figures of the run files in outdir into figdir (outdir when NULL).
 * Returns 0, or 2 (bad or missing files, no working gnuplot) with one line on
 * stderr; prints the figures written unless quiet. */
int plot_run_dir(const char *outdir, const char *figdir, int quiet);

/* `anguilla plot OUTDIR [-o FIGDIR] [--quiet]`: argv holds the arguments after
 * the command name; returns the exit status. */
int plot_command(int argc, char **argv);

#endif

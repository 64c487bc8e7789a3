/* gnuplot for `anguilla plot` and `anguilla coefficients`: finding it on PATH,
 * running one script per figure as a child with a time limit (killed past it),
 * and the hidden work directories the figures are drawn in. */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "plot.h"
#include "plot_data.h"

#define LOG "gnuplot.log"
#define DEFAULT_TIMEOUT_S 60.0

/* 0 when an executable gnuplot is on PATH, else -1 with a message (plot.h). */
int plot_check_gnuplot(char *err, size_t errlen) {
  const char *path = getenv("PATH");
  char dir[PATHLEN], p[PATHLEN];
  for (const char *s = path ? path : ""; *s;) {
    size_t n = strcspn(s, ":");
    snprintf(dir, sizeof dir, "%.*s", (int)n, n ? s : ".");
    if (!access(plot_join(p, dir, "gnuplot"), X_OK)) return 0;
    s += n + (s[n] == ':');
  }
  return plot_fail(err, errlen, "gnuplot not found on PATH (install it: apt-get install gnuplot-nox, "
                           "or sh scripts/install-deps.sh)");
}

/* The time limit of one gnuplot child in seconds: $ANGUILLA_GNUPLOT_TIMEOUT
 * when it is a number > 0, else 60 (plot.h). */
double plot_gnuplot_timeout(void) {
  const char *s = getenv("ANGUILLA_GNUPLOT_TIMEOUT");
  char *end;
  double t = s && *s ? strtod(s, &end) : 0;
  return s && *s && !*end && t > 0 && t < 1e6 ? t : DEFAULT_TIMEOUT_S;
}

/* Seconds on the monotonic clock. */
static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* The last non-empty line of dir/gnuplot.log into buf, at most 160 characters
 * of printable ASCII (gnuplot's own text is never passed on raw). */
static void last_log_line(const char *dir, char *buf, size_t n) {
  char p[PATHLEN], line[512];
  snprintf(buf, n, "no message");
  FILE *f = fopen(plot_join(p, dir, LOG), "r");
  if (!f) return;
  while (fgets(line, sizeof line, f)) {
    line[strcspn(line, "\r\n")] = '\0';
    char *s = line + strspn(line, " \t^");
    if (!*s) continue;
    for (char *c = s; *c; c++)
      if (*c < 32 || *c > 126) *c = '?';
    snprintf(buf, n, "%.160s", s);
  }
  fclose(f);
}

/* Start gnuplot on script in folder dir, stdin /dev/null, stdout and stderr
 * into dir/gnuplot.log; the child's pid or -1. */
static pid_t start_gnuplot(const char *dir, const char *script) {
  fflush(stdout);
  fflush(stderr);
  pid_t pid = fork();
  if (pid != 0) return pid;
  if (chdir(dir)) _exit(126);
  int in = open("/dev/null", O_RDONLY), out = open(LOG, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (in < 0 || out < 0 || dup2(in, 0) < 0 || dup2(out, 1) < 0 || dup2(out, 2) < 0) _exit(126);
  execlp("gnuplot", "gnuplot", script, (char *)NULL);
  _exit(127);
}

/* Wait for the child pid at most limit seconds; 1 when it ended (status in
 * *st), 0 when it was killed at the limit. */
static int wait_limited(pid_t pid, double limit, int *st) {
  double t0 = now_s();
  for (long k = 0;; k++) {
    pid_t w = waitpid(pid, st, WNOHANG);
    if (w == pid || (w < 0 && errno != EINTR)) return 1;
    if (now_s() - t0 > limit) break;
    struct timespec ts = {0, (k < 50 ? 2 : 20) * 1000000L}; /* quick figures answer quickly */
    nanosleep(&ts, NULL);
  }
  kill(pid, SIGKILL);
  while (waitpid(pid, st, 0) < 0 && errno == EINTR) {}
  return 0;
}

/* Run gnuplot on script in dir for the figure named figure, killed past
 * plot_gnuplot_timeout(); 0, or -1 with one line naming the figure (plot.h). */
int plot_gnuplot(const char *dir, const char *script, const char *figure, char *err,
                 size_t errlen) {
  double limit = plot_gnuplot_timeout();
  pid_t pid = start_gnuplot(dir, script);
  if (pid < 0) return plot_fail(err, errlen, "%s: cannot start gnuplot: %s", figure, strerror(errno));
  int st = 0;
  if (!wait_limited(pid, limit, &st))
    return plot_fail(err, errlen, "%s: gnuplot did not finish within %g s and was stopped "
                             "(ANGUILLA_GNUPLOT_TIMEOUT sets the limit)", figure, limit);
  if (WIFEXITED(st) && WEXITSTATUS(st) == 0) return 0;
  if (WIFEXITED(st) && WEXITSTATUS(st) == 127)
    return plot_fail(err, errlen, "%s: cannot run gnuplot (not found on PATH)", figure);
  char msg[200];
  last_log_line(dir, msg, sizeof msg);
  if (WIFSIGNALED(st))
    return plot_fail(err, errlen, "%s: gnuplot was killed by signal %d", figure, WTERMSIG(st));
  return plot_fail(err, errlen, "%s: gnuplot failed (exit %d): %s", figure, WEXITSTATUS(st), msg);
}

/* Create directory path and its missing parents; -1 with one line (plot.h). */
int plot_make_dirs(const char *path, char *err, size_t errlen) {
  char p[PATHLEN];
  if (snprintf(p, sizeof p, "%s", path) >= (int)sizeof p)
    return plot_fail(err, errlen, "%.200s...: path too long", path);
  for (char *s = p + 1;; s++) {
    if (*s && *s != '/') continue;
    char c = *s;
    *s = '\0';
    if (mkdir(p, 0777) && errno != EEXIST) return plot_fail(err, errlen, "%s: %s", p, strerror(errno));
    *s = c;
    if (!c) break;
  }
  struct stat st;
  if (stat(path, &st) || !S_ISDIR(st.st_mode)) return plot_fail(err, errlen, "%s: not a directory", path);
  return 0;
}

/* Create a hidden work directory dir/.anguilla-TAG-XXXXXX, its path into work
 * (n bytes); -1 with one line (plot.h). */
int plot_work_dir(const char *dir, const char *tag, char *work, size_t n, char *err,
                  size_t errlen) {
  int k = snprintf(work, n, "%s/.anguilla-%s-XXXXXX", dir, tag);
  if (k < 0 || (size_t)k >= n) return plot_fail(err, errlen, "%s: path too long", dir);
  if (!mkdtemp(work)) return plot_fail(err, errlen, "%s: %s", work, strerror(errno));
  return 0;
}

/* Remove a work directory and the files in it (plot.h). */
void plot_remove_work(const char *work) {
  DIR *d = opendir(work);
  if (!d) return;
  char p[PATHLEN];
  for (struct dirent *e; (e = readdir(d));)
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
      unlink(plot_join(p, work, e->d_name));
  closedir(d);
  rmdir(work);
}

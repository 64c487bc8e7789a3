/* Helpers shared by the tests: cmocka, a default configuration, norms. */
#ifndef AN_TESTUTIL_H
#define AN_TESTUTIL_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "anguilla.h"

/* |a - b| for 3-vectors */
static inline double tu_dist3(const double *a, const double *b) {
  double s = 0;
  for (int k = 0; k < 3; k++) s += (a[k] - b[k]) * (a[k] - b[k]);
  return sqrt(s);
}

/* |a| for 3-vectors */
static inline double tu_norm3(const double *a) {
  return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

/* Index of column name in a table's column names cols (fails when absent). */
static inline int tu_column(const char *const *cols, int nc, const char *name) {
  for (int j = 0; j < nc; j++)
    if (!strcmp(cols[j], name)) return j;
  fail_msg("no column %s", name);
  return -1;
}

/* Model of cfg or fail the test. */
static inline an_model *tu_model(const an_config *cfg) {
  char err[512];
  an_model *m = an_model_create(cfg, err, sizeof err);
  if (!m) fail_msg("an_model_create: %s", err);
  return m;
}

/* The paper's configuration for gait type g (defaults of section IX). */
static inline an_config tu_paper(an_gait_kind g) {
  an_config c;
  an_config_default(&c);
  c.gait.type = g;
  an_config_gait_defaults(&c);
  return c;
}

/* A straight rigid body: the propulsion law with alpha = 0 (K = 0 exactly). */
static inline an_config tu_rigid(void) {
  an_config c = tu_paper(AN_GAIT_PROPULSION);
  c.gait.alpha[0] = c.gait.alpha[1] = c.gait.alpha[2] = 0;
  return c;
}

/* A circular cylinder of radius R over [0, L] as a two-row table profile;
 * table holds the 6 numbers (an_model_create copies them). */
static inline void tu_cylinder(an_config *c, double R, double L, double table[6]) {
  const double t[6] = {0, R, R, L, R, R};
  memcpy(table, t, sizeof t);
  c->body.profile = AN_PROFILE_TABLE;
  c->body.ntable = 2;
  c->body.table = table;
  c->body.length = L;
}

/* Wave component w = h_o (a sin(2 pi (X / lambda - t / T) + phase) + offset). */
static inline void tu_wave(an_wave *w, double a, double lambda, double T, double phase,
                           double offset) {
  w->nenv = 1;
  w->env[0] = a;
  w->wavelength = lambda;
  w->period = T;
  w->phase = phase;
  w->offset = offset;
}

/* Load YAML text through a temporary file (prefix: its name, ending in
 * XXXXXX): 0, or -1 with the message in err. */
static inline int tu_load_text(const char *text, const char *prefix, char *err, size_t n) {
  char path[256];
  snprintf(path, sizeof path, "%s", prefix);
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  FILE *f = fdopen(fd, "w");
  fputs(text, f);
  fclose(f);
  an_config c;
  int rc = an_config_load(&c, path, 0, NULL, err, n);
  if (rc == 0) an_config_free(&c);
  remove(path);
  return rc;
}

/* Cubic Lagrange interpolation in t of a table sampled every dt (nt samples
 * of stride doubles each, x) at t into y: the 4 nearest samples. */
static inline void tu_table_cubic(const double *x, int nt, int stride, double dt, double t,
                                  double *y) {
  double u = t / dt;
  int i0 = (int)floor(u + 1e-9) - 1;
  if (i0 < 0) i0 = 0;
  if (i0 > nt - 4) i0 = nt - 4;
  double s = u - i0, w[4];
  for (int a = 0; a < 4; a++) {
    w[a] = 1;
    for (int b = 0; b < 4; b++)
      if (b != a) w[a] *= (s - b) / (a - b);
  }
  for (int k = 0; k < stride; k++) {
    double v = 0;
    for (int a = 0; a < 4; a++) v += w[a] * x[(size_t)(i0 + a) * stride + k];
    y[k] = v;
  }
}

/* The mean over [t0, t1) of head.csv's column col of run cfg, sampled at
 * every output row (an_run into memory; continuous and discrete alike), and
 * the run's metrics into met (may be NULL). */
static inline double tu_mean_head(const an_config *cfg, const char *col, double t0, double t1,
                                  an_metrics_result *met) {
  an_run_summary sum;
  char err[512];
  an_sink *k = an_sink_memory();
  int rc = an_run(cfg, k, NULL, &sum, err, sizeof err);
  if (rc) fail_msg("an_run: %d %s", rc, err);
  int nrow, ncol, ct = -1, cx = -1, n = 0;
  const char *const *cols;
  const double *v = an_sink_memory_table(k, AN_TAB_HEAD, &nrow, &ncol, &cols);
  for (int j = 0; j < ncol; j++) {
    if (!strcmp(cols[j], "t")) ct = j;
    if (!strcmp(cols[j], col)) cx = j;
  }
  assert_true(ct >= 0 && cx >= 0);
  double s = 0;
  for (int i = 0; i < nrow; i++)
    if (v[i * ncol + ct] >= t0 - 1e-9 && v[i * ncol + ct] < t1 - 1e-9) {
      s += v[i * ncol + cx];
      n++;
    }
  an_sink_free(k);
  if (met) *met = sum.metrics;
  an_run_summary_free(&sum);
  return s / n;
}

/* Progress callback (an_run_options.progress): raise the stop flag at user
 * (a volatile sig_atomic_t, read by the trajectory's thread: an atomic
 * store) once t reaches 0.5 s. */
static inline void tu_stop_at_half(void *user, double t, double t_end) {
  (void)t_end;
  if (t >= 0.5) __atomic_store_n((volatile sig_atomic_t *)user, SIGINT, __ATOMIC_RELAXED);
}

#endif

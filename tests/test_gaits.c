/* Gaits of one's own (issue "Results", Gaits): the general travelling wave
 * reproduces the paper's four laws, a table of K on a grid of (X, t)
 * reproduces the built-in propulsion law, and bad tables are refused with a
 * located one-line message. */
#include <unistd.h>

#include "testutil.h"
#include "engine.h" /* the phase cache's grid (an_model_private) */

/* The same law as the built-in type of c, written as a wave. */
static an_config as_wave(const an_config *src) {
  an_config c = *src;
  c.gait.type = AN_GAIT_WAVE;
  an_wave *K2 = &c.gait.wave[1], *K3 = &c.gait.wave[2];
  /* alpha(X) = a1 X^2 + a2 X + a3: the envelope's coefficients of X^0, X^1, X^2 */
  K3->nenv = 3;
  K3->env[0] = src->gait.alpha[2];
  K3->env[1] = src->gait.alpha[1];
  K3->env[2] = src->gait.alpha[0];
  for (int k = 0; k < 3; k++) {
    an_wave *w = &c.gait.wave[k];
    w->wavelength = src->gait.wavelength;
    w->period = src->gait.period;
    w->t_start = src->gait.t_start;
    w->t_ramp = src->gait.t_ramp;
  }
  an_gait_kind t = src->gait.type;
  if (t == AN_GAIT_TURNING || t == AN_GAIT_SPIRAL) K3->offset = src->gait.k3_offset;
  if (t == AN_GAIT_SPIRAL) K2->offset = src->gait.k2_offset;
  if (t == AN_GAIT_SUBMERGENCE) {
    memcpy(K2->schedule, src->gait.times, sizeof K2->schedule);
    K2->schedule_value = src->gait.k2_offset;
  }
  return c;
}

/* Head position after T s of configuration c. */
static void run_to(const an_config *c, double T, double r[3]) {
  an_model *m = tu_model(c);
  an_data *d = an_data_create(m);
  assert_int_equal(an_advance(m, d, T), AN_OK);
  memcpy(r, d->r_o, 3 * sizeof(double));
  an_data_free(d);
  an_model_free(m);
}

/* The four laws of section IX are special cases of the wave: same motion. */
static void test_wave_is_paper(void **state) {
  (void)state;
  for (int g = 0; g < 4; g++) {
    an_config c = tu_paper((an_gait_kind)g), w = as_wave(&c);
    double T = g == AN_GAIT_SUBMERGENCE ? 14.0 : 4.0, a[3], b[3];
    run_to(&c, T, a);
    run_to(&w, T, b);
    print_message("gait %d as a wave: |dr| = %.2e m\n", g, tu_dist3(a, b));
    assert_true(tu_dist3(a, b) < 1e-12);
  }
}

/* Write the law of c sampled on nx X and nt times over [t0, t0 + T] to a CSV
 * file; returns its name (static). */
static const char *write_law_csv(const an_config *c, int nx, int nt, double t0, double T) {
  static char path[] = "/tmp/anguilla_gait_XXXXXX.csv";
  strcpy(path, "/tmp/anguilla_gait_XXXXXX.csv");
  int fd = mkstemps(path, 4);
  assert_true(fd >= 0);
  FILE *f = fdopen(fd, "w");
  an_model *m = tu_model(c);
  fprintf(f, "X,t,K1,K2,K3\n");
  for (int j = 0; j < nt; j++)
    for (int i = 0; i < nx; i++) {
      double X = c->body.length * i / (nx - 1), t = t0 + T * j / (nt - 1), K[3], Kd[3], Kdd[3];
      an_curvature(m, X, t, K, Kd, Kdd);
      fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g\n", X, t, K[0], K[1], K[2]);
    }
  fclose(f);
  an_model_free(m);
  return path;
}

/* Index of the mesh point nearest X. */
static int an_nearest(const an_model *m, double X) {
  int best = 0;
  for (int p = 1; p < m->npoint; p++)
    if (fabs(m->X[p] - X) < fabs(m->X[best] - X)) best = p;
  return best;
}

/* Load a configuration from YAML text (written to a temporary file). */
static int load_yaml(const char *text, an_config *c, char *err, size_t n) {
  char path[] = "/tmp/anguilla_cfg_XXXXXX.yaml";
  int fd = mkstemps(path, 5);
  assert_true(fd >= 0);
  assert_true(write(fd, text, strlen(text)) == (ssize_t)strlen(text));
  close(fd);
  int rc = an_config_load(c, path, 0, NULL, err, n);
  unlink(path);
  return rc;
}

/* A table of the propulsion law on a grid of (X, t), through the
 * configuration file, reproduces the built-in law to 1e-6 on the head
 * trajectory (quintic in X, quintic B-spline in t).  The start ramp lasts 2 s:
 * the law's third time derivative jumps at t_ramp, which no spline of class C4
 * follows exactly (with t_ramp = 1 s the error is 2.6e-6 m, docs/model.md). */
static void test_table_reproduces_propulsion(void **state) {
  (void)state;
  an_config c = tu_paper(AN_GAIT_PROPULSION);
  c.gait.t_ramp = 2.0;
  const double T = 3.0;
  const char *csv = write_law_csv(&c, 101, 661, 0, T + 0.3); /* dX 0.02 m, dt 0.005 s */
  char yaml[512], err[512];
  snprintf(yaml, sizeof yaml,
           "gait:\n  type: table\n  file: %s\nnumerics:\n  t_end: %g\n", csv, T);
  (void)0;
  an_config t;
  assert_int_equal(load_yaml(yaml, &t, err, sizeof err), 0);
  assert_int_equal(t.gait.ntx, 101);
  assert_int_equal(t.gait.ntt, 661);
  double a[3], b[3];
  run_to(&c, T, a);
  run_to(&t, T, b);
  double dist = tu_dist3(a, (double[3]){0, 0, 0});
  print_message("table: |dr| = %.2e m after %.2f m of travel\n", tu_dist3(a, b), dist);
  assert_true(tu_dist3(a, b) < 1e-6);
  an_config_free(&t);
  unlink(csv);
}

/* A periodic table of one period of the propulsion law (after its ramp): the
 * interpolant repeats, and the phase cache applies to it. */
static void test_table_periodic(void **state) {
  (void)state;
  an_config c = tu_paper(AN_GAIT_PROPULSION);
  const char *csv = write_law_csv(&c, 101, 201, 2.0, 1.0);
  char yaml[512], err[512];
  snprintf(yaml, sizeof yaml, "gait:\n  type: table\n  periodic: true\n  file: %s\n", csv);
  an_config t;
  assert_int_equal(load_yaml(yaml, &t, err, sizeof err), 0);
  an_model *m = tu_model(&t);
  assert_true(m->priv->nslot == 100); /* the phase cache applies to it too */
  an_model *law = tu_model(&c);
  double K0[3], K1[3], d0[3], d1[3], e0[3], e1[3], Kl[3], dl[3], el[3];
  an_curvature(m, 1.0, 0.3, K0, d0, e0);
  an_curvature(m, 1.0, 5.3, K1, d1, e1);
  an_curvature(law, m->X[an_nearest(m, 1.0)], 5.3, Kl, dl, el);
  print_message("periodic table: K3 %.12f law %.12f, Kddot3 %.9f law %.9f\n", K1[2], Kl[2], e1[2],
                el[2]);
  assert_true(tu_dist3(K0, K1) < 1e-9 && tu_dist3(d0, d1) < 1e-8 && tu_dist3(e0, e1) < 1e-6);
  assert_true(fabs(K1[2] - Kl[2]) < 1e-8 && fabs(e1[2] - el[2]) < 1e-4 * fabs(el[2]));
  an_model_free(law);
  an_model_free(m);
  an_config_free(&t);
  unlink(csv);
}

/* Bad tables: one located line each. */
static void test_table_errors(void **state) {
  (void)state;
  struct { const char *csv, *want; int periodic; } cases[] = {
      {"X,t,K1,K2\n0,0,0,0\n", ":1:1: gait.file: header has 4 columns", 0},
      {"X,t,K1,K2,K9\n", ":1:5: gait.file: header: unknown column 'K9'", 0},
      {"X,t,K1,K2,K3\n0,0,0,0,0\n2,0,0,nan,0\n", ":3:7: gait.file: column K2: expected a finite number", 0},
      {"X,t,K1,K2,K3\n0,0,0,0,0\n2,0,0,x,0\n", ":3:7: gait.file: column K2: expected a finite number", 0},
      {"X,t,K1,K2,K3\n0,0,0,0,0\n2,0,0,0,0\n0,1,0,0,0\n2,1,0,0,0\n0,20,0,0,0\n0,30,0,0,0\n",
       "is not a complete grid", 0},
      {"X,t,K1,K2,K3\n0,0,0,0,0\n2,0,0,0,0\n0,1,0,0,0\n2,1,0,0,0\n0,20,0,0,0\n2,20,0,0,0\n",
       "needs at least 4 distinct times", 0},
      {"X,t,K1,K2,K3\n0,0,0,0,0\n0,5,0,0,0\n0,20,0,0,0\n", "needs at least 2 distinct X", 0},
      {"X,t,K1,K2,K3\n0.1,0,0,0,0\n2,0,0,0,0\n0.1,5,0,0,0\n2,5,0,0,0\n0.1,20,0,0,0\n2,20,0,0,0\n",
       "the first X must be 0", 0},
      {"X,t,K1,K2,K3\n0,0,0,0,0\n1,0,0,0,0\n0,5,0,0,0\n1,5,0,0,0\n0,20,0,0,0\n1,20,0,0,0\n",
       "the last X must be body.length", 0},
      {"X,t,K1,K2,K3\n0,0,0,0,0\n2,0,0,0,0\n0,5,0,0,0\n2,5,0,0,0\n0,6,0,0,0\n2,6,0,0,0\n"
       "0,5.5,0,0,0\n2,5.5,0,0,0\n",
       "the table covers t in [0, 6] s, the run needs [0, 10]", 0},
      {"X,t,K1,K2,K3\n0,0,0,0,1\n2,0,0,0,0\n0,5,0,0,0\n2,5,0,0,0\n0,9,0,0,0\n2,9,0,0,0\n"
       "0,7,0,0,0\n2,7,0,0,0\n",
       "periodic, but K at t = 9 differs from K at t = 0", 1},
      {"X,t,K1,K2,K3\n0,0,0,0,0\n2,0,0,0,0\n0,0,0,0,0\n2,5,0,0,0\n0,20,0,0,0\n2,20,0,0,0\n"
       "0,30,0,0,0\n2,30,0,0,0\n",
       "given twice", 0},
  };
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    char path[] = "/tmp/anguilla_bad_XXXXXX.csv";
    int fd = mkstemps(path, 4);
    assert_true(write(fd, cases[k].csv, strlen(cases[k].csv)) == (ssize_t)strlen(cases[k].csv));
    close(fd);
    char yaml[512], err[512];
    snprintf(yaml, sizeof yaml, "gait:\n  type: table\n  periodic: %s\n  file: %s\n",
             cases[k].periodic ? "true" : "false", path);
    an_config c;
    int rc = load_yaml(yaml, &c, err, sizeof err);
    print_message("%s\n", err);
    assert_int_equal(rc, -1);
    assert_non_null(strstr(err, cases[k].want));
    assert_null(strchr(err, '\n'));
    unlink(path);
  }
  /* a table type without a file, and a file that does not exist */
  char err[512];
  an_config c;
  assert_int_equal(load_yaml("gait:\n  type: table\n", &c, err, sizeof err), -1);
  assert_non_null(strstr(err, ":2:9: gait.file: gait type 'table' needs a CSV file"));
  assert_int_equal(load_yaml("gait:\n  type: table\n  file: /nonexistent.csv\n", &c, err, sizeof err), -1);
  assert_non_null(strstr(err, ":3:9: gait.file: /nonexistent.csv: cannot open"));
  /* a device would never end: refused (found by fuzzing) */
  assert_int_equal(load_yaml("gait:\n  type: table\n  file: /dev/zero\n", &c, err, sizeof err), -1);
  assert_non_null(strstr(err, ":3:9: gait.file: /dev/zero: not a regular file"));
}

/* The wave's keys: read, checked, written back. */
static void test_wave_config(void **state) {
  (void)state;
  char err[512];
  an_config c;
  assert_int_equal(load_yaml("gait:\n  type: wave\n  wave:\n    K3: {envelope: [1, -0.75, 1], "
                             "offset: 0.5, phase: 0.3}\n    K1: {envelope: [0.2], period: 0.5}\n",
                             &c, err, sizeof err), 0);
  assert_int_equal(c.gait.wave[2].nenv, 3);
  assert_true(c.gait.wave[2].offset == 0.5 && c.gait.wave[2].phase == 0.3);
  assert_true(c.gait.wave[0].period == 0.5);
  /* round trip of the resolved configuration */
  char path[] = "/tmp/anguilla_wave_XXXXXX.yaml";
  int fd = mkstemps(path, 5);
  FILE *f = fdopen(fd, "w");
  assert_int_equal(an_config_write_yaml(&c, f), 0);
  fclose(f);
  an_config c2;
  assert_int_equal(an_config_load(&c2, path, 0, NULL, err, sizeof err), 0);
  assert_memory_equal(c.gait.wave, c2.gait.wave, sizeof c.gait.wave);
  an_config_free(&c);
  an_config_free(&c2);
  unlink(path);
  const struct { const char *yaml, *want; } bad[] = {
      {"gait:\n  wave:\n    K4: {}\n", ":3:5: gait.wave.K4: unknown key (did you mean 'K1'?)"},
      {"gait:\n  wave:\n    K1: {periodd: 1}\n", ":3:10: gait.wave.K1.periodd: unknown key (did you mean 'period'?)"},
      {"gait:\n  wave:\n    K1: {period: 0}\n", ":3:18: gait.wave.K1.period: must be > 0"},
      {"gait:\n  wave:\n    K1: {t_start: 2, t_ramp: 1}\n", ":3:30: gait.wave.K1.t_ramp: must be > t_start"},
      {"gait:\n  wave:\n    K1: {envelope: [1, 2, 3, 4, 5, 6, 7, 8, 9]}\n", "gait.wave.K1.envelope: expected a list of at most 8"},
      {"gait:\n  wave: 3\n", ":2:9: gait.wave: expected a mapping of K1, K2, K3"},
      {"gait:\n  periodic: yes\n", ":2:13: gait.periodic: expected true or false"},
  };
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    int rc = load_yaml(bad[k].yaml, &c, err, sizeof err);
    print_message("%s\n", err);
    assert_int_equal(rc, -1);
    assert_non_null(strstr(err, bad[k].want));
  }
}

/* Every gait test. */
int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_wave_is_paper),
      cmocka_unit_test(test_table_reproduces_propulsion),
      cmocka_unit_test(test_table_periodic),
      cmocka_unit_test(test_table_errors),
      cmocka_unit_test(test_wave_config),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* anguilla optimize: NLopt finds the known optimum of smooth test problems
 * (with and without a constraint), a one-parameter study of the wavelength
 * lands within 1 % of the best of a fine grid, best.yaml repeats the best run
 * to the bit, a constraint holds, bad files are refused with their place. */
#define _XOPEN_SOURCE 700 /* nftw, mkdtemp */

#include "clitest.h"
#include "anguilla/sweep.h"

/* A tilted quadratic bowl with its minimum at (0.3, 0.7); cons[0] = x + y - 1. */
static double bowl(const double *x, void *user, double *cons) {
  int *calls = user;
  (*calls)++;
  double a = x[0] - 0.3, b = x[1] - 0.7;
  if (cons) cons[0] = x[0] + x[1] - 0.8;
  return a * a + 2 * b * b + 0.5 * a * b;
}

/* Every algorithm finds the bowl's minimum; COBYLA the constrained one. */
static void test_smooth_optimum(void **state) {
  (void)state;
  const char *names[] = {"cobyla", "bobyqa", "neldermead", "sbplx"};
  const double lo[2] = {0, 0}, hi[2] = {1, 1};
  for (int k = 0; k < 4; k++) {
    double x[2] = {0.9, 0.1}, f;
    int calls = 0;
    assert_int_equal(an_optimize_box(2, lo, hi, x, 0, bowl, &calls, an_optimize_algorithm(names[k]),
                                     2000, 0.1, &f), 0);
    if (fabs(x[0] - 0.3) > 1e-4 || fabs(x[1] - 0.7) > 1e-4)
      fail_msg("%s: (%g, %g) after %d calls", names[k], x[0], x[1], calls);
    assert_true(calls <= 2000);
  }
  /* min of the bowl on x + y <= 0.8 (a + b = -0.2 there): Lagrange, the
   * gradient along (1, 1), 2a + 0.5b = 4b + 0.5a: 1.5a = 3.5b, a = -0.14 */
  double A = -0.2 * 3.5 / 5.0, B = -0.2 - A;
  double x[2] = {0.1, 0.1}, f;
  int calls = 0;
  assert_int_equal(an_optimize_box(2, lo, hi, x, 1, bowl, &calls, an_optimize_algorithm("cobyla"),
                                   2000, 0.1, &f), 0);
  if (fabs(x[0] - (0.3 + A)) > 1e-4 || fabs(x[1] - (0.7 + B)) > 1e-4)
    fail_msg("constrained: (%g, %g), expected (%g, %g)", x[0], x[1], 0.3 + A, 0.7 + B);
}

static const char *const BASE =
    "gait: {type: propulsion, alpha: [1, -0.75, 1], period: 1, t_ramp: 1}\n"
    "numerics: {nodes: 21, t_end: 4, dt: 0.02}\n"
    "output: {every: 0.1, snapshots: [0]}\n";

/* The numeric field k of line n (0: header) of a CSV text. */
static double csv_num(const char *t, int n, int k) {
  for (int i = 0; i < n; i++) t = strchr(t, '\n') + 1;
  for (int i = 0; i < k; i++) t = strchr(t, ',') + 1;
  return strtod(t, NULL);
}

/* Column of name in the header of t. */
static int col_of(const char *t, const char *name) {
  size_t n = strlen(name);
  int k = 0;
  for (const char *p = t; *p && *p != '\n'; k++) {
    size_t m = strcspn(p, ",\n");
    if (m == n && !strncmp(p, name, n)) return k;
    p += m + (p[m] == ',');
  }
  fail_msg("no column %s", name);
  return -1;
}

/* Lines of a text. */
static int nlines(const char *t) {
  int k = 0;
  for (; *t; t++) k += *t == '\n';
  return k;
}

/* Run the binary with args; assert exit status st. */
static void run_cmd(const fx *f, int st, const char *a1, const char *a2, const char *a3,
                    const char *a4) {
  args a;
  args_init(&a);
  args_add(&a, a1, a2, a3, a4, "--quiet", NULL);
  result r = run_args(f, &a);
  if (r.status != st) fail_msg("%s %s: exit %d: %s", a1, a2, r.status, r.err);
  result_free(&r);
}

/* The wavelength study: optimize lands within 1 % of the best of a 61-point
 * grid; best.yaml, run again, gives the best row's speed to the bit. */
static void test_wavelength_study(void **state) {
  fx *f = *state;
  char b[PATH_LEN], sw[PATH_LEN], op[PATH_LEN], so[PATH_LEN], oo[PATH_LEN], ro[PATH_LEN],
      best[PATH_LEN], p[PATH_LEN];
  fixture(f, "base.yaml", BASE, b);
  fixture(f, "grid.yaml", "base: base.yaml\nvary:\n  gait.wavelength: {min: 2, max: 8, points: 61}\n", sw);
  fixture(f, "opt.yaml", "base: base.yaml\nvary:\n  gait.wavelength: {min: 2, max: 8}\n"
                         "objective: {maximize: metrics.forward_speed}\nevaluations: 60\n"
                         "algorithm: bobyqa\n", op);
  in_dir(f, "grid", so);
  in_dir(f, "opt", oo);
  in_dir(f, "rerun", ro);
  run_cmd(f, 0, "sweep", sw, "-o", so);
  run_cmd(f, 0, "optimize", op, "-o", oo);
  char *g = slurp(path_join(p, so, "results.csv"), NULL);
  int k = col_of(g, "metrics.forward_speed");
  double gmax = 0;
  for (int i = 1; i < nlines(g); i++) gmax = fmax(gmax, csv_num(g, i, k));
  char *h = slurp(path_join(p, oo, "history.csv"), NULL);
  int kh = col_of(h, "metrics.forward_speed"), ib = 0;
  double hmax = -1;
  for (int i = 1; i < nlines(h); i++)
    if (csv_num(h, i, kh) > hmax) hmax = csv_num(h, i, kh), ib = i;
  printf("grid best %.9g, optimize best %.9g after %d evaluations\n", gmax, hmax, nlines(h) - 1);
  assert_true(hmax >= 0.99 * gmax);
  assert_true(nlines(h) - 1 <= 60);
  run_cmd(f, 0, "run", path_join(best, oo, "best.yaml"), "-o", ro);
  char *j = summary_of(ro);
  assert_true(json_number(j, "forward_speed") == csv_num(h, ib, kh));
  free(j);
  free(g);
  free(h);
}

/* COBYLA with the peak torque held: the best run meets the constraint and
 * swims faster than the start (the paper's law). */
static void test_constrained_gait(void **state) {
  fx *f = *state;
  char b[PATH_LEN], op[PATH_LEN], oo[PATH_LEN], p[PATH_LEN];
  fixture(f, "base.yaml", BASE, b);
  fixture(f, "opt.yaml", "base: base.yaml\nvary:\n  gait.wavelength: {min: 0.5, max: 3}\n"
                         "  gait.alpha[2]: {min: 0.2, max: 2}\n"
                         "objective: {maximize: metrics.forward_speed}\n"
                         "constraints: ['metrics.torque.M3.peak <= 4']\nevaluations: 40\n", op);
  in_dir(f, "opt", oo);
  run_cmd(f, 0, "optimize", op, "-o", oo);
  char *h = slurp(path_join(p, oo, "history.csv"), NULL);
  int ks = col_of(h, "metrics.forward_speed"), kt = col_of(h, "metrics.torque.M3.peak");
  double v0 = csv_num(h, 1, ks), best = 0;
  for (int i = 1; i < nlines(h); i++)
    if (csv_num(h, i, kt) <= 4) best = fmax(best, csv_num(h, i, ks));
  printf("start %.6g m/s, best with M3 peak <= 4: %.6g m/s\n", v0, best);
  assert_true(best > v0);
  free(h);
}

/* Assert that OPT text is refused at line:col naming key. */
static void refused(const fx *f, const char *text, int line, int col, const char *key) {
  char b[PATH_LEN], p[PATH_LEN], err[1024], msg[1100];
  fixture(f, "base.yaml", BASE, b);
  fixture(f, "opt.yaml", text, p);
  an_optimize *o = an_optimize_load(p, err, sizeof err);
  if (o) fail_msg("accepted: %s", text);
  snprintf(msg, sizeof msg, "%s\n", err);
  where w = {p, line, col, key, NULL};
  assert_message(msg, &w);
}

/* Bad optimisation files. */
static void test_bad_optimize_files(void **state) {
  fx *f = *state;
  const char *V = "base: base.yaml\nvary: {gait.period: {min: 1, max: 2}}\n";
  char t[512];
  refused(f, V, 1, 1, "objective");
  snprintf(t, sizeof t, "%sobjective: {maximise: metrics.forward_speed}\n", V);
  refused(f, t, 3, 13, "objective.maximise");
  snprintf(t, sizeof t, "%sobjective: {maximize: metrics.speed}\n", V);
  refused(f, t, 3, 23, "objective.maximize");
  snprintf(t, sizeof t, "%sobjective: {minimize: mass}\nconstraints: ['mass < 3']\n", V);
  refused(f, t, 4, 15, "constraints[0]");
  snprintf(t, sizeof t, "%sobjective: {minimize: mass}\nconstraints: ['masss <= 3']\n", V);
  refused(f, t, 4, 15, "constraints[0]");
  snprintf(t, sizeof t, "%salgorithm: bobyqa\nobjective: {minimize: mass}\nconstraints: ['mass <= 3']\n", V);
  refused(f, t, 5, 15, "constraints[0]");
  snprintf(t, sizeof t, "%salgorithm: cmaes\nobjective: {minimize: mass}\n", V);
  refused(f, t, 3, 12, "algorithm");
  snprintf(t, sizeof t, "%sevaluations: 0\nobjective: {minimize: mass}\n", V);
  refused(f, t, 3, 14, "evaluations");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_smooth_optimum),
      cmocka_unit_test_setup_teardown(test_wavelength_study, setup, teardown),
      cmocka_unit_test_setup_teardown(test_constrained_gait, setup, teardown),
      cmocka_unit_test_setup_teardown(test_bad_optimize_files, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

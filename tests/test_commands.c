/* The `anguilla coefficients` command: its CSV and figure, and its errors.
 * The binary is $ANGUILLA (default build/anguilla), run from the repository
 * root; every test works in its own mkdtemp directory under /tmp. */
#define _XOPEN_SOURCE 700 /* nftw, mkdtemp, setenv */

#define SCRATCH_PREFIX "/tmp/anguilla_coef_XXXXXX"
#include "clitest.h"

/* `anguilla coefficients ARGS... -o DIR` (args NULL-terminated), captured. */
static result coefficients(const fx *f, const char *dir, ...) {
  args a;
  args_init(&a);
  args_add(&a, "coefficients", NULL);
  va_list ap;
  va_start(ap, dir);
  for (const char *s; (s = va_arg(ap, const char *));) args_add(&a, s, NULL);
  va_end(ap);
  args_add(&a, "-o", dir, NULL);
  return run_args(f, &a);
}

/* 91 rows of angles 0..90 deg; C_d and C_l as the seed's formulas for a cylinder. */
static void test_coefficients_csv(void **state) {
  fx *f = *state;
  char cfg[PATH_LEN], path[PATH_LEN];
  /* a cylinder of radius 0.04 m: int C_ld1 = rho C1 pi R L, int C_ld3 = rho C3 R L */
  fixture(f, "cyl.yaml", "body:\n  table: [[0, 0.04, 0.04], [2, 0.04, 0.04]]\n", cfg);
  result r = coefficients(f, f->dir, cfg, NULL);
  if (r.status != 0) fail_msg("exit %d, stderr: %s", r.status, r.err);
  result_free(&r);
  FILE *fp = fopen(in_dir(f, "coefficients.csv", path), "r");
  assert_non_null(fp);
  char line[512];
  assert_non_null(fgets(line, sizeof line, fp));
  assert_string_equal(line, "alpha_deg,alpha,Cd,Cl,Cd_nose,Cl_nose\n");
  double I1 = 1000 * 0.01 * M_PI * 0.04 * 2, I3 = 1000 * 1.0 * 0.04 * 2;
  int rows = 0;
  while (fgets(line, sizeof line, fp)) {
    double deg, al, Cd, Cl, Cdn, Cln;
    assert_int_equal(sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf", &deg, &al, &Cd, &Cl, &Cdn, &Cln), 6);
    double c = cos(al), s = sin(al);
    assert_true(fabs(Cd + (I1 * fabs(c) * c * c + I3 * fabs(s) * s * s)) < 1e-12 * (I1 + I3));
    assert_true(fabs(Cl - (I1 * fabs(c) - I3 * fabs(s)) * s * c) < 1e-12 * (I1 + I3));
    rows++;
  }
  fclose(fp);
  assert_int_equal(rows, 91);
  if (have_gnuplot()) {
    struct stat st;
    assert_int_equal(stat(in_dir(f, "coefficients.png", path), &st), 0);
    assert_true(st.st_size > 2000);
  }
}

/* Assert exit 2, one line on stderr holding mention (if set), and no dir. */
static void assert_refused(const result *r, const char *dir, const char *mention) {
  if (r->status != 2) fail_msg("exit %d, expected 2; stderr: %s", r->status, r->err);
  where w = {NULL, 0, 0, NULL, mention};
  assert_message(r->err, &w);
  if (exists(dir)) fail_msg("%s was created by a refused command", dir);
}

/* Bad input: exit 2, one line, nothing written. */
static void test_coefficients_errors(void **state) {
  fx *f = *state;
  char never[PATH_LEN];
  in_dir(f, "never", never);
  const char *const cases[][3] = {{NULL}, {"examples/spiral.yaml", "--speed", "-1"},
                                  {"examples/spiral.yaml", "--bogus"}, {"/nonexistent.yaml"},
                                  {"examples/spiral.yaml", "--set", "body.length=-1"}};
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    result r = coefficients(f, never, cases[k][0], cases[k][1], cases[k][2], NULL);
    assert_refused(&r, never, NULL);
    result_free(&r);
  }
}

/* Load the 91 rows of dir/coefficients.csv into c[k] = {Cd, Cl, Cd_nose, Cl_nose}. */
static void load_coefficients(const char *dir, double c[91][4]) {
  csv t;
  csv_load_in(dir, "coefficients.csv", &t);
  assert_int_equal(t.nrows, 91);
  const char *names[4] = {"Cd", "Cl", "Cd_nose", "Cl_nose"};
  for (int j = 0; j < 4; j++) {
    int col = csv_col(&t, names[j]);
    for (int k = 0; k < 91; k++) c[k][j] = csv_at(&t, k, col);
  }
  csv_free(&t);
}

/* A speed whose v^2 overflows or underflows (1e308, 1e-200), or whose force
 * overflows (a dense fluid): exit 2, one line, nothing written; the speed
 * range's ends are accepted and give the coefficients of 1 m/s. */
static void test_coefficients_speed(void **state) {
  fx *f = *state;
  char never[PATH_LEN], d1[PATH_LEN], d2[PATH_LEN];
  in_dir(f, "never", never);
  const char *const bad[][5] = {{"--speed", "1e308"}, {"--speed", "1e-200"},
                                {"--speed", "1000", "--set", "fluid.density=1e306"}};
  const char *mention[] = {"--speed", "--speed", "overflow"};
  for (int k = 0; k < 3; k++) {
    result r = coefficients(f, never, "examples/spiral.yaml", bad[k][0], bad[k][1], bad[k][2],
                            bad[k][3], NULL);
    assert_refused(&r, never, mention[k]);
    result_free(&r);
  }
  double c1[91][4], c2[91][4];
  result r = coefficients(f, in_dir(f, "v1", d1), "examples/spiral.yaml", NULL);
  if (r.status != 0) fail_msg("exit %d: %s", r.status, r.err);
  result_free(&r);
  r = coefficients(f, in_dir(f, "vmax", d2), "examples/spiral.yaml", "--speed", "1e6", NULL);
  if (r.status != 0) fail_msg("--speed 1e6: exit %d: %s", r.status, r.err);
  result_free(&r);
  load_coefficients(d1, c1);
  load_coefficients(d2, c2);
  for (int k = 0; k < 91; k++)
    for (int j = 0; j < 4; j++) assert_true(fabs(c1[k][j] - c2[k][j]) <= 1e-12 * (1 + fabs(c1[k][j])));
}

/* fluid.model: vacuum gives zero drag and lift at every angle, with one note
 * naming the key on stderr; the same body in water has a drag. */
static void test_coefficients_vacuum(void **state) {
  fx *f = *state;
  char dv[PATH_LEN], dw[PATH_LEN];
  double cv[91][4], cw[91][4];
  result r = coefficients(f, in_dir(f, "vac", dv), "examples/spiral.yaml", "--set",
                          "fluid.model=vacuum", NULL);
  if (r.status != 0) fail_msg("exit %d: %s", r.status, r.err);
  where w = {NULL, 0, 0, NULL, "fluid.model"};
  assert_message(r.err, &w);
  result_free(&r);
  r = coefficients(f, in_dir(f, "water", dw), "examples/spiral.yaml", NULL);
  if (r.status != 0) fail_msg("exit %d: %s", r.status, r.err);
  result_free(&r);
  load_coefficients(dv, cv);
  load_coefficients(dw, cw);
  for (int k = 0; k < 91; k++)
    for (int j = 0; j < 4; j++)
      if (cv[k][j] != 0) fail_msg("vacuum: row %d column %d is %g", k, j, cv[k][j]);
  assert_true(cw[0][0] < 0 && cw[90][0] < cw[0][0]); /* -F_x/v^2: along the flow */
}

/* -o naming a file that is not a directory: exit 2, one line naming it. */
static void test_coefficients_outdir_file(void **state) {
  fx *f = *state;
  char file[PATH_LEN];
  fixture(f, "plain", "not a directory\n", file);
  result r = coefficients(f, file, "examples/spiral.yaml", NULL);
  if (r.status != 2) fail_msg("exit %d, expected 2; stderr: %s", r.status, r.err);
  where w = {NULL, 0, 0, NULL, file};
  assert_message(r.err, &w);
  result_free(&r);
}

/* A gnuplot that hangs is stopped at its limit, one that fails is summed up in
 * one line: exit 2 naming coefficients.png, the CSV kept, no figure, no
 * work directory left. */
static void test_coefficients_bad_gnuplot(void **state) {
  fx *f = *state;
  char out[PATH_LEN], path[PATH_LEN], p[PATH_LEN];
  in_dir(f, "out", out);
  fake_gnuplot(f, "printf 'gnuplot> plot\\n  ^\\n  line 0: undefined\\n' >&2; exec sleep 30", path);
  args a;
  args_init(&a);
  args_add(&a, "coefficients", "examples/spiral.yaml", "-o", out, NULL);
  result r = run_args_gnuplot_limit(f, &a, path, "1");
  if (r.status != 2) fail_msg("exit %d, expected 2; stderr: %s", r.status, r.err);
  where w = {NULL, 0, 0, NULL, "coefficients.png"};
  assert_message(r.err, &w);
  result_free(&r);
  assert_true(exists(path_join(p, out, "coefficients.csv")));
  assert_false(exists(path_join(p, out, "coefficients.png")));

  snprintf(p, sizeof p, "%s/bin/gnuplot", f->dir);
  spit(p, "#!/bin/sh\nprintf '\\ngnuplot> plot x\\n      ^\\n  line 0: all points undefined!\\n\\n' >&2\nexit 1\n");
  r = run_args_path(f, &a, path);
  if (r.status != 2) fail_msg("exit %d, expected 2; stderr: %s", r.status, r.err);
  assert_message(r.err, &w);
  if (strstr(r.err, "gnuplot>")) fail_msg("gnuplot's text passed through: %s", r.err);
  result_free(&r);
  assert_no_hidden(out);
}

/* Every command test, each in its own scratch directory. */
int main(void) {
#define T(fn) cmocka_unit_test_setup_teardown(fn, setup, teardown)
  const struct CMUnitTest tests[] = {
      T(test_coefficients_csv),
      T(test_coefficients_errors),
      T(test_coefficients_speed),
      T(test_coefficients_vacuum),
      T(test_coefficients_outdir_file),
      T(test_coefficients_bad_gnuplot),
  };
#undef T
  return cmocka_run_group_tests_name("commands", tests, NULL, NULL);
}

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

/* Every command test, each in its own scratch directory. */
int main(void) {
#define T(fn) cmocka_unit_test_setup_teardown(fn, setup, teardown)
  const struct CMUnitTest tests[] = {
      T(test_coefficients_csv),
      T(test_coefficients_errors),
  };
#undef T
  return cmocka_run_group_tests_name("commands", tests, NULL, NULL);
}

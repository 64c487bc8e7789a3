/* The run loop through the library (include/anguilla/run.h): the memory
 * sink, the output schedule that never moves the trajectory, the side steps
 * that reach an output time off the grid, the same loop for the chain. */
#define _XOPEN_SOURCE 700
#include <float.h>
#include <math.h>

#include "an_math.h" /* an_finite */
#include "system.h" /* an_warn_contact */
#include "testutil.h"

/* Run cfg into a new memory sink; asserts the exit status rc. */
static an_sink *run_memory(const an_config *cfg, int rc, an_run_summary *sum) {
  an_sink *k = an_sink_memory();
  assert_non_null(k);
  char err[512];
  int got = an_run(cfg, k, NULL, sum, err, sizeof err);
  if (got != rc) fail_msg("an_run: %d, expected %d (%s)", got, rc, err);
  return k;
}

/* The row of table tab whose first column (t) is t, or NULL. */
static const double *row_at(const an_sink *k, an_table tab, double t) {
  int nr, nc;
  const double *v = an_sink_memory_table(k, tab, &nr, &nc, NULL);
  for (int i = 0; i < nr; i++)
    if (v[(size_t)nc * i] == t) return v + (size_t)nc * i;
  return NULL;
}

/* The paper's propulsion at 21 nodes over t_end. */
static an_config short_run(double t_end, double every) {
  an_config c = tu_paper(AN_GAIT_PROPULSION);
  c.numerics.nodes = 21;
  c.numerics.t_end = t_end;
  c.output.every = every;
  c.output.nsnapshots = 0;
  an_config_resolve(&c);
  return c;
}

/* Sampling every 0.03 s over a grid of 0.02 s: the rows at the common times
 * (0.06 k) equal to the bit those of a run sampled every 0.02 s (the output
 * never moves the trajectory), and the row at 0.03 equals a step of 0.01 s
 * from the state at 0.02, made by hand. */
static void test_side_samples(void **state) {
  (void)state;
  an_config a = short_run(0.6, 0.02), b = short_run(0.6, 0.03);
  an_run_summary sa, sb;
  an_sink *ka = run_memory(&a, 0, &sa), *kb = run_memory(&b, 0, &sb);
  int nr, nc;
  const char *const *cols;
  const double *hb = an_sink_memory_table(kb, AN_TAB_HEAD, &nr, &nc, &cols);
  assert_non_null(hb);
  assert_int_equal(nr, 21);
  assert_string_equal(cols[0], "t");
  for (int j = 0; j <= 10; j++) {
    double t = 0.06 * j; /* sample 2j of b, 3j of a: on the grid for both */
    const double *ra = row_at(ka, AN_TAB_HEAD, 3 * j * 0.02), *rb = hb + (size_t)nc * 2 * j;
    assert_non_null(ra);
    assert_true(fabs(rb[0] - t) < 1e-12);
    for (int k = 1; k < nc; k++)
      if (ra[k] != rb[k]) fail_msg("t = %g, column %s: %.17g != %.17g", t, cols[k], ra[k], rb[k]);
  }
  assert_true(sa.t == sb.t && sa.final_position[0] == sb.final_position[0]);
  an_model *m = tu_model(&b);
  an_data *d = an_data_create(m);
  assert_int_equal(an_advance(m, d, 0.02), AN_OK);
  assert_int_equal(an_advance(m, d, 0.03), AN_OK);
  assert_int_equal(an_fields(m, d), AN_OK);
  const double *r3 = hb + nc; /* t = 0.03 */
  assert_true(r3[0] == 0.03);
  assert_true(r3[1] == d->r_o[0] && r3[2] == d->r_o[1] && r3[8] == d->v_o[0]);
  an_data_free(d);
  an_model_free(m);
  an_run_summary_free(&sa);
  an_run_summary_free(&sb);
  an_sink_free(ka);
  an_sink_free(kb);
  an_config_free(&a);
  an_config_free(&b);
}

/* A run into no sink gives the summary of a run into memory, to the bit. */
static void test_null_sink(void **state) {
  (void)state;
  an_config c = short_run(1, 0.1);
  an_run_summary s0, s1;
  char err[256];
  assert_int_equal(an_run(&c, NULL, NULL, &s0, err, sizeof err), 0);
  an_sink *k = run_memory(&c, 0, &s1);
  assert_true(s0.metrics.speed == s1.metrics.speed && s0.metrics.power_mean == s1.metrics.power_mean);
  assert_true(s0.final_position[2] == s1.final_position[2] && s0.steps == s1.steps);
  assert_string_equal(s0.status, "ok");
  an_run_summary_free(&s0);
  an_run_summary_free(&s1);
  an_sink_free(k);
  an_config_free(&c);
}

/* A stop flag raised before the run ends it before the first step: outcome
 * interrupted, exit 1, status "interrupted by SIGINT at t = ...". */
static void test_stop_flag(void **state) {
  (void)state;
  an_config c = short_run(1, 0.1);
  volatile sig_atomic_t stop = SIGINT;
  an_run_options opt = {.stop = &stop};
  an_run_summary s;
  char err[256];
  assert_int_equal(an_run(&c, NULL, &opt, &s, err, sizeof err), 1);
  assert_int_equal(s.outcome, AN_RUN_INTERRUPTED);
  assert_true(!strncmp(s.status, "interrupted by SIGINT at t = ", 29));
  assert_true(s.t == 0);
  an_run_summary_free(&s);
  an_config_free(&c);
}

/* The chain through the same loop: joints table present, head rows on the
 * schedule, and the metrics' power is the joints' tau . nu summed. */
static void test_chain_tables(void **state) {
  (void)state;
  an_config c = short_run(0.4, 0.05);
  c.body.discretization = 1;
  c.body.vertebrae = 6;
  an_run_summary s;
  an_sink *k = run_memory(&c, 0, &s);
  int nr, nc;
  const double *h = an_sink_memory_table(k, AN_TAB_HEAD, &nr, &nc, NULL);
  assert_true(h && nr == 9);
  const char *const *jc;
  const double *j = an_sink_memory_table(k, AN_TAB_JOINTS, &nr, &nc, &jc);
  assert_true(j && nr == 9 * 6 && !strcmp(jc[1], "joint"));
  assert_true(s.discrete && s.nodes == 6 && !strcmp(s.joint, "spherical"));
  assert_true(isnan(s.closure_force));
  assert_true(isfinite(s.metrics.power_mean) && s.metrics.M_peak[2] > 0);
  an_run_summary_free(&s);
  an_sink_free(k);
  an_config_free(&c);
}

/* The largest change of the momentum columns Px..Hz of a head table from
 * their first row, relative to the largest |P| and |H| seen. */
static double momentum_drift(const an_sink *k) {
  int nr, nc;
  const char *const *cols;
  const double *h = an_sink_memory_table(k, AN_TAB_HEAD, &nr, &nc, &cols);
  int px = 0;
  while (px < nc && strcmp(cols[px], "Px")) px++;
  assert_true(px + 6 <= nc);
  double d = 0, sP = 1e-300, sH = 1e-300;
  for (int i = 0; i < nr; i++)
    for (int j = 0; j < 6; j++) {
      double x = h[(size_t)nc * i + px + j];
      if (j < 3) sP = fmax(sP, fabs(x)); else sH = fmax(sH, fabs(x));
    }
  for (int i = 0; i < nr; i++)
    for (int j = 0; j < 6; j++) {
      double e = fabs(h[(size_t)nc * i + px + j] - h[px + j]) / (j < 3 ? sP : sH);
      d = fmax(d, e);
    }
  return d;
}

/* dopri5 drives the chain too: in vacuum, with the head free and the joints on
 * a 3-D gait, the momentum stays at its initial value to the tolerance asked
 * (rtol 1e-10), and the head ends where a fine RK4 puts it. */
static void test_chain_dopri5(void **state) {
  (void)state;
  an_config c = tu_paper(AN_GAIT_SPIRAL);
  c.fluid.model = AN_FLUID_VACUUM;
  c.numerics.t_end = 2;
  c.output.every = 0.05;
  c.output.nsnapshots = 0;
  c.body.discretization = 1;
  c.body.vertebrae = 8;
  c.initial.velocity[0] = 0.1;
  c.initial.angular_velocity[2] = 0.2;
  c.numerics.integrator = AN_INT_DOPRI5;
  c.numerics.rtol = 1e-10;
  c.numerics.atol = 1e-12;
  an_config_resolve(&c);
  an_run_summary s5, s4;
  an_sink *k5 = run_memory(&c, 0, &s5);
  double drift = momentum_drift(k5);
  print_message("chain, dopri5 at rtol 1e-10: momentum drift %.3g, %d steps\n", drift, s5.steps);
  assert_true(drift < 1e-8);
  c.numerics.integrator = AN_INT_RK4;
  c.numerics.dt = 0.001;
  an_sink *k4 = run_memory(&c, 0, &s4);
  double e = 0;
  for (int i = 0; i < 3; i++) e = fmax(e, fabs(s5.final_position[i] - s4.final_position[i]));
  print_message("dopri5 against RK4 at dt 1e-3: head %.3g m apart after 2 s\n", e);
  assert_true(e < 1e-8);
  an_run_summary_free(&s5);
  an_run_summary_free(&s4);
  an_sink_free(k5);
  an_sink_free(k4);
  an_config_free(&c);
}

/* A sink that counts the rows of each table against the layout's rows. */
typedef struct {
  an_sink base;
  long long expect[AN_NTAB], got[AN_NTAB];
  int ncol[AN_NTAB];
} counting_sink;

/* Keep what the layout expects. */
static int count_begin(an_sink *s, const an_run_layout *lay, const an_config *cfg, char *err,
                       size_t n) {
  (void)cfg, (void)err, (void)n;
  counting_sink *o = (counting_sink *)s;
  for (int k = 0; k < AN_NTAB; k++) {
    o->expect[k] = lay->rows[k];
    o->ncol[k] = lay->ncol[k];
  }
  return 0;
}

/* Count the rows. */
static int count_rows(an_sink *s, an_table k, int nrow, const double *v, char *err, size_t n) {
  (void)v, (void)err, (void)n;
  ((counting_sink *)s)->got[k] += nrow;
  return 0;
}

/* Nothing to end. */
static int count_end(an_sink *s, const an_run_summary *sum, char *err, size_t n) {
  (void)s, (void)sum, (void)err, (void)n;
  return 0;
}

/* Run cfg (on threads threads, with stop) into a counting sink: every table
 * gets the rows the layout said, all of them when the run ends at t_end,
 * at most that many when it stops early. */
static void rows_as_expected(const an_config *cfg, int threads, volatile sig_atomic_t *stop,
                             const char *what) {
  counting_sink o = {{count_begin, count_rows, count_end, NULL, NULL}, {0}, {0}, {0}};
  an_run_options opt = {.threads = threads, .stop = stop};
  an_run_summary s;
  char err[256];
  int rc = an_run(cfg, &o.base, &opt, &s, err, sizeof err);
  assert_int_equal(rc, stop ? 1 : 0);
  for (int k = 0; k < AN_NTAB; k++) {
    if (!o.ncol[k] && o.expect[k]) fail_msg("%s: %s: %lld rows for no columns", what,
                                            an_table_name((an_table)k), o.expect[k]);
    if (stop ? o.got[k] > o.expect[k] : o.got[k] != o.expect[k])
      fail_msg("%s: table %s: %lld rows, the layout said %lld", what, an_table_name((an_table)k),
               o.got[k], o.expect[k]);
  }
  an_run_summary_free(&s);
}

/* The layout's rows (an_run_layout.rows, from the output schedule) are the
 * rows each table gets: samples off the grid, a t_end off both, snapshots
 * and probes and frames, one thread and two, RK4 and dopri5, the chain; and
 * a run stopped at half time gets fewer. */
static void test_expected_rows(void **state) {
  (void)state;
  an_config c = short_run(0.61, 0.03);
  const double snaps[] = {0.6, 0.1, 0.07, 5.0}, probes[] = {0.3, 1.5};
  free(c.output.snapshots); /* one past t_end, one off the grid, not sorted */
  free(c.output.probes);
  c.output.snapshots = malloc(sizeof snaps);
  c.output.probes = malloc(sizeof probes);
  assert_true(c.output.snapshots && c.output.probes);
  memcpy(c.output.snapshots, snaps, sizeof snaps);
  memcpy(c.output.probes, probes, sizeof probes);
  c.output.nsnapshots = 4;
  c.output.nprobes = 2;
  c.output.frames = 7;
  rows_as_expected(&c, 1, NULL, "rk4");
  rows_as_expected(&c, 2, NULL, "rk4, two threads");
  c.numerics.integrator = AN_INT_DOPRI5;
  rows_as_expected(&c, 1, NULL, "dopri5");
  c.numerics.integrator = AN_INT_RK4;
  c.body.discretization = 1;
  c.body.vertebrae = 5;
  rows_as_expected(&c, 1, NULL, "chain");
  c.body.discretization = 0;
  volatile sig_atomic_t stop = 0;
  c.numerics.t_end = 2;
  an_run_options opt = {.stop = &stop, .progress = tu_stop_at_half, .progress_user = (void *)&stop};
  counting_sink o = {{count_begin, count_rows, count_end, NULL, NULL}, {0}, {0}, {0}};
  an_run_summary s;
  char err[256];
  assert_int_equal(an_run(&c, &o.base, &opt, &s, err, sizeof err), 1);
  assert_true(o.got[AN_TAB_HEAD] > 0 && o.got[AN_TAB_HEAD] < o.expect[AN_TAB_HEAD]);
  an_run_summary_free(&s);
  an_config_free(&c);
}

/* The contact check of every pair, in order: the index of the first pair
 * (i n + j) closer than its half-thicknesses, -1 when none. */
static long brute_contact(int n, const double *X, const double *r, const double *b) {
  for (int i = 0; i < n; i++)
    for (int j = i + 1; j < n; j++) {
      double reach = b[i] + b[j];
      if (X[j] - X[i] <= 2 * reach || !(reach > 0)) continue;
      double d2 = 0;
      for (int k = 0; k < 3; k++) d2 += (r[3 * i + k] - r[3 * j + k]) * (r[3 * i + k] - r[3 * j + k]);
      if (d2 < reach * reach) return (long)i * n + j;
    }
  return -1;
}

/* The contact warning, which skips the pairs the polyline proves apart,
 * finds what checking every pair finds, and reports the same first pair:
 * 3000 random bodies of 2 to 300 sections, coiled (a random walk of unit
 * steps in X), some crossing themselves, some only grazing. */
static void test_contact_pruned(void **state) {
  (void)state;
  srand(7);
  int found = 0;
  for (int c = 0; c < 3000; c++) {
    int n = 2 + rand() % 299;
    double *X = malloc(sizeof(double) * n), *b = malloc(sizeof(double) * n);
    double *r = malloc(sizeof(double) * 3 * n);
    double h = 0.01 + 0.05 * rand() / RAND_MAX, bs = h * (0.2 + 3.0 * rand() / RAND_MAX);
    double dir[3] = {1, 0, 0};
    for (int i = 0; i < n; i++) {
      X[i] = h * i;
      b[i] = bs * (0.2 + (double)rand() / RAND_MAX);
      for (int k = 0; k < 3; k++) dir[k] += 0.9 * ((double)rand() / RAND_MAX - 0.5);
      double l = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
      for (int k = 0; k < 3; k++) {
        dir[k] /= l;
        r[3 * i + k] = i ? r[3 * (i - 1) + k] + h * dir[k] * (0.5 + 0.5 * rand() / RAND_MAX) : 0;
      }
    }
    long want = brute_contact(n, X, r, b);
    an_warnings w = {0};
    an_warn_contact(&w, n, X, 1, r, b, b, NULL, 0.5);
    if ((want >= 0) != (w.n == 1))
      fail_msg("case %d (%d sections): brute force %ld, the check %d warnings", c, n, want, w.n);
    if (want >= 0) {
      char x[64];
      snprintf(x, sizeof x, "X = %.4g m and X = %.4g m", X[want / n], X[want % n]);
      if (!strstr(w.text[0], x)) fail_msg("case %d: '%s' lacks '%s'", c, w.text[0], x);
      found++;
    }
    an_warnings_free(&w);
    free(X), free(b), free(r);
  }
  print_message("%d of 3000 random bodies pass through themselves\n", found);
  assert_true(found > 300 && found < 2700);
}

/* The finite check (its integer test of the exponent bits): NaN of either
 * sign, +Inf and -Inf anywhere in 1 to 40 values are caught; the largest,
 * the smallest subnormal, -0 and ordinary values pass. */
static void test_finite_check(void **state) {
  (void)state;
  const double good[] = {0.0, -0.0, 1.0, -3.5, DBL_MAX, -DBL_MAX, 4.9e-324, DBL_MIN, 1e300};
  const double bad[] = {NAN, -NAN, INFINITY, -INFINITY};
  double x[40];
  for (int n = 1; n <= 40; n++) {
    for (int i = 0; i < n; i++) x[i] = good[(i * 7 + n) % 9];
    assert_true(an_finite(x, (size_t)n));
    for (int j = 0; j < n; j++)
      for (int b = 0; b < 4; b++) {
        double keep = x[j];
        x[j] = bad[b];
        if (an_finite(x, (size_t)n)) fail_msg("n = %d: %g at %d passed", n, bad[b], j);
        x[j] = keep;
      }
  }
}

/* Bad input does not start: exit 2 and a message, the sink never begun. */
static void test_bad_input(void **state) {
  (void)state;
  an_config c = short_run(1, 0.1);
  c.body.density = -1;
  an_run_summary s;
  char err[256] = "";
  an_sink *k = an_sink_memory();
  assert_int_equal(an_run(&c, k, NULL, &s, err, sizeof err), 2);
  assert_true(err[0] != 0);
  assert_null(an_sink_memory_table(k, AN_TAB_HEAD, NULL, NULL, NULL));
  an_sink_free(k);
  an_config_free(&c);
}

/* Entry point. */
int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_side_samples), cmocka_unit_test(test_null_sink),
      cmocka_unit_test(test_stop_flag),    cmocka_unit_test(test_chain_tables),
      cmocka_unit_test(test_chain_dopri5), cmocka_unit_test(test_bad_input),
      cmocka_unit_test(test_expected_rows), cmocka_unit_test(test_contact_pruned),
      cmocka_unit_test(test_finite_check),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

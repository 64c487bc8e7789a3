/* The energy of the wake (summary.json metrics wake_power_mean, thrust_mean,
 * thrust_power_mean, froude_efficiency; docs/model.md "Wake power and Froude
 * efficiency"): Lighthill's small-amplitude values computed here from the
 * gait's curvature law, the energy balance at large amplitude, and where the
 * metrics are not defined. */
#include "testutil.h"

/* A body whose nose closes to a point and whose tail has a finite span
 * (table: b, c = 0 at X = 0, 0.1 and 0.05 m at 0.3 m, 0.06 and 0.03 m at the
 * tail X = L = 2 m), lighthill, the propulsion gait, N = 81, dt = 0.02 s; with
 * ideal, C1..C4 and the head terms 0; towed at -U E1 (head first) when tow. */
static an_config tail_body(double table[9], int ideal, int tow, double U) {
  an_config c = tu_paper(AN_GAIT_PROPULSION);
  const double t[9] = {0, 0, 0, 0.3, 0.1, 0.05, 2.0, 0.06, 0.03};
  memcpy(table, t, sizeof t);
  c.body.profile = AN_PROFILE_TABLE;
  c.body.ntable = 3;
  c.body.table = table;
  c.fluid.model = AN_FLUID_LIGHTHILL;
  if (ideal) {
    for (int k = 0; k < 4; k++) c.fluid.C[k] = 0;
    c.fluid.head_drag = c.fluid.head_added_mass = 0;
  }
  c.tow.on = tow;
  c.tow.velocity[0] = -U;
  c.numerics.nodes = 81;
  c.output.nsnapshots = 0;
  return c;
}

/* The metrics of the run of c (no files), which must reach t_end. */
static an_metrics_result run_metrics(const an_config *c) {
  an_run_summary s;
  char err[512];
  int rc = an_run(c, NULL, NULL, &s, err, sizeof err);
  if (rc) fail_msg("an_run: %d %s (%s)", rc, err, s.status);
  an_metrics_result r = s.metrics;
  an_run_summary_free(&s);
  return r;
}

/* Lighthill's small-amplitude tail quantities of gait c after its ramp (h_o =
 * 1, the head held along E1): K3 = alpha(X) sin(2 pi (X / lambda - t / T)),
 * the slope h_x(L, t) = int_0^L K3 dX and the lateral velocity h_t(L, t) =
 * int_0^L (L - X) dK3/dt dX (Simpson in X on 2000 intervals); the means over
 * a period (64 times: exact for these second-degree trigonometric
 * polynomials) of h_t^2, h_x^2, h_t w and w^2, w = h_t + U h_x, and the
 * largest |h_x| into *slope. */
static void small_amplitude(const an_config *c, double U, double m[4], double *slope) {
  const double L = c->body.length, k = 2 * M_PI / c->gait.wavelength;
  const double om = 2 * M_PI / c->gait.period, *a = c->gait.alpha;
  const int nx = 2000, nt = 64;
  for (int i = 0; i < 4; i++) m[i] = 0;
  *slope = 0;
  for (int j = 0; j < nt; j++) {
    double t = c->gait.period * j / nt, hx = 0, ht = 0;
    for (int i = 0; i <= nx; i++) {
      double X = L * i / nx, wq = (i == 0 || i == nx) ? 1 : (i % 2 ? 4 : 2);
      double al = a[0] * X * X + a[1] * X + a[2], ph = k * X - om * t;
      hx += wq * al * sin(ph);
      ht += wq * (L - X) * al * -om * cos(ph);
    }
    hx *= L / (3.0 * nx);
    ht *= L / (3.0 * nx);
    double w = ht + U * hx;
    m[0] += ht * ht / nt;
    m[1] += hx * hx / nt;
    m[2] += ht * w / nt;
    m[3] += w * w / nt;
    *slope = fmax(*slope, fabs(hx));
  }
}

/* 1. Towed at U in the ideal fluid with a small wave (the paper's alpha
 *    times 0.02: tail amplitude ~ 1 mm), over the window [1, 4] s: the mean
 *    wake power is (1/2) m_L U <w^2>, the mean thrust Lighthill's (1960) T =
 *    (m_L/2)(<h_t^2> - U^2 <h_x^2>), and the Froude efficiency T U / (T U +
 *    E) = 1 - <w^2> / (2 <h_t w>), with m_L = rho pi c_L^2 C5 of the tail
 *    section; above the wave speed (U = 6 m/s) T < 0 and the efficiency is
 *    not defined.  The model's large-amplitude values differ from these by
 *    relative O(eps), eps = max|h_x|^2 + rms(h_t) max|h_x| / U (the cosine
 *    and sine of the tail angle, the arc length; the axial part h_t h_x of
 *    the tail's velocity against U), measured on the gait: the tolerance is
 *    2 eps, times (<h_t^2> + U^2 <h_x^2>) / |T| (m_L / 2) for the thrust, a
 *    difference of two terms, and their sum for the efficiency. */
static void test_small_amplitude(void **state) {
  (void)state;
  const double U[3] = {0.5, 2.0, 6.0};
  for (int iu = 0; iu < 3; iu++) {
    double tab[9], mm[4], slope;
    an_config c = tail_body(tab, 1, 1, U[iu]);
    for (int k = 0; k < 3; k++) c.gait.alpha[k] *= 0.02;
    c.numerics.t_end = 4.0;
    an_metrics_result r = run_metrics(&c);
    small_amplitude(&c, U[iu], mm, &slope);
    const double mL = c.fluid.density * M_PI * tab[8] * tab[8] * c.fluid.C[4];
    const double E = 0.5 * mL * U[iu] * mm[3], T = 0.5 * mL * (mm[0] - U[iu] * U[iu] * mm[1]);
    const double eta = T * U[iu] / (T * U[iu] + E), eta2 = 1 - mm[3] / (2 * mm[2]);
    const double eps = slope * slope + sqrt(mm[0]) * slope / U[iu], tolE = 2 * eps;
    const double tolT = tolE * 0.5 * mL * (mm[0] + U[iu] * U[iu] * mm[1]) / fabs(T);
    print_message("U = %.1f: wake power %.9e W, (1/2) m_L U <w^2> %.9e; thrust %.6e N, T %.6e; "
                  "efficiency %.6f, Lighthill %.6f (eps %.1e)\n",
                  U[iu], r.wake_power_mean, E, r.thrust_mean, T, r.froude_efficiency, eta, eps);
    assert_true(r.nperiod == 3 && r.window[0] == 1.0);
    assert_true(eps < 1e-3); /* small amplitude */
    assert_true(fabs(r.wake_power_mean - E) < tolE * E);
    assert_true(fabs(r.thrust_mean - T) < tolT * fabs(T));
    assert_true(fabs(r.thrust_power_mean - T * U[iu]) < tolT * fabs(T) * U[iu]);
    assert_true(fabs(eta - eta2) < 1e-12);
    if (T > 0) {
      assert_true(fabs(r.froude_efficiency - eta) < (tolE + tolT) * eta);
    } else {
      assert_true(U[iu] > 5 && isnan(r.froude_efficiency));
    }
  }
}

/* Body plus fluid kinetic energy. */
static double total_energy(const an_model *m, an_data *d) {
  double P[3], H[3], Ef, Eb, tail[6];
  an_fluid_momentum(m, d, P, H, &Ef, tail, &Eb);
  return Eb + Ef;
}

/* The largest |P_wake - (P_ctrl + F_tow . v_tow - d/dt (E_body + E_fluid))|
 * at six times of the ideal-fluid run of c (central differences, step 1e-5
 * s), and the largest |P_wake|, |P_ctrl| into scale[0], scale[1]. */
static double energy_residual(const an_config *c, double scale[2]) {
  an_model *m = tu_model(c);
  an_data *d = an_data_create(m);
  const double h = 1e-5;
  double worst = 0, pw = 0, pmax = 0;
  for (int k = 1; k <= 6; k++) {
    double t = 0.43 * k + 0.5;
    an_reset(m, d);
    assert_int_equal(an_advance(m, d, t - h), AN_OK);
    double Em = total_energy(m, d);
    assert_int_equal(an_advance(m, d, t + h), AN_OK);
    double Ep = total_energy(m, d);
    an_reset(m, d);
    assert_int_equal(an_advance(m, d, t), AN_OK);
    assert_int_equal(an_fields(m, d), AN_OK);
    double tow = 0;
    for (int i = 0; i < 3; i++) tow += d->tow[i] * c->tow.velocity[i];
    double rest = d->power + tow - (Ep - Em) / (2 * h);
    worst = fmax(worst, fabs(d->wake_power - rest));
    pw = fmax(pw, fabs(d->wake_power));
    pmax = fmax(pmax, fabs(d->power));
  }
  an_data_free(d);
  an_model_free(m);
  scale[0] = pw;
  scale[1] = pmax;
  return worst;
}

/* 2. At large amplitude in 3-D (the spiral gait: bending in both planes,
 *    towed obliquely, ideal fluid) the wake power is what the actuators and
 *    the tow put in and the body and its fluid slices do not keep: P_wake =
 *    P_ctrl + F_tow . v_tow - d/dt (E_body + E_fluid) at every instant, to
 *    the space truncation (fourth order in N, as the tail closure). */
static void test_energy_balance(void **state) {
  (void)state;
  double tab[9], s41[2], s81[2];
  an_config c = tail_body(tab, 1, 1, 0.4);
  c.gait.type = AN_GAIT_SPIRAL;
  an_config_gait_defaults(&c);
  c.tow.velocity[1] = 0.1;
  c.tow.velocity[2] = -0.05;
  c.numerics.nodes = 41;
  double e41 = energy_residual(&c, s41);
  c.numerics.nodes = 81;
  double e81 = energy_residual(&c, s81);
  print_message("|P_wake - (P_ctrl + P_tow - dE/dt)| %.2e W (N = 41), %.2e W (N = 81); P_wake "
                "up to %.3g W, P_ctrl %.3g W\n", e41, e81, s81[0], s81[1]);
  assert_true(s81[0] > 1e-2 * s81[1]); /* the wake takes no small part */
  assert_true(e81 < 1e-6 * s81[1] && e81 < 1e-4 * s81[0]);
  assert_true(log2(e41 / e81) > 3); /* the space truncation, not a missing term */
}

/* 3. A free swimmer with the drag on and a finite tail: thrust and wake
 *    power positive and the efficiency between 0 and 1, the thrust power
 *    near the thrust times the forward speed (the per-period chords are the
 *    window's). */
static void test_free_swimmer(void **state) {
  (void)state;
  double tab[9];
  an_config c = tail_body(tab, 0, 0, 0);
  c.numerics.t_end = 6.0;
  an_metrics_result r = run_metrics(&c);
  print_message("speed %.4f m/s: wake power %.4g W, thrust %.4g N, thrust power %.4g W, "
                "efficiency %.4f, control power %.4g W\n",
                r.speed, r.wake_power_mean, r.thrust_mean, r.thrust_power_mean,
                r.froude_efficiency, r.power_mean);
  assert_true(r.wake_power_mean > 0 && r.thrust_mean > 0);
  assert_true(r.froude_efficiency > 0 && r.froude_efficiency < 1);
  assert_true(fabs(r.thrust_power_mean - r.thrust_mean * r.speed) < 0.02 * r.thrust_power_mean);
  double Pu = r.thrust_power_mean;
  assert_true(fabs(r.froude_efficiency - Pu / (Pu + r.wake_power_mean)) < 1e-15);
}

/* The member "key": VALUE of the summary's JSON text, or fail. */
static const char *json_value(const char *js, const char *key) {
  char k[64];
  snprintf(k, sizeof k, "\"%s\": ", key);
  const char *p = strstr(js, k);
  if (!p) fail_msg("no %s in %s", key, js);
  return p + strlen(k);
}

/* 4. Not defined: Morison's slices have no wake model, continuous or
 *    discrete, so all four are null in summary.json; a lighthill body
 *    whose tail closes to a point sheds nothing (wake power 0, thrust 0) and
 *    has no efficiency; neither has a towed body at rest (no forward
 *    motion: thrust power 0, no thrust direction). */
static void test_undefined(void **state) {
  (void)state;
  an_config c = tu_paper(AN_GAIT_PROPULSION);
  c.numerics.t_end = 3.0;
  c.output.nsnapshots = 0;
  an_metrics_result r = run_metrics(&c);
  assert_true(isnan(r.wake_power_mean) && isnan(r.thrust_mean));
  assert_true(isnan(r.thrust_power_mean) && isnan(r.froude_efficiency));
  assert_true(isfinite(r.power_mean) && r.speed > 0.05);
  char *js = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&js, &len);
  an_metrics_write_json(&r, f);
  fclose(f);
  const char *keys[4] = {"wake_power_mean", "thrust_mean", "thrust_power_mean",
                         "froude_efficiency"};
  for (int k = 0; k < 4; k++) assert_true(!strncmp(json_value(js, keys[k]), "null,", 5));
  free(js);
  c.body.discretization = 1;
  c.body.vertebrae = 6;
  r = run_metrics(&c);
  assert_true(isnan(r.wake_power_mean) && isnan(r.froude_efficiency));
  c.body.discretization = 0;
  c.fluid.model = AN_FLUID_LIGHTHILL;
  r = run_metrics(&c);
  print_message("pointed tail: wake power %g W, thrust %g N\n", r.wake_power_mean, r.thrust_mean);
  assert_true(r.wake_power_mean == 0 && r.thrust_mean == 0 && isnan(r.froude_efficiency));
  double tab[9];
  c = tail_body(tab, 0, 1, 0);
  c.numerics.t_end = 3.0;
  r = run_metrics(&c);
  print_message("towed at rest: wake power %g W, thrust power %g W\n", r.wake_power_mean,
                r.thrust_power_mean);
  assert_true(isfinite(r.wake_power_mean) && r.thrust_power_mean == 0);
  assert_true(isnan(r.thrust_mean) && isnan(r.froude_efficiency));
  f = open_memstream(&js, &len);
  an_metrics_write_json(&r, f);
  fclose(f);
  assert_true(!strncmp(json_value(js, "thrust_power_mean"), "0,", 2));
  assert_true(!strncmp(json_value(js, "froude_efficiency"), "null,", 5));
  free(js);
}

/* Every test of the wake's energy. */
int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_small_amplitude),
      cmocka_unit_test(test_energy_balance),
      cmocka_unit_test(test_free_swimmer),
      cmocka_unit_test(test_undefined),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

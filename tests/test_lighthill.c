/* The reactive fluid model (fluid.model: lighthill): the invariants of
 * potential flow under strip theory that Morison's slices do not have
 * (docs/model.md "The reactive fluid model"). */
#include "testutil.h"

/* An ideal fluid (no drag, no head terms) on an ellipsoid of semi-axes b, c
 * over [0, 2] m, whose section vanishes at both ends. */
static an_config ideal(an_fluid_kind model, double b, double c) {
  an_config cf = tu_paper(AN_GAIT_PROPULSION);
  cf.fluid.model = model;
  for (int k = 0; k < 4; k++) cf.fluid.C[k] = 0;
  cf.fluid.head_drag = cf.fluid.head_added_mass = 0;
  cf.body.profile = AN_PROFILE_ELLIPSOID;
  cf.body.semi_axes[0] = b;
  cf.body.semi_axes[1] = c;
  cf.numerics.nodes = 41;
  return cf;
}

/* Body plus fluid: impulse P, its moment H about O, kinetic energy E. */
static void totals(const an_model *m, an_data *d, double P[3], double H[3], double *E) {
  double Pb[3], Hb[3], Pf[3], Hf[3], Ef, Eb, tail[6];
  an_momentum(m, d, Pb, Hb);
  an_fluid_momentum(m, d, Pf, Hf, &Ef, tail, &Eb);
  for (int k = 0; k < 3; k++) {
    P[k] = Pb[k] + Pf[k];
    H[k] = Hb[k] + Hf[k];
  }
  *E = Eb + Ef;
}

/* Largest drifts of the totals over [0, T] (relative to their initial size). */
static void drifts(const an_config *c, double T, double *dP, double *dH, double *dE) {
  an_model *m = tu_model(c);
  an_data *d = an_data_create(m);
  double P0[3], H0[3], E0, P[3], H[3], E;
  totals(m, d, P0, H0, &E0);
  *dP = *dH = *dE = 0;
  for (int k = 1; k <= 20; k++) {
    assert_int_equal(an_advance(m, d, T * k / 20), AN_OK);
    totals(m, d, P, H, &E);
    *dP = fmax(*dP, tu_dist3(P, P0) / tu_norm3(P0));
    *dH = fmax(*dH, tu_dist3(H, H0) / tu_norm3(H0));
    *dE = fmax(*dE, fabs(E - E0) / E0);
  }
  an_data_free(d);
  an_model_free(m);
}

/* 1. A rigid body started with an oblique velocity and a spin in the ideal
 *    fluid: Kirchhoff's rigid-body equations with the strip added mass, so
 *    the total impulse, its moment and the kinetic energy are conserved to
 *    the time integration error (falling as dt^4); Morison conserves none. */
static void test_rigid_conservation(void **state) {
  (void)state;
  an_config c = ideal(AN_FLUID_LIGHTHILL, 0.12, 0.06);
  c.gait.alpha[0] = c.gait.alpha[1] = c.gait.alpha[2] = 0;
  const double v[3] = {-0.4, 0.2, -0.1}, w[3] = {0.3, -0.2, 0.5}, q[4] = {0.9, 0.1, 0.2, -0.1};
  memcpy(c.initial.velocity, v, sizeof v);
  memcpy(c.initial.angular_velocity, w, sizeof w);
  memcpy(c.initial.orientation, q, sizeof q);
  double dP, dH, dE, dP2, dH2, dE2;
  c.numerics.dt = 0.01;
  drifts(&c, 4.0, &dP, &dH, &dE);
  c.numerics.dt = 0.0025;
  drifts(&c, 4.0, &dP2, &dH2, &dE2);
  print_message("lighthill: drift P %.2e -> %.2e, H %.2e -> %.2e, E %.2e -> %.2e\n", dP, dP2,
                dH, dH2, dE, dE2);
  assert_true(dP2 < 1e-7 && dH2 < 1e-7 && dE2 < 1e-7);
  assert_true(log2(dP / dP2) > 7 && log2(dE / dE2) > 7); /* dt / 4: 4th order */
  c.fluid.model = AN_FLUID_MORISON;
  drifts(&c, 4.0, &dP, &dH, &dE);
  print_message("morison:   drift P %.2e, H %.2e, E %.2e\n", dP, dH, dE);
  assert_true(dH > 1e-3 || dE > 1e-3);
}

/* 2. Steady oblique translation, velocity -U t1 + W t2 (towed): no force,
 *    and the Munk couple U W int C_lm2 dX about t3, turning the body
 *    broadside; int C_lm2 = rho pi c^2 (2 L / 3) on the ellipsoid.  The tow
 *    holds it with the opposite wrench.  Morison gives neither. */
static void test_munk_moment(void **state) {
  (void)state;
  const double U = 0.7, W = 0.25, cax = 0.06, L = 2.0;
  an_config c = ideal(AN_FLUID_LIGHTHILL, 0.12, cax);
  c.gait.alpha[0] = c.gait.alpha[1] = c.gait.alpha[2] = 0;
  c.tow.on = 1;
  c.tow.velocity[0] = -U;
  c.tow.velocity[1] = W;
  c.numerics.nodes = 161;
  an_model *m = tu_model(&c);
  an_data *d = an_data_create(m);
  assert_int_equal(an_advance(m, d, 0.2), AN_OK);
  assert_int_equal(an_fields(m, d), AN_OK);
  double munk = U * W * c.fluid.density * M_PI * cax * cax * 2.0 * L / 3.0;
  print_message("tow force (%.3g, %.3g, %.3g), torque (%.3g, %.3g, %.9f), -U W int m2 = %.9f\n",
                d->tow[0], d->tow[1], d->tow[2], d->tow[3], d->tow[4], d->tow[5], -munk);
  assert_true(tu_norm3(d->tow) < 1e-12 * munk);
  assert_true(fabs(d->tow[3]) < 1e-12 * munk && fabs(d->tow[4]) < 1e-12 * munk);
  assert_true(fabs(d->tow[5] + munk) < 1e-6 * munk); /* the mesh's quadrature of c^2 */
  assert_true(d->closure_force < 1e-9 && d->closure_torque < 1e-9);
  an_data_free(d);
  an_model_free(m);
  c.fluid.model = AN_FLUID_MORISON;
  m = tu_model(&c);
  d = an_data_create(m);
  assert_int_equal(an_fields(m, d), AN_OK);
  assert_true(tu_norm3(d->tow) < 1e-12 * munk && tu_norm3(d->tow + 3) < 1e-12 * munk);
  an_data_free(d);
  an_model_free(m);
}

/* Mean over one gait period from t0 of the towed run's axial tow force, and
 * its largest magnitude (midpoint rule: spectrally exact on a periodic force). */
static double mean_axial_tow(const an_config *c, double t0, double *peak) {
  an_model *m = tu_model(c);
  an_data *d = an_data_create(m);
  int n = (int)lround(c->gait.period / c->numerics.dt);
  double s = 0;
  *peak = 0;
  for (int j = 0; j < n; j++) {
    assert_int_equal(an_advance(m, d, t0 + (j + 0.5) * c->numerics.dt), AN_OK);
    assert_int_equal(an_fields(m, d), AN_OK);
    s += d->tow[0];
    *peak = fmax(*peak, fabs(d->tow[0]));
  }
  an_data_free(d);
  an_model_free(m);
  return s / n;
}

/* 3. A pointed tail gives no mean reactive thrust: towed at U with the
 *    propulsion gait in the ideal fluid, body and fluid impulse are periodic,
 *    so the mean axial tow force vanishes (Lighthill); Morison finds thrust. */
static void test_pointed_tail_no_thrust(void **state) {
  (void)state;
  an_config c = ideal(AN_FLUID_LIGHTHILL, 0.12, 0.06);
  c.tow.on = 1;
  c.tow.velocity[0] = -0.3;
  double peak, F = mean_axial_tow(&c, 2.0, &peak);
  c.fluid.model = AN_FLUID_MORISON;
  double peakm, Fm = mean_axial_tow(&c, 2.0, &peakm);
  print_message("mean axial tow force: lighthill %.3e N (peak %.3g), morison %.4f N\n", F, peak,
                Fm);
  assert_true(fabs(F) < 1e-9 * peak);
  assert_true(fabs(Fm) > 1e-2 * peakm);
}

/* The largest |P_body + P_fluid| of the ideal swimmer started from rest over
 * 3 s at step dt, and the largest |P_body| into *scale. */
static double swimmer_impulse(double dt, double *scale) {
  an_config c = ideal(AN_FLUID_LIGHTHILL, 0.12, 0.06);
  c.numerics.dt = dt;
  an_model *m = tu_model(&c);
  an_data *d = an_data_create(m);
  double worst = 0, sc = 0;
  for (int k = 1; k <= 30; k++) {
    assert_int_equal(an_advance(m, d, 0.1 * k), AN_OK);
    double P[3], H[3], E, Pb[3], Hb[3];
    totals(m, d, P, H, &E);
    an_momentum(m, d, Pb, Hb);
    worst = fmax(worst, tu_norm3(P));
    sc = fmax(sc, tu_norm3(Pb));
  }
  an_data_free(d);
  an_model_free(m);
  *scale = sc;
  return worst;
}

/* 4. A deforming swimmer started from rest in the ideal fluid keeps body plus
 *    fluid impulse at zero (it only moves by its shape changes), to the time
 *    integration error. */
static void test_swimmer_zero_impulse(void **state) {
  (void)state;
  double s1, s2, e1 = swimmer_impulse(0.005, &s1), e2 = swimmer_impulse(0.0025, &s2);
  print_message("|P_body + P_fluid| <= %.2e -> %.2e, |P_body| up to %.3g\n", e1, e2, s2);
  assert_true(s2 > 0.1 && e2 < 1e-6 * s2 && log2(e1 / e2) > 3.5);
}

/* 5. The tail closes to 1e-6 with the lighthill fluid (its drag on) on the
 *    four paper gaits, the fluxes added. */
static void test_closure(void **state) {
  (void)state;
  for (int g = 0; g < 4; g++) {
    an_config c = tu_paper((an_gait_kind)g);
    c.fluid.model = AN_FLUID_LIGHTHILL;
    an_model *m = tu_model(&c);
    an_data *d = an_data_create(m);
    double wn = 0, wm = 0;
    for (int k = 1; k <= 40; k++) {
      assert_int_equal(an_advance(m, d, 0.25 * k), AN_OK);
      assert_int_equal(an_fields(m, d), AN_OK);
      wn = fmax(wn, d->closure_force);
      wm = fmax(wm, d->closure_torque);
    }
    print_message("gait %d: |n(L)|/max|n| %.2e, |M(L)|/max|M| %.2e, x(10) = %.4f\n", g, wn, wm,
                  d->r_o[0]);
    assert_true(wn <= 1e-6 && wm <= 1e-6);
    an_data_free(d);
    an_model_free(m);
  }
}

/* Every test of the reactive model. */
int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_rigid_conservation),
      cmocka_unit_test(test_munk_moment),
      cmocka_unit_test(test_pointed_tail_no_thrust),
      cmocka_unit_test(test_swimmer_zero_impulse),
      cmocka_unit_test(test_closure),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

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

/* c = a x b */
static void cross3(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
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


/* Solve the n x n system A x = b (Gaussian elimination, partial pivoting; A, b overwritten). */
static void solve(int n, double *A, double *b, double *x) {
  for (int k = 0; k < n; k++) {
    int piv = k;
    for (int i = k + 1; i < n; i++)
      if (fabs(A[i * n + k]) > fabs(A[piv * n + k])) piv = i;
    for (int j = 0; j < n; j++) {
      double t = A[k * n + j];
      A[k * n + j] = A[piv * n + j];
      A[piv * n + j] = t;
    }
    double t = b[k];
    b[k] = b[piv];
    b[piv] = t;
    for (int i = k + 1; i < n; i++) {
      double f = A[i * n + k] / A[k * n + k];
      for (int j = k; j < n; j++) A[i * n + j] -= f * A[k * n + j];
      b[i] -= f * b[k];
    }
  }
  for (int i = n - 1; i >= 0; i--) {
    double s = b[i];
    for (int j = i + 1; j < n; j++) s -= A[i * n + j] * x[j];
    x[i] = s / A[i * n + i];
  }
}

/* 1b. The initial accelerations of a rigid straight body (along E1, head at
 *     O) with velocity v and spin w in the ideal fluid are Kirchhoff's: with
 *     the total 6x6 mass about the head M = int [[m, -m r^], [r^ m, I - r^ m
 *     r^]] dX, m = rho A 1 + C, I = rho J + J e1 e1^T, r = X e1, assembled
 *     here from the sections, and (P, Pi) = M (v, w), M (v', w') = -(w x P,
 *     w x Pi + v x P); the head's acceleration is v' + w x v. */
static void test_kirchhoff_accelerations(void **state) {
  (void)state;
  an_config c = ideal(AN_FLUID_LIGHTHILL, 0.12, 0.06);
  c.gait.alpha[0] = c.gait.alpha[1] = c.gait.alpha[2] = 0;
  const double v[3] = {-0.5, 0.3, -0.2}, w[3] = {0.4, -0.6, 0.7};
  memcpy(c.initial.velocity, v, sizeof v);
  memcpy(c.initial.angular_velocity, w, sizeof w);
  an_model *m = tu_model(&c);
  an_data *d = an_data_create(m);
  assert_int_equal(an_head_acceleration(m, d), AN_OK);
  double M[36] = {0};
  for (int p = 0; p < m->npoint; p++) {
    const double X = m->X[p], W = m->W[p], rA = m->rhoA[p];
    const double mm[3] = {rA, rA + m->Clm[2 * p], rA + m->Clm[2 * p + 1]};
    const double I[3] = {m->rhoJ[3 * p] + m->Cam1[p], m->rhoJ[3 * p + 1], m->rhoJ[3 * p + 2]};
    /* r^ = X [[0,0,0],[0,0,-1],[0,1,0]]: r^ m = X [[0,0,0],[0,0,-m3],[0,m2,0]] */
    double blk[36] = {0};
    for (int k = 0; k < 3; k++) blk[6 * k + k] = mm[k];
    blk[6 * 1 + 5] = X * mm[1]; /* -m r^ */
    blk[6 * 2 + 4] = -X * mm[2];
    blk[6 * 4 + 2] = -X * mm[2]; /* r^ m */
    blk[6 * 5 + 1] = X * mm[1];
    blk[6 * 3 + 3] = I[0]; /* I - r^ m r^ */
    blk[6 * 4 + 4] = I[1] + X * X * mm[2];
    blk[6 * 5 + 5] = I[2] + X * X * mm[1];
    for (int k = 0; k < 36; k++) M[k] += W * blk[k];
  }
  double h[6] = {0}, vw[6] = {v[0], v[1], v[2], w[0], w[1], w[2]};
  for (int i = 0; i < 6; i++)
    for (int j = 0; j < 6; j++) h[i] += M[6 * i + j] * vw[j];
  double wP[3], wPi[3], vP[3], rhs[6], acc[6], wv[3];
  cross3(w, h, wP);
  cross3(w, h + 3, wPi);
  cross3(v, h, vP);
  for (int k = 0; k < 3; k++) {
    rhs[k] = -wP[k];
    rhs[3 + k] = -wPi[k] - vP[k];
  }
  solve(6, M, rhs, acc);
  cross3(w, v, wv);
  double a[3] = {acc[0] + wv[0], acc[1] + wv[1], acc[2] + wv[2]};
  print_message("a_o (%.9f, %.9f, %.9f) Kirchhoff (%.9f, %.9f, %.9f)\n", d->a_o[0], d->a_o[1],
                d->a_o[2], a[0], a[1], a[2]);
  print_message("dw_o (%.9f, %.9f, %.9f) Kirchhoff (%.9f, %.9f, %.9f)\n", d->dw_o[0],
                d->dw_o[1], d->dw_o[2], acc[3], acc[4], acc[5]);
  assert_true(tu_dist3(d->a_o, a) < 1e-10 * tu_norm3(a));
  assert_true(tu_dist3(d->dw_o, acc + 3) < 1e-10 * tu_norm3(acc + 3));
  an_data_free(d);
  an_model_free(m);
}

/* The ideal fluid on a body whose nose closes to a point and whose tail has a
 * finite span (table: b, c = 0 at X = 0, 0.1 and 0.05 m at 0.3 m, 0.06 and
 * 0.03 m at the tail X = 2 m), towed at U head first, N = 81. */
static an_config finite_tail(double U, double table[9]) {
  an_config c = ideal(AN_FLUID_LIGHTHILL, 0.1, 0.05);
  const double t[9] = {0, 0, 0, 0.3, 0.1, 0.05, 2.0, 0.06, 0.03};
  memcpy(table, t, sizeof t);
  c.body.profile = AN_PROFILE_TABLE;
  c.body.ntable = 3;
  c.body.table = table;
  c.tow.on = 1;
  c.tow.velocity[0] = -U;
  c.numerics.nodes = 81;
  return c;
}

/* 6. With a tail of finite span the total impulse changes by exactly the
 *    trailing-edge flux: d/dt (P_b + P_f) = F_tow + F_L and d/dt (H_b + H_f)
 *    = M_tow + r_o x F_tow + r_L x F_L + C_L (central differences in t). */
static void test_tail_flux_balance(void **state) {
  (void)state;
  double tab[9];
  an_config c = finite_tail(0.4, tab);
  an_model *m = tu_model(&c);
  an_data *d = an_data_create(m);
  const double h = 1e-4;
  double wf = 0, wm = 0, sf = 0, sm = 0, sl = 0;
  for (int k = 1; k <= 6; k++) {
    double t = 0.43 * k, Pm[3], Hm[3], Pp[3], Hp[3], E;
    an_reset(m, d);
    assert_int_equal(an_advance(m, d, t - h), AN_OK);
    totals(m, d, Pm, Hm, &E);
    assert_int_equal(an_advance(m, d, t + h), AN_OK);
    totals(m, d, Pp, Hp, &E);
    an_reset(m, d);
    assert_int_equal(an_advance(m, d, t), AN_OK);
    assert_int_equal(an_fields(m, d), AN_OK);
    double Pf[3], Hf[3], Ef, tail[6], rF[3], rL[3];
    an_fluid_momentum(m, d, Pf, Hf, &Ef, tail, NULL);
    cross3(d->r_o, d->tow, rF);
    cross3(d->r + 3 * (m->nnode - 1), tail, rL);
    for (int i = 0; i < 3; i++) {
      double dP = (Pp[i] - Pm[i]) / (2 * h), dH = (Hp[i] - Hm[i]) / (2 * h);
      wf = fmax(wf, fabs(dP - d->tow[i] - tail[i]));
      wm = fmax(wm, fabs(dH - d->tow[3 + i] - rF[i] - rL[i] - tail[3 + i]));
    }
    sf = fmax(sf, tu_norm3(d->tow));
    sm = fmax(sm, tu_norm3(d->tow + 3));
    sl = fmax(sl, tu_norm3(tail));
    assert_true(d->closure_force < 1e-6 && d->closure_torque < 1e-6);
  }
  print_message("impulse rate - F_tow - F_L %.2e (|F_tow| %.3g, |F_L| %.3g), moment %.2e (%.3g)\n",
                wf, sf, sl, wm, sm);
  assert_true(sl > 1e-2 * sf); /* the tail flux is no small part */
  assert_true(wf < 1e-6 * sf && wm < 1e-6 * sm);
  an_data_free(d);
  an_model_free(m);
}

/* 7. Small amplitude, towed at U (Lighthill 1960): the mean axial tow force
 *    equals (m_L / 2) (<h_t^2> - U^2 <h_x^2>) at the tail, m_L = C_lm2(L),
 *    h_t the tail's lateral velocity and h_x its slope, taken from the
 *    fields; the reactive thrust falls with U and changes sign. */
static void test_lighthill_1960_thrust(void **state) {
  (void)state;
  const double U[3] = {0.5, 2.0, 6.0};
  double F[3];
  for (int iu = 0; iu < 3; iu++) {
    double tab[9];
    an_config c = finite_tail(U[iu], tab);
    for (int k = 0; k < 3; k++) c.gait.alpha[k] *= 0.02; /* lateral amplitude ~ 1 mm */
    an_model *m = tu_model(&c);
    an_data *d = an_data_create(m);
    const int e = m->nnode - 1, n = (int)lround(c.gait.period / c.numerics.dt);
    const double mL = m->Clm[2 * (m->npoint - 1)];
    double sF = 0, sht = 0, shx = 0;
    for (int j = 0; j < n; j++) {
      assert_int_equal(an_advance(m, d, 2.0 + (j + 0.5) * c.numerics.dt), AN_OK);
      assert_int_equal(an_fields(m, d), AN_OK);
      const double *q = d->q + 4 * e; /* t1 of the tail section, earth frame */
      double t1x = 1 - 2 * (q[2] * q[2] + q[3] * q[3]), t1y = 2 * (q[1] * q[2] + q[0] * q[3]);
      double ht = d->rdot[3 * e + 1], hx = t1y / t1x;
      sF += d->tow[0];
      sht += ht * ht;
      shx += hx * hx;
    }
    F[iu] = sF / n;
    double T = 0.5 * mL * (sht / n - U[iu] * U[iu] * shx / n);
    print_message("U = %.1f: mean tow force %.6e N, Lighthill 1960 %.6e N (m_L %.3f)\n", U[iu],
                  F[iu], T, mL);
    assert_true(fabs(F[iu] - T) < 1e-3 * fabs(T)); /* O(amplitude^2) */
    an_data_free(d);
    an_model_free(m);
  }
  assert_true(F[0] > F[1] && F[1] > F[2] && F[0] > 0 && F[2] < 0);
}

/* y = R x, R of the unit quaternion q = [w, x, y, z] */
static void rotate(const double q[4], const double x[3], double y[3]) {
  double w = q[0], a = q[1], b = q[2], c = q[3];
  double R[9] = {1 - 2 * (b * b + c * c), 2 * (a * b - w * c), 2 * (a * c + w * b),
                 2 * (a * b + w * c), 1 - 2 * (a * a + c * c), 2 * (b * c - w * a),
                 2 * (a * c - w * b), 2 * (b * c + w * a), 1 - 2 * (a * a + b * b)};
  for (int i = 0; i < 3; i++) y[i] = R[3 * i] * x[0] + R[3 * i + 1] * x[1] + R[3 * i + 2] * x[2];
}

/* 8. Symmetries with the drag on and a tail of finite span (free swimming):
 *    the mirrored planar gait mirrors the trajectory (y -> -y), and a rotated
 *    and translated initial pose (3-D gait, initial velocity and spin) moves
 *    the whole solution rigidly. */
static void test_symmetries(void **state) {
  (void)state;
  double tab[9];
  an_config c = finite_tail(0, tab);
  c.tow.on = 0;
  c.numerics.nodes = 41;
  const double drag[4] = {0.01, 1, 1, 1}; /* the paper's C1..C4 */
  memcpy(c.fluid.C, drag, sizeof drag);
  an_model *m1 = tu_model(&c);
  for (int k = 0; k < 3; k++) c.gait.alpha[k] = -c.gait.alpha[k];
  an_model *m2 = tu_model(&c);
  an_data *d1 = an_data_create(m1), *d2 = an_data_create(m2);
  double worst = 0;
  for (int s = 1; s <= 6; s++) {
    assert_int_equal(an_advance(m1, d1, 0.5 * s), AN_OK);
    assert_int_equal(an_advance(m2, d2, 0.5 * s), AN_OK);
    double mr[3] = {d2->r_o[0], -d2->r_o[1], d2->r_o[2]};
    worst = fmax(worst, fmax(tu_dist3(d1->r_o, mr), fabs(d1->w_o[2] + d2->w_o[2])));
  }
  print_message("mirror: %.2e (x %.4f m)\n", worst, d1->r_o[0]);
  assert_true(worst < 1e-12 && fabs(d1->r_o[0]) > 0.05);
  an_data_free(d1);
  an_data_free(d2);
  an_model_free(m1);
  an_model_free(m2);
  c.gait.type = AN_GAIT_SPIRAL;
  an_config_gait_defaults(&c);
  const double v0[3] = {-0.2, 0.1, 0.05}, w0[3] = {0.05, -0.1, 0.2};
  memcpy(c.initial.velocity, v0, sizeof v0);
  memcpy(c.initial.angular_velocity, w0, sizeof w0);
  m1 = tu_model(&c);
  const double qc[4] = {0.8, 0.2, -0.4, 0.4}, dc[3] = {1.0, -2.0, 0.5};
  double qn[4], nq = 0;
  for (int k = 0; k < 4; k++) nq += qc[k] * qc[k];
  for (int k = 0; k < 4; k++) qn[k] = qc[k] / sqrt(nq);
  memcpy(c.initial.position, dc, sizeof dc);
  memcpy(c.initial.orientation, qn, sizeof qn);
  rotate(qn, v0, c.initial.velocity);
  rotate(qn, w0, c.initial.angular_velocity);
  m2 = tu_model(&c);
  d1 = an_data_create(m1);
  d2 = an_data_create(m2);
  worst = 0;
  for (int s = 1; s <= 6; s++) {
    assert_int_equal(an_advance(m1, d1, 0.5 * s), AN_OK);
    assert_int_equal(an_advance(m2, d2, 0.5 * s), AN_OK);
    double r[3], v[3], w[3];
    rotate(qn, d1->r_o, r);
    rotate(qn, d1->v_o, v);
    rotate(qn, d1->w_o, w);
    for (int k = 0; k < 3; k++) r[k] += dc[k];
    worst = fmax(worst, fmax(tu_dist3(r, d2->r_o), fmax(tu_dist3(v, d2->v_o), tu_dist3(w, d2->w_o))));
  }
  print_message("rotated pose: %.2e\n", worst);
  assert_true(worst < 1e-9);
  an_data_free(d1);
  an_data_free(d2);
  an_model_free(m1);
  an_model_free(m2);
}

/* Every test of the reactive model. */
/* 10. The chain of vertebrae carries the reactive model (its slices' bias on
 *     each rigid vertebra and the trailing-edge wrench on the last): towed
 *     head first at 0.3 m/s with the propulsion gait and a tail of finite
 *     span in the ideal fluid, the discrete body's mean tow force equals its
 *     mean reactive thrust (its impulse is periodic) and converges to the
 *     continuous lighthill body's as the vertebrae double (24, 48, 96), not
 *     to the Morison one's; its wake power converges at the first order (the
 *     last vertebra is straight: its tail end points along its middle's
 *     tangent, an angle O(length) off the body's). */
static void test_discrete_chain(void **state) {
  (void)state;
  double tab[9];
  an_config c = finite_tail(0.3, tab);
  c.numerics.t_end = 3;
  c.output.every = c.numerics.dt;
  c.output.nsnapshots = 0;
  an_metrics_result r;
  double Fl = tu_mean_head(&c, "tow_fx", 2, 3, &r), W = r.wake_power_mean, e[3], ew[3];
  c.fluid.model = AN_FLUID_MORISON;
  double Fm = tu_mean_head(&c, "tow_fx", 2, 3, NULL);
  c.fluid.model = AN_FLUID_LIGHTHILL;
  c.body.discretization = AN_DISCRETE;
  for (int k = 0; k < 3; k++) {
    c.body.vertebrae = 24 << k;
    double F = tu_mean_head(&c, "tow_fx", 2, 3, &r);
    e[k] = fabs(F - Fl);
    ew[k] = fabs(r.wake_power_mean - W);
    print_message("%d vertebrae: mean tow fx %.6g N (continuous %.6g, morison %.6g), thrust "
                  "%.6g N, wake power %.5g W (continuous %.5g)\n", c.body.vertebrae, F, Fl, Fm,
                  r.thrust_mean, r.wake_power_mean, W);
    assert_true(fabs(r.thrust_mean - F) < 1e-4 * fabs(F));
  }
  assert_true(e[0] > 1.3 * e[1] && e[1] > 1.3 * e[2]);
  assert_true(e[2] < 0.005 * fabs(Fl) && e[2] < 0.01 * fabs(Fl - Fm));
  assert_true(ew[0] > 1.7 * ew[1] && ew[1] > 1.7 * ew[2] && ew[2] < 0.2 * W);
}

/* 12. A discrete lighthill body swims free: the paper body (its graded mesh
 *     ends with a zero slope at the pointed tail, where the trailing edge's
 *     coefficients are read) runs without NaN, and its pointed tail sheds
 *     nothing, as the continuous body's: wake power and thrust 0. */
static void test_discrete_free_pointed(void **state) {
  (void)state;
  an_config c = tu_paper(AN_GAIT_PROPULSION);
  c.fluid.model = AN_FLUID_LIGHTHILL;
  c.body.discretization = AN_DISCRETE;
  c.numerics.t_end = 3.0;
  c.output.nsnapshots = 0;
  an_run_summary sum;
  char err[512];
  int rc = an_run(&c, NULL, NULL, &sum, err, sizeof err);
  print_message("rc %d, %s: speed %.4g m/s, wake power %.3g W, thrust %.3g N\n", rc,
                sum.status, sum.metrics.speed, sum.metrics.wake_power_mean,
                sum.metrics.thrust_mean);
  assert_int_equal(rc, 0);
  assert_true(sum.metrics.speed > 0.01);
  assert_true(sum.metrics.wake_power_mean == 0 && sum.metrics.thrust_mean == 0);
  an_run_summary_free(&sum);
}

/* Whether the summary of run c has a warning containing text. */
static int warns(const an_config *c, const char *text) {
  an_run_summary sum;
  char err[512];
  if (an_run(c, NULL, NULL, &sum, err, sizeof err)) fail_msg("an_run: %s", err);
  int found = 0;
  for (int i = 0; i < sum.nwarnings; i++) found |= strstr(sum.warnings[i], text) != NULL;
  an_run_summary_free(&sum);
  return found;
}

/* 11. A twisting gait under the lighthill fluid says that its energy balance
 *     has a known gap (docs/model.md "A twisting gait"); no twist, or
 *     Morison's fluid, says nothing of it. */
static void test_twist_warning(void **state) {
  (void)state;
  static const struct { an_fluid_kind model; double k1; int warned; } cases[] = {
      {AN_FLUID_LIGHTHILL, 0.0, 0}, {AN_FLUID_LIGHTHILL, 0.5, 1}, {AN_FLUID_MORISON, 0.5, 0}};
  for (int k = 0; k < 3; k++) {
    an_config c = tu_paper(AN_GAIT_SPIRAL);
    c.numerics.t_end = 1.0;
    c.output.nsnapshots = 0;
    c.fluid.model = cases[k].model;
    c.gait.k1_amplitude = cases[k].k1;
    assert_int_equal(warns(&c, "fluid.model: lighthill with a twist rate"), cases[k].warned);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_rigid_conservation),
      cmocka_unit_test(test_kirchhoff_accelerations),
      cmocka_unit_test(test_munk_moment),
      cmocka_unit_test(test_pointed_tail_no_thrust),
      cmocka_unit_test(test_swimmer_zero_impulse),
      cmocka_unit_test(test_closure),
      cmocka_unit_test(test_tail_flux_balance),
      cmocka_unit_test(test_lighthill_1960_thrust),
      cmocka_unit_test(test_symmetries),
      cmocka_unit_test(test_discrete_chain),
      cmocka_unit_test(test_twist_warning),
      cmocka_unit_test(test_discrete_free_pointed),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

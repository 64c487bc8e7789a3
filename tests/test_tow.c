/* Towed runs (tow.velocity): the head moves at the tow's constant velocity
 * with its initial orientation, and an_data.tow is the wrench that keeps it
 * so.  Each test checks that wrench against physics computed another way. */
#include "testutil.h"

/* c = a x b */
static void cross3(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

/* cfg towed at velocity v (earth frame). */
static void tow(an_config *c, double vx, double vy, double vz) {
  c->tow.on = 1;
  c->tow.velocity[0] = vx;
  c->tow.velocity[1] = vy;
  c->tow.velocity[2] = vz;
}

/* 1. In vacuum a rigid straight body towed at a constant oblique velocity
 *    needs no tow wrench; the head goes r_o(0) + V t with its orientation
 *    and the tail closes. */
static void test_vacuum_rigid(void **state) {
  (void)state;
  an_config c = tu_rigid();
  c.fluid.model = AN_FLUID_VACUUM;
  c.numerics.nodes = 41;
  const double q[4] = {0.9, 0.1, -0.3, 0.2}, r0[3] = {0.5, -1, 2};
  memcpy(c.initial.orientation, q, sizeof q);
  memcpy(c.initial.position, r0, sizeof r0);
  c.initial.angular_velocity[2] = 0.7; /* a tow sets no spin */
  tow(&c, 0.3, -0.2, 0.1);
  an_model *m = tu_model(&c);
  an_data *d = an_data_create(m);
  double q0[4];
  memcpy(q0, d->q_o, sizeof q0);
  for (int k = 1; k <= 5; k++) {
    double t = 0.37 * k;
    assert_int_equal(an_advance(m, d, t), AN_OK);
    assert_int_equal(an_fields(m, d), AN_OK);
    double want[3], P[3], H[3];
    for (int i = 0; i < 3; i++) want[i] = r0[i] + c.tow.velocity[i] * t;
    an_momentum(m, d, P, H);
    assert_true(tu_dist3(want, d->r_o) < 1e-12);
    for (int i = 0; i < 4; i++) assert_true(d->q_o[i] == q0[i]);
    assert_true(tu_norm3(d->w_o) == 0 && tu_dist3(d->v_o, c.tow.velocity) == 0);
    assert_true(tu_norm3(d->a_o) == 0 && tu_norm3(d->dw_o) == 0);
    print_message("t = %.2f: |F_tow| %.2e |M_tow| %.2e (|P| %.3g)\n", t, tu_norm3(d->tow),
                  tu_norm3(d->tow + 3), tu_norm3(P));
    assert_true(tu_norm3(d->tow) < 1e-12 * tu_norm3(P));
    assert_true(tu_norm3(d->tow + 3) < 1e-12 * tu_norm3(P));
  }
  an_data_free(d);
  an_model_free(m);
}

/* P, H (about O) of the towed body at time t (advanced from its reset). */
static void momentum_at(const an_model *m, an_data *d, double t, double P[3], double H[3]) {
  an_reset(m, d);
  assert_int_equal(an_advance(m, d, t), AN_OK);
  an_momentum(m, d, P, H);
}

/* 2. In vacuum a deforming body (3-D gait with twist) towed obliquely: the
 *    tow is the only external wrench, so dP/dt = F_tow and dH_O/dt = M_tow +
 *    r_o x F_tow, the rates by central differences of an_momentum. */
static void test_vacuum_momentum_balance(void **state) {
  (void)state;
  an_config c = tu_paper(AN_GAIT_SPIRAL);
  c.fluid.model = AN_FLUID_VACUUM;
  c.gait.k1_amplitude = 0.5;
  c.gait.k1_offset = 0.2;
  c.numerics.nodes = 41;
  const double q[4] = {0.8, 0.2, 0.1, -0.3}, r0[3] = {1, 2, -0.5};
  memcpy(c.initial.orientation, q, sizeof q);
  memcpy(c.initial.position, r0, sizeof r0);
  tow(&c, -0.4, 0.1, 0.05);
  an_model *m = tu_model(&c);
  an_data *d = an_data_create(m);
  const double h = 1e-4;
  double worst_f = 0, worst_m = 0, scale_f = 0, scale_m = 0;
  for (int k = 1; k <= 6; k++) {
    double t = 0.41 * k, Pm[3], Hm[3], Pp[3], Hp[3];
    momentum_at(m, d, t - h, Pm, Hm);
    momentum_at(m, d, t + h, Pp, Hp);
    an_reset(m, d);
    assert_int_equal(an_advance(m, d, t), AN_OK);
    assert_int_equal(an_fields(m, d), AN_OK);
    double rF[3];
    cross3(d->r_o, d->tow, rF);
    for (int i = 0; i < 3; i++) {
      double dP = (Pp[i] - Pm[i]) / (2 * h), dH = (Hp[i] - Hm[i]) / (2 * h);
      worst_f = fmax(worst_f, fabs(dP - d->tow[i]));
      worst_m = fmax(worst_m, fabs(dH - d->tow[3 + i] - rF[i]));
    }
    scale_f = fmax(scale_f, tu_norm3(d->tow));
    scale_m = fmax(scale_m, tu_norm3(d->tow + 3));
    assert_true(d->closure_force < 1e-6 && d->closure_torque < 1e-6);
  }
  print_message("dP/dt - F_tow %.2e (|F| up to %.3g), dH/dt - M_tow - r_o x F %.2e (|M| %.3g)\n",
                worst_f, scale_f, worst_m, scale_m);
  assert_true(scale_f > 1 && scale_m > 1); /* the gait does load the tow */
  assert_true(worst_f < 1e-6 * scale_f && worst_m < 1e-6 * scale_m);
  an_data_free(d);
  an_model_free(m);
}

/* 3. A rigid straight cylinder along E1 towed at v through still water at an
 *    angle of attack alpha, V = -v (cos alpha, 0, sin alpha): the tow balances
 *    the seed's steady drag and lift (section IV, Fig. 2: closed form with the
 *    integrated C_ld1, C_ld3 of the circular section, given along the flow and
 *    across it, here turned into the body's axes), and the added mass gives
 *    nothing. */
static void test_steady_drag(void **state) {
  (void)state;
  const double R = 0.04, L = 2.0, v = 0.8;
  const double alphas[4] = {0, 0.3, M_PI / 4, 1.2};
  for (int ia = 0; ia < 4; ia++) {
    const double al = alphas[ia], ca = cos(al), sa = sin(al);
    an_config c = tu_rigid();
    double cyl[6];
    tu_cylinder(&c, R, L, cyl);
    c.fluid.head_drag = 0;
    tow(&c, -v * ca, 0, -v * sa);
    an_model *m = tu_model(&c);
    an_data *d = an_data_create(m);
    assert_int_equal(an_advance(m, d, 0.3), AN_OK);
    assert_int_equal(an_fields(m, d), AN_OK);
    const double rf = c.fluid.density, v2 = v * v;
    const double Cld1 = 0.5 * rf * c.fluid.C[0] * 2 * M_PI * R * L;
    const double Cld3 = 0.5 * rf * c.fluid.C[2] * 2 * R * L;
    /* the fluid's force: drag -D along the flow's direction u, lift -Lf across it */
    const double D = -(Cld1 * fabs(ca) * ca * ca + Cld3 * fabs(sa) * sa * sa) * v2;
    const double Lf = (Cld1 * fabs(ca) - Cld3 * fabs(sa)) * sa * ca * v2;
    const double u[3] = {ca, 0, sa}, nrm[3] = {-sa, 0, ca}; /* flow and its normal */
    double want[3];
    for (int k = 0; k < 3; k++) want[k] = D * u[k] + Lf * nrm[k]; /* the tow's: minus it */
    const double scale = (Cld1 + Cld3) * v2;
    print_message("alpha %.3f: F_tow = (%.9f, %.3g, %.9f), seed (%.9f, 0, %.9f)\n", al,
                  d->tow[0], d->tow[1], d->tow[2], want[0], want[2]);
    assert_true(tu_dist3(d->tow, want) < 1e-12 * scale);
    assert_true(fabs(d->tow[3]) < 1e-12 * scale * L && fabs(d->tow[5]) < 1e-12 * scale * L);
    an_data_free(d);
    an_model_free(m);
  }
}

/* Mean of the tow force's component k over [t0, t0 + T] (every dt). */
static double mean_tow(const an_config *c, double t0, double T, int k) {
  an_model *m = tu_model(c);
  an_data *d = an_data_create(m);
  int n = (int)lround(T / c->numerics.dt);
  double s = 0;
  for (int j = 0; j < n; j++) { /* the midpoint rule is exact on a periodic trig. polynomial */
    assert_int_equal(an_advance(m, d, t0 + (j + 0.5) * c->numerics.dt), AN_OK);
    assert_int_equal(an_fields(m, d), AN_OK);
    s += d->tow[k];
  }
  an_data_free(d);
  an_model_free(m);
  return s / n;
}

/* 4. The thrust-speed curve of the paper's propulsion gait (towed head
 *    first at U): the mean axial tow force (along +E1, against the swim)
 *    falls as U grows and crosses zero, where the drag takes up the thrust.
 *    Towed, the body's points move as r_o(0) + U t + R_o r_e(X, t), so
 *    their accelerations do not depend on U: Morison's added-mass force
 *    (-c_lm rddot) is the same at every U and the whole dependence on U is
 *    the drag's (an exact check: the curve with and without C5..C7 differs
 *    by the same amount at every speed). */
static void test_thrust_speed(void **state) {
  (void)state;
  an_config c = tu_paper(AN_GAIT_PROPULSION);
  c.numerics.nodes = 41;
  an_config cd = c; /* the drag alone */
  cd.fluid.C[4] = cd.fluid.C[5] = cd.fluid.C[6] = 0;
  cd.fluid.head_added_mass = 0;
  const double U[4] = {0.2, 0.6, 1.2, 2.0};
  double F[4], diff[4];
  for (int i = 0; i < 4; i++) {
    tow(&c, -U[i], 0, 0);
    tow(&cd, -U[i], 0, 0);
    F[i] = mean_tow(&c, 2.0, c.gait.period, 0);
    diff[i] = F[i] - mean_tow(&cd, 2.0, c.gait.period, 0);
    print_message("U = %.2f m/s: mean tow force %.6f N, added-mass part %.12f N\n", U[i], F[i],
                  diff[i]);
  }
  for (int i = 1; i < 4; i++) {
    assert_true(F[i] < F[i - 1]);
    assert_true(fabs(diff[i] - diff[0]) < 1e-9 * fabs(diff[0]));
  }
  assert_true(F[0] > 0 && F[3] < 0); /* thrust at low speed, drag at high */
}

/* The largest |dP/dt - F_tow| and |dH_O/dt - M_O| (central differences of
 * the chain's momentum at step dt) over [t0, t1], M_O = M_tow + r_o x F_tow,
 * and in err[2] the largest |w_o - 2 (dq_o/dt) q_o*| (the head's spin against
 * its orientation's rate, central differences). */
static void chain_balance(const an_config *c, double dt, double t0, double t1, double err[3],
                          double *Fmax) {
  char msg[512];
  an_chain *ch = an_chain_create(c, msg, sizeof msg);
  if (!ch) fail_msg("an_chain_create: %s", msg);
  an_chain_data *cd = an_chain_data_create(ch);
  assert_non_null(cd);
  an_chain_reset(ch, cd);
  const double *r0 = c->initial.position, *V = c->tow.velocity;
  double P[3][3], H[3][3], Q[3][4], F[6], r[3], w[3];
  err[0] = err[1] = err[2] = *Fmax = 0;
  int n = (int)lround(t1 / dt);
  for (int k = 0; k <= n; k++) {
    memcpy(P[0], P[1], sizeof P[0]); memcpy(P[1], P[2], sizeof P[0]);
    memcpy(H[0], H[1], sizeof H[0]); memcpy(H[1], H[2], sizeof H[0]);
    memcpy(Q[0], Q[1], sizeof Q[0]); memcpy(Q[1], Q[2], sizeof Q[0]);
    an_chain_momentum(ch, cd, P[2], H[2]);
    memcpy(Q[2], cd->q_o, sizeof Q[2]);
    double t = k * dt;
    /* the head's nose at the tow's velocity (its body turns with the gait) */
    for (int i = 0; i < 3; i++)
      if (!(fabs(cd->r_o[i] - (r0[i] + V[i] * t)) < 1e-12))
        fail_msg("t %g: r_o[%d] %.17g, r0 + V t %.17g", t, i, cd->r_o[i], r0[i] + V[i] * t);
    assert_true(tu_dist3(cd->v_o, V) == 0);
    if (k >= 2 && (k - 1) * dt >= t0 - 1e-12) { /* the balance at the previous step */
      /* spin = 2 q' q*, vector part (q = [w, x, y, z]) */
      const double *q = Q[1];
      double qd[4], ws[3];
      for (int i = 0; i < 4; i++) qd[i] = (Q[2][i] - Q[0][i]) / (2 * dt);
      ws[0] = 2 * (-qd[0] * q[1] + qd[1] * q[0] - qd[2] * q[3] + qd[3] * q[2]);
      ws[1] = 2 * (-qd[0] * q[2] + qd[1] * q[3] + qd[2] * q[0] - qd[3] * q[1]);
      ws[2] = 2 * (-qd[0] * q[3] - qd[1] * q[2] + qd[2] * q[1] + qd[3] * q[0]);
      if (tu_dist3(ws, w) > err[2]) err[2] = tu_dist3(ws, w);
      double MO[3], rF[3];
      cross3(r, F, rF);
      for (int i = 0; i < 3; i++) {
        MO[i] = F[3 + i] + rF[i];
        double eP = fabs((P[2][i] - P[0][i]) / (2 * dt) - F[i]);
        double eH = fabs((H[2][i] - H[0][i]) / (2 * dt) - MO[i]);
        if (eP > err[0]) err[0] = eP;
        if (eH > err[1]) err[1] = eH;
      }
      if (tu_norm3(F) > *Fmax) *Fmax = tu_norm3(F);
    }
    memcpy(F, cd->tow, sizeof F);
    memcpy(r, cd->r_o, sizeof r);
    memcpy(w, cd->w_o, sizeof w);
    if (k < n) assert_int_equal(an_chain_step(ch, cd, dt), AN_OK);
  }
  an_chain_data_free(cd);
  an_chain_free(ch);
}

/* 6. A discrete body (16 vertebrae, vacuum) towed obliquely with the
 *    propulsion gait: the tow's wrench is the rate of the chain's momentum
 *    and of its moment about O, and the head's spin the rate of its
 *    orientation, to the central differences' second order. */
static void test_discrete_momentum_balance(void **state) {
  (void)state;
  an_config c = tu_paper(AN_GAIT_PROPULSION);
  c.body.discretization = AN_DISCRETE;
  c.body.vertebrae = 16;
  c.fluid.model = AN_FLUID_VACUUM;
  const double r0[3] = {0.4, -0.2, 0.1};
  memcpy(c.initial.position, r0, sizeof r0);
  tow(&c, 0.3, 0.1, -0.05);
  double e1[3], e2[3], F1, F2; /* [1.2, 1.8] s: past the ramp's kink at 1 s */
  chain_balance(&c, 4e-3, 1.2, 1.8, e1, &F1);
  chain_balance(&c, 2e-3, 1.2, 1.8, e2, &F2);
  print_message("dt 4e-3: |dP/dt - F| %.3e |dH/dt - M| %.3e |spin| %.3e; 2e-3: %.3e %.3e %.3e "
                "(|F| up to %.3g N)\n", e1[0], e1[1], e1[2], e2[0], e2[1], e2[2], F2);
  assert_true(F2 > 10);
  assert_true(e2[0] < 1e-4 * F2 && e2[1] < 1e-4 * F2);
  assert_true(e1[0] > 3.5 * e2[0] && e1[1] > 3.5 * e2[1] && e1[2] > 3.5 * e2[2]); /* 2nd order */
}

/* 7. With the seed's fluid, the discrete body's mean tow force converges to
 *    the continuous body's as the vertebrae double (12, 24, 48). */
static void test_discrete_converges(void **state) {
  (void)state;
  an_config c = tu_paper(AN_GAIT_PROPULSION);
  c.numerics.t_end = 4;
  c.output.every = c.numerics.dt;
  c.output.nsnapshots = 0;
  tow(&c, -0.2, 0, 0);
  double Fc = tu_mean_head(&c, "tow_fx", 3, 4, NULL), e[3];
  c.body.discretization = AN_DISCRETE;
  for (int k = 0; k < 3; k++) {
    c.body.vertebrae = 12 << k;
    e[k] = fabs(tu_mean_head(&c, "tow_fx", 3, 4, NULL) - Fc);
    print_message("%d vertebrae: |mean tow fx - continuous| %.4g N (continuous %.6g N)\n",
                  c.body.vertebrae, e[k], Fc);
  }
  assert_true(fabs(Fc) > 1);
  assert_true(e[0] > 3 * e[1] && e[1] > 3 * e[2] && e[2] < 0.005 * fabs(Fc)); /* 2nd order */
}

/* Load YAML text as a configuration file; the loader's return code. */
static int load_text(an_config *c, const char *text, char *err, size_t n) {
  char path[] = "/tmp/an_tow_XXXXXX";
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  FILE *f = fdopen(fd, "w");
  fputs(text, f);
  fclose(f);
  int rc = an_config_load(c, path, 0, NULL, err, n);
  remove(path);
  return rc;
}

/* 5. tow.velocity is read, written back only when given (config.yaml loads
 *    back identically), in discrete runs too. */
static void test_config(void **state) {
  (void)state;
  an_config c;
  char err[512];
  assert_int_equal(load_text(&c, "tow:\n  velocity: [-0.3, 0, 0.1]\n", err, sizeof err), 0);
  assert_true(c.tow.on && c.tow.velocity[0] == -0.3 && c.tow.velocity[2] == 0.1);
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  assert_int_equal(an_config_write_yaml(&c, f), 0);
  fclose(f);
  assert_non_null(strstr(buf, "tow:\n  velocity: [-0.3, 0, 0.1]"));
  an_config back;
  assert_int_equal(load_text(&back, buf, err, sizeof err), 0);
  assert_true(back.tow.on && back.tow.velocity[0] == -0.3);
  free(buf);
  an_config_free(&back);
  an_config_free(&c);
  assert_int_equal(load_text(&c, "fluid:\n  model: vacuum\n", err, sizeof err), 0);
  assert_false(c.tow.on);
  buf = NULL;
  f = open_memstream(&buf, &len);
  assert_int_equal(an_config_write_yaml(&c, f), 0);
  fclose(f);
  assert_null(strstr(buf, "tow"));
  free(buf);
  an_config_free(&c);
  assert_int_equal(load_text(&c, "body:\n  discretization: discrete\ntow:\n  velocity: [1, 0, 0]\n",
                             err, sizeof err), 0);
  assert_true(c.tow.on && c.body.discretization == AN_DISCRETE);
  an_config_free(&c);
}

/* Every towed-run test. */
int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_vacuum_rigid),
      cmocka_unit_test(test_vacuum_momentum_balance),
      cmocka_unit_test(test_steady_drag),
      cmocka_unit_test(test_thrust_speed),
      cmocka_unit_test(test_config),
      cmocka_unit_test(test_discrete_momentum_balance),
      cmocka_unit_test(test_discrete_converges),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* The prismatic joints of the vertebra chain (issue 10, item 4): body.joint
 * extensible (spherical plus a stretch along t1) and reissner (spherical plus
 * three prismatic dofs, the lumped Gough-Stewart platform).  Each test
 * asserts a physical property: zero strain gives the spherical chain, momentum
 * is conserved in vacuum, inverse then direct dynamics give back the
 * accelerations and the motion, the chain converges to the continuous model
 * with imposed stretch and shear, and the loader refuses a joint that does
 * not match the body's kinematics. */
#include <sys/wait.h>
#include <unistd.h>

#include "testutil.h"

#include "anguilla_chain.h"
#include "chainutil.h"
#include "engine.h" /* the continuous shape's points, for its centre of mass */

static const char *jname[2] = {"extensible", "reissner"};
static const an_joint_kind jkind[2] = {AN_JOINT_EXTENSIBLE, AN_JOINT_REISSNER};

/* A 3-D wave gait with twist and both bendings, the stretch G1 and (reissner)
 * both shears travelling along the body; kinematics to match joint i. */
static an_config strain_gait(int i) {
  an_config c;
  an_config_default(&c);
  c.gait.type = AN_GAIT_WAVE;
  tu_wave(&c.gait.wave[0], 0.3, 0.9, 1.0, 0.2, 0.1);  /* twist */
  tu_wave(&c.gait.wave[1], 0.5, 1.2, 1.0, 0.0, 0.2);  /* pitch */
  tu_wave(&c.gait.wave[2], 2.0, 1.0, 1.0, 0.0, 0.5);  /* yaw */
  tu_wave(&c.gait.wave[3], 0.08, 1.0, 1.0, 0.0, 0.05); /* stretch */
  c.body.kinematics = AN_KIN_EXTENSIBLE;
  if (i == 1) {
    c.body.kinematics = AN_KIN_REISSNER;
    tu_wave(&c.gait.wave[4], 0.05, 0.8, 1.0, 0.7, 0.0);
    tu_wave(&c.gait.wave[5], 0.04, 1.0, 1.0, -0.4, 0.02);
  }
  return c;
}

/* The same in vacuum with the head launched. */
static an_config vacuum_gait(int i) {
  an_config c = strain_gait(i);
  c.fluid.model = AN_FLUID_VACUUM;
  const double v[3] = {0.3, 0.1, -0.05}, w[3] = {0.1, 0.2, 0.3};
  memcpy(c.initial.velocity, v, sizeof v);
  memcpy(c.initial.angular_velocity, w, sizeof w);
  return c;
}

/* Chain of cfg with n joints of type jt, or fail. */
static an_chain *tc_chain(const an_config *cfg, int n, an_joint_kind jt) {
  char err[512];
  an_config c = *cfg; /* shallow: only the chain's keys change */
  c.body.vertebrae = n;
  c.body.joint = jt;
  an_chain *ch = an_chain_create(&c, err, sizeof err);
  if (!ch) fail_msg("an_chain_create: %s", err);
  return ch;
}

/* 1. With G1 = G2 = G3 = 0 given explicitly, the extensible and reissner
 *    chains are the spherical chain: the same head trajectory and torques (to
 *    rounding, 1e-13), prismatic coordinates and velocities exactly 0. */
static void test_zero_strain(void **state) {
  (void)state;
  for (int i = 0; i < 2; i++) {
    an_config c = strain_gait(i), s = c;
    for (int k = 3; k < 6; k++) tu_wave(&c.gait.wave[k], 0.0, 0.7, 0.9, 0.1, 0.0);
    s.body.kinematics = AN_KIN_SPHERICAL;
    for (int k = 3; k < 6; k++) s.gait.wave[k].nenv = 0, s.gait.wave[k].offset = 0;
    an_chain *cp = tc_chain(&c, 12, jkind[i]), *cs = tc_chain(&s, 12, AN_JOINT_SPHERICAL);
    an_chain_data *dp = an_chain_data_create(cp), *ds = an_chain_data_create(cs);
    an_chain_reset(cp, dp);
    an_chain_reset(cs, ds);
    double e = 0, es = 0;
    for (int k = 0; k < 100; k++) {
      assert_int_equal(an_chain_step(cp, dp, 0.01), AN_OK);
      assert_int_equal(an_chain_step(cs, ds, 0.01), AN_OK);
      e = fmax(e, tu_dist3(dp->r_o, ds->r_o));
      for (int j = 1; j <= 12; j++) {
        e = fmax(e, tu_dist3(dp->Mj + 3 * j, ds->Mj + 3 * j) / 10);
        es = fmax(es, fabs(dp->s[3 * j]) + fabs(dp->sd[3 * j]) + fabs(dp->s[3 * j + 1]));
      }
    }
    print_message("%s, G = 0: head and torques within %.2e of the spherical chain\n", jname[i], e);
    assert_true(e < 1e-13);
    assert_true(es == 0);
    an_chain_data_free(dp);
    an_chain_data_free(ds);
    an_chain_free(cp);
    an_chain_free(cs);
  }
}

/* 2. Without fluid, the free-floating chain on a 3-D gait with twist, stretch
 *    (and both shears for reissner) and a launched head conserves P and H to
 *    1e-8 relative at dt = 0.002 over 4 s; from dt = 0.02 to 0.01 the drift
 *    falls as dt^4 (the RK4 error only). */
static void test_momentum(void **state) {
  (void)state;
  for (int i = 0; i < 2; i++) {
    an_config c = vacuum_gait(i);
    an_chain *ch = tc_chain(&c, 12, jkind[i]);
    double dP, dH, dP1, dH1, dP2, dH2;
    chain_drift(ch, 0.002, 4.0, &dP, &dH);
    chain_drift(ch, 0.02, 4.0, &dP1, &dH1);
    chain_drift(ch, 0.01, 4.0, &dP2, &dH2);
    print_message("%s: dt 0.002: P %.2e H %.2e; dt 0.02 -> 0.01: P %.2e -> %.2e (order %.2f), "
                  "H %.2e -> %.2e (order %.2f)\n", jname[i], dP, dH, dP1, dP2, log2(dP1 / dP2),
                  dH1, dH2, log2(dH1 / dH2));
    assert_true(dP < 1e-8 && dH < 1e-8);
    assert_true(log2(dP1 / dP2) > 3.5 && log2(dH1 / dH2) > 3.5);
    an_chain_free(ch);
  }
}

/* Spring-damper prismatic forces (an_chain_force_fn): f = -200 s - 0.5 sd. */
static void spring_force(const an_chain *ch, double t, const double *s, const double *sd,
                         void *user, double *f) {
  (void)t; (void)user;
  for (int j = 1; j <= ch->n; j++)
    for (int a = 0; a < ch->np; a++) f[3 * j + a] = -200 * s[3 * j + a] - 0.5 * sd[3 * j + a];
}

/* 2b. Direct dynamics in vacuum, passive ball joints (k 2, c 0.05) and
 *     spring-damper prismatic dofs, from the gait's bent, stretched and moving
 *     state at t = 0 with the head launched: the chain moves freely (the
 *     prismatic coordinates change by more than 1 mm) and conserves P and H
 *     to 1e-8 relative over 2 s at dt = 0.002. */
static void test_direct_momentum(void **state) {
  (void)state;
  for (int i = 0; i < 2; i++) {
    an_config c = vacuum_gait(i);
    c.body.stiffness = 2;
    c.body.damping = 0.05;
    an_chain *ch = tc_chain(&c, 12, jkind[i]);
    an_chain_data *cd = an_chain_data_create(ch);
    cd->mode = AN_CHAIN_TORQUE;
    cd->torque_fn = an_chain_torque_passive;
    cd->force_fn = spring_force;
    an_chain_reset(ch, cd);
    double P0[3], H0[3], P[3], H[3], s0[39], dP = 0, dH = 0, ds = 0;
    memcpy(s0, cd->s, sizeof s0);
    an_chain_momentum(ch, cd, P0, H0);
    for (int k = 1; k <= 1000; k++) {
      assert_int_equal(an_chain_step(ch, cd, 0.002), AN_OK);
      an_chain_momentum(ch, cd, P, H);
      dP = fmax(dP, tu_dist3(P, P0) / tu_norm3(P0));
      dH = fmax(dH, tu_dist3(H, H0) / tu_norm3(H0));
      for (int a = 3; a < 39; a++) ds = fmax(ds, fabs(cd->s[a] - s0[a]));
    }
    print_message("%s, direct, passive: P %.2e H %.2e over 2 s (prismatic moved %.3g m)\n",
                  jname[i], dP, dH, ds);
    assert_true(dP < 1e-8 && dH < 1e-8 && ds > 1e-3);
    an_chain_data_free(cd);
    an_chain_free(ch);
  }
}

/* The state of the prescribed data ci in cf, in torque mode, with ci's prismatic forces. */
static void copy_to_torque(const an_chain *ch, const an_chain_data *ci, an_chain_data *cf) {
  cf->mode = AN_CHAIN_TORQUE;
  assert_int_equal(an_chain_copy_state(ch, cf, ci), AN_OK);
  memcpy(cf->f, ci->f, 3 * sizeof(double) * ((size_t)ch->n + 1));
}

/* 3a. At states along a swim in water, the torques and prismatic forces of
 *     the inverse dynamics fed to the direct dynamics give back the joint
 *     accelerations (rotation and prismatic) and the head's (1e-10). */
static void test_inverse_direct_algebra(void **state) {
  (void)state;
  for (int i = 0; i < 2; i++) {
    an_config c = strain_gait(i);
    an_chain *ch = tc_chain(&c, 12, jkind[i]);
    an_chain_data *ci = an_chain_data_create(ch), *cf = an_chain_data_create(ch);
    an_chain_reset(ch, ci);
    double worst = 0, fmax_ = 0;
    for (int k = 0; k < 150; k++) {
      assert_int_equal(an_chain_step(ch, ci, 0.01), AN_OK);
      if (k % 10) continue;
      copy_to_torque(ch, ci, cf);
      assert_int_equal(an_chain_direct(ch, cf, ci->tau), AN_OK);
      double sa = 0, se = 0, pa = 0, pe = 0;
      for (int j = 1; j <= 12; j++) {
        for (int a = 0; a < 3; a++) {
          sa = fmax(sa, fabs(ci->nud[3 * j + a]));
          se = fmax(se, fabs(ci->nud[3 * j + a] - cf->nud[3 * j + a]));
        }
        for (int a = 0; a < ch->np; a++) {
          pa = fmax(pa, fabs(ci->sdd[3 * j + a]));
          pe = fmax(pe, fabs(ci->sdd[3 * j + a] - cf->sdd[3 * j + a]));
          fmax_ = fmax(fmax_, fabs(ci->f[3 * j + a]));
        }
      }
      double e = fmax(se / sa, pe / pa);
      e = fmax(e, tu_dist3(ci->a_o, cf->a_o) / tu_norm3(ci->a_o));
      e = fmax(e, tu_dist3(ci->dw_o, cf->dw_o) / tu_norm3(ci->dw_o));
      worst = fmax(worst, e);
    }
    print_message("%s: inverse -> direct accelerations agree to %.2e (max |f| %.3g N)\n",
                  jname[i], worst, fmax_);
    assert_true(worst < 1e-10);
    assert_true(fmax_ > 0.1); /* the stretch is actuated: the forces are not zero */
    an_chain_data_free(ci);
    an_chain_data_free(cf);
    an_chain_free(ch);
  }
}

/* Torques and forces on a uniform time grid, cubic Lagrange in t. */
typedef struct {
  int nt, stride; /* samples, doubles per sample (3 (n + 1)) */
  double dt;
  double *tau, *f;
} wrench_table;

/* Torque callback of a wrench_table. */
static void table_torque(const an_chain *ch, double t, const double *q, const double *nu,
                         void *user, double *tau) {
  (void)ch; (void)q; (void)nu;
  const wrench_table *tt = user;
  tu_table_cubic(tt->tau, tt->nt, tt->stride, tt->dt, t, tau);
}

/* Force callback of a wrench_table. */
static void table_force(const an_chain *ch, double t, const double *s, const double *sd,
                        void *user, double *f) {
  (void)ch; (void)s; (void)sd;
  const wrench_table *tt = user;
  tu_table_cubic(tt->f, tt->nt, tt->stride, tt->dt, t, f);
}

/* Largest head distance and joint-coordinate difference (quaternion and s)
 * between the prescribed run and the direct run under its tabulated torques
 * and forces, over [0, T] in water at step dt. */
static void replay(int i, double dt, double T, double *er, double *eq, double *es) {
  an_config c = strain_gait(i);
  an_chain *ch = tc_chain(&c, 12, jkind[i]);
  an_chain_data *ci = an_chain_data_create(ch), *cf = an_chain_data_create(ch);
  int ns = (int)lround(T / dt), stride = 3 * 13;
  const size_t nw = (size_t)(2 * ns + 1) * stride;
  wrench_table tt = {2 * ns + 1, stride, dt / 2, calloc(2 * nw, sizeof(double)), NULL};
  tt.f = tt.tau + nw;
  /* the prescribed run's history: head, joint quaternions, prismatic coordinates */
  double *rh = calloc((size_t)(ns + 1) * (3 + 52 + 39), sizeof(double));
  double *qh = rh + (size_t)(ns + 1) * 3, *sh = qh + (size_t)(ns + 1) * 52;
  an_chain_reset(ch, ci);
  for (int k = 0; k <= 2 * ns; k++) { /* the inverse run at dt / 2: the stages are samples */
    if (k) assert_int_equal(an_chain_step(ch, ci, dt / 2), AN_OK);
    memcpy(tt.tau + (size_t)k * stride, ci->tau, stride * sizeof(double));
    memcpy(tt.f + (size_t)k * stride, ci->f, stride * sizeof(double));
    if (k % 2) continue;
    memcpy(rh + 3 * (k / 2), ci->r_o, 3 * sizeof(double));
    memcpy(qh + (size_t)(k / 2) * 52, ci->q, 52 * sizeof(double));
    memcpy(sh + (size_t)(k / 2) * 39, ci->s, 39 * sizeof(double));
  }
  cf->mode = AN_CHAIN_TORQUE;
  cf->torque_fn = table_torque;
  cf->torque_user = &tt;
  cf->force_fn = table_force;
  cf->force_user = &tt;
  an_chain_reset(ch, cf);
  *er = *eq = *es = 0;
  for (int k = 1; k <= ns; k++) {
    assert_int_equal(an_chain_step(ch, cf, dt), AN_OK);
    *er = fmax(*er, tu_dist3(cf->r_o, rh + 3 * k));
    for (int j = 1; j <= 12; j++) {
      for (int a = 0; a < 4; a++)
        *eq = fmax(*eq, fabs(cf->q[4 * j + a] - qh[(size_t)k * 52 + 4 * j + a]));
      for (int a = 0; a < 3; a++)
        *es = fmax(*es, fabs(cf->s[3 * j + a] - sh[(size_t)k * 39 + 3 * j + a]));
    }
  }
  an_chain_data_free(ci);
  an_chain_data_free(cf);
  an_chain_free(ch);
  free(rh);
  free(tt.tau);
}

/* 3b. Over half a gait period in water, the direct dynamics under the inverse
 *     dynamics' torques and prismatic forces (tabulated every dt / 2, cubic in
 *     t) reproduce the head trajectory and the joint coordinates, rotations
 *     and prismatic, to 1e-8; the rest is the RK4 and interpolation error. */
static void test_replay_torques_forces(void **state) {
  (void)state;
  for (int i = 0; i < 2; i++) {
    double er, eq, es, er2, eq2, es2;
    replay(i, 0.0005, 0.5, &er, &eq, &es);
    replay(i, 0.00025, 0.5, &er2, &eq2, &es2);
    print_message("%s: dt 0.0005 -> 0.00025: head %.2e -> %.2e m, joints %.2e -> %.2e, "
                  "prismatic %.2e -> %.2e m\n", jname[i], er, er2, eq, eq2, es, es2);
    assert_true(er2 < 1e-8 && eq2 < 1e-8 && es2 < 1e-8);
  }
}

/* Centre of mass of the continuous body at its current state (earth frame). */
static void continuous_com(const an_model *m, an_data *d, double G[3]) {
  double P[3], H[3], R[9], s[3] = {0, 0, 0}, mass = 0;
  an_momentum(m, d, P, H); /* the shape at d->t is then cached */
  int computed;
  const struct an_shape *sh = an_shape_at(m, d->work, d->t, &computed);
  an_quat2mat(d->q_o, R);
  for (int p = 0; p < m->npoint; p++) {
    double Q[9], r[3], sw[3], su[3];
    an_shape_point(sh, m->npoint, p, Q, r, sw, su, NULL, NULL);
    double w = m->W[p] * m->rhoA[p];
    for (int k = 0; k < 3; k++) s[k] += w * r[k];
    mass += w;
  }
  double x[3];
  for (int k = 0; k < 3; k++) s[k] /= mass;
  an_mulv(R, s, x);
  for (int k = 0; k < 3; k++) G[k] = d->r_o[k] + x[k];
}

/* Centre of mass of the chain at its last evaluation (earth frame). */
static void chain_com(const an_chain *ch, const an_chain_data *cd, double G[3]) {
  double mass = 0;
  G[0] = G[1] = G[2] = 0;
  for (int j = 0; j <= ch->n; j++) {
    double mj, c[3], I[3], x[3];
    an_chain_body(ch, j, &mj, c, I);
    an_mulv(cd->R + 9 * j, c, x);
    for (int k = 0; k < 3; k++) G[k] += mj * (cd->r[3 * j + k] + x[k]);
    mass += mj;
  }
  for (int k = 0; k < 3; k++) G[k] /= mass;
}

/* Errors of the chain of n joints against the continuous model m (same
 * configuration), sampled every 0.1 s over [0, T]: the centre of mass, the
 * torque and the force at the joint n / 2 (about the ball, joint frame)
 * against the continuous M and n at X_j; Mmax, nmax: their maxima there. */
static void against_continuous(const an_config *c, an_joint_kind jt, const an_model *m,
                               an_data *d, int n, double T, double e[3], double *Mmax,
                               double *nmax, double *X) {
  an_chain *ch = tc_chain(c, n, jt);
  an_chain_data *cd = an_chain_data_create(ch);
  an_chain_reset(ch, cd);
  an_reset(m, d);
  int jm = n / 2, ns = (int)lround(T / 0.1), sub = (int)lround(0.1 / c->numerics.dt);
  *X = ch->X[jm];
  e[0] = e[1] = e[2] = *Mmax = *nmax = 0;
  for (int k = 1; k <= ns; k++) {
    for (int s = 0; s < sub; s++) assert_int_equal(an_chain_step(ch, cd, c->numerics.dt), AN_OK);
    assert_int_equal(an_advance(m, d, 0.1 * k), AN_OK);
    assert_int_equal(an_fields(m, d), AN_OK);
    double nn[3], M[3], G1[3], G2[3];
    an_probe(m, d, *X, nn, M);
    continuous_com(m, d, G1);
    chain_com(ch, cd, G2);
    e[0] = fmax(e[0], tu_dist3(G1, G2));
    e[1] = fmax(e[1], tu_dist3(cd->Mj + 3 * jm, M));
    e[2] = fmax(e[2], tu_dist3(cd->nj + 3 * jm, nn));
    *Mmax = fmax(*Mmax, tu_norm3(M));
    *nmax = fmax(*nmax, tu_norm3(nn));
  }
  an_chain_data_free(cd);
  an_chain_free(ch);
}

/* 4. As n goes 8, 16, 32, 64 the chain approaches the continuous model with
 *    the same imposed stretch (and shear) in water (161 nodes, dt = 0.01, 2 s):
 *    the centre of mass, the torque and the force at the joint nearest L / 2,
 *    at a measured order (about 2, docs/discrete.md). */
static void test_convergence(void **state) {
  (void)state;
  for (int i = 0; i < 2; i++) {
    an_config c = strain_gait(i);
    c.numerics.nodes = 161;
    c.numerics.dt = 0.01;
    an_model *m = tu_model(&c);
    an_data *d = an_data_create(m);
    double e[4][3], Mm, nm, X;
    for (int l = 0; l < 4; l++) {
      int n = 8 << l;
      against_continuous(&c, jkind[i], m, d, n, 2.0, e[l], &Mm, &nm, &X);
      print_message("%s: n %2d X_j %.4f  com %.3e m  torque %.3e N m (%.2e)  force %.3e N "
                    "(%.2e)\n", jname[i], n, X, e[l][0], e[l][1], e[l][1] / Mm, e[l][2],
                    e[l][2] / nm);
      if (l)
        print_message("%s:       orders  com %.2f  torque %.2f  force %.2f\n", jname[i],
                      log2(e[l - 1][0] / e[l][0]), log2(e[l - 1][1] / e[l][1]),
                      log2(e[l - 1][2] / e[l][2]));
    }
    double p[3];
    for (int k = 0; k < 3; k++) p[k] = log2(e[0][k] / e[3][k]) / 3;
    print_message("%s: mean orders 8 -> 64: com %.2f, torque %.2f, force %.2f\n", jname[i], p[0],
                  p[1], p[2]);
    for (int k = 0; k < 3; k++) assert_true(p[k] > 1.7);
    an_data_free(d);
    an_model_free(m);
  }
}

/* 5. A discrete body's joint must match its kinematics: the loader refuses a
 *    mismatch naming the key where it was given (body.joint or
 *    body.kinematics), and pd control of a prismatic joint; it accepts the
 *    matching pairs.  The command line exits 2 and writes nothing. */
static void test_refusals(void **state) {
  (void)state;
  static const struct { const char *kin, *joint, *control, *key; } cases[] = {
      {"spherical", "extensible", "gait", ":4:10: body.joint: "},
      {"spherical", "reissner", "gait", ":4:10: body.joint: "},
      {"extensible", "reissner", "gait", ":3:15: body.kinematics: "},
      {"reissner", "extensible", "gait", ":3:15: body.kinematics: "},
      {"reissner", "spherical", "gait", ":3:15: body.kinematics: "},
      {"extensible", "revolute", "gait", ":3:15: body.kinematics: "},
      {"extensible", "extensible", "pd", ":5:12: body.control: "},
      {"extensible", "extensible", "gait", NULL},
      {"reissner", "reissner", "gait", NULL},
      {"spherical", "universal", "gait", NULL},
  };
  char text[512], err[512];
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    snprintf(text, sizeof text,
             "body:\n  discretization: discrete\n  kinematics: %s\n  joint: %s\n  control: %s\n"
             "gait:\n  type: wave\n  wave:\n    K3: {envelope: [1]}\n", cases[i].kin,
             cases[i].joint, cases[i].control);
    int rc = tu_load_text(text, "/tmp/test_chain_prismatic_XXXXXX", err, sizeof err);
    print_message("%s + %s + %s: %s\n", cases[i].kin, cases[i].joint, cases[i].control,
                  rc ? err : "accepted");
    if (!cases[i].key) {
      assert_int_equal(rc, 0);
      continue;
    }
    assert_int_equal(rc, -1);
    assert_non_null(strstr(err, cases[i].key));
  }
  const char *exe = getenv("ANGUILLA");
  if (!exe) exe = "build/anguilla";
  char cmd[1024];
  snprintf(cmd, sizeof cmd, "%s run examples/spiral.yaml --set body.discretization=discrete "
           "--set body.joint=reissner -o /tmp/test_chain_prismatic_never 2>/dev/null", exe);
  int st = system(cmd);
  assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 2);
  FILE *f = fopen("/tmp/test_chain_prismatic_never/head.csv", "r");
  assert_null(f); /* nothing written */
}

/* 6. Through the command line (examples/stretch.yaml as a discrete reissner
 *    body): joints.csv keeps its 16 columns in place and appends the
 *    prismatic ones; at the last sample the s columns are the gait's
 *    prismatic coordinates (an_chain_gait_prismatic) to the digits printed. */
static void test_run_files(void **state) {
  (void)state;
  const char *exe = getenv("ANGUILLA");
  if (!exe) exe = "build/anguilla";
  char dir[] = "/tmp/test_chain_prismatic_run_XXXXXX", cmd[1024], path[600], line[4096];
  assert_non_null(mkdtemp(dir));
  snprintf(cmd, sizeof cmd, "%s run examples/stretch.yaml --set body.discretization=discrete "
           "--set body.joint=reissner --set numerics.t_end=1.5 -o %s/out >/dev/null 2>&1",
           exe, dir);
  assert_int_equal(system(cmd), 0);
  snprintf(path, sizeof path, "%s/out/joints.csv", dir);
  FILE *f = fopen(path, "r");
  assert_non_null(f);
  assert_non_null(fgets(line, sizeof line, f));
  assert_string_equal(line, "t,joint,X,q0,q1,q2,q3,nu1,nu2,nu3,nud1,nud2,nud3,tau1,tau2,tau3,"
                            "s1,s2,s3,sd1,sd2,sd3,sdd1,sdd2,sdd3,f1,f2,f3\n");
  double row[13][28], t = 0;
  int nrow = 0;
  while (fgets(line, sizeof line, f)) { /* keep the last sample's 12 rows */
    double v[28];
    char *p = line;
    for (int k = 0; k < 28; k++) v[k] = strtod(p, &p), p += *p == ',';
    int j = (int)v[1];
    assert_true(j >= 1 && j <= 12);
    memcpy(row[j], v, sizeof v);
    t = v[0];
    nrow++;
  }
  fclose(f);
  assert_int_equal(nrow % 12, 0);
  char err[512];
  char *sets[] = {"body.discretization=discrete", "body.joint=reissner"};
  an_config c;
  assert_int_equal(an_config_load(&c, "examples/stretch.yaml", 2, sets, err, sizeof err), 0);
  an_chain *ch = tc_chain(&c, 12, AN_JOINT_REISSNER);
  double S[39], Sd[39], Sdd[39], e = 0, smax = 0;
  an_chain_gait_prismatic(ch, t, S, Sd, Sdd);
  for (int j = 1; j <= 12; j++)
    for (int a = 0; a < 3; a++) {
      e = fmax(e, fabs(row[j][16 + a] - S[3 * j + a]) + fabs(row[j][19 + a] - Sd[3 * j + a]));
      smax = fmax(smax, fabs(S[3 * j + a]));
    }
  print_message("t = %g: joints.csv s, sd against the gait: %.2e (max |s| %.3g m)\n", t, e, smax);
  assert_true(t == 1.5 && smax > 1e-3 && e < 1e-15);
  an_chain_free(ch);
  an_config_free(&c);
  snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
  assert_int_equal(system(cmd), 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_zero_strain),
      cmocka_unit_test(test_momentum),
      cmocka_unit_test(test_direct_momentum),
      cmocka_unit_test(test_inverse_direct_algebra),
      cmocka_unit_test(test_replay_torques_forces),
      cmocka_unit_test(test_convergence),
      cmocka_unit_test(test_refusals),
      cmocka_unit_test(test_run_files),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

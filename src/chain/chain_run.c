/* `anguilla run` with body.discretization: discrete: the chain of vertebrae
 * (chain.c) with its joints on the gait (body.control gait: inverse
 * dynamics) or driven by the PD law tracking it (pd: direct dynamics), RK4 at
 * numerics.dt, and its files: head.csv, torque.csv (one row per joint and
 * sample), joints.csv, fields.csv (the vertebrae at the snapshots), body.csv,
 * config.yaml, summary.json. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "anguilla_chain.h"
#include "engine.h"

enum { R_HEAD, R_TORQUE, R_JOINTS, R_FIELDS, R_BODY, R_CONFIG, R_SUMMARY, R_N };
static const char *const run_files[R_N] = {"head.csv",   "torque.csv",  "joints.csv",
                                           "fields.csv", "body.csv",    "config.yaml",
                                           "summary.json"};

/* body.csv: one row per body, its span, rigid mass properties (body frame). */
static void write_bodies(const an_chain *ch, FILE *f) {
  fprintf(f, "body,X,length,mass,cx,cy,cz,I1,I2,I3\n");
  for (int j = 0; j <= ch->n; j++) {
    double m, c[3], I[3];
    an_chain_body(ch, j, &m, c, I);
    fprintf(f, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", j, ch->X[j],
            ch->len[j], m, c[0], c[1], c[2], I[0], I[1], I[2]);
  }
}

/* Set cd to be driven by a new PD law of cfg (body.pd_gains, feedforward,
 * passive), or leave it prescribed under control gait; -1 when out of memory. */
static int setup_control(const an_config *cfg, an_chain *ch, an_chain_data *cd,
                         an_chain_pd **pd) {
  *pd = NULL;
  ch->stiffness = cfg->body.stiffness;
  ch->damping = cfg->body.damping;
  if (cfg->body.control != 1) return 0;
  *pd = an_chain_pd_create(ch, cd, cfg->body.pd_gains[0], cfg->body.pd_gains[1],
                           cfg->body.feedforward);
  if (!*pd) return -1;
  for (int i = 0; i < cfg->body.npassive; i++) {
    int j = (int)cfg->body.passive[i];
    if (j >= 1 && j <= ch->n) (*pd)->passive[j] = 1;
  }
  cd->mode = AN_CHAIN_TORQUE;
  cd->torque_fn = an_chain_torque_pd;
  cd->torque_user = *pd;
  return 0;
}

/* One sample: head.csv, torque.csv and joints.csv rows; fields.csv when snap. */
static void chain_sample(const an_chain *ch, const an_chain_data *cd, FILE **f, int snap) {
  double P[3], H[3];
  an_chain_momentum(ch, cd, P, H);
  fprintf(f[R_HEAD], "%.17g", cd->t);
  const double *v[6] = {cd->r_o, cd->q_o, cd->v_o, cd->w_o, P, H};
  for (int i = 0; i < 6; i++)
    for (int k = 0; k < (i == 1 ? 4 : 3); k++) fprintf(f[R_HEAD], ",%.17g", v[i][k]);
  fputc('\n', f[R_HEAD]);
  for (int j = 1; j <= ch->n; j++) {
    fprintf(f[R_TORQUE], "%.17g,%.17g", cd->t, ch->X[j]);
    for (int k = 0; k < 3; k++) fprintf(f[R_TORQUE], ",%.17g", cd->Mj[3 * j + k]);
    for (int k = 0; k < 3; k++) fprintf(f[R_TORQUE], ",%.17g", cd->nj[3 * j + k]);
    fprintf(f[R_TORQUE], ",%d\n", j);
    fprintf(f[R_JOINTS], "%.17g,%d,%.17g", cd->t, j, ch->X[j]);
    for (int k = 0; k < 4; k++) fprintf(f[R_JOINTS], ",%.17g", cd->q[4 * j + k]);
    const double *u[3] = {cd->nu + 3 * j, cd->nud + 3 * j, cd->tau + 3 * j};
    for (int i = 0; i < 3; i++)
      for (int k = 0; k < 3; k++) fprintf(f[R_JOINTS], ",%.17g", u[i][k]);
    fputc('\n', f[R_JOINTS]);
  }
  if (!snap) return;
  for (int j = 0; j <= ch->n; j++) {
    double q[4], ve[3], we[3];
    const double *R = cd->R + 9 * j;
    an_mat2quat(R, q);
    an_mulv(R, cd->v + 3 * j, ve);
    an_mulv(R, cd->w + 3 * j, we);
    fprintf(f[R_FIELDS], "%.17g,%.17g", cd->t, ch->X[j]);
    static const double zero[3] = {0, 0, 0}; /* no joint at the nose */
    const double *x[6] = {cd->r + 3 * j, q, ve, we, j ? cd->nj + 3 * j : zero,
                          j ? cd->Mj + 3 * j : zero};
    for (int i = 0; i < 6; i++)
      for (int k = 0; k < (i == 1 ? 4 : 3); k++) fprintf(f[R_FIELDS], ",%.17g", x[i][k]);
    fprintf(f[R_FIELDS], ",%d\n", j);
  }
}

/* Run the discrete robot of cfg and write its files into dir.  Returns 0,
 * 1 on a numerical failure (files kept, summary says it), 2 on bad input or
 * I/O error (message in err). */
int an_chain_run_files(const an_config *cfg, const char *dir, int quiet, char *err,
                       size_t errlen) {
  if (mkdir(dir, 0777) && errno != EEXIST) {
    snprintf(err, errlen, "%s: %s", dir, strerror(errno));
    return 2;
  }
  an_chain *ch = an_chain_create(cfg, cfg->body.vertebrae, (an_joint_kind)cfg->body.joint, err,
                                 errlen);
  if (!ch) return 2;
  an_chain_data *cd = an_chain_data_create(ch);
  FILE *f[R_N] = {NULL};
  char path[AN_PATH + 64];
  int rc = 0;
  for (int i = 0; i < R_N && cd; i++) {
    snprintf(path, sizeof path, "%s/%s", dir, run_files[i]);
    if (!(f[i] = fopen(path, "w"))) {
      snprintf(err, errlen, "%s: %s", path, strerror(errno));
      rc = 2;
      break;
    }
  }
  an_chain_pd *pd = NULL;
  if (!cd || setup_control(cfg, ch, cd, &pd)) {
    snprintf(err, errlen, "out of memory");
    rc = 2;
  }
  const an_config *c = &ch->m->cfg;
  an_status st = AN_OK;
  if (rc == 0) {
    fprintf(f[R_HEAD], "t,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,Px,Py,Pz,Hx,Hy,Hz\n");
    fprintf(f[R_TORQUE], "t,X,M1,M2,M3,n1,n2,n3,joint\n");
    fprintf(f[R_JOINTS], "t,joint,X,q0,q1,q2,q3,nu1,nu2,nu3,nud1,nud2,nud3,tau1,tau2,tau3\n");
    fprintf(f[R_FIELDS], "t,X,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,n1,n2,n3,M1,M2,M3,body\n");
    write_bodies(ch, f[R_BODY]);
    if (an_config_write_yaml(cfg, f[R_CONFIG])) {
      snprintf(err, errlen, "%s/config.yaml: write error", dir);
      rc = 2;
    }
  }
  if (rc == 0) {
    an_chain_reset(ch, cd);
    double dt = c->numerics.dt, T = c->numerics.t_end, every = c->output.every;
    int nsteps = (int)ceil(T / dt - 1e-9), isnap = 0, next_sample = 1;
    double ts = every;
    while (isnap < c->output.nsnapshots && c->output.snapshots[isnap] < 1e-12) isnap++;
    chain_sample(ch, cd, f, isnap > 0);
    for (int k = 1; k <= nsteps && st == AN_OK; k++) {
      double h = fmin(dt, T - cd->t);
      st = an_chain_step(ch, cd, h);
      if (st != AN_OK) break;
      if (fabs(cd->t - k * dt) < 1e-9 * dt) cd->t = k * dt; /* no drift of the clock */
      int snap = 0;
      while (isnap < c->output.nsnapshots && c->output.snapshots[isnap] <= cd->t + 1e-9 * dt) {
        snap = 1;
        isnap++;
      }
      if (cd->t >= ts - 1e-9 * dt || snap || k == nsteps) {
        chain_sample(ch, cd, f, snap);
        while (ts <= cd->t + 1e-9 * dt) ts = every * ++next_sample;
      }
    }
    fprintf(f[R_SUMMARY],
            "{\n  \"status\": \"%s\",\n  \"discretization\": \"discrete\",\n  \"joints\": %d,\n"
            "  \"joint\": \"%s\",\n  \"control\": \"%s\",\n  \"mass\": %.17g,\n  \"t_end\": %.17g,\n  \"steps\": %d,\n"
            "  \"final_position\": [%.17g, %.17g, %.17g]\n}\n",
            st == AN_OK ? "ok" : an_status_text(st), ch->n,
            ch->joint == AN_JOINT_SPHERICAL ? "spherical"
            : ch->joint == AN_JOINT_UNIVERSAL ? "universal" : "revolute",
            cfg->body.control == 1 ? "pd" : "gait", ch->total_mass, cd->t, cd->nstep, cd->r_o[0], cd->r_o[1], cd->r_o[2]);
    if (!quiet)
      printf("anguilla: discrete robot, %d %s joints -> %s/\n  simulated        %g s, %d steps\n"
             "  mass             %.4g kg, %d bodies\n  final position   (%.6g, %.6g, %.6g) m\n",
             ch->n, ch->joint == AN_JOINT_SPHERICAL ? "spherical"
                    : ch->joint == AN_JOINT_UNIVERSAL ? "universal" : "revolute",
             dir, cd->t, cd->nstep, ch->total_mass, ch->n + 1, cd->r_o[0], cd->r_o[1],
             cd->r_o[2]);
    if (st != AN_OK) rc = 1;
  }
  for (int i = 0; i < R_N; i++)
    if (f[i] && fclose(f[i]) && rc == 0) {
      snprintf(err, errlen, "%s/%s: write error", dir, run_files[i]);
      rc = 2;
    }
  an_chain_pd_free(pd);
  an_chain_data_free(cd);
  an_chain_free(ch);
  return rc;
}

/* Output files of a run (README "Files"): CSV with a header row, the resolved
 * configuration and a JSON summary.  Every file is written under a hidden
 * temporary name and renamed into place when complete. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "engine.h"

enum { F_HEAD, F_FIELDS, F_TORQUE, F_NSTREAM };
static const char *stream_name[F_NSTREAM] = {"head.csv", "fields.csv", "torque.csv"};

struct an_output {
  char dir[4096];
  FILE *f[F_NSTREAM];
  double cf_max, cm_max;      /* largest tail residuals seen */
  int nsamp, cap;             /* head history for the mean velocity */
  double *hist;               /* cap x 7: t, r_o, v_o */
  an_metrics *metrics;        /* swimming metrics (metrics.c) */
  int failed;                 /* a write failed */
};

/* Path dir/name, or dir/.name.tmp when tmp is set. */
static void path_of(const an_output *o, const char *name, int tmp, char *buf, size_t n) {
  if (tmp) snprintf(buf, n, "%s/.%s.tmp", o->dir, name);
  else snprintf(buf, n, "%s/%s", o->dir, name);
}

/* Create directory dir and its parents (mkdir -p). */
static int mkdirs(const char *dir) {
  char buf[4096];
  snprintf(buf, sizeof buf, "%s", dir);
  for (char *p = buf + 1; *p; p++) {
    if (*p != '/') continue;
    *p = 0;
    if (mkdir(buf, 0777) && errno != EEXIST) return -1;
    *p = '/';
  }
  if (mkdir(buf, 0777) && errno != EEXIST) return -1;
  struct stat st;
  return stat(buf, &st) == 0 && S_ISDIR(st.st_mode) ? 0 : -1;
}

/* Print n doubles with full precision, comma separated, after a comma. */
static void put(FILE *f, const double *x, int n) {
  for (int k = 0; k < n; k++) fprintf(f, ",%.17g", x[k]);
}

/* Open the streaming files and write their header rows. */
an_output *an_output_open(const an_model *m, const char *dir, char *err, size_t errlen) {
  an_output *o = calloc(1, sizeof *o);
  if (!o) { snprintf(err, errlen, "out of memory"); return NULL; }
  snprintf(o->dir, sizeof o->dir, "%s", dir);
  if (mkdirs(dir)) {
    snprintf(err, errlen, "%s: cannot create the output directory: %s", dir, strerror(errno));
    free(o);
    return NULL;
  }
  const an_config *c = &m->cfg;
  o->cap = (int)(c->numerics.t_end / c->output.every) + 2 + c->output.nsnapshots;
  o->hist = malloc(sizeof(double) * 7 * (size_t)o->cap);
  o->metrics = an_metrics_create(m);
  for (int k = 0; k < F_NSTREAM; k++) {
    char p[4200];
    path_of(o, stream_name[k], 1, p, sizeof p);
    o->f[k] = fopen(p, "w");
    if (!o->f[k] || !o->hist || !o->metrics) {
      snprintf(err, errlen, "%s: cannot write: %s", p, strerror(errno));
      for (int j = 0; j <= k; j++)
        if (o->f[j]) { fclose(o->f[j]); path_of(o, stream_name[j], 1, p, sizeof p); remove(p); }
      free(o->hist);
      an_metrics_free(o->metrics);
      free(o);
      return NULL;
    }
  }
  fprintf(o->f[F_HEAD], "t,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,Px,Py,Pz,Hx,Hy,Hz,"
                        "ax,ay,az,dwx,dwy,dwz,closure_force,closure_torque\n");
  fprintf(o->f[F_FIELDS], "t,X,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,n1,n2,n3,M1,M2,M3,"
                          "K1,K2,K3\n");
  fprintf(o->f[F_TORQUE], "t,X,M1,M2,M3,n1,n2,n3,probe\n");
  return o;
}

/* Rows of the current state (after an_fields). */
int an_output_sample(an_output *o, const an_model *m, an_data *d, int sample, int snapshot) {
  const an_config *c = &m->cfg;
  if (sample) {
    double P[3], H[3];
    an_momentum(m, d, P, H);
    FILE *f = o->f[F_HEAD];
    fprintf(f, "%.17g", d->t);
    put(f, d->r_o, 3);
    put(f, d->q_o, 4);
    put(f, d->v_o, 3);
    put(f, d->w_o, 3);
    put(f, P, 3);
    put(f, H, 3);
    put(f, d->a_o, 3);
    put(f, d->dw_o, 3);
    put(f, &d->closure_force, 1);
    put(f, &d->closure_torque, 1);
    fputc('\n', f);
    for (int k = 0; k < c->output.nprobes; k++) {
      double n[3], M[3], X = c->output.probes[k];
      an_probe(m, d, X, n, M);
      fprintf(o->f[F_TORQUE], "%.17g,%.17g", d->t, X);
      put(o->f[F_TORQUE], M, 3);
      put(o->f[F_TORQUE], n, 3);
      fprintf(o->f[F_TORQUE], ",%d\n", k);
    }
    if (d->closure_force > o->cf_max) o->cf_max = d->closure_force;
    if (d->closure_torque > o->cm_max) o->cm_max = d->closure_torque;
    if (o->nsamp < o->cap) {
      double *h = o->hist + 7 * o->nsamp++;
      h[0] = d->t;
      memcpy(h + 1, d->r_o, 3 * sizeof(double));
      memcpy(h + 4, d->v_o, 3 * sizeof(double));
    }
    an_metrics_sample(o->metrics, m, d);
  }
  if (snapshot) {
    FILE *f = o->f[F_FIELDS];
    for (int i = 0; i < m->nnode; i++) {
      double K[3], Kd[3], Kdd[3], X = m->X[2 * i];
      an_gait_point(m, d->work, 2 * i, d->t, K, Kd, Kdd);
      fprintf(f, "%.17g,%.17g", d->t, X);
      put(f, d->r + 3 * i, 3);
      put(f, d->q + 4 * i, 4);
      put(f, d->rdot + 3 * i, 3);
      put(f, d->omega + 3 * i, 3);
      put(f, d->n + 3 * i, 3);
      put(f, d->M + 3 * i, 3);
      put(f, K, 3);
      fputc('\n', f);
    }
  }
  for (int k = 0; k < F_NSTREAM; k++)
    if (ferror(o->f[k])) o->failed = 1;
  return o->failed ? -1 : 0;
}

/* Head position at time t from the history (cubic Hermite with the velocities). */
static void history_position(const an_output *o, double t, double r[3]) {
  int i = 0;
  while (i + 2 < o->nsamp && o->hist[7 * (i + 1)] <= t) i++;
  const double *a = o->hist + 7 * i, *b = a + 7;
  if (o->nsamp < 2) { memcpy(r, a + 1, 3 * sizeof(double)); return; }
  double h = b[0] - a[0], s = h > 0 ? (t - a[0]) / h : 0;
  double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
  double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
  for (int k = 0; k < 3; k++)
    r[k] = h00 * a[1 + k] + h10 * h * a[4 + k] + h01 * b[1 + k] + h11 * h * b[4 + k];
}

/* Largest residuals and the mean velocity over the last gait period. */
void an_output_metrics(const an_output *o, const an_model *m, double *closure_force,
                       double *closure_torque, double mean_velocity[3]) {
  *closure_force = o->cf_max;
  *closure_torque = o->cm_max;
  mean_velocity[0] = mean_velocity[1] = mean_velocity[2] = 0;
  if (o->nsamp < 2) return;
  const double *last = o->hist + 7 * (o->nsamp - 1);
  double t1 = last[0], t0 = t1 - m->cfg.gait.period;
  if (t0 < o->hist[0]) t0 = o->hist[0];
  if (!(t1 > t0)) return;
  double r0[3];
  history_position(o, t0, r0);
  for (int k = 0; k < 3; k++) mean_velocity[k] = (last[1 + k] - r0[k]) / (t1 - t0);
}

/* The run's swimming metrics accumulator. */
const an_metrics *an_output_swim_metrics(const an_output *o) { return o->metrics; }

/* Text of an an_status. */
const char *an_status_text(an_status st) {
  switch (st) {
  case AN_OK: return "ok";
  case AN_ERR_NAN: return "NaN or Inf in the state";
  case AN_ERR_SINGULAR: return "head inertia not positive definite";
  case AN_ERR_STEP: return "step size underflow";
  }
  return "unknown";
}

/* JSON string with quotes and backslashes escaped. */
static void put_json_string(FILE *f, const char *s) {
  fputc('"', f);
  for (; *s; s++) {
    if (*s == '"' || *s == '\\') fputc('\\', f);
    if ((unsigned char)*s < 0x20) { fprintf(f, "\\u%04x", *s); continue; }
    fputc(*s, f);
  }
  fputc('"', f);
}

/* body.csv: the sections and fluid coefficients at the nodes. */
static void write_body(FILE *f, const an_model *m) {
  fprintf(f, "X,b,c,rhoA,rhoJ1,rhoJ2,rhoJ3,Cld1,Cld2,Cld3,Clm2,Clm3,Cad1,Cam1\n");
  for (int i = 0; i < m->nnode; i++) {
    int p = 2 * i;
    fprintf(f, "%.17g", m->X[p]);
    put(f, m->b + p, 1);
    put(f, m->c + p, 1);
    put(f, m->rhoA + p, 1);
    put(f, m->rhoJ + 3 * p, 3);
    put(f, m->Cld + 3 * p, 3);
    put(f, m->Clm + 2 * p, 2);
    put(f, m->Cad1 + p, 1);
    put(f, m->Cam1 + p, 1);
    fputc('\n', f);
  }
}

/* summary.json. */
static void write_summary(FILE *f, const an_output *o, const an_model *m, const an_data *d,
                          const char *status, double wall) {
  double cf, cm, mv[3];
  an_output_metrics(o, m, &cf, &cm, mv);
  fprintf(f, "{\n  \"status\": ");
  put_json_string(f, status);
  fprintf(f, ",\n  \"version\": \"%s\",\n", AN_VERSION);
  fprintf(f, "  \"t_end\": %.17g,\n  \"t_end_requested\": %.17g,\n", d->t, m->cfg.numerics.t_end);
  fprintf(f, "  \"nodes\": %d,\n  \"steps\": %d,\n", m->nnode, d->nstep);
  fprintf(f, "  \"mass\": %.17g,\n", m->mass);
  fprintf(f, "  \"closure_force\": %.17g,\n  \"closure_torque\": %.17g,\n", cf, cm);
  fprintf(f, "  \"mean_velocity\": [%.17g, %.17g, %.17g],\n", mv[0], mv[1], mv[2]);
  fprintf(f, "  \"mean_speed\": %.17g,\n", an_norm(mv));
  fprintf(f, "  \"final_position\": [%.17g, %.17g, %.17g],\n", d->r_o[0], d->r_o[1], d->r_o[2]);
  fprintf(f, "  \"final_orientation\": [%.17g, %.17g, %.17g, %.17g],\n", d->q_o[0], d->q_o[1],
          d->q_o[2], d->q_o[3]);
  an_metrics_result mr;
  an_metrics_finish(o->metrics, &mr);
  an_metrics_write_json(&mr, f);
  fprintf(f, ",\n");
  fprintf(f, "  \"wall_seconds\": %.6g,\n", wall);
  fprintf(f, "  \"real_time_factor\": %.6g\n}\n", wall > 0 ? d->t / wall : 0.0);
}

/* Write one whole file under its temporary name, then rename it. */
static int write_whole(an_output *o, const char *name, const an_model *m, const an_data *d,
                       const char *status, double wall, char *err, size_t errlen) {
  char tmp[4200], fin[4200];
  path_of(o, name, 1, tmp, sizeof tmp);
  path_of(o, name, 0, fin, sizeof fin);
  FILE *f = fopen(tmp, "w");
  if (!f) { snprintf(err, errlen, "%s: cannot write: %s", tmp, strerror(errno)); return -1; }
  int rc = 0;
  if (!strcmp(name, "body.csv")) write_body(f, m);
  else if (!strcmp(name, "config.yaml")) rc = an_config_write_yaml(&m->cfg, f);
  else write_summary(f, o, m, d, status, wall);
  if (ferror(f)) rc = -1;
  if (fclose(f)) rc = -1;
  if (rc || rename(tmp, fin)) {
    snprintf(err, errlen, "%s: cannot write: %s", fin, strerror(errno));
    remove(tmp);
    return -1;
  }
  return 0;
}

/* Close the streams, write the whole files, rename everything into place. */
int an_output_close(an_output *o, const an_model *m, const an_data *d, const char *status,
                    double wall_seconds, char *err, size_t errlen) {
  int rc = o->failed ? -1 : 0;
  if (rc) snprintf(err, errlen, "%s: a write failed", o->dir);
  for (int k = 0; k < F_NSTREAM; k++) {
    char tmp[4200], fin[4200];
    path_of(o, stream_name[k], 1, tmp, sizeof tmp);
    path_of(o, stream_name[k], 0, fin, sizeof fin);
    if (fclose(o->f[k]) || rename(tmp, fin)) {
      if (!rc) snprintf(err, errlen, "%s: cannot write: %s", fin, strerror(errno));
      rc = -1;
    }
  }
  const char *whole[3] = {"body.csv", "config.yaml", "summary.json"};
  for (int k = 0; k < 3 && !rc; k++)
    rc = write_whole(o, whole[k], m, d, status, wall_seconds, err, errlen);
  free(o->hist);
  an_metrics_free(o->metrics);
  free(o);
  return rc;
}

/* Swimming metrics of a run (docs/model.md "Swimming metrics"): speed,
 * drift, heading, turning radius, depth, power and energy of the control
 * torques, torque peaks and RMS, tail residuals.  One accumulator per run,
 * fed at every output sample after an_fields, its memory sized at creation. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine.h"

/* Columns of one history row. */
enum { H_T = 0, H_R = 1, H_V = 4, H_P = 7, H_S = 8, H_F = 11, H_L = 14, H_W = 17, H_N = 18 };

struct an_metrics {
  int cap, n;        /* history rows allocated, stored */
  int nseen;         /* samples seen (stored or not) */
  int stride;        /* rows kept: one sample in stride (doubles when the history is full) */
  int prov;          /* the last row is the newest sample, not one of those kept */
  double *h;         /* cap x H_N: t, r_o, v_o, power, (1/L) int M_k^2 dX, (1/L) int n_k^2 dX,
                      * the trailing-edge force F_L, the wake power */
  double T, t_ramp, L, mass;
  double h0[3];      /* horizontal heading at the first sample (unit, or 0) */
  double M_peak[3], M_peak_X[3], M_peak_t[3];
  double F_peak[3], F_peak_X[3], F_peak_t[3]; /* the actuated forces n_1..n_nforce */
  int nforce;
  double P_peak, P_peak_t;
  double cf, cf_t, cm, cm_t;
  int wake;          /* the samples carry the wake (fluid.model lighthill) */
  double current[3]; /* the water's current (with the wake) */
};

/* An empty accumulator for runs of model m (the history grows as needed). */
an_metrics *an_metrics_create(const an_model *m) {
  an_metrics *a = an_metrics_create_for(m->cfg.gait.period, m->cfg.gait.t_ramp, m->L, m->mass);
  return a;
}

/* An empty accumulator for a body of length L and mass, gait period T, ramp t_ramp. */
an_metrics *an_metrics_create_for(double T, double t_ramp, double L, double mass) {
  an_metrics *a = calloc(1, sizeof *a);
  if (!a) return NULL;
  a->cap = 256;
  a->h = malloc(sizeof(double) * H_N * (size_t)a->cap);
  if (!a->h) { free(a); return NULL; }
  for (int k = 0; k < 3; k++) a->M_peak[k] = a->F_peak[k] = -1;
  a->T = T;
  a->t_ramp = t_ramp;
  a->L = L;
  a->mass = mass;
  a->stride = 1;
  return a;
}

/* Release the accumulator. */
void an_metrics_free(an_metrics *a) {
  if (!a) return;
  free(a->h);
  free(a);
}

/* Record one sample of the continuous body (after an_fields). */
void an_metrics_sample(an_metrics *a, const an_model *m, const an_data *d) {
  an_kinematics_kind kin = m->cfg.body.kinematics;
  an_metrics_point p = {d->t, {0}, {0}, {0}, d->power, m->nnode, 2, m->X, d->M,
                        d->closure_force, d->closure_torque, d->n,
                        kin == AN_KIN_REISSNER ? 3 : kin == AN_KIN_EXTENSIBLE ? 1 : 0,
                        0, {0}, NAN, {0}};
  memcpy(p.r_o, d->r_o, sizeof p.r_o);
  memcpy(p.v_o, d->v_o, sizeof p.v_o);
  memcpy(p.q_o, d->q_o, sizeof p.q_o);
  if (m->cfg.fluid.model == AN_FLUID_LIGHTHILL) { /* the wake model */
    p.wake = 1;
    memcpy(p.tail_force, d->tail_force, sizeof p.tail_force);
    p.wake_power = d->wake_power;
    memcpy(p.current, m->cfg.fluid.current, sizeof p.current);
  }
  an_metrics_add(a, &p);
}

/* Room for one more history row: grow, or when the history is at its
 * largest, keep every other row (and the newest), so that the series then
 * holds one sample in 2 stride. */
static int history_room(an_metrics *a) {
  if (a->n < a->cap) return 1;
  if (a->cap < AN_METRICS_MAX_ROWS) {
    size_t cap = (size_t)a->cap * 2;
    double *h = realloc(a->h, sizeof(double) * H_N * cap);
    if (h) { a->h = h; a->cap = (int)cap; return 1; }
  }
  int nc = a->n - a->prov, j = 0; /* rows kept so far, the newest apart */
  double tail[H_N];
  int has_tail = a->prov || (nc - 1) % 2 == 1; /* the newest would be dropped */
  memcpy(tail, a->h + H_N * (a->n - 1), sizeof tail);
  for (int i = 0; i < nc; i += 2, j++)
    if (i != j) memcpy(a->h + H_N * j, a->h + H_N * i, sizeof tail);
  if (has_tail) memcpy(a->h + H_N * j++, tail, sizeof tail);
  a->prov = has_tail;
  a->n = j;
  a->stride *= 2;
  return a->n < a->cap;
}

/* Peaks (value, X, t) of |V_k|, k < nk, over the nodes of sample pt (V nM x 3)
 * and S_k = int V_k^2 dX (trapezoid on the node values). */
static void field_peaks(const an_metrics_point *pt, const double *V, int nk, double *peak,
                        double *pX, double *pT, double S[3]) {
  const double *X = pt->X;
  for (int i = 0; i < pt->nM; i++) {
    const double *M = V + 3 * i;
    double Xi = X[(size_t)pt->Xstride * i];
    for (int k = 0; k < nk; k++)
      if (fabs(M[k]) > peak[k]) {
        peak[k] = fabs(M[k]);
        pX[k] = Xi;
        pT[k] = pt->t;
      }
    if (i + 1 < pt->nM) { /* trapezoid in X on the node values */
      const double *M1 = M + 3, h = X[(size_t)pt->Xstride * (i + 1)] - Xi;
      for (int k = 0; k < nk; k++) S[k] += 0.5 * h * (M[k] * M[k] + M1[k] * M1[k]);
    }
  }
}

/* Record one sample: peaks and running sums now, the time series row once in
 * stride samples (always the latest: a row that was not kept is replaced). */
void an_metrics_add(an_metrics *a, const an_metrics_point *pt) {
  double S[3] = {0, 0, 0}, F[3] = {0, 0, 0};
  field_peaks(pt, pt->M, 3, a->M_peak, a->M_peak_X, a->M_peak_t, S);
  if (pt->n && pt->nforce > 0) {
    a->nforce = pt->nforce > 3 ? 3 : pt->nforce;
    field_peaks(pt, pt->n, a->nforce, a->F_peak, a->F_peak_X, a->F_peak_t, F);
  }
  if (a->nseen == 0 || pt->power > a->P_peak) { a->P_peak = pt->power; a->P_peak_t = pt->t; }
  if (a->nseen == 0 || pt->closure_force > a->cf) { a->cf = pt->closure_force; a->cf_t = pt->t; }
  if (a->nseen == 0 || pt->closure_torque > a->cm) { a->cm = pt->closure_torque; a->cm_t = pt->t; }
  if (a->nseen == 0) { /* initial heading: the head's forward axis -t1, horizontal part */
    double R[9], t1[3];
    an_quat2mat(pt->q_o, R);
    an_col1(R, t1);
    double hn = hypot(t1[0], t1[1]);
    a->h0[0] = hn > 1e-9 ? -t1[0] / hn : 0;
    a->h0[1] = hn > 1e-9 ? -t1[1] / hn : 0;
    a->h0[2] = 0;
    a->wake = pt->wake;
    memcpy(a->current, pt->current, sizeof a->current);
  }
  a->nseen++;
  double *row;
  if (a->n > 0 && pt->t <= a->h[H_N * (a->n - 1)]) row = a->h + H_N * (a->n - 1); /* same time */
  else {
    if (!a->prov && !history_room(a)) return;
    row = a->prov ? a->h + H_N * (a->n - 1) : a->h + H_N * a->n++; /* the newest replaces the newest */
  }
  a->prov = (a->nseen - 1) % a->stride != 0;
  row[H_T] = pt->t;
  memcpy(row + H_R, pt->r_o, 3 * sizeof(double));
  memcpy(row + H_V, pt->v_o, 3 * sizeof(double));
  row[H_P] = pt->power;
  for (int k = 0; k < 3; k++) row[H_S + k] = a->L > 0 ? S[k] / a->L : 0;
  for (int k = 0; k < 3; k++) row[H_F + k] = a->L > 0 ? F[k] / a->L : 0;
  for (int k = 0; k < 3; k++) row[H_L + k] = a->wake ? pt->tail_force[k] : 0;
  row[H_W] = a->wake ? pt->wake_power : 0;
}

/* Index i of the history segment [t_i, t_i+1] that holds t (n >= 2). */
static int segment(const an_metrics *a, double t) {
  int lo = 0, hi = a->n - 1;
  while (hi - lo > 1) {
    int mid = (lo + hi) / 2;
    if (a->h[H_N * mid] <= t) lo = mid; else hi = mid;
  }
  return lo;
}

/* Head position at t: cubic Hermite on the sampled positions and velocities. */
static void position_at(const an_metrics *a, double t, double r[3]) {
  const double *p = a->h + H_N * segment(a, t), *q = p + H_N;
  double h = q[H_T] - p[H_T], s = h > 0 ? (t - p[H_T]) / h : 0;
  double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
  double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
  for (int k = 0; k < 3; k++)
    r[k] = h00 * p[H_R + k] + h10 * h * p[H_V + k] + h01 * q[H_R + k] + h11 * h * q[H_V + k];
}

/* Integral over [t0, t1] of the piecewise-linear interpolant of column col
 * (the trapezoid rule), and in *pos that of its positive part. */
static double integral(const an_metrics *a, int col, double t0, double t1, double *pos) {
  double sum = 0, sp = 0;
  for (int i = segment(a, t0); i + 1 < a->n; i++) {
    const double *p = a->h + H_N * i, *q = p + H_N;
    double ta = p[H_T], tb = q[H_T];
    if (ta >= t1) break;
    double u = fmax(ta, t0), w = fmin(tb, t1), h = tb - ta;
    if (!(w > u) || !(h > 0)) continue;
    double fu = p[col] + (q[col] - p[col]) * (u - ta) / h;
    double fw = p[col] + (q[col] - p[col]) * (w - ta) / h;
    sum += 0.5 * (w - u) * (fu + fw);
    if (fu >= 0 && fw >= 0) sp += 0.5 * (w - u) * (fu + fw);
    else if (fu > 0 || fw > 0) { /* one sign change: the positive triangle */
      double fp = fmax(fu, fw);
      sp += 0.5 * (w - u) * fp * fp / (fabs(fu) + fabs(fw));
    }
  }
  if (pos) *pos = sp;
  return sum;
}

/* Head position j = 0..np of the once-per-period points t1 - (np - j) T, the
 * first clipped to the window start w0. */
static void period_point(const an_metrics *a, int j, int np, double w0, double t1,
                         double p[3]) {
  if (j == np) memcpy(p, a->h + H_N * (a->n - 1) + H_R, 3 * sizeof(double));
  else position_at(a, j == 0 ? w0 : t1 - (np - j) * a->T, p);
}

/* Least-squares circle (Kasa) through the horizontal once-per-period points;
 * the radius, or NAN when they are collinear. */
static double circle_fit(const an_metrics *a, int np, double w0, double t1, double c[2]) {
  double mx = 0, my = 0, p[3];
  int n = np + 1;
  for (int j = 0; j < n; j++) {
    period_point(a, j, np, w0, t1, p);
    mx += p[0];
    my += p[1];
  }
  mx /= n;
  my /= n;
  double suu = 0, svv = 0, suv = 0, suuu = 0, svvv = 0, suvv = 0, svuu = 0;
  for (int j = 0; j < n; j++) {
    period_point(a, j, np, w0, t1, p);
    double u = p[0] - mx, v = p[1] - my;
    suu += u * u; svv += v * v; suv += u * v;
    suuu += u * u * u; svvv += v * v * v; suvv += u * v * v; svuu += v * u * u;
  }
  double det = suu * svv - suv * suv;
  if (!(det > 1e-12 * (suu + svv) * (suu + svv))) return NAN;
  double bu = 0.5 * (suuu + suvv), bv = 0.5 * (svvv + svuu);
  double uc = (svv * bu - suv * bv) / det, vc = (suu * bv - suv * bu) / det;
  c[0] = mx + uc;
  c[1] = my + vc;
  return sqrt(uc * uc + vc * vc + (suu + svv) / n);
}

/* The wake power, the thrust and its power, and the Froude efficiency over
 * the window [w0, t1] of np periods (docs/model.md "Wake power and Froude
 * efficiency"): per period j, the mean trailing-edge force <F_L>_j and the
 * chord velocity U_j of the head relative to the water, T U = sum_j <F_L>_j .
 * U_j dt_j / (t1 - w0). */
static void wake_energy(const an_metrics *a, int np, double w0, double t1, an_metrics_result *r) {
  double Pu = 0, Th = 0, prev[3], tp = w0;
  position_at(a, w0, prev);
  for (int j = 1; j <= np; j++) {
    double p[3], U[3], F[3], tj = j == np ? t1 : t1 - (np - j) * a->T, dt = tj - tp;
    period_point(a, j, np, w0, t1, p);
    for (int k = 0; k < 3; k++) {
      F[k] = integral(a, H_L + k, tp, tj, NULL) / dt;
      U[k] = (p[k] - prev[k]) / dt - a->current[k];
    }
    double u = an_norm(U), P = an_dot(F, U);
    Pu += P * dt;
    Th += u > 0 ? P / u * dt : NAN;
    memcpy(prev, p, sizeof prev);
    tp = tj;
  }
  double Pw = integral(a, H_W, w0, t1, NULL) / (t1 - w0);
  r->wake_power_mean = Pw;
  r->thrust_mean = Th / (t1 - w0);
  r->thrust_power_mean = Pu / (t1 - w0);
  if (r->thrust_power_mean > 0 && Pw >= 0)
    r->froude_efficiency = r->thrust_power_mean / (r->thrust_power_mean + Pw);
}

/* The metrics of the samples recorded so far. */
void an_metrics_finish(const an_metrics *a, an_metrics_result *r) {
  memset(r, 0, sizeof *r);
  double *nan_fields[] = {&r->t_first, &r->t_last, &r->window[0], &r->window[1], &r->speed,
                          &r->speed_bl, &r->forward[0], &r->forward[1], &r->forward[2],
                          &r->distance, &r->path_speed, &r->lateral_drift, &r->heading_change,
                          &r->heading_rate, &r->turning_radius, &r->turning_centre[0],
                          &r->turning_centre[1], &r->depth_change, &r->power_mean,
                          &r->power_mean_run, &r->power_peak, &r->power_peak_t, &r->energy,
                          &r->energy_positive, &r->energy_positive_window,
                          &r->cost_of_transport, &r->closure_force, &r->closure_force_t,
                          &r->closure_torque, &r->closure_torque_t, &r->wake_power_mean,
                          &r->thrust_mean, &r->thrust_power_mean, &r->froude_efficiency};
  for (size_t k = 0; k < sizeof nan_fields / sizeof nan_fields[0]; k++) *nan_fields[k] = NAN;
  for (int k = 0; k < 3; k++) r->M_peak[k] = r->M_peak_X[k] = r->M_peak_t[k] = r->M_rms[k] = NAN;
  for (int k = 0; k < 3; k++) r->n_peak[k] = r->n_peak_X[k] = r->n_peak_t[k] = r->n_rms[k] = NAN;
  r->nforce = a->nforce;
  for (int k = 0; k < 3; k++) r->mean_velocity[k] = 0;
  r->nsample = a->nseen;
  if (a->n == 0) return;
  for (int k = 0; k < 3; k++) {
    r->M_peak[k] = a->M_peak[k];
    r->M_peak_X[k] = a->M_peak_X[k];
    r->M_peak_t[k] = a->M_peak_t[k];
  }
  for (int k = 0; k < a->nforce; k++) {
    r->n_peak[k] = a->F_peak[k];
    r->n_peak_X[k] = a->F_peak_X[k];
    r->n_peak_t[k] = a->F_peak_t[k];
  }
  r->power_peak = a->P_peak;
  r->power_peak_t = a->P_peak_t;
  r->closure_force = a->cf;
  r->closure_force_t = a->cf_t;
  r->closure_torque = a->cm;
  r->closure_torque_t = a->cm_t;
  const double *first = a->h, *last = a->h + H_N * (a->n - 1);
  double t0 = first[H_T], t1 = last[H_T], T = a->T;
  r->t_first = t0;
  r->t_last = t1;
  r->depth_change = last[H_R + 2] - first[H_R + 2];
  if (a->h0[0] != 0 || a->h0[1] != 0) /* left of the initial heading: E3 x h0 */
    r->lateral_drift = (last[H_R] - first[H_R]) * -a->h0[1] +
                       (last[H_R + 1] - first[H_R + 1]) * a->h0[0];
  r->energy = r->energy_positive = 0; /* no time elapsed yet */
  if (a->n < 2 || !(t1 > t0)) return;
  double tp = fmax(t1 - T, t0), rp[3]; /* the last period */
  position_at(a, tp, rp);
  for (int k = 0; k < 3; k++) r->mean_velocity[k] = (last[H_R + k] - rp[k]) / (t1 - tp);

  /* the window: whole periods after the ramp, ending at the last sample */
  double start = fmax(a->t_ramp, t0);
  double fit = floor((t1 - start) / T + 1e-9);
  int np = fit < 1 ? 1 : (fit > 1e6 ? 1000000 : (int)fit);
  double w0 = fmax(t1 - np * T, t0);
  r->nperiod = np;
  r->window[0] = w0;
  r->window[1] = t1;
  double rs[3], re[3], D[3];
  position_at(a, w0, rs);
  memcpy(re, last + H_R, sizeof re);
  for (int k = 0; k < 3; k++) D[k] = re[k] - rs[k];
  double dn = an_norm(D);
  r->speed = dn / (t1 - w0);
  r->speed_bl = a->L > 0 ? r->speed / a->L : NAN;
  for (int k = 0; k < 3; k++) r->forward[k] = dn > 0 ? D[k] / dn : NAN;

  /* once per period: path, headings of the chords, the circle */
  double dist = 0, psi0 = NAN, psi = NAN, prev[3];
  int heading_ok = 1;
  memcpy(prev, rs, sizeof prev);
  for (int j = 0; j <= np; j++) {
    double p[3];
    period_point(a, j, np, w0, t1, p);
    if (j == 0) continue;
    double c[3] = {p[0] - prev[0], p[1] - prev[1], p[2] - prev[2]};
    dist += an_norm(c);
    if (hypot(c[0], c[1]) < 1e-12) heading_ok = 0;
    double ang = atan2(c[1], c[0]);
    if (j == 1) psi0 = psi = ang;
    else psi = ang + 2 * M_PI * round((psi - ang) / (2 * M_PI)); /* unwrap */
    memcpy(prev, p, sizeof prev);
  }
  r->distance = dist;
  r->path_speed = dist / (t1 - w0);
  if (heading_ok) {
    r->heading_change = (psi - psi0) * 180 / M_PI;
    if (np >= 2) r->heading_rate = r->heading_change / ((np - 1) * T);
    if (np >= 2 && fabs(r->heading_change) >= AN_METRICS_MIN_TURN)
      r->turning_radius = circle_fit(a, np, w0, t1, r->turning_centre);
    if (isnan(r->turning_radius)) r->turning_centre[0] = r->turning_centre[1] = NAN;
  }

  /* power and energy: trapezoid in time on the samples */
  double pos;
  r->energy = integral(a, H_P, t0, t1, &pos);
  r->energy_positive = pos;
  r->power_mean_run = r->energy / (t1 - t0);
  r->power_mean = integral(a, H_P, w0, t1, &pos) / (t1 - w0);
  r->energy_positive_window = pos;
  if (dist > 0 && a->mass > 0) r->cost_of_transport = pos / (a->mass * 9.81 * dist);
  for (int k = 0; k < 3; k++) {
    double s = integral(a, H_S + k, w0, t1, NULL) / (t1 - w0);
    r->M_rms[k] = sqrt(fmax(s, 0));
  }
  for (int k = 0; k < a->nforce; k++)
    r->n_rms[k] = sqrt(fmax(integral(a, H_F + k, w0, t1, NULL) / (t1 - w0), 0));
  if (a->wake) wake_energy(a, np, w0, t1, r);
}

/* A JSON number at full precision, or null when not finite. */
static void jnum(FILE *f, double x) {
  if (isfinite(x)) fprintf(f, "%.17g", x);
  else fputs("null", f);
}

/* "key": x, with the separator before it. */
static void jkey(FILE *f, const char *ind, const char *key, double x, int comma) {
  fprintf(f, "%s\"%s\": ", ind, key);
  jnum(f, x);
  if (comma) fputs(",\n", f);
}

/* "key": [x0, ..., xn-1], then ",\n". */
static void jvec(FILE *f, const char *ind, const char *key, const double *x, int n) {
  fprintf(f, "%s\"%s\": ", ind, key);
  int ok = 1;
  for (int k = 0; k < n; k++) ok = ok && isfinite(x[k]);
  if (!ok) { fputs("null,\n", f); return; }
  fputc('[', f);
  for (int k = 0; k < n; k++) {
    if (k) fputs(", ", f);
    jnum(f, x[k]);
  }
  fputs("],\n", f);
}

/* The "metrics" member of summary.json. */
void an_metrics_write_json(const an_metrics_result *r, FILE *f) {
  const char *I = "    ";
  fprintf(f, "  \"metrics\": {\n%s\"samples\": %d,\n", I, r->nsample);
  jvec(f, I, "window", r->window, 2);
  fprintf(f, "%s\"periods\": %d,\n", I, r->nperiod);
  jkey(f, I, "forward_speed", r->speed, 1);
  jkey(f, I, "forward_speed_bl", r->speed_bl, 1);
  jvec(f, I, "forward_direction", r->forward, 3);
  jkey(f, I, "distance", r->distance, 1);
  jkey(f, I, "path_speed", r->path_speed, 1);
  jkey(f, I, "lateral_drift", r->lateral_drift, 1);
  jkey(f, I, "heading_change_deg", r->heading_change, 1);
  jkey(f, I, "heading_rate_deg_s", r->heading_rate, 1);
  jkey(f, I, "turning_radius", r->turning_radius, 1);
  fprintf(f, "%s\"turning_radius_method\": \"circle fit to the head positions once per "
             "period\",\n", I);
  jvec(f, I, "turning_centre", r->turning_centre, 2);
  jkey(f, I, "depth_change", r->depth_change, 1);
  jkey(f, I, "power_mean", r->power_mean, 1);
  jkey(f, I, "power_mean_run", r->power_mean_run, 1);
  jkey(f, I, "power_peak", r->power_peak, 1);
  jkey(f, I, "power_peak_t", r->power_peak_t, 1);
  jkey(f, I, "energy", r->energy, 1);
  jkey(f, I, "energy_positive", r->energy_positive, 1);
  jkey(f, I, "energy_positive_window", r->energy_positive_window, 1);
  jkey(f, I, "cost_of_transport", r->cost_of_transport, 1);
  jkey(f, I, "wake_power_mean", r->wake_power_mean, 1);
  jkey(f, I, "thrust_mean", r->thrust_mean, 1);
  jkey(f, I, "thrust_power_mean", r->thrust_power_mean, 1);
  jkey(f, I, "froude_efficiency", r->froude_efficiency, 1);
  fprintf(f, "%s\"torque\": {\n", I);
  for (int k = 0; k < 3; k++) {
    fprintf(f, "%s  \"M%d\": {", I, k + 1);
    jkey(f, "", "peak", r->M_peak[k], 0);
    jkey(f, ", ", "X", r->M_peak_X[k], 0);
    jkey(f, ", ", "t", r->M_peak_t[k], 0);
    jkey(f, ", ", "rms", r->M_rms[k], 0);
    fputs(k < 2 ? "},\n" : "}\n", f);
  }
  fprintf(f, "%s},\n", I);
  if (r->nforce > 0) { /* the actuated forces of body.kinematics extensible, reissner */
    fprintf(f, "%s\"force\": {\n", I);
    for (int k = 0; k < r->nforce; k++) {
      fprintf(f, "%s  \"n%d\": {", I, k + 1);
      jkey(f, "", "peak", r->n_peak[k], 0);
      jkey(f, ", ", "X", r->n_peak_X[k], 0);
      jkey(f, ", ", "t", r->n_peak_t[k], 0);
      jkey(f, ", ", "rms", r->n_rms[k], 0);
      fputs(k < r->nforce - 1 ? "},\n" : "}\n", f);
    }
    fprintf(f, "%s},\n", I);
  }
  fprintf(f, "%s\"closure\": {", I);
  jkey(f, "", "force", r->closure_force, 0);
  jkey(f, ", ", "force_t", r->closure_force_t, 0);
  jkey(f, ", ", "torque", r->closure_torque, 0);
  jkey(f, ", ", "torque_t", r->closure_torque_t, 0);
  fputs("}\n  }", f);
}

/* A number in %.4g, or "-" when not defined, into buf. */
static const char *fmt(char *buf, size_t n, const char *spec, double x) {
  if (isfinite(x)) snprintf(buf, n, spec, x);
  else snprintf(buf, n, "-");
  return buf;
}

/* The table printed at the end of `anguilla run`. */
void an_metrics_print(const an_metrics_result *r, FILE *f) {
  char b[8][48];
  fprintf(f, "  swimming metrics (window: the last %d period%s, t = %s .. %s s; "
             "run: t = %s .. %s s)\n",
          r->nperiod, r->nperiod == 1 ? "" : "s", fmt(b[0], 48, "%.4g", r->window[0]),
          fmt(b[1], 48, "%.4g", r->window[1]), fmt(b[2], 48, "%.4g", r->t_first),
          fmt(b[3], 48, "%.4g", r->t_last));
  fprintf(f, "    forward speed    %s m/s = %s body lengths/s, direction (%s, %s, %s), window\n",
          fmt(b[0], 48, "%.4g", r->speed), fmt(b[1], 48, "%.4g", r->speed_bl),
          fmt(b[2], 48, "%.3f", r->forward[0]), fmt(b[3], 48, "%.3f", r->forward[1]),
          fmt(b[4], 48, "%.3f", r->forward[2]));
  fprintf(f, "    path             %s m at %s m/s (the head once per period), window\n",
          fmt(b[0], 48, "%.4g", r->distance), fmt(b[1], 48, "%.4g", r->path_speed));
  fprintf(f, "    lateral drift    %s m (+ left of the initial heading), run\n",
          fmt(b[0], 48, "%.4g", r->lateral_drift));
  fprintf(f, "    depth change     %s m (+ up), run\n", fmt(b[0], 48, "%.4g", r->depth_change));
  fprintf(f, "    heading change   %s deg (+ anticlockwise from above), %s deg/s, window\n",
          fmt(b[0], 48, "%.4g", r->heading_change), fmt(b[1], 48, "%.4g", r->heading_rate));
  if (isfinite(r->turning_radius))
    fprintf(f, "    turning radius   %.4g m (circle fitted to the head once per period)\n",
            r->turning_radius);
  else
    fprintf(f, "    turning radius   - (heading change below %g deg)\n", AN_METRICS_MIN_TURN);
  fprintf(f, "    power            mean %s W (window), %s W (run); peak %s W at t = %s s\n",
          fmt(b[0], 48, "%.4g", r->power_mean), fmt(b[1], 48, "%.4g", r->power_mean_run),
          fmt(b[2], 48, "%.4g", r->power_peak), fmt(b[3], 48, "%.4g", r->power_peak_t));
  fprintf(f, "    energy           %s J, positive part %s J, run\n",
          fmt(b[0], 48, "%.4g", r->energy), fmt(b[1], 48, "%.4g", r->energy_positive));
  fprintf(f, "    cost of transp.  %s (positive energy / (m g path)), window\n",
          fmt(b[0], 48, "%.4g", r->cost_of_transport));
  if (isfinite(r->wake_power_mean))
    fprintf(f, "    wake             power %s W, thrust %s N, thrust power %s W, Froude "
               "efficiency %s, window\n",
            fmt(b[0], 48, "%.4g", r->wake_power_mean), fmt(b[1], 48, "%.4g", r->thrust_mean),
            fmt(b[2], 48, "%.4g", r->thrust_power_mean),
            fmt(b[3], 48, "%.4g", r->froude_efficiency));
  fprintf(f, "    torque           peak [N m]   at X [m]   at t [s]   rms [N m]   "
             "(peak: run, rms: window)\n");
  for (int k = 0; k < 3; k++)
    fprintf(f, "      M%d             %-12s %-10s %-10s %s\n", k + 1,
            fmt(b[0], 48, "%.4g", r->M_peak[k]), fmt(b[1], 48, "%.4g", r->M_peak_X[k]),
            fmt(b[2], 48, "%.4g", r->M_peak_t[k]), fmt(b[3], 48, "%.4g", r->M_rms[k]));
  if (r->nforce > 0)
    fprintf(f, "    actuated force   peak [N]     at X [m]   at t [s]   rms [N]\n");
  for (int k = 0; k < r->nforce; k++)
    fprintf(f, "      n%d             %-12s %-10s %-10s %s\n", k + 1,
            fmt(b[0], 48, "%.4g", r->n_peak[k]), fmt(b[1], 48, "%.4g", r->n_peak_X[k]),
            fmt(b[2], 48, "%.4g", r->n_peak_t[k]), fmt(b[3], 48, "%.4g", r->n_rms[k]));
  fprintf(f, "    tail residuals   |n(L)|/max|n| %s at t = %s s, |M(L)|/max|M| %s at t = %s s\n",
          fmt(b[0], 48, "%.2e", r->closure_force), fmt(b[1], 48, "%.4g", r->closure_force_t),
          fmt(b[2], 48, "%.2e", r->closure_torque), fmt(b[3], 48, "%.4g", r->closure_torque_t));
}

/* 1/2 int (rho A |r-dot|^2 + omega . rho I omega) dX over all points, with the
 * model's quadrature weights, at the current state. */
double an_kinetic_energy(const an_model *m, an_data *d) {
  double R[9], y[AN_NHEAD];
  an_headvel hv;
  an_head_pack(d, y);
  an_head_frame(m, y, R, &hv); /* as the fields see the state */
  int computed;
  const struct an_shape *s = an_shape_at(m, d->work, d->t, &computed);
  d->nshape += computed;
  double ke = 0;
  for (int p = 0; p < m->npoint; p++) {
    double Q[9], r[3], sw[3], su[3], om[3], wr[3], rd[3], Ws[3];
    an_shape_point(s, m->npoint, p, Q, r, sw, su, NULL, NULL);
    for (int k = 0; k < 3; k++) om[k] = hv.w[k] + sw[k];
    an_cross(hv.w, r, wr);
    for (int k = 0; k < 3; k++) rd[k] = hv.v[k] + wr[k] + su[k];
    an_mulvT(Q, om, Ws);
    double rot = 0;
    for (int k = 0; k < 3; k++) rot += m->rhoJ[3 * p + k] * Ws[k] * Ws[k];
    ke += m->W[p] * (m->rhoA[p] * an_dot(rd, rd) + rot);
  }
  return 0.5 * ke;
}

/* Model and data objects: allocation (once), reset, and the algorithms that
 * read the state: head acceleration, fields along the body, momentum, probes. */
#include <stdlib.h>
#include <string.h>

#include "engine.h"

/* Build the immutable model: mesh, sections, fluid coefficients, gait tables. */
an_model *an_model_create(const an_config *cfg, char *err, size_t errlen) {
  if (cfg->numerics.nodes < 2) {
    snprintf(err, errlen, "numerics.nodes: must be >= 2, got %d", cfg->numerics.nodes);
    return NULL;
  }
  if (cfg->gait.type == AN_GAIT_USER && !cfg->gait.user_fn && !cfg->gait.user_body_fn) {
    snprintf(err, errlen, "gait: user law without a callback");
    return NULL;
  }
  an_model *m = calloc(1, sizeof *m);
  if (!m) goto oom;
  if (an_config_copy(&m->cfg, cfg)) goto oom;
  an_config_resolve(&m->cfg);
  m->nnode = cfg->numerics.nodes;
  m->npoint = 2 * m->nnode - 1;
  m->L = cfg->body.length;
  size_t P = (size_t)m->npoint;
  /* one block: X hs W b c rhoA rhoJ Cld Clm Cad1 Cam1 alpha sin cos */
  size_t total = P + 3 * (size_t)(m->nnode - 1) + P + P + P + P + 3 * P + 3 * P + 2 * P + P +
                 P + AN_C_N * P + P + P + P + 9 * P;
  double *blk = calloc(total, sizeof(double));
  if (!blk) goto oom;
  m->X = blk; blk += P;
  m->hs = blk; blk += 3 * (size_t)(m->nnode - 1);
  m->W = blk; blk += P;
  m->b = blk; blk += P;
  m->c = blk; blk += P;
  m->rhoA = blk; blk += P;
  m->rhoJ = blk; blk += 3 * P;
  m->Cld = blk; blk += 3 * P;
  m->Clm = blk; blk += 2 * P;
  m->Cad1 = blk; blk += P;
  m->Cam1 = blk; blk += P;
  m->pc = blk; blk += AN_C_N * P;
  m->alphaX = blk; blk += P;
  m->sinX = blk; blk += P;
  m->cosX = blk; blk += P;
  m->wavepc = blk;
  if (an_profile_build(m, err, errlen)) {
    an_model_free(m);
    return NULL;
  }
  an_fluid_coefficients(m);
  for (int p = 0; p < m->npoint; p++) { /* SoA copy for the wrench kernel */
    const double v[AN_C_N] = {m->W[p],       m->rhoA[p],         m->rhoJ[3 * p],
                              m->rhoJ[3 * p + 1], m->rhoJ[3 * p + 2], m->Cld[3 * p],
                              m->Cld[3 * p + 1],  m->Cld[3 * p + 2],  m->Cad1[p],
                              m->Clm[2 * p],      m->Clm[2 * p + 1],  m->Cam1[p]};
    for (int k = 0; k < AN_C_N; k++) m->pc[(size_t)k * P + p] = v[k];
  }
  if (an_gait_prepare(m, err, errlen)) {
    an_model_free(m);
    return NULL;
  }
  return m;
oom:
  snprintf(err, errlen, "out of memory");
  an_model_free(m);
  return NULL;
}

/* Free the model. */
void an_model_free(an_model *m) {
  if (!m) return;
  an_gait_table_free(m);
  free(m->X);
  an_config_free(&m->cfg);
  free(m);
}

/* Allocate the data object and all its workspace for model m. */
an_data *an_data_create(const an_model *m) {
  an_data *d = calloc(1, sizeof *d);
  an_work *wk = calloc(1, sizeof *wk);
  size_t N = (size_t)m->nnode, P = (size_t)m->npoint;
  size_t total = N * (3 + 4 + 3 + 3 + 3 + 3 + 3 + 3 + 3 + 3) + AN_NCACHE * P * AN_S_N + P * 9 + P * 9 + P * 9 + 6 * P + 24 * 2 * N + 21 * P + 15 * P +
                 P * 3 * 4;
  double *blk = calloc(total, sizeof(double));
  if (!d || !wk || !blk) {
    free(d); free(wk); free(blk);
    return NULL;
  }
  d->work = wk;
  d->r = blk; blk += 3 * N;
  d->q = blk; blk += 4 * N;
  d->rdot = blk; blk += 3 * N;
  d->omega = blk; blk += 3 * N;
  d->rddot = blk; blk += 3 * N;
  d->omegadot = blk; blk += 3 * N;
  d->n = blk; blk += 3 * N;
  d->M = blk; blk += 3 * N;
  d->dn = blk; blk += 3 * N;
  d->dM = blk; blk += 3 * N;
  for (int k = 0; k < AN_NCACHE; k++) {
    struct an_shape *s = &wk->shape[k];
    s->S = blk; blk += AN_S_N * P;
  }
  wk->K = blk; blk += 3 * P;
  wk->Kd = blk; blk += 3 * P;
  wk->Kdd = blk; blk += 3 * P;
  wk->tr = blk; blk += 9 * P;
  wk->kt = blk; blk += 9 * P;
  wk->out = blk; blk += 6 * P;
  wk->om = blk; blk += 9 * 2 * N;
  wk->ej = blk; blk += 15 * 2 * N;
  wk->ii = blk; blk += 21 * P;
  wk->hsoa = blk; blk += 15 * P;
  wk->nd = blk; blk += 3 * P;
  wk->tau = blk; blk += 3 * P;
  wk->np = blk; blk += 3 * P;
  wk->Cp = blk;
  if (m->gtab && !(wk->gws = an_gait_table_ws(m))) {
    an_data_free(d);
    return NULL;
  }
  /* the periodic phase slots, when they fit in AN_PCACHE_BYTES */
  size_t per = (size_t)AN_S_N * P;
  if (m->nslot > 0 && (size_t)m->nslot * per * sizeof(double) <= AN_PCACHE_BYTES) {
    wk->pslot = calloc((size_t)m->nslot, sizeof(struct an_shape));
    double *pb = calloc((size_t)m->nslot * per, sizeof(double));
    if (wk->pslot && pb) {
      wk->npslot = m->nslot;
      for (int k = 0; k < m->nslot; k++) wk->pslot[k].S = pb + (size_t)k * per;
    } else {
      free(wk->pslot);
      free(pb);
      wk->pslot = NULL;
    }
  }
  an_reset(m, d);
  return d;
}

/* Free the data object. */
void an_data_free(an_data *d) {
  if (!d) return;
  an_work *wk = d->work;
  if (wk) an_gait_table_ws_free(wk->gws);
  if (wk && wk->pslot) {
    free(wk->pslot[0].S);
    free(wk->pslot);
  }
  free(d->r);
  free(d->work);
  free(d);
}

/* Time 0 and the configuration's initial head state. */
void an_reset(const an_model *m, an_data *d) {
  const an_config *c = &m->cfg;
  an_work *wk = d->work;
  d->t = 0;
  memcpy(d->r_o, c->initial.position, sizeof d->r_o);
  memcpy(d->q_o, c->initial.orientation, sizeof d->q_o);
  an_quat_normalize(d->q_o);
  memcpy(d->v_o, c->initial.velocity, sizeof d->v_o);
  memcpy(d->w_o, c->initial.angular_velocity, sizeof d->w_o);
  memset(d->a_o, 0, sizeof d->a_o);
  memset(d->dw_o, 0, sizeof d->dw_o);
  d->status = AN_OK;
  d->nstep = d->nfirst = d->nshape = 0;
  d->dt_last = 0;
  for (int k = 0; k < AN_NCACHE; k++) wk->shape[k].valid = 0;
  for (int k = 0; k < wk->npslot; k++) wk->pslot[k].valid = 0;
  wk->next = 0;
  wk->h_next = 0;
}

/* Shape, R_o and head velocities (F_o) at the current state. */
static const struct an_shape *current(const an_model *m, an_data *d, double R[9],
                                      an_headvel *hv) {
  an_work *wk = d->work;
  an_quat2mat(d->q_o, R);
  an_headvel_of(m, R, d->v_o, d->w_o, hv);
  int computed;
  const struct an_shape *s = an_shape_at(m, wk, d->t, &computed);
  d->nshape += computed;
  return s;
}

/* First space loop and eq. 61 at the current state: d->a_o, d->dw_o. */
an_status an_head_acceleration(const an_model *m, an_data *d) {
  double R[9], acc[6];
  an_headvel hv;
  const struct an_shape *s = current(m, d, R, &hv);
  if (!an_head_solve(m, s, &hv, ((an_work *)d->work)->out, acc))
    return d->status = AN_ERR_SINGULAR;
  d->nfirst++;
  an_mulv(R, acc, d->a_o);
  an_mulv(R, acc + 3, d->dw_o);
  if (!an_finite(d->a_o, 3) || !an_finite(d->dw_o, 3)) return d->status = AN_ERR_NAN;
  return AN_OK;
}

/* The 6x6 inertia II of eq. 54 (with 57) at the current time, head frame. */
void an_inertia(const an_model *m, an_data *d, double II[36]) {
  double R[9];
  an_headvel hv;
  const struct an_shape *s = current(m, d, R, &hv);
  memcpy(II, s->II, 36 * sizeof(double));
}

/* Both space loops at the current state: kinematic fields (earth frame), n and
 * M (section frame) with their X-derivatives, and the tail residuals. */
an_status an_fields(const an_model *m, an_data *d) {
  an_work *wk = d->work;
  double R[9], acc[6];
  an_headvel hv;
  const struct an_shape *s = current(m, d, R, &hv);
  if (!an_head_solve(m, s, &hv, wk->out, acc)) return d->status = AN_ERR_SINGULAR;
  d->nfirst++;
  an_mulv(R, acc, d->a_o);
  an_mulv(R, acc + 3, d->dw_o);
  an_torque_loop(m, wk, s, &hv, acc);
  an_gait_eval(m, wk, d->t, wk->K, wk->Kd, wk->Kdd);
  double nmax = 0, Mmax = 0;
  const int P = m->npoint;
  for (int i = 0; i < m->nnode; i++) {
    int p = 2 * i;
    double Q[9], r[3], sw[3], su[3], sa[3], sg[3];
    an_shape_point(s, P, p, Q, r, sw, su, sa, sg);
    double x[3], Rq[9], qs[4];
    an_mulv(R, r, x);
    for (int k = 0; k < 3; k++) d->r[3 * i + k] = d->r_o[k] + x[k];
    an_mulm(R, Q, Rq);
    an_mat2quat(Rq, qs);
    if (i > 0) { /* continuous sign along X */
      const double *qp = d->q + 4 * (i - 1);
      if (qs[0] * qp[0] + qs[1] * qp[1] + qs[2] * qp[2] + qs[3] * qp[3] < 0)
        for (int k = 0; k < 4; k++) qs[k] = -qs[k];
    }
    memcpy(d->q + 4 * i, qs, sizeof qs);
    /* velocities (eqs. 50-51) and accelerations (eq. 62) */
    double om[3], wr[3], rd[3], g[3], omd[3], c1[3], c2[3];
    for (int k = 0; k < 3; k++) om[k] = hv.w[k] + sw[k];
    an_cross(hv.w, r, wr);
    for (int k = 0; k < 3; k++) rd[k] = hv.v[k] + wr[k] + su[k];
    an_mulv(R, rd, d->rdot + 3 * i);
    an_mulv(R, om, d->omega + 3 * i);
    an_cross(hv.w, su, c1);
    an_cross(hv.w, wr, c2);
    double ar[3], ww[3];
    an_cross(acc + 3, r, ar);
    an_cross(hv.w, sw, ww);
    for (int k = 0; k < 3; k++) {
      g[k] = acc[k] + ar[k] + sg[k] + 2.0 * c1[k] + c2[k];
      omd[k] = acc[3 + k] + sa[k] + ww[k];
    }
    an_mulv(R, g, d->rddot + 3 * i);
    an_mulv(R, omd, d->omegadot + 3 * i);
    /* n, M in the section frame and d/dX of both: (Q^T y)' = Q^T y' - K x Q^T y */
    double *n = d->n + 3 * i, *M = d->M + 3 * i, t[3], kx[3];
    const double *K = wk->K + 3 * p;
    an_mulvT(Q, wk->np + 3 * p, n);
    an_mulvT(Q, wk->Cp + 3 * p, M);
    an_mulvT(Q, wk->nd + 3 * p, t);
    an_cross(K, n, kx);
    for (int k = 0; k < 3; k++) d->dn[3 * i + k] = t[k] - kx[k];
    an_mulvT(Q, wk->tau + 3 * p, t);
    an_cross(K, M, kx);
    for (int k = 0; k < 3; k++) d->dM[3 * i + k] = t[k] - kx[k];
    double nn = an_norm(n), mm = an_norm(M);
    if (nn > nmax) nmax = nn;
    if (mm > Mmax) Mmax = mm;
  }
  /* power of the control torques: int M . Kdot_d dX over all points */
  double pw = 0;
  for (int p = 0; p < P; p++) {
    double Q[9], Ms[3];
    an_shape_point(s, P, p, Q, NULL, NULL, NULL, NULL, NULL);
    an_mulvT(Q, wk->Cp + 3 * p, Ms);
    pw += m->W[p] * an_dot(Ms, wk->Kd + 3 * p);
  }
  d->power = pw;
  int e = m->nnode - 1;
  d->closure_force = nmax > 0 ? an_norm(d->n + 3 * e) / nmax : 0;
  d->closure_torque = Mmax > 0 ? an_norm(d->M + 3 * e) / Mmax : 0;
  int ok = an_finite(d->n, 3 * m->nnode) && an_finite(d->M, 3 * m->nnode);
  return d->status = ok ? AN_OK : AN_ERR_NAN;
}

/* P = int rho A rdot dX and H = int (r x rho A rdot + rho I omega) dX (about O). */
void an_momentum(const an_model *m, an_data *d, double P[3], double H[3]) {
  double R[9];
  an_headvel hv;
  const struct an_shape *s = current(m, d, R, &hv);
  double Ph[3] = {0, 0, 0}, Hh[3] = {0, 0, 0};
  for (int p = 0; p < m->npoint; p++) {
    double Q[9], r[3], sw[3], su[3];
    an_shape_point(s, m->npoint, p, Q, r, sw, su, NULL, NULL);
    double om[3], rd[3], wr[3], rf[3], Ws[3], JW[3], Jw[3];
    for (int k = 0; k < 3; k++) om[k] = hv.w[k] + sw[k];
    an_cross(hv.w, r, wr);
    for (int k = 0; k < 3; k++) rd[k] = m->rhoA[p] * (hv.v[k] + wr[k] + su[k]);
    an_cross(r, rd, rf);
    an_mulvT(Q, om, Ws);
    for (int k = 0; k < 3; k++) JW[k] = m->rhoJ[3 * p + k] * Ws[k];
    an_mulv(Q, JW, Jw);
    for (int k = 0; k < 3; k++) {
      Ph[k] += m->W[p] * rd[k];
      Hh[k] += m->W[p] * (rf[k] + Jw[k]);
    }
  }
  /* H_O = r_o x P + R_o H_{O_o} */
  an_mulv(R, Ph, P);
  double Hr[3], rP[3];
  an_mulv(R, Hh, Hr);
  an_cross(d->r_o, P, rP);
  for (int k = 0; k < 3; k++) H[k] = rP[k] + Hr[k];
}

/* n and M at X by cubic Hermite interpolation on node values and X-derivatives. */
void an_probe(const an_model *m, const an_data *d, double X, double n[3], double M[3]) {
  int lo = 0, hi = m->nnode - 1;
  if (X <= m->X[0]) X = m->X[0];
  if (X >= m->X[2 * hi]) X = m->X[2 * hi];
  while (hi - lo > 1) {
    int mid = (lo + hi) / 2;
    if (m->X[2 * mid] <= X) lo = mid; else hi = mid;
  }
  double X0 = m->X[2 * lo], X1 = m->X[2 * hi], h = X1 - X0;
  double s = h > 0 ? (X - X0) / h : 0;
  double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
  double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
  for (int k = 0; k < 3; k++) {
    n[k] = h00 * d->n[3 * lo + k] + h10 * h * d->dn[3 * lo + k] + h01 * d->n[3 * hi + k] +
           h11 * h * d->dn[3 * hi + k];
    M[k] = h00 * d->M[3 * lo + k] + h10 * h * d->dM[3 * lo + k] + h01 * d->M[3 * hi + k] +
           h11 * h * d->dM[3 * hi + k];
  }
}

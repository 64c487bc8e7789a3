/* The vertebra chain's recursions (docs/discrete.md D3-D7): velocities, body
 * wrenches, inverse dynamics by composite inertias, direct dynamics by
 * articulated bodies, the RK4 time loop and the momentum. */
#include "chain_priv.h"

/* --------------------------------------- D3, D4: velocities and body wrench */

/* Lighthill's trailing-edge wrench [f; c] on the last vertebra (body frame,
 * about X = L), f = V1 C V - e e1, c = V1 J w1 e1, from its velocity vr
 * relative to the water and spin w (body frame); returns the power shed into
 * the wake, -V1 e (docs/model.md "Wake power and Froude efficiency"). */
static double trailing_edge(const an_chain *ch, const double vr[3], const double w[3],
                            double f[3], double c[3]) {
  const double s = ch->len[ch->n], *C = ch->gC + NGC * NG * (ch->n + 1);
  const double m2 = C[4], m3 = C[5], J = C[6];
  const double V0 = vr[0], V1 = vr[1] + w[2] * s, V2 = vr[2] - w[1] * s;
  const double e = 0.5 * (m2 * V1 * V1 + m3 * V2 * V2 + J * w[0] * w[0]);
  f[0] = -e, f[1] = V0 * m2 * V1, f[2] = V0 * m3 * V2;
  c[0] = V0 * J * w[0], c[1] = c[2] = 0;
  return -V0 * e;
}

/* Lighthill's reactive slice wrench less Morison's, on a rigid vertebra
 * (section frame = body frame, Omega = w), f = C (w x V) - w x (C V) and
 * c = -w x (J w1 e1) - V x (C V) at each Gauss point, V = vr + w x s e1
 * (docs/model.md "Reactive fluid"); on the last body, the trailing-edge
 * wrench [G; H] at X = L, G = V1 C V - e e1, H = V1 J w1 e1; taken from b. */
static void reactive_bias(const an_chain *ch, int j, const double vr[3], const double w[3],
                          double st, double *b) {
  for (int gq = 0; gq <= NG; gq++) {
    const int tail = gq == NG;
    if (tail && j < ch->n) break;
    const double s = tail ? ch->len[j] : ch->gs[NG * j + gq];
    const double *C = ch->gC + NGC * (tail ? NG * (ch->n + 1) : NG * j + gq);
    const double m2 = st * C[4], m3 = st * C[5], J = st * C[6];
    const double V0 = vr[0], V1 = vr[1] + w[2] * s, V2 = vr[2] - w[1] * s;
    double f[3], c[3], wt = 1;
    if (tail) {
      trailing_edge(ch, vr, w, f, c);
    } else {
      wt = ch->gw[NG * j + gq];
      f[0] = m2 * w[2] * V1 - m3 * w[1] * V2;
      f[1] = m2 * w[2] * V0 + (m3 - m2) * w[0] * V2;
      f[2] = -m3 * w[1] * V0 + (m3 - m2) * w[0] * V1;
      c[0] = -(m3 - m2) * V1 * V2;
      c[1] = -J * w[0] * w[2] + m3 * V0 * V2;
      c[2] = J * w[0] * w[1] - m2 * V0 * V1;
    }
    b[0] -= wt * f[0];
    b[1] -= wt * f[1];
    b[2] -= wt * f[2];
    b[3] -= wt * c[0];
    b[4] -= wt * (c[1] - s * f[2]); /* + s e1 x f = (0, -s f2, s f1) */
    b[5] -= wt * (c[2] + s * f[1]);
  }
}

/* Bias wrench of body j less its drag (body frame, about the origin):
 * b = [w x (w x c) + Ds g; w x (I_O w) + e1 x (Dss g)] - F_drag, g = w x (w x e1),
 * the slices' terms (Ds, Dss, drag) times the stretch factor st (1 without
 * prismatic joints). */
static void body_bias(const an_chain *ch, int j, const double R[9], const double v[3],
                      const double w[3], double st, double *b) {
  const double *pr = ch->prop + P_N * j;
  double c[3] = {pr[P_S], 0, 0}, wc[3], wwc[3], Iw[3], wIw[3];
  an_cross(w, c, wc);
  an_cross(w, wc, wwc);
  Iw[0] = (pr[P_J1]) * w[0];
  Iw[1] = (pr[P_J2] + pr[P_SS]) * w[1];
  Iw[2] = (pr[P_J3] + pr[P_SS]) * w[2];
  an_cross(w, Iw, wIw);
  /* g = w x (w x e1) = (-(w1^2 + w2^2), w0 w1, w0 w2) */
  double g[3] = {-(w[1] * w[1] + w[2] * w[2]), w[0] * w[1], w[0] * w[2]};
  b[0] = wwc[0];
  b[1] = wwc[1] + st * pr[P_S2] * g[1];
  b[2] = wwc[2] + st * pr[P_S3] * g[2];
  b[3] = wIw[0];
  b[4] = wIw[1] - st * pr[P_SS3] * g[2]; /* e1 x (0, SS2 g1, SS3 g2) = (0, -SS3 g2, SS2 g1) */
  b[5] = wIw[2] + st * pr[P_SS2] * g[1];
  if (!ch->m->fluid_on) return;
  /* the slices' drag (eq. 14) at the Gauss points, velocity relative to the water */
  double U[3], vr[3];
  an_mulvT(R, ch->m->cfg.fluid.current, U);
  for (int k = 0; k < 3; k++) vr[k] = v[k] - U[k];
  for (int gq = 0; gq < NG; gq++) {
    double s = ch->gs[NG * j + gq], wt = st * ch->gw[NG * j + gq];
    const double *C = ch->gC + NGC * (NG * j + gq);
    double V[3] = {vr[0], vr[1] + w[2] * s, vr[2] - w[1] * s}, fd[3], cd1;
    an_drag_density(C, C[3], V, w[0], fd, &cd1);
    b[0] -= wt * fd[0];
    b[1] -= wt * fd[1];
    b[2] -= wt * fd[2];
    b[3] -= wt * cd1;
    b[4] -= wt * (-s * fd[2]); /* s e1 x fd = (0, -s fd2, s fd1) */
    b[5] -= wt * (s * fd[1]);
  }
  if (j == 0) b[0] -= an_fluid_head_drag(ch->m, vr[0]); /* the nose, eq. 16 */
  if (ch->m->cfg.fluid.model == AN_FLUID_LIGHTHILL) reactive_bias(ch, j, vr, w, st, b);
}

/* The prismatic part of joint j (docs D2): offset p = (s + Q s) / 2 (parent
 * frame, added to D), relative velocity vr = (Q^T sd + sd) / 2 + wr x s / 2 and
 * acceleration ar = wr x sd + (wd x s + wr x (wr x s)) / 2 [+ (Q^T sdd + sdd) / 2
 * when sdd] of the child's origin (child frame), and the linear rows of the
 * motion subspace: -hat(s) S / 2 under the rotation dofs, (Q^T e_a + e_a) / 2
 * under the prismatic ones. */
static void joint_prismatic(int nd, int np, const double Q[9], double *S, const double *s,
                            const double *sd, const double *sdd, const double wr[3],
                            const double wd[3], double p[3], double vr[3], double ar[3]) {
  double x[3], y[3], z[3];
  an_mulv(Q, s, p);
  an_mulvT(Q, sd, x);
  an_cross(wr, s, y);
  for (int k = 0; k < 3; k++) {
    p[k] = 0.5 * (s[k] + p[k]);
    vr[k] = 0.5 * (x[k] + sd[k] + y[k]);
  }
  an_cross(wr, y, z);
  an_cross(wd, s, x);
  an_cross(wr, sd, y);
  for (int k = 0; k < 3; k++) ar[k] = y[k] + 0.5 * (x[k] + z[k]);
  if (sdd) {
    an_mulvT(Q, sdd, x);
    for (int k = 0; k < 3; k++) ar[k] += 0.5 * (x[k] + sdd[k]);
  }
  for (int a = 0; a < nd; a++) {
    const double Sa[3] = {S[18 + a], S[24 + a], S[30 + a]};
    an_cross(s, Sa, x);
    for (int k = 0; k < 3; k++) S[6 * k + a] = -0.5 * x[k];
  }
  for (int a = 0; a < np; a++)
    for (int k = 0; k < 3; k++) {
      S[6 * k + nd + a] = 0.5 * (Q[3 * a + k] + (k == a));
      S[6 * (3 + k) + nd + a] = 0;
    }
}

/* The fluid's stretch of every body (docs D1): 1 + g, g the stretch s1 of
 * its joints per unit length (the mean of the two, the one at the ends), and
 * its inertia Mi + g Ma. */
static void body_stretch(const an_chain *ch, an_chain_data *cd) {
  chain_work *wk = cd->work;
  const int n = ch->n;
  for (int j = 0; j <= n; j++) {
    double s = j == 0 ? cd->s[3] : j == n ? cd->s[3 * n] : 0.5 * (cd->s[3 * j] + cd->s[3 * j + 3]);
    double g = s / ch->len[j];
    wk->st[j] = 1 + g;
    for (int k = 0; k < 36; k++) wk->Mt[36 * j + k] = ch->Mi[36 * j + k] + g * ch->Ma[36 * j + k];
  }
}

/* Velocities and positions of every body from the head state and the joint
 * coordinates, the T and zeta of every joint, the bias wrenches (docs D3):
 * w_j = Q^T w_p + S nu, v_j = Q^T (v_p + w_p x D) + vr, zeta = [Q^T (w_p x (w_p x D)
 * + 2 w_p x Q vr) + ar; c + w_j x S nu (+ S nud when prescribed)], D = d e1 + p
 * (p, vr, ar: joint_prismatic, zero without prismatic dofs). */
static void forward_kin(const an_chain *ch, an_chain_data *cd, int with_nud) {
  chain_work *wk = cd->work;
  double *R = cd->R;
  const int np = ch->np;
  an_quat2mat(cd->q_o, R);
  an_copy3(cd->r_o, cd->r);
  an_mulvT(R, cd->v_o, cd->v);
  an_mulvT(R, cd->w_o, cd->w);
  if (np) body_stretch(ch, cd);
  body_bias(ch, 0, R, cd->v, cd->w, np ? wk->st[0] : 1.0, wk->b);
  for (int j = 1; j <= ch->n; j++) {
    double *Q = wk->Q + 9 * j, *S = wk->S + 36 * j, *c = wk->c + 3 * j;
    double *wr = wk->wr + 3 * j, *wd = wk->wd + 3 * j;
    joint_kin(joint_rot(ch), cd->q + 4 * j, cd->nu + 3 * j, Q, S + 18, c);
    s_mul(S + 18, ch->nd, cd->nu + 3 * j, wr, 0);
    if (with_nud) s_mul(S + 18, ch->nd, cd->nud + 3 * j, wd, 0);
    else wd[0] = wd[1] = wd[2] = 0;
    for (int k = 0; k < 3; k++) wd[k] += c[k];
    double d = ch->len[j - 1], dv[3] = {d, 0, 0}, x[3], y[3], z[3], p[3], vr[3], ar[3];
    if (np) {
      joint_prismatic(ch->nd, np, Q, S, cd->s + 3 * j, cd->sd + 3 * j,
                      with_nud ? cd->sdd + 3 * j : NULL, wr, wd, p, vr, ar);
      for (int k = 0; k < 3; k++) dv[k] += p[k];
    }
    const double *Rp = cd->R + 9 * (j - 1), *wp = cd->w + 3 * (j - 1), *vp = cd->v + 3 * (j - 1);
    an_mulm(Rp, Q, cd->R + 9 * j);
    an_mulv(Rp, dv, x);
    for (int k = 0; k < 3; k++) cd->r[3 * j + k] = cd->r[3 * (j - 1) + k] + x[k];
    an_cross(wp, dv, x);
    for (int k = 0; k < 3; k++) y[k] = vp[k] + x[k];
    an_mulvT(Q, y, cd->v + 3 * j);
    if (np)
      for (int k = 0; k < 3; k++) cd->v[3 * j + k] += vr[k];
    an_mulvT(Q, wp, y);
    for (int k = 0; k < 3; k++) cd->w[3 * j + k] = y[k] + wr[k];
    an_cross(wp, x, y);
    if (np) { /* Coriolis of the sliding origin: 2 w_p x (Q vr) */
      double pd[3];
      an_mulv(Q, vr, pd);
      an_cross(wp, pd, z);
      for (int k = 0; k < 3; k++) y[k] += 2 * z[k];
    }
    double *ze = wk->zeta + 6 * j;
    an_mulvT(Q, y, ze);
    if (np)
      for (int k = 0; k < 3; k++) ze[k] += ar[k];
    an_cross(cd->w + 3 * j, wr, z);
    for (int k = 0; k < 3; k++) ze[3 + k] = wd[k] + z[k];
    joint_T(Q, d, np ? p : NULL, wk->T + 36 * j);
    body_bias(ch, j, cd->R + 9 * j, cd->v + 3 * j, cd->w + 3 * j, np ? wk->st[j] : 1.0,
              wk->b + 6 * j);
  }
}

/* Head acceleration in the earth frame from A_0, and the joint wrenches in the
 * joint frame (the half-way rotation of each joint, docs D5). */
static an_status finish(const an_chain *ch, an_chain_data *cd) {
  an_mulv(cd->R, cd->A, cd->a_o);
  an_mulv(cd->R, cd->A + 3, cd->dw_o);
  chain_work *wk = cd->work;
  for (int j = 1; j <= ch->n; j++) {
    double qj[4], H[9];
    an_mat2quat(wk->Q + 9 * j, qj);
    qj[0] += 1.0;
    an_quat_normalize(qj);
    an_quat2mat(qj, H);
    an_mulv(H, cd->fj + 6 * j, cd->nj + 3 * j);
    if (!ch->np) {
      an_mulv(H, cd->fj + 6 * j + 3, cd->Mj + 3 * j);
      continue;
    }
    /* the torque about the ball, o_j - s / 2: M + s / 2 x n */
    double sn[3], Mb[3];
    an_cross(cd->s + 3 * j, cd->fj + 6 * j, sn);
    for (int k = 0; k < 3; k++) Mb[k] = cd->fj[6 * j + 3 + k] + 0.5 * sn[k];
    an_mulv(H, Mb, cd->Mj + 3 * j);
  }
  int ok = an_finite(cd->A, 6) && an_finite(cd->fj + 6, 6 * ch->n);
  return cd->status = ok ? AN_OK : AN_ERR_NAN;
}

/* The head body's acceleration A_0 from its (articulated or composite)
 * inertia IA_0 and bias pA_0, IA_0 A_0 + pA_0 = F: free, F = 0; towed
 * (tow.velocity), A_0 is the head's prescribed motion (tow_head) and F =
 * IA_0 A_0 + pA_0 the tow's wrench, turned into the earth frame in cd->tow.
 * Nonzero when IA_0 is singular. */
static int head_acceleration(const an_chain *ch, an_chain_data *cd) {
  chain_work *wk = cd->work;
  if (ch->m->cfg.tow.on) {
    double F[6];
    memset(cd->A, 0, 3 * sizeof(double));
    memcpy(cd->A + 3, wk->tow_alpha, 3 * sizeof(double));
    an_m6_vec(wk->IA, cd->A, F, 0);
    for (int k = 0; k < 6; k++) F[k] += wk->pA[k];
    an_mulv(cd->R, F, cd->tow);
    an_mulv(cd->R, F + 3, cd->tow + 3);
    return 0;
  }
  double rhs[6];
  for (int k = 0; k < 6; k++) rhs[k] = -wk->pA[k];
  return !an_spd_solve(6, wk->IA, rhs, cd->A);
}

/* -------------------------------------------------- D5: inverse dynamics */

/* The generalized forces S^T F of a joint with prismatic dofs: the torques
 * (rotation dofs) and the prismatic forces. */
static void joint_forces(const an_chain *ch, const double *S, const double *F, double *tau,
                         double *f) {
  for (int a = 0; a < ch->nd + ch->np; a++) {
    double x = 0;
    for (int k = 0; k < 6; k++) x += S[6 * k + a] * F[k];
    if (a < ch->nd) tau[a] = x; else f[a - ch->nd] = x;
  }
}

/* Inverse dynamics with the free-floating head (docs D5): composite inertias
 * Ic_{j-1} = M_{j-1} + T^T Ic_j T, biases pc_{j-1} = b_{j-1} + T^T (Ic_j zeta_j + pc_j)
 * backwards, A_0 = -Ic_0^-1 pc_0, then A_j = T A_{j-1} + zeta_j and the joint
 * wrench F_j = Ic_j A_j + pc_j forwards, tau_j = S^T (moment of F_j). */
an_status an_chain_inverse(const an_chain *ch, an_chain_data *cd) {
  chain_work *wk = cd->work;
  forward_kin(ch, cd, 1);
  int n = ch->n;
  const double *Mb = ch->np ? wk->Mt : ch->Mi; /* the bodies' inertias */
  memcpy(wk->IA + 36 * n, Mb + 36 * n, 36 * sizeof(double));
  memcpy(wk->pA + 6 * n, wk->b + 6 * n, 6 * sizeof(double));
  for (int j = n; j >= 1; j--) {
    double x[6], TI[36];
    an_m6_vec(wk->IA + 36 * j, wk->zeta + 6 * j, x, 0);
    for (int k = 0; k < 6; k++) x[k] += wk->pA[6 * j + k];
    an_m6_vec(wk->T + 36 * j, x, x, 1);
    an_m6_congruence(wk->T + 36 * j, wk->IA + 36 * j, TI);
    for (int k = 0; k < 36; k++) wk->IA[36 * (j - 1) + k] = Mb[36 * (j - 1) + k] + TI[k];
    for (int k = 0; k < 6; k++) wk->pA[6 * (j - 1) + k] = wk->b[6 * (j - 1) + k] + x[k];
  }
  if (head_acceleration(ch, cd)) return cd->status = AN_ERR_SINGULAR;
  for (int j = 1; j <= n; j++) {
    double *A = cd->A + 6 * j, *F = cd->fj + 6 * j;
    an_m6_vec(wk->T + 36 * j, cd->A + 6 * (j - 1), A, 0);
    for (int k = 0; k < 6; k++) A[k] += wk->zeta[6 * j + k];
    an_m6_vec(wk->IA + 36 * j, A, F, 0);
    for (int k = 0; k < 6; k++) F[k] += wk->pA[6 * j + k];
    if (ch->np) joint_forces(ch, wk->S + 36 * j, F, cd->tau + 3 * j, cd->f + 3 * j);
    else s_mul(wk->S + 36 * j + 18, ch->nd, F + 3, cd->tau + 3 * j, 1);
  }
  return finish(ch, cd);
}

/* --------------------------------------------------- D6: direct dynamics */

/* Direct dynamics (docs D6), articulated bodies with the floating head:
 * backwards U = IA_j S, D = S^T U, u = [tau; f] - S^T pA_j,
 * Ia = IA_j - U D^-1 U^T, pa = pA_j + Ia zeta + U D^-1 u,
 * IA_{j-1} = M_{j-1} + T^T Ia T, pA_{j-1} = b_{j-1} + T^T pa; A_0 = -IA_0^-1 pA_0;
 * forwards A' = T A_{j-1} + zeta, nud = D^-1 (u - U^T A'), A_j = A' + S nud.
 * S is 6 x (nd + np); without prismatic dofs its linear rows are zero and skipped.
 * The prismatic forces are cd->f.  k0: the first row of S used (3 without
 * prismatic dofs), nd and nt = nd + np: constants of each inlined copy. */
static inline __attribute__((always_inline)) an_status
direct_dyn(const an_chain *ch, an_chain_data *cd, const double *tau, const int k0, const int nd,
           const int nt) {
  chain_work *wk = cd->work;
  forward_kin(ch, cd, 0);
  const int n = ch->n;
  const double *Mb = ch->np ? wk->Mt : ch->Mi; /* the bodies' inertias */
  memcpy(wk->IA + 36 * n, Mb + 36 * n, 36 * sizeof(double));
  memcpy(wk->pA + 6 * n, wk->b + 6 * n, 6 * sizeof(double));
  for (int j = n; j >= 1; j--) {
    const double *IA = wk->IA + 36 * j, *pA = wk->pA + 6 * j, *S = wk->S + 36 * j;
    double *U = wk->U + 36 * j, *Di = wk->Dinv + 36 * j, *u = wk->u + 6 * j;
    /* U (6 x nt, stride 6) = IA S */
    for (int i = 0; i < 6; i++)
      for (int a = 0; a < nt; a++) {
        double s = 0;
        for (int k = k0; k < 6; k++) s += IA[6 * i + k] * S[6 * k + a];
        U[6 * i + a] = s;
      }
    double D[36];
    for (int a = 0; a < nt; a++)
      for (int b = 0; b < nt; b++) {
        double s = 0;
        for (int k = k0; k < 6; k++) s += S[6 * k + a] * U[6 * k + b];
        D[nt * a + b] = s;
      }
    for (int b = 0; b < nt; b++) { /* D^-1 column by column */
      double e[6] = {0, 0, 0, 0, 0, 0}, x[6];
      e[b] = 1;
      if (!an_spd_solve(nt, D, e, x)) return cd->status = AN_ERR_SINGULAR;
      for (int a = 0; a < nt; a++) Di[6 * a + b] = x[a];
    }
    for (int a = 0; a < nt; a++) {
      double s = 0;
      for (int k = k0; k < 6; k++) s += S[6 * k + a] * pA[k];
      u[a] = (a < nd ? tau[3 * j + a] : cd->f[3 * j + a - nd]) - s;
    }
    /* UD = U D^-1 (6 x nt) */
    double UD[36], Ia[36], pa[6];
    for (int i = 0; i < 6; i++)
      for (int a = 0; a < nt; a++) {
        double s = 0;
        for (int b = 0; b < nt; b++) s += U[6 * i + b] * Di[6 * b + a];
        UD[6 * i + a] = s;
      }
    for (int i = 0; i < 6; i++)
      for (int k = 0; k < 6; k++) {
        double s = 0;
        for (int a = 0; a < nt; a++) s += UD[6 * i + a] * U[6 * k + a];
        Ia[6 * i + k] = IA[6 * i + k] - s;
      }
    an_m6_vec(Ia, wk->zeta + 6 * j, pa, 0);
    for (int i = 0; i < 6; i++) {
      double s = 0;
      for (int a = 0; a < nt; a++) s += UD[6 * i + a] * u[a];
      pa[i] += pA[i] + s;
    }
    double TI[36];
    an_m6_congruence(wk->T + 36 * j, Ia, TI);
    an_m6_vec(wk->T + 36 * j, pa, pa, 1);
    for (int k = 0; k < 36; k++) wk->IA[36 * (j - 1) + k] = Mb[36 * (j - 1) + k] + TI[k];
    for (int k = 0; k < 6; k++) wk->pA[6 * (j - 1) + k] = wk->b[6 * (j - 1) + k] + pa[k];
  }
  if (head_acceleration(ch, cd)) return cd->status = AN_ERR_SINGULAR;
  for (int j = 1; j <= n; j++) {
    double *A = cd->A + 6 * j, *F = cd->fj + 6 * j, x[6], acc[6];
    const double *U = wk->U + 36 * j, *Di = wk->Dinv + 36 * j, *u = wk->u + 6 * j;
    const double *S = wk->S + 36 * j;
    an_m6_vec(wk->T + 36 * j, cd->A + 6 * (j - 1), A, 0);
    for (int k = 0; k < 6; k++) A[k] += wk->zeta[6 * j + k];
    for (int a = 0; a < nt; a++) {
      double s = u[a];
      for (int i = 0; i < 6; i++) s -= U[6 * i + a] * A[i];
      x[a] = s;
    }
    for (int a = 0; a < nt; a++) {
      double s = 0;
      for (int b = 0; b < nt; b++) s += Di[6 * a + b] * x[b];
      acc[a] = s;
    }
    for (int i = k0; i < 6; i++) {
      double s = 0;
      for (int a = 0; a < nt; a++) s += S[6 * i + a] * acc[a];
      A[i] += s;
    }
    double *nud = cd->nud + 3 * j, *sdd = cd->sdd + 3 * j;
    for (int a = 0; a < 3; a++) {
      nud[a] = a < nd ? acc[a] : 0;
      sdd[a] = a < nt - nd ? acc[nd + a] : 0;
    }
    an_m6_vec(wk->IA + 36 * j, A, F, 0);
    for (int k = 0; k < 6; k++) F[k] += wk->pA[6 * j + k];
    for (int a = 0; a < 3; a++) cd->tau[3 * j + a] = a < nd ? tau[3 * j + a] : 0;
  }
  return finish(ch, cd);
}

/* Direct dynamics (docs D6): direct_dyn with or without the linear rows of S. */
an_status an_chain_direct(const an_chain *ch, an_chain_data *cd, const double *tau) {
  if (ch->np) return ch->np == 1 ? direct_dyn(ch, cd, tau, 0, 3, 4) :
                                   direct_dyn(ch, cd, tau, 0, 3, 6);
  return ch->nd == 3 ? direct_dyn(ch, cd, tau, 3, 3, 3) :
         ch->nd == 2 ? direct_dyn(ch, cd, tau, 3, 2, 2) : direct_dyn(ch, cd, tau, 3, 1, 1);
}

/* ------------------------------------------------ D7: time integration */

/* Copy the state vector y into cd (head, then joints in torque mode). */
static void load_state(const an_chain *ch, an_chain_data *cd, const double *y) {
  memcpy(cd->r_o, y, 3 * sizeof(double));
  memcpy(cd->q_o, y + 3, 4 * sizeof(double));
  memcpy(cd->v_o, y + 7, 3 * sizeof(double));
  memcpy(cd->w_o, y + 10, 3 * sizeof(double));
  if (cd->mode == AN_CHAIN_TORQUE)
    for (int j = 1; j <= ch->n; j++) {
      memcpy(cd->q + 4 * j, y + 13 + 7 * (j - 1), 4 * sizeof(double));
      memcpy(cd->nu + 3 * j, y + 17 + 7 * (j - 1), 3 * sizeof(double));
    }
  if (cd->mode == AN_CHAIN_TORQUE && ch->np)
    for (int j = 1; j <= ch->n; j++) {
      const double *z = y + 13 + 7 * (size_t)ch->n + 6 * (j - 1);
      memcpy(cd->s + 3 * j, z, 3 * sizeof(double));
      memcpy(cd->sd + 3 * j, z + 3, 3 * sizeof(double));
    }
}

/* Copy cd's state into y. */
static void save_state(const an_chain *ch, const an_chain_data *cd, double *y) {
  memcpy(y, cd->r_o, 3 * sizeof(double));
  memcpy(y + 3, cd->q_o, 4 * sizeof(double));
  memcpy(y + 7, cd->v_o, 3 * sizeof(double));
  memcpy(y + 10, cd->w_o, 3 * sizeof(double));
  for (int j = 1; j <= ch->n; j++) {
    memcpy(y + 13 + 7 * (j - 1), cd->q + 4 * j, 4 * sizeof(double));
    memcpy(y + 17 + 7 * (j - 1), cd->nu + 3 * j, 3 * sizeof(double));
  }
  for (int j = 1; ch->np && j <= ch->n; j++) {
    double *z = y + 13 + 7 * (size_t)ch->n + 6 * (j - 1);
    memcpy(z, cd->s + 3 * j, 3 * sizeof(double));
    memcpy(z + 3, cd->sd + 3 * j, 3 * sizeof(double));
  }
}

/* Towed: the head body at time t as the continuous body's towed head frame
 * (the nose frame) sees it: the nose at the tow's velocity, the orientation
 * R0 Qh(t) and spin R0 Qh wh of the gait's rotation from the nose to the
 * body's middle (fixed R0, initial.orientation), its angular acceleration
 * wdh (body frame) for head_acceleration. */
static void tow_head(const an_chain *ch, an_chain_data *cd, double t) {
  const an_config *cfg = &ch->m->cfg;
  chain_work *wk = cd->work;
  double q0[4], R0[9], Qh[9], wh[3], R[9], q[4];
  memcpy(q0, cfg->initial.orientation, sizeof q0);
  an_quat_normalize(q0);
  an_quat2mat(q0, R0);
  an_chain_gait_rotation(ch->m, t, 0, body_mid(ch, 0), ch->substeps, Qh, wh, wk->tow_alpha);
  an_mulm(R0, Qh, R);
  an_mat2quat(R, q);
  double dot = q[0] * cd->q_o[0] + q[1] * cd->q_o[1] + q[2] * cd->q_o[2] + q[3] * cd->q_o[3];
  for (int k = 0; k < 4; k++) cd->q_o[k] = dot < 0 ? -q[k] : q[k]; /* the state's sign */
  an_mulv(R, wh, cd->w_o);
  memcpy(cd->v_o, cfg->tow.velocity, sizeof cd->v_o);
}

/* Accelerations at the state held in cd at time t (inverse dynamics on the
 * gait, or direct dynamics under torque_fn), and the state's rate into yd. */
static an_status evaluate(const an_chain *ch, an_chain_data *cd, double t, double *yd) {
  an_status st;
  cd->t = t;
  if (ch->m->cfg.tow.on) tow_head(ch, cd, t);
  if (cd->mode == AN_CHAIN_PRESCRIBED) {
    an_chain_gait_joints(ch, cd, t, cd->q, cd->nu, cd->nud);
    if (ch->np) an_chain_gait_prismatic(ch, t, cd->s, cd->sd, cd->sdd);
    st = an_chain_inverse(ch, cd);
  } else {
    memset(cd->tau, 0, 3 * sizeof(double) * ((size_t)ch->n + 1));
    if (cd->torque_fn) cd->torque_fn(ch, t, cd->q, cd->nu, cd->torque_user, cd->tau);
    if (ch->np) {
      memset(cd->f, 0, 3 * sizeof(double) * ((size_t)ch->n + 1));
      if (cd->force_fn) cd->force_fn(ch, t, cd->s, cd->sd, cd->force_user, cd->f);
    }
    st = an_chain_direct(ch, cd, cd->tau);
  }
  if (st != AN_OK || !yd) return st;
  double wq[4] = {0, cd->w_o[0], cd->w_o[1], cd->w_o[2]}, qd[4];
  an_quat_mul(wq, cd->q_o, qd); /* q_o' = 1/2 (0, w_o) q_o */
  memcpy(yd, cd->v_o, 3 * sizeof(double));
  for (int k = 0; k < 4; k++) yd[3 + k] = 0.5 * qd[k];
  memcpy(yd + 7, cd->a_o, 3 * sizeof(double));
  memcpy(yd + 10, cd->dw_o, 3 * sizeof(double));
  for (int j = 1; j <= ch->n; j++) {
    double *z = yd + 13 + 7 * (j - 1);
    memset(z, 0, 7 * sizeof(double));
    if (cd->mode != AN_CHAIN_TORQUE) continue;
    const double *nu = cd->nu + 3 * j;
    if (joint_rot(ch) == AN_JOINT_SPHERICAL) { /* q' = 1/2 q (0, nu), nu in the child frame */
      double wn[4] = {0, nu[0], nu[1], nu[2]};
      an_quat_mul(cd->q + 4 * j, wn, qd);
      for (int k = 0; k < 4; k++) z[k] = 0.5 * qd[k];
    } else {
      for (int a = 0; a < ch->nd; a++) z[a] = nu[a];
    }
    memcpy(z + 4, cd->nud + 3 * j, 3 * sizeof(double));
  }
  for (int j = 1; ch->np && j <= ch->n; j++) {
    double *z = yd + 13 + 7 * (size_t)ch->n + 6 * (j - 1);
    memset(z, 0, 6 * sizeof(double));
    if (cd->mode != AN_CHAIN_TORQUE) continue;
    memcpy(z, cd->sd + 3 * j, 3 * sizeof(double));
    memcpy(z + 3, cd->sdd + 3 * j, 3 * sizeof(double));
  }
  return st;
}

/* Renormalise the quaternions of a state vector. */
static void normalize_state(const an_chain *ch, const an_chain_data *cd, double *y) {
  an_quat_normalize(y + 3);
  if (cd->mode == AN_CHAIN_TORQUE && joint_rot(ch) == AN_JOINT_SPHERICAL)
    for (int j = 0; j < ch->n; j++) an_quat_normalize(y + 13 + 7 * j);
}

/* Time 0, the configuration's head state (its orientation turned to the
 * middle of the head, as the head's frame is there), the joints on the gait. */
void an_chain_reset(const an_chain *ch, an_chain_data *cd) {
  const an_config *cfg = &ch->m->cfg;
  chain_work *wk = cd->work;
  cd->t = 0;
  cd->status = AN_OK;
  cd->nstep = 0;
  memset(cd->q, 0, 4 * sizeof(double) * ((size_t)ch->n + 1));
  memset(cd->nu, 0, 3 * sizeof(double) * ((size_t)ch->n + 1));
  memset(cd->nud, 0, 3 * sizeof(double) * ((size_t)ch->n + 1));
  an_chain_gait_joints(ch, cd, 0, cd->q, cd->nu, cd->nud);
  memset(cd->s, 0, 3 * sizeof(double) * ((size_t)ch->n + 1));
  memset(cd->sd, 0, 3 * sizeof(double) * ((size_t)ch->n + 1));
  memset(cd->sdd, 0, 3 * sizeof(double) * ((size_t)ch->n + 1));
  memset(cd->f, 0, 3 * sizeof(double) * ((size_t)ch->n + 1));
  if (ch->np) an_chain_gait_prismatic(ch, 0, cd->s, cd->sd, cd->sdd);
  double q0[4], R0[9], Qh[9], wh[3], wdh[3], R[9], x[3];
  memcpy(q0, cfg->initial.orientation, sizeof q0);
  an_quat_normalize(q0);
  an_quat2mat(q0, R0);
  an_chain_gait_rotation(ch->m, 0, 0, body_mid(ch, 0), ch->substeps, Qh, wh, wdh);
  an_mulm(R0, Qh, R);
  an_mat2quat(R, cd->q_o);
  memcpy(cd->r_o, cfg->initial.position, sizeof cd->r_o);
  memcpy(cd->v_o, cfg->initial.velocity, sizeof cd->v_o);
  an_mulv(R, wh, x);
  for (int k = 0; k < 3; k++) cd->w_o[k] = cfg->initial.angular_velocity[k] + x[k];
  if (ch->np) { /* the head's middle where the law puts m_0: the nose moved by R0 int_0^m0 G */
    double G[3], Gd[3], Gdd[3], dr[3], dv[3], wx[3];
    an_chain_gait_strain(ch->m, 0, 0, body_mid(ch, 0), ch->substeps, G, Gd, Gdd);
    if (ch->np == 1) G[1] = G[2] = Gd[1] = Gd[2] = 0;
    an_mulv(R0, G, dr);
    an_mulv(R0, Gd, dv);
    an_cross(cfg->initial.angular_velocity, dr, wx);
    for (int k = 0; k < 3; k++) {
      cd->r_o[k] += dr[k];
      cd->v_o[k] += dv[k] + wx[k];
    }
  }
  memset(cd->tow, 0, sizeof cd->tow); /* towed: the head's state is set by evaluate */
  wk->k1_valid = 0;
  evaluate(ch, cd, 0, NULL);
}

/* One RK4 step of size dt (docs D7); the last slope is kept as the next step's first. */
an_status an_chain_step(const an_chain *ch, an_chain_data *cd, double dt) {
  chain_work *wk = cd->work;
  const int ny = wk->ny;
  double t0 = cd->t;
  an_status st;
  save_state(ch, cd, wk->y);
  if (!wk->k1_valid && (st = evaluate(ch, cd, t0, wk->k[0])) != AN_OK) return st;
  static const double cs[3] = {0.5, 0.5, 1.0};
  for (int s = 0; s < 3; s++) {
    for (int i = 0; i < ny; i++) wk->ys[i] = wk->y[i] + cs[s] * dt * wk->k[s][i];
    normalize_state(ch, cd, wk->ys);
    load_state(ch, cd, wk->ys);
    if ((st = evaluate(ch, cd, t0 + cs[s] * dt, wk->k[s + 1])) != AN_OK) return st;
  }
  for (int i = 0; i < ny; i++)
    wk->y[i] += dt / 6 * (wk->k[0][i] + 2 * wk->k[1][i] + 2 * wk->k[2][i] + wk->k[3][i]);
  normalize_state(ch, cd, wk->y);
  load_state(ch, cd, wk->y);
  cd->nstep++;
  st = evaluate(ch, cd, t0 + dt, wk->k[0]);
  wk->k1_valid = st == AN_OK;
  if (st == AN_OK && !an_finite(wk->y, ny)) st = cd->status = AN_ERR_NAN;
  return st;
}

/* Lighthill's trailing-edge force on the last vertebra (earth frame) and the
 * power shed into the wake at the state of the last dynamics; 0 and NAN for
 * the other fluids. */
void an_chain_wake(const an_chain *ch, const an_chain_data *cd, double F[3], double *Pw) {
  F[0] = F[1] = F[2] = 0;
  *Pw = NAN;
  if (ch->m->cfg.fluid.model != AN_FLUID_LIGHTHILL) return;
  const int n = ch->n;
  const double *R = cd->R + 9 * n, *v = cd->v + 3 * n;
  double U[3], vr[3], f[3], c[3];
  an_mulvT(R, ch->m->cfg.fluid.current, U);
  for (int k = 0; k < 3; k++) vr[k] = v[k] - U[k];
  *Pw = trailing_edge(ch, vr, cd->w + 3 * n, f, c);
  an_mulv(R, f, F);
}

/* P = sum R_j (m v_j + w_j x c_j), H = sum r_j x P_j + R_j (c_j x v_j + I_O w_j). */
void an_chain_momentum(const an_chain *ch, const an_chain_data *cd, double P[3], double H[3]) {
  for (int k = 0; k < 3; k++) P[k] = H[k] = 0;
  for (int j = 0; j <= ch->n; j++) {
    const double *pr = ch->prop + P_N * j, *v = cd->v + 3 * j, *w = cd->w + 3 * j;
    const double *R = cd->R + 9 * j;
    double c[3] = {pr[P_S], 0, 0}, wc[3], p[3], pe[3], h[3], he[3], rp[3];
    an_cross(w, c, wc);
    for (int k = 0; k < 3; k++) p[k] = pr[P_M] * v[k] + wc[k];
    an_cross(c, v, h);
    h[0] += pr[P_J1] * w[0];
    h[1] += (pr[P_J2] + pr[P_SS]) * w[1];
    h[2] += (pr[P_J3] + pr[P_SS]) * w[2];
    an_mulv(R, p, pe);
    an_mulv(R, h, he);
    an_cross(cd->r + 3 * j, pe, rp);
    for (int k = 0; k < 3; k++) {
      P[k] += pe[k];
      H[k] += rp[k] + he[k];
    }
  }
}


/* Copy the state of src (time, head, joints) into dst and evaluate dst there:
 * afterwards dst is what src is, and its next step starts afresh. */
an_status an_chain_copy_state(const an_chain *ch, an_chain_data *dst, const an_chain_data *src) {
  size_t nb = (size_t)ch->n + 1;
  memcpy(dst->r_o, src->r_o, sizeof dst->r_o);
  memcpy(dst->q_o, src->q_o, sizeof dst->q_o);
  memcpy(dst->v_o, src->v_o, sizeof dst->v_o);
  memcpy(dst->w_o, src->w_o, sizeof dst->w_o);
  memcpy(dst->q, src->q, 4 * sizeof(double) * nb);
  memcpy(dst->nu, src->nu, 3 * sizeof(double) * nb);
  memcpy(dst->s, src->s, 3 * sizeof(double) * nb);
  memcpy(dst->sd, src->sd, 3 * sizeof(double) * nb);
  dst->nstep = src->nstep;
  ((chain_work *)dst->work)->k1_valid = 0;
  return dst->status = evaluate(ch, dst, src->t, NULL);
}

/* The rate of the chain's state for the adaptive integrator: y loaded into
 * the data, then the accelerations there. */
static an_status ode_rate(void *ctx, double t, const double *y, double *dy) {
  an_chain_data *cd = ctx;
  const an_chain *ch = ((chain_work *)cd->work)->ch;
  load_state(ch, cd, y);
  return evaluate(ch, cd, t, dy);
}

/* Unit quaternions of a stage state. */
static void ode_project(void *ctx, double *y) {
  an_chain_data *cd = ctx;
  normalize_state(((chain_work *)cd->work)->ch, cd, y);
}

/* One accepted Dormand-Prince 5(4) step towards t_stop (numerics.rtol, atol);
 * afterwards the state's accelerations, torques and wrenches are current. */
an_status an_chain_step_dopri5(const an_chain *ch, an_chain_data *cd, double t_stop,
                               double rtol, double atol, double h0) {
  chain_work *wk = cd->work;
  an_ode *o = &wk->ode;
  if (!o->rate) { /* the first step: o->k is the scratch of the data's block */
    o->yt = o->k + 7 * (size_t)wk->ny;
    o->yn = o->yt + wk->ny;
    o->rate = ode_rate;
    o->project = ode_project;
    o->ctx = cd;
    o->ny = wk->ny;
  }
  wk->ch = ch;
  o->rtol = rtol;
  o->atol = atol;
  double t = cd->t;
  save_state(ch, cd, wk->y);
  an_status st = an_ode_dopri5(o, &t, wk->y, t_stop, h0);
  if (st == AN_OK) {
    normalize_state(ch, cd, wk->y);
    load_state(ch, cd, wk->y);
    st = evaluate(ch, cd, t, NULL);
    cd->nstep++;
  }
  wk->k1_valid = 0;
  return cd->status = st;
}

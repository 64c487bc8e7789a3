/* The bias wrench of each vertebra (docs/discrete.md D3-D4): its gyroscopic
 * terms, the seed's slice drag and head drag, and with the lighthill fluid
 * the slices' reactive bias and the trailing-edge wrench of the last one
 * ("The reactive fluid"). */
#include <math.h>

#include "chain_priv.h"

/* Lighthill's trailing-edge wrench [f; c] on the last vertebra (body frame,
 * about X = L), f = V1 C V - e e1, c = V1 J w1 e1, from its velocity vr
 * relative to the water and spin w (body frame); returns the power shed into
 * the wake, -V1 e (docs/model.md "Wake power and Froude efficiency"). */
static double trailing_edge(const an_chain *ch, const double vr[3], const double w[3],
                            double f[3], double c[3]) {
  const double s = ch->len[ch->n], *C = ch->gC + NGC * NG * (ch->n + 1);
  const double V[3] = {vr[0], vr[1] + w[2] * s, vr[2] - w[1] * s};
  return -V[0] * an_lighthill_slice_flux(C[4], C[5], C[6], V, w[0], f, c);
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
    double f[3] = {0, 0, 0}, c[3] = {0, 0, 0}, wt = 1;
    if (tail) {
      trailing_edge(ch, vr, w, f, c);
    } else {
      const double *C = ch->gC + NGC * (NG * j + gq);
      wt = ch->gw[NG * j + gq];
      an_reactive_bias(st * C[4], st * C[5], st * C[6], vr[0], vr[1] + w[2] * s,
                       vr[2] - w[1] * s, w[0], w[1], w[2], f, c);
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
void an_chain_body_bias(const an_chain *ch, int j, const double R[9], const double v[3],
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

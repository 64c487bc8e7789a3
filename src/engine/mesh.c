/* The mesh along X on which both space loops integrate (docs/model.md
 * "Numerics"): intervals spread over the profile's segments, each segment
 * mapped from a uniform coordinate xi (graded where the profile has a sqrt end
 * singularity), and the Simpson weights of the integral over [0, L]. */
#include <math.h>

#include "engine.h"

/* Map of segment k: X(xi) and dX/dxi for xi in [0, 1]. */
static void seg_map(double a, double bnd, int grade, double xi, double *X, double *dX) {
  double l = bnd - a;
  switch (grade) {
  case AN_GRADE_LEFT: *X = a + l * xi * xi; *dX = 2.0 * l * xi; break;
  case AN_GRADE_RIGHT: *X = bnd - l * (1 - xi) * (1 - xi); *dX = 2.0 * l * (1 - xi); break;
  default: *X = a + l * xi; *dX = l; break;
  }
}

/* Intervals per segment, proportional to length times wt, at least one each. */
static void seg_counts(int nseg, const double *brk, const double *wt, int nint, int *cnt) {
  double L = 0;
  for (int k = 0; k < nseg; k++) L += wt[k] * (brk[k + 1] - brk[k]);
  int tot = 0;
  for (int k = 0; k < nseg; k++) {
    cnt[k] = (int)lround(nint * wt[k] * (brk[k + 1] - brk[k]) / L);
    if (cnt[k] < 1) cnt[k] = 1;
    tot += cnt[k];
  }
  while (tot != nint) {
    int best = -1;
    double bv = 0;
    for (int k = 0; k < nseg; k++) {
      double h = wt[k] * (brk[k + 1] - brk[k]) / cnt[k];
      if (tot < nint && (best < 0 || h > bv)) { best = k; bv = h; }
      if (tot > nint && cnt[k] > 1 && (best < 0 || h < bv)) { best = k; bv = h; }
    }
    cnt[best] += tot < nint ? 1 : -1;
    tot += tot < nint ? 1 : -1;
  }
}

/* The mesh of m from nseg segments [brk[k], brk[k+1]] graded by grade[k]:
 * m->X, m->hs (Simpson steps) and m->W (weights). */
void an_mesh_build(an_model *m, int nseg, double *brk, int *grade) {
  const double L = m->cfg.body.length;
  int nint = m->nnode - 1;
  if (nseg > nint) { /* too few nodes for the breakpoints: one uniform segment */
    nseg = 1;
    brk[1] = L;
    grade[0] = AN_GRADE_UNIFORM;
  }
  int cnt[AN_MAXSEG];
  double wt[AN_MAXSEG];
  /* graded segments (nose, tail tip) get 4x their share: it minimises the
   * tail-closure residual of paper2006 (docs/model.md "Numerics") */
  for (int k = 0; k < nseg; k++) wt[k] = grade[k] == AN_GRADE_UNIFORM ? 1.0 : 4.0;
  seg_counts(nseg, brk, wt, nint, cnt);

  int i = 0;
  for (int k = 0; k < nseg; k++) {
    double dxi = 1.0 / cnt[k];
    for (int j = 0; j < cnt[k]; j++, i++) {
      double X0, Xm, X1, d0, dm, d1;
      seg_map(brk[k], brk[k + 1], grade[k], j * dxi, &X0, &d0);
      seg_map(brk[k], brk[k + 1], grade[k], (j + 0.5) * dxi, &Xm, &dm);
      seg_map(brk[k], brk[k + 1], grade[k], (j + 1) * dxi, &X1, &d1);
      if (j == 0) X0 = brk[k];
      if (j == cnt[k] - 1) X1 = brk[k + 1];
      m->X[2 * i] = X0;
      m->X[2 * i + 1] = Xm;
      m->X[2 * i + 2] = X1;
      m->hs[3 * i] = dxi * d0;
      m->hs[3 * i + 1] = dxi * dm;
      m->hs[3 * i + 2] = dxi * d1;
    }
  }
  /* Simpson weights of the integral over [0, L] */
  for (int p = 0; p < m->npoint; p++) m->W[p] = 0;
  for (i = 0; i < nint; i++) {
    m->W[2 * i] += m->hs[3 * i] / 6.0;
    m->W[2 * i + 1] += 4.0 * m->hs[3 * i + 1] / 6.0;
    m->W[2 * i + 2] += m->hs[3 * i + 2] / 6.0;
  }
}

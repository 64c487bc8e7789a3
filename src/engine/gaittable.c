/* A gait of one's own as a table: K1, K2, K3 (and G1, G2, G3 when given)
 * sampled on a grid of (X, t) in a CSV file (columns X, t, K1, K2, K3 and
 * optionally G1, G2, G3), interpolated at the mesh points in X by
 * the local quintic through the 6 nearest grid abscissas (once, at model
 * creation: 6th order up to the ends), then in t by an interpolating quintic
 * B-spline (GSL; not-a-knot ends, periodic by wrapping when asked), so that
 * K-dot and K-ddot are continuous and 4th-order accurate in the time step of
 * the table (a cubic spline's K-ddot is only 2nd order). */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_bspline.h>
#include <gsl/gsl_linalg.h>

#include "cfginput.h"
#include "engine.h"

enum { COL_X, COL_T, COL_K1, COL_K2, COL_K3, COL_G1, COL_G2, COL_G3, NCOL };
static const char *col_name[NCOL] = {"X", "t", "K1", "K2", "K3", "G1", "G2", "G3"};
#define NCOL_K 5 /* the columns without G1, G2, G3 */

/* Index of v in the sorted array a[0..n-1] (exact match), or -1. */
static int find_sorted(const double *a, int n, double v) {
  int lo = 0, hi = n - 1;
  while (lo <= hi) {
    int mid = (lo + hi) / 2;
    if (a[mid] == v) return mid;
    if (a[mid] < v) lo = mid + 1; else hi = mid - 1;
  }
  return -1;
}

/* qsort comparison of doubles. */
static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* The sorted distinct values of x[0..n-1] into u; their count. */
static int distinct(const double *x, int n, double *u) {
  memcpy(u, x, sizeof(double) * (size_t)n);
  qsort(u, (size_t)n, sizeof *u, cmp_double);
  int k = 0;
  for (int i = 0; i < n; i++)
    if (k == 0 || u[i] != u[k - 1]) u[k++] = u[i];
  return k;
}

/* Split the header line into the column order and count (*ncol: 5, or 8 with
 * G1, G2, G3); -1 with a message if not X, t, K1, K2, K3 [, G1, G2, G3]. */
static int read_header(char *line, const char *path, int *order, int *ncol, char *err,
                       size_t errlen) {
  int seen[NCOL] = {0}, n = 0;
  char *save = NULL;
  for (char *tok = strtok_r(line, ",", &save); tok; tok = strtok_r(NULL, ",", &save), n++) {
    while (*tok == ' ' || *tok == '\t') tok++;
    size_t len = strlen(tok);
    while (len && strchr(" \t\r\n", tok[len - 1])) tok[--len] = 0;
    int c = -1;
    for (int k = 0; k < NCOL; k++)
      if (!strcmp(tok, col_name[k])) c = k;
    if (c < 0 || seen[c] || n >= NCOL) {
      snprintf(err, errlen, "%s:1:%d: gait.file: header: %s column '%s' (expected X,t,K1,K2,K3"
               "[,G1,G2,G3])",
               path, n + 1, c < 0 ? "unknown" : "repeated", tok);
      return -1;
    }
    seen[c] = 1;
    order[n] = c;
  }
  if ((n != NCOL && n != NCOL_K) || (n == NCOL_K && (seen[COL_G1] || seen[COL_G2] || seen[COL_G3]))) {
    snprintf(err, errlen, "%s:1:1: gait.file: header has %d columns, expected X,t,K1,K2,K3 "
             "(and G1,G2,G3 together)", path, n);
    return -1;
  }
  *ncol = n;
  return 0;
}

/* Read gait.file (path) into cfg->gait: the grid of X and t and K on it, checked:
 * a complete grid, X from 0 to body.length, at least 3 times, finite values,
 * and equal first and last times when periodic.  0, or -1 with
 * "FILE:LINE:COLUMN: what" in err. */
int an_gait_table_load(an_config *cfg, const char *path, char *err, size_t errlen) {
  char *text; /* a regular file or a pipe, at most AN_MAX_TABLE_BYTES (cfginput.h) */
  size_t size;
  if (an_read_input(path, AN_MAX_TABLE_BYTES, "gait.file", &text, &size, err, errlen)) return -1;
  FILE *f = fmemopen(text, size + 1, "r"); /* + 1: fmemopen refuses a size of 0 */
  if (!f) {
    free(text);
    snprintf(err, errlen, "%s: gait.file: cannot open: %s", path, strerror(errno));
    return -1;
  }
  char line[4096];
  int order[NCOL], lineno = 0, nrow = 0, cap = 0, rc = -1, header = 0, ncol = NCOL_K;
  double *rows = NULL; /* nrow x NCOL in canonical column order */
  int *rowline = NULL;
  while (fgets(line, sizeof line, f)) {
    lineno++;
    size_t len = strlen(line);
    if (len == sizeof line - 1 && line[len - 1] != '\n') {
      snprintf(err, errlen, "%s:%d:1: gait.file: line too long", path, lineno);
      goto done;
    }
    char *p = line;
    while (*p == ' ' || *p == '\t') p++;
    if (*p == '\n' || *p == '\r' || *p == 0 || *p == '#') continue;
    if (!header) {
      if (read_header(p, path, order, &ncol, err, errlen)) goto done;
      header = 1;
      continue;
    }
    if (nrow == cap) {
      cap = cap ? 2 * cap : 256;
      double *nr = realloc(rows, sizeof(double) * NCOL * (size_t)cap);
      int *nl = realloc(rowline, sizeof(int) * (size_t)cap);
      if (nr) rows = nr;
      if (nl) rowline = nl;
      if (!nr || !nl) { snprintf(err, errlen, "%s: gait.file: out of memory", path); goto done; }
    }
    char *s = p;
    for (int k = 0; k < ncol; k++) {
      char *end;
      double v = strtod(s, &end);
      while (*end == ' ' || *end == '\t') end++;
      int last = k == ncol - 1;
      if (end == s || !isfinite(v) || (last ? (*end && *end != '\n' && *end != '\r') : *end != ',')) {
        snprintf(err, errlen, "%s:%d:%d: gait.file: column %s: expected a finite number",
                 path, lineno, (int)(s - line) + 1, col_name[order[k]]);
        goto done;
      }
      rows[NCOL * nrow + order[k]] = v;
      s = end + (last ? 0 : 1);
    }
    rowline[nrow++] = lineno;
  }
  if (!header || nrow == 0) {
    snprintf(err, errlen, "%s: gait.file: no header X,t,K1,K2,K3 or no rows", path);
    goto done;
  }
  /* the grid */
  double *col = malloc(sizeof(double) * (size_t)nrow), *ux = malloc(sizeof(double) * (size_t)nrow);
  double *ut = malloc(sizeof(double) * (size_t)nrow);
  if (!col || !ux || !ut) { free(col); free(ux); free(ut); snprintf(err, errlen, "out of memory"); goto done; }
  for (int i = 0; i < nrow; i++) col[i] = rows[NCOL * i + COL_X];
  int nx = distinct(col, nrow, ux);
  for (int i = 0; i < nrow; i++) col[i] = rows[NCOL * i + COL_T];
  int nt = distinct(col, nrow, ut);
  free(col);
  double L = cfg->body.length;
  const char *bad = NULL;
  if (nx < 2) bad = "needs at least 2 distinct X";
  else if (ux[0] != 0) bad = "the first X must be 0";
  else if (fabs(ux[nx - 1] - L) > 1e-9 * L) bad = "the last X must be body.length";
  else if (nt < 4) bad = "needs at least 4 distinct times";
  else if ((long)nx * nt != nrow) bad = "is not a complete grid: rows != (distinct X) x (distinct t)";
  if (bad) {
    snprintf(err, errlen, "%s: gait.file: %s (%d rows, %d X from %g to %g, %d times, length %g)",
             path, bad, nrow, nx, ux[0], ux[nx - 1], nt, L);
    free(ux); free(ut);
    goto done;
  }
  const int ncomp = ncol - 2; /* K1..K3 [, G1..G3] */
  double *tab = calloc((size_t)(nx + nt + ncomp * nx * nt), sizeof(double));
  char *filled = calloc((size_t)(nx * nt), 1);
  if (!tab || !filled) { free(tab); free(filled); free(ux); free(ut); snprintf(err, errlen, "out of memory"); goto done; }
  memcpy(tab, ux, sizeof(double) * (size_t)nx);
  memcpy(tab + nx, ut, sizeof(double) * (size_t)nt);
  free(ux); free(ut);
  double *K = tab + nx + nt; /* K[(c nt + j) nx + i] */
  for (int r = 0; r < nrow; r++) {
    int i = find_sorted(tab, nx, rows[NCOL * r + COL_X]);
    int j = find_sorted(tab + nx, nt, rows[NCOL * r + COL_T]);
    if (filled[j * nx + i]) {
      snprintf(err, errlen, "%s:%d:1: gait.file: (X, t) = (%g, %g) given twice", path,
               rowline[r], tab[i], tab[nx + j]);
      free(tab); free(filled);
      goto done;
    }
    filled[j * nx + i] = 1;
    for (int c = 0; c < ncomp; c++) K[((size_t)c * nt + j) * nx + i] = rows[NCOL * r + COL_K1 + c];
  }
  free(filled);
  if (cfg->gait.periodic) { /* K at the last time must repeat the first */
    double big = 0, dif = 0;
    for (int c = 0; c < ncomp; c++)
      for (int i = 0; i < nx; i++) {
        double a = K[((size_t)c * nt) * nx + i], b = K[((size_t)c * nt + nt - 1) * nx + i];
        big = fmax(big, fmax(fabs(a), fabs(b)));
        dif = fmax(dif, fabs(a - b));
      }
    if (dif > 1e-12 * fmax(big, 1e-300) && dif > 0) {
      snprintf(err, errlen, "%s: gait.file: periodic, but K at t = %g differs from K at t = %g by %g",
               path, tab[nx + nt - 1], tab[nx], dif);
      free(tab);
      goto done;
    }
  }
  free(cfg->gait.tab);
  cfg->gait.tab = tab;
  cfg->gait.ntx = nx;
  cfg->gait.ntt = nt;
  cfg->gait.ntg = ncomp - 3;
  rc = 0;
done:
  free(rows);
  free(rowline);
  fclose(f);
  free(text);
  return rc;
}

/* The model's interpolant in t at every mesh point and component: a B-spline
 * of order k (quintic, k = 6) through the table's times, coefficients per
 * spline, common breakpoints. */
struct an_gait_table {
  int k, nbreak, ncoef;
  double *brk;    /* nbreak breakpoints */
  double *coef;   /* ((3 + ntg) npoint) x ncoef: K at 3 p + c, then G at 3 (npoint + p) + c */
  double t0, t1;  /* the table's span */
  int periodic;
};

/* Weights w of the Lagrange polynomial through the 6 grid abscissas nearest x
 * (fewer when the grid has fewer), and the index of the first; X sorted. */
static int lagrange6(const double *X, int nx, double x, double w[6]) {
  int np = nx < 6 ? nx : 6, i = 0;
  while (i + 1 < nx - 1 && X[i + 1] <= x) i++; /* X[i] <= x < X[i+1] */
  int i0 = i - (np - 1) / 2;
  if (i0 < 0) i0 = 0;
  if (i0 > nx - np) i0 = nx - np;
  for (int a = 0; a < np; a++) {
    double v = 1;
    for (int b = 0; b < np; b++)
      if (b != a) v *= (x - X[i0 + b]) / (X[i0 + a] - X[i0 + b]);
    w[a] = v;
  }
  return i0;
}

/* A B-spline workspace of order k on the breakpoints brk (GSL); NULL if out of memory. */
static gsl_bspline_workspace *bspline_ws(int k, const double *brk, int nbreak) {
  gsl_bspline_workspace *w = gsl_bspline_alloc((size_t)k, (size_t)nbreak);
  if (!w) return NULL;
  gsl_vector_const_view b = gsl_vector_const_view_array(brk, (size_t)nbreak);
  gsl_bspline_knots(&b.vector, w);
  return w;
}

/* Interpolating B-splines through (s_j, y_j) for the 3P columns of y (ns x 3P,
 * column-major per spline): the collocation system is banded (GSL LU). */
static int interpolate(struct an_gait_table *g, const double *s, int ns, const double *y,
                       int nsp) {
  g->k = ns >= 6 ? 6 : 4;
  g->nbreak = ns - g->k + 2;
  g->ncoef = ns;
  g->brk = malloc(sizeof(double) * (size_t)g->nbreak);
  g->coef = malloc(sizeof(double) * (size_t)nsp * (size_t)ns);
  if (!g->brk || !g->coef) return -1;
  /* breakpoints: the end sites and the interior sites less (k-2)/2 at each end
   * (not-a-knot), so that there are as many coefficients as sites */
  int h = g->k / 2;
  g->brk[0] = s[0];
  for (int j = h; j <= ns - 1 - h; j++) g->brk[j - h + 1] = s[j];
  g->brk[g->nbreak - 1] = s[ns - 1];
  gsl_bspline_workspace *w = bspline_ws(g->k, g->brk, g->nbreak);
  gsl_vector *B = gsl_vector_alloc((size_t)g->k);
  size_t *first = malloc(sizeof(size_t) * (size_t)ns);
  double *rows = malloc(sizeof(double) * (size_t)ns * (size_t)g->k);
  int rc = -1, lb = 0, ub = 0;
  gsl_matrix *AB = NULL;
  gsl_vector_uint *piv = NULL;
  if (!w || !B || !first || !rows) goto done;
  for (int j = 0; j < ns; j++) {
    size_t i0, i1;
    gsl_bspline_eval_nonzero(s[j], B, &i0, &i1, w);
    first[j] = i0;
    for (int q = 0; q < g->k; q++) rows[(size_t)j * g->k + q] = gsl_vector_get(B, (size_t)q);
    if (j - (int)i0 > lb) lb = j - (int)i0;
    if ((int)i1 - j > ub) ub = (int)i1 - j;
  }
  AB = gsl_matrix_calloc((size_t)ns, (size_t)(2 * lb + ub + 1));
  piv = gsl_vector_uint_alloc((size_t)ns);
  if (!AB || !piv) goto done;
  for (int j = 0; j < ns; j++) /* A(j, c) at AB(c, lb + ub + j - c) (GSL's band layout) */
    for (int q = 0; q < g->k; q++) {
      int c = (int)first[j] + q;
      double a = rows[(size_t)j * g->k + q];
      if (a != 0) gsl_matrix_set(AB, (size_t)c, (size_t)(lb + ub + j - c), a);
    }
  if (gsl_linalg_LU_band_decomp((size_t)ns, (size_t)lb, (size_t)ub, AB, piv)) goto done;
  for (int sp = 0; sp < nsp; sp++) {
    gsl_vector_const_view bv = gsl_vector_const_view_array(y + (size_t)sp * ns, (size_t)ns);
    gsl_vector_view xv = gsl_vector_view_array(g->coef + (size_t)sp * ns, (size_t)ns);
    if (gsl_linalg_LU_band_solve((size_t)lb, (size_t)ub, AB, piv, &bv.vector, &xv.vector))
      goto done;
  }
  rc = 0;
done:
  if (w) gsl_bspline_free(w);
  if (B) gsl_vector_free(B);
  if (AB) gsl_matrix_free(AB);
  if (piv) gsl_vector_uint_free(piv);
  free(first);
  free(rows);
  return rc;
}

/* Build the interpolant at the mesh points: in X once, then B-splines in t. */
int an_gait_table_build(an_model *m, char *err, size_t errlen) {
  const an_config *c = &m->cfg;
  int nx = c->gait.ntx, nt = c->gait.ntt, P = m->npoint, ncomp = 3 + c->gait.ntg;
  int nsp = ncomp * P;
  const double *X = c->gait.tab, *T = X + nx, *K = T + nt;
  struct an_gait_table *g = calloc(1, sizeof *g);
  m->priv->gtab = g;
  if (!g) goto oom;
  g->periodic = c->gait.periodic;
  g->t0 = T[0];
  g->t1 = T[nt - 1];
  /* sites: the times, and for a periodic table up to 40 wrapped ones before and
   * after (the end effects of the spline then fall below 1e-14 of the data) */
  int marg = g->periodic ? (nt - 1 < 40 ? nt - 1 : 40) : 0, ns = nt + 2 * marg;
  double Tp = g->t1 - g->t0;
  double *s = malloc(sizeof(double) * (size_t)ns), *y = malloc(sizeof(double) * (size_t)ns * nsp);
  int *src = malloc(sizeof(int) * (size_t)ns);
  if (!s || !y || !src) { free(s); free(y); free(src); goto oom; }
  for (int q = 0; q < ns; q++) {
    int j = q - marg;
    if (j < 0) { src[q] = j + nt - 1; s[q] = T[j + nt - 1] - Tp; }
    else if (j >= nt) { src[q] = j - nt + 1; s[q] = T[j - nt + 1] + Tp; }
    else { src[q] = j; s[q] = T[j]; }
  }
  gsl_set_error_handler_off();
  for (int p = 0; p < P; p++) { /* K_c(X_p, t_j): the quintic through the 6 nearest X */
    double x = fmin(fmax(m->X[p], X[0]), X[nx - 1]), w[6];
    int i0 = lagrange6(X, nx, x, w), np = nx < 6 ? nx : 6;
    for (int cc = 0; cc < ncomp; cc++)
      for (int q = 0; q < ns; q++) {
        const double *row = K + ((size_t)cc * nt + src[q]) * nx;
        double v = 0;
        for (int a = 0; a < np; a++) v += w[a] * row[i0 + a];
        size_t sp = (size_t)(cc < 3 ? 0 : 3 * P) + 3 * (size_t)p + cc % 3;
        y[sp * ns + q] = v;
      }
  }
  int rc = interpolate(g, s, ns, y, nsp);
  free(s);
  free(y);
  free(src);
  if (rc) goto oom;
  return 0;
oom:
  snprintf(err, errlen, "gait.file: out of memory, or a singular spline system");
  an_gait_table_free(m);
  return -1;
}

/* Time t in the table's span: wrapped when periodic, else clamped. */
static double table_time(const struct an_gait_table *g, double t) {
  if (g->periodic) {
    double T = g->t1 - g->t0, x = fmod(t - g->t0, T);
    if (x < 0) x += T;
    return g->t0 + x;
  }
  return fmin(fmax(t, g->t0), g->t1);
}

/* A workspace for evaluating the table gait of m (one per data object). */
void *an_gait_table_ws(const an_model *m) {
  const struct an_gait_table *g = m->priv->gtab;
  return g ? bspline_ws(g->k, g->brk, g->nbreak) : NULL;
}

/* Free a workspace of an_gait_table_ws. */
void an_gait_table_ws_free(void *ws) {
  if (ws) gsl_bspline_free(ws);
}

/* K, K-dot, K-ddot of splines first..first+n-1 (consecutive, 3 per point) at
 * time t, into K, Kd, Kdd; ws from an_gait_table_ws. */
static void table_eval(const an_model *m, void *ws, int first, int n, double t, double *K,
                       double *Kd, double *Kdd) {
  const struct an_gait_table *g = m->priv->gtab;
  double tt = table_time(g, t), dbuf[6 * 3];
  int hold = !g->periodic && (t < g->t0 || t > g->t1); /* held constant outside */
  gsl_matrix_view dB = gsl_matrix_view_array(dbuf, (size_t)g->k, 3);
  size_t i0, i1;
  gsl_bspline_deriv_eval_nonzero(tt, 2, &dB.matrix, &i0, &i1, ws);
  for (int s = 0; s < n; s++) {
    const double *c = g->coef + (size_t)(first + s) * g->ncoef + i0;
    double v = 0, d = 0, dd = 0;
    for (int q = 0; q < g->k; q++) {
      v += c[q] * dbuf[3 * q];
      d += c[q] * dbuf[3 * q + 1];
      dd += c[q] * dbuf[3 * q + 2];
    }
    K[s] = v;
    Kd[s] = hold ? 0 : d;
    Kdd[s] = hold ? 0 : dd;
  }
}

/* K, K-dot, K-ddot at every point at time t (npoint x 3). */
void an_gait_table_eval(const an_model *m, void *ws, double t, double *K, double *Kd,
                        double *Kdd) {
  table_eval(m, ws, 0, 3 * m->npoint, t, K, Kd, Kdd);
}

/* K, K-dot, K-ddot at point p only (ws NULL: a temporary workspace). */
void an_gait_table_point(const an_model *m, void *ws, int p, double t, double K[3], double Kd[3],
                         double Kdd[3]) {
  void *own = ws ? NULL : an_gait_table_ws(m);
  table_eval(m, ws ? ws : own, 3 * p, 3, t, K, Kd, Kdd);
  an_gait_table_ws_free(own);
}

/* G, G-dot, G-ddot at every point at time t, SoA into G (9 x npoint, as
 * an_strain_eval), through the scratch tmp (9 npoint). */
void an_gait_table_strain(const an_model *m, void *ws, double t, double *G, double *tmp) {
  const int P = m->npoint;
  table_eval(m, ws, 3 * P, 3 * P, t, tmp, tmp + 3 * P, tmp + 6 * P);
  for (int d = 0; d < 3; d++)
    for (int p = 0; p < P; p++)
      for (int c = 0; c < 3; c++) G[(3 * d + c) * P + p] = tmp[d * 3 * P + 3 * p + c];
}

/* G, G-dot, G-ddot at point p only (ws NULL: a temporary workspace). */
void an_gait_table_strain_point(const an_model *m, void *ws, int p, double t, double G[3],
                                double Gd[3], double Gdd[3]) {
  void *own = ws ? NULL : an_gait_table_ws(m);
  table_eval(m, ws ? ws : own, 3 * (m->npoint + p), 3, t, G, Gd, Gdd);
  an_gait_table_ws_free(own);
}

/* Release the interpolant. */
void an_gait_table_free(an_model *m) {
  struct an_gait_table *g = m->priv->gtab;
  if (!g) return;
  free(g->brk);
  free(g->coef);
  free(g);
  m->priv->gtab = NULL;
}

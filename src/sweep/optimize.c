/* anguilla optimize (docs/sweeps.md "Optimisation"): a derivative-free search
 * of NLopt (COBYLA, BOBYQA, Nelder-Mead, Sbplx) over the ranges of the varied
 * keys, in the unit cube (a log range on the log), from the base's values;
 * each evaluation is one run, written as a row of history.csv. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <nlopt.h>

#include "sweep_priv.h"

#define COUNT(a) ((int)(sizeof(a) / sizeof((a)[0])))
#define MAX_CONSTRAINTS 16
#define PENALTY 1e30 /* objective of a failed run */

static const char *const algo_names[] = {"cobyla", "bobyqa", "neldermead", "sbplx"};
static const nlopt_algorithm algos[] = {NLOPT_LN_COBYLA, NLOPT_LN_BOBYQA, NLOPT_LN_NELDERMEAD,
                                        NLOPT_LN_SBPLX};

/* One constraint METRIC <= VALUE (sign 1) or METRIC >= VALUE (sign -1). */
typedef struct {
  char metric[KEY_LEN];
  int sign;
  double value;
} constraint;

struct an_optimize {
  an_sweep *s;
  char metric[KEY_LEN];
  int maximize, nc, evaluations, algorithm;
  constraint c[MAX_CONSTRAINTS];
};

/* The value of top-level key name of the file, or NULL. */
static const node *top(const an_sweep *s, const char *name) {
  for (size_t i = 0; i < s->root->n; i++)
    if (!strcmp(s->root->key[i]->text, name)) return s->root->item[i];
  return NULL;
}

/* objective: {maximize: METRIC} or {minimize: METRIC}. */
static int read_objective(an_optimize *o, ctx *c) {
  const node *v = top(o->s, "objective");
  char buf[96];
  if (!v) return cfg_fail(c, o->s->root, "objective", "missing: {maximize: METRIC} or {minimize: METRIC}");
  if (v->kind != NODE_MAPPING || v->n != 1 || v->key[0]->kind != NODE_SCALAR)
    return cfg_fail(c, v, "objective", "expected {maximize: METRIC} or {minimize: METRIC}, got %s",
                    cfg_describe(v, buf, sizeof buf));
  const char *k = v->key[0]->text;
  const node *m = v->item[0];
  if (strcmp(k, "maximize") && strcmp(k, "minimize")) {
    static const char *const names[] = {"maximize", "minimize"};
    char key[KEY_LEN + 16];
    snprintf(key, sizeof key, "objective.%s", k);
    return cfg_unknown_key(c, v->key[0], key, k, names, 2);
  }
  o->maximize = !strcmp(k, "maximize");
  if (m->kind != NODE_SCALAR || !an_sweep_is_metric(m->text))
    return cfg_fail(c, m, o->maximize ? "objective.maximize" : "objective.minimize",
                    "expected a numeric column of results.csv like metrics.forward_speed, got %s",
                    cfg_describe(m, buf, sizeof buf));
  snprintf(o->metric, sizeof o->metric, "%s", m->text);
  return 0;
}

/* constraints: a list of "METRIC <= VALUE" or "METRIC >= VALUE". */
static int read_constraints(an_optimize *o, ctx *c) {
  const node *v = top(o->s, "constraints");
  char buf[96], key[64];
  if (!v) return 0;
  if (v->kind != NODE_SEQUENCE || v->n > MAX_CONSTRAINTS)
    return cfg_fail(c, v, "constraints", "expected a list of at most %d lines like "
                    "'metrics.torque.M3.peak <= 2.5', got %s", MAX_CONSTRAINTS,
                    cfg_describe(v, buf, sizeof buf));
  for (size_t i = 0; i < v->n; i++) {
    const node *x = v->item[i];
    constraint *k = &o->c[o->nc];
    cfg_item_key(key, sizeof key, "constraints", i);
    char m[KEY_LEN], op[4], rest[2];
    double val = 0;
    if (x->kind != NODE_SCALAR ||
        sscanf(x->text, "%255s %3s %lf %1s", m, op, &val, rest) != 3 ||
        (strcmp(op, "<=") && strcmp(op, ">=")) || !isfinite(val))
      return cfg_fail(c, x, key, "expected 'METRIC <= VALUE' or 'METRIC >= VALUE', got %s",
                      cfg_describe(x, buf, sizeof buf));
    if (!an_sweep_is_metric(m))
      return cfg_fail(c, x, key, "'%s' is not a numeric column of results.csv", m);
    if (o->algorithm != 0)
      return cfg_fail(c, x, key, "only algorithm cobyla takes constraints");
    snprintf(k->metric, sizeof k->metric, "%s", m);
    k->sign = op[0] == '<' ? 1 : -1;
    k->value = val;
    o->nc++;
  }
  return 0;
}

/* Load OPT.yaml. */
an_optimize *an_optimize_load(const char *path, char *err, size_t errlen) {
  an_optimize *o = calloc(1, sizeof *o);
  if (!o) { snprintf(err, errlen, "%s: out of memory", path); return NULL; }
  if (!(o->s = an_sweep_load(path, AN_OPTIMIZE_FILE, err, errlen))) {
    free(o);
    return NULL;
  }
  ctx c = {err, errlen, o->s->path};
  const node *a = top(o->s, "algorithm"), *e = top(o->s, "evaluations");
  int rc = 0, algo = 0;
  double n = 100;
  if (a) rc = cfg_get_choice(a, "algorithm", algo_names, COUNT(algo_names), &algo, &c);
  o->algorithm = algo;
  if (!rc && e) rc = cfg_get_number(e, "evaluations", "an integer", &n, &c);
  if (!rc && (n != floor(n) || n < 1 || n > 1e7))
    rc = cfg_fail(&c, e, "evaluations", "expected an integer from 1 to 10000000, got %s", e->text);
  o->evaluations = (int)n;
  if (!rc) rc = read_objective(o, &c);
  if (!rc) rc = read_constraints(o, &c);
  if (rc) {
    an_optimize_free(o);
    return NULL;
  }
  return o;
}

/* Release. */
void an_optimize_free(an_optimize *o) {
  if (!o) return;
  an_sweep_free(o->s);
  free(o);
}

const an_sweep *an_optimize_sweep(const an_optimize *o) { return o->s; }

/* ------------------------------------------------------ the generic search */

typedef struct {
  an_opt_fn f;
  void *user;
  int n, m;
  double *cons; /* m */
  double *last_x;
  int stopped;
} box_call;

/* NLopt objective: the user's, constraints kept for the constraint callbacks. */
static double box_f(unsigned n, const double *x, double *grad, void *data) {
  box_call *b = data;
  (void)n;
  (void)grad;
  memcpy(b->last_x, x, sizeof(double) * (size_t)b->n);
  return b->f(x, b->user, b->cons);
}

/* NLopt constraints: those of the last objective call at the same x, or a fresh call. */
static void box_c(unsigned m, double *r, unsigned n, const double *x, double *grad, void *data) {
  box_call *b = data;
  (void)grad;
  if (memcmp(b->last_x, x, sizeof(double) * n)) box_f(n, x, NULL, b);
  memcpy(r, b->cons, sizeof(double) * m);
}

/* Minimise f over the box [lo, hi] from x with algorithm (an_optimize_algorithm
 * index), at most evals calls; m constraints cons <= 0. */
int an_optimize_box(int n, const double *lo, const double *hi, double *x, int m, an_opt_fn f,
                    void *user, int algorithm, int evals, double step, double *fbest) {
  nlopt_opt opt = nlopt_create(algos[algorithm], (unsigned)n);
  if (!opt) return -1;
  box_call b = {f, user, n, m, calloc((size_t)(m > 0 ? m : 1), sizeof(double)),
                calloc((size_t)n, sizeof(double)), 0};
  for (int i = 0; i < n; i++) b.last_x[i] = NAN;
  double *tol = calloc((size_t)(m > 0 ? m : 1), sizeof(double));
  nlopt_set_lower_bounds(opt, lo);
  nlopt_set_upper_bounds(opt, hi);
  nlopt_set_min_objective(opt, box_f, &b);
  if (m > 0) nlopt_add_inequality_mconstraint(opt, (unsigned)m, box_c, &b, tol);
  nlopt_set_maxeval(opt, evals);
  nlopt_set_xtol_abs1(opt, 1e-7);
  nlopt_set_initial_step1(opt, step);
  nlopt_result r = nlopt_optimize(opt, x, fbest);
  nlopt_destroy(opt);
  free(b.cons);
  free(b.last_x);
  free(tol);
  return r < 0 && r != NLOPT_FORCED_STOP && r != NLOPT_ROUNDOFF_LIMITED ? -1 : 0;
}

/* The index of an algorithm name, -1 when unknown. */
int an_optimize_algorithm(const char *name) {
  for (int i = 0; i < COUNT(algo_names); i++)
    if (!strcmp(name, algo_names[i])) return i;
  return -1;
}

/* -------------------------------------------------------- runs as evaluations */

typedef struct {
  an_optimize *o;
  FILE *hist;
  volatile sig_atomic_t *stop;
  int k;              /* evaluations done */
  double best, *xbest, *v; /* best objective (minimised), its unit point; key values */
  int have_best;
} opt_state;

/* The key values of unit point u. */
static void key_values(const an_sweep *s, const double *u, double *v) {
  for (int j = 0; j < s->nvary; j++) {
    const sweep_key *k = &s->vary[j];
    v[j] = k->log ? exp(log(k->min) + u[j] * (log(k->max) - log(k->min)))
                  : k->min + u[j] * (k->max - k->min);
    if (u[j] <= 0) v[j] = k->min;
    if (u[j] >= 1) v[j] = k->max;
  }
}

/* One evaluation: the run at unit point u, its history row; the objective
 * (to minimise) and the constraints (<= 0 where met). */
static double evaluate(const double *u, void *user, double *cons) {
  opt_state *st = user;
  an_optimize *o = st->o;
  const an_sweep *s = o->s;
  if (st->stop && *st->stop) return PENALTY;
  key_values(s, u, st->v);
  an_config cfg;
  char err[1024], status[1100];
  an_run_summary sum;
  int ok = 0;
  char *row = NULL;
  double f = PENALTY;
  for (int i = 0; i < o->nc; i++) cons[i] = PENALTY;
  if (an_sweep_config_at(s, st->v, &cfg, err, sizeof err)) {
    snprintf(status, sizeof status, "invalid: %s", err);
    row = sweep_row_at(s, st->k, st->v, status, NULL);
  } else {
    an_run_options opt = {st->stop, NULL, NULL};
    int rc = an_run(&cfg, NULL, &opt, &sum, err, sizeof err);
    an_config_free(&cfg);
    if (rc == 2) {
      snprintf(status, sizeof status, "invalid: %s", err);
      row = sweep_row_at(s, st->k, st->v, status, NULL);
    } else {
      row = sweep_row_at(s, st->k, st->v, NULL, &sum);
      double x;
      ok = sum.outcome == AN_RUN_OK && !an_sweep_metric(&sum, o->metric, &x) && isfinite(x);
      if (ok) f = o->maximize ? -x : x;
      for (int i = 0; ok && i < o->nc; i++) {
        ok = !an_sweep_metric(&sum, o->c[i].metric, &x) && isfinite(x);
        cons[i] = ok ? o->c[i].sign * (x - o->c[i].value) : PENALTY;
      }
      an_run_summary_free(&sum);
    }
  }
  if (row) fputs(row, st->hist);
  fflush(st->hist);
  free(row);
  int feasible = ok;
  for (int i = 0; feasible && i < o->nc; i++) feasible = cons[i] <= 0;
  if (feasible && (!st->have_best || f < st->best)) {
    st->best = f;
    st->have_best = 1;
    memcpy(st->xbest, st->v, sizeof(double) * (size_t)s->nvary);
  }
  st->k++;
  return f;
}

/* Run the optimisation into outdir/history.csv, the best configuration into
 * outdir/best.yaml; *best its objective (as given: maximised or minimised). */
int an_optimize_run(an_optimize *o, const char *outdir, volatile sig_atomic_t *stop,
                    double *best, int *evals, char *err, size_t errlen) {
  const an_sweep *s = o->s;
  int n = s->nvary;
  char path[AN_PATH + 32];
  double *lo = calloc((size_t)n, sizeof(double)), *hi = calloc((size_t)n, sizeof(double)),
         *u = calloc((size_t)n, sizeof(double)), *xb = calloc((size_t)n, sizeof(double)),
         *v = calloc((size_t)n, sizeof(double));
  opt_state st = {o, NULL, stop, 0, 0, xb, v, 0};
  int rc = -1;
  snprintf(path, sizeof path, "%s/history.csv", outdir);
  if (!lo || !hi || !u || !xb || !v || !(st.hist = fopen(path, "w"))) {
    snprintf(err, errlen, "%s: cannot write", path);
    goto out;
  }
  char *header = an_sweep_header(s);
  fputs(header ? header : "", st.hist);
  free(header);
  for (int j = 0; j < n; j++) { /* start at the base's value, clipped into the range */
    const sweep_key *k = &s->vary[j];
    double x[SWEEP_MAX_ELEM];
    int m = cfg_get_numbers(&s->base_cfg, k->base, x, SWEEP_MAX_ELEM, NULL);
    int e = k->elem >= 0 ? k->elem : 0;
    double b = m > e ? x[e] : k->min;
    b = b < k->min ? k->min : b > k->max ? k->max : b;
    hi[j] = 1;
    u[j] = k->log ? log(b / k->min) / log(k->max / k->min) : (b - k->min) / (k->max - k->min);
  }
  double f;
  if (an_optimize_box(n, lo, hi, u, o->nc, evaluate, &st, o->algorithm, o->evaluations, 0.1, &f)) {
    snprintf(err, errlen, "NLopt %s stopped with an error", algo_names[o->algorithm]);
    goto out;
  }
  *evals = st.k;
  if (!st.have_best) {
    snprintf(err, errlen, "no run met the constraints (see %s)", path);
    rc = 1;
    goto out;
  }
  *best = o->maximize ? -st.best : st.best;
  an_config cfg;
  snprintf(path, sizeof path, "%s/best.yaml", outdir);
  FILE *bf = NULL;
  if (an_sweep_config_at(s, xb, &cfg, err, errlen)) goto out;
  if (!(bf = fopen(path, "w")) || an_config_write_yaml(&cfg, bf)) {
    snprintf(err, errlen, "%s: cannot write", path);
  } else {
    rc = 0;
  }
  if (bf && fclose(bf)) rc = -1;
  an_config_free(&cfg);
out:
  if (st.hist && fclose(st.hist)) rc = -1;
  free(lo);
  free(hi);
  free(u);
  free(xb);
  free(v);
  return rc;
}

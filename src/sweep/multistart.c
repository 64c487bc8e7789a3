/* Multi-start (docs/sweeps.md "Parallel evaluations"): independent local
 * searches of one NLopt algorithm from the given point and from Sobol points
 * of the box, the budget of evaluations split among them, on the threads of
 * the sweep's pool (pool.c); and the ordered text that writes their rows in
 * start order, whatever order they come in. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sweep_priv.h"

#define SOBOL_MAX_DIM 40 /* GSL's Sobol */

/* Evaluations of start k of starts sharing evals. */
int an_optimize_budget(int evals, int starts, int k) {
  return evals / starts + (k < evals % starts);
}

/* The searches under way. */
typedef struct {
  int n, m;
  const double *lo, *hi;
  an_opt_fn f;
  void *const *users;
  const an_multistart *ms;
  double *x;  /* starts x n: the start points, then the minimisers */
  double *fx; /* starts: NLopt's minimum, INFINITY when not run */
  int *rc;    /* starts: 0 done, -1 NLopt failed, 1 not run */
} search;

/* Start k: a local search from its point. */
static int search_task(void *user, int k) {
  search *s = user;
  const an_multistart *ms = s->ms;
  s->rc[k] = an_optimize_box(s->n, s->lo, s->hi, s->x + (size_t)k * s->n, s->m, s->f, s->users[k],
                             ms->algorithm, an_optimize_budget(ms->evals, ms->starts, k), ms->step,
                             &s->fx[k]);
  if (ms->done) ms->done(s->users[k], k);
  return 0;
}

/* The start points: x, then Sobol points mapped on the box. */
static int start_points(const search *s, const double *x) {
  int n = s->n, S = s->ms->starts;
  memcpy(s->x, x, sizeof(double) * (size_t)n);
  if (S == 1) return 0;
  if (n > SOBOL_MAX_DIM || sweep_sobol(n, S - 1, s->ms->seed, s->x + n)) return -1;
  for (size_t i = (size_t)n; i < (size_t)S * n; i++) {
    int j = (int)(i % (size_t)n);
    s->x[i] = s->lo[j] + s->x[i] * (s->hi[j] - s->lo[j]);
  }
  return 0;
}

/* Minimise f from ms->starts points; the best minimiser into x. */
int an_optimize_multistart(int n, const double *lo, const double *hi, double *x, int m,
                           an_opt_fn f, void *const *users, const an_multistart *ms,
                           double *fbest) {
  int S = ms->starts, rc = -1;
  if (S < 1 || ms->evals < S) return -1;
  search s = {n, m, lo, hi, f, users, ms, malloc(sizeof(double) * (size_t)S * n),
              malloc(sizeof(double) * (size_t)S), malloc(sizeof(int) * (size_t)S)};
  if (!s.x || !s.fx || !s.rc || start_points(&s, x)) goto out;
  for (int k = 0; k < S; k++) {
    s.fx[k] = INFINITY;
    s.rc[k] = 1;
  }
  int jobs = ms->jobs < 1 ? 1 : ms->jobs > S ? S : ms->jobs;
  an_pool *p = sweep_pool_start(S, jobs, ms->stop, search_task, NULL, &s, NULL);
  if (!p || an_pool_finish(p)) goto out;
  int best = -1;
  rc = 0;
  for (int k = 0; k < S; k++) {
    if (s.rc[k] < 0) rc = -1;
    if (!s.rc[k] && (best < 0 || s.fx[k] < s.fx[best])) best = k;
  }
  if (best >= 0) {
    memcpy(x, s.x + (size_t)best * n, sizeof(double) * (size_t)n);
    *fbest = s.fx[best];
  } else if (!rc) {
    rc = 1;
  }
out:
  free(s.x);
  free(s.fx);
  free(s.rc);
  return rc;
}

/* ------------------------------------------------------- the ordered text */

struct sweep_ordered {
  FILE *f;
  pthread_mutex_t mu;
  int n, next; /* streams; the one written straight to f */
  char **buf;  /* n: what a later stream has so far */
  size_t *len, *cap;
  int *done, failed;
};

/* A writer of n streams into f. */
sweep_ordered *sweep_ordered_open(FILE *f, int n) {
  sweep_ordered *w = calloc(1, sizeof *w);
  if (!w) return NULL;
  w->f = f;
  w->n = n;
  w->buf = calloc((size_t)n, sizeof *w->buf);
  w->len = calloc((size_t)n, sizeof *w->len);
  w->cap = calloc((size_t)n, sizeof *w->cap);
  w->done = calloc((size_t)n, sizeof *w->done);
  pthread_mutex_init(&w->mu, NULL);
  if (!w->buf || !w->len || !w->cap || !w->done) {
    sweep_ordered_close(w);
    return NULL;
  }
  return w;
}

/* Append text to the buffer of stream k. */
static int buffer(sweep_ordered *w, int k, const char *text) {
  size_t m = strlen(text);
  if (w->len[k] + m + 1 > w->cap[k]) {
    size_t cap = 2 * (w->len[k] + m + 1);
    char *b = realloc(w->buf[k], cap);
    if (!b) return -1;
    w->buf[k] = b;
    w->cap[k] = cap;
  }
  memcpy(w->buf[k] + w->len[k], text, m + 1);
  w->len[k] += m;
  return 0;
}

/* Write text on f and flush it. */
static int emit(sweep_ordered *w, const char *text, size_t m) {
  return fwrite(text, 1, m, w->f) != m || fflush(w->f) ? -1 : 0;
}

/* Add text to stream k (thread-safe). */
int sweep_ordered_put(sweep_ordered *w, int k, const char *text) {
  pthread_mutex_lock(&w->mu);
  int rc = k == w->next ? emit(w, text, strlen(text)) : buffer(w, k, text);
  if (rc) w->failed = 1;
  pthread_mutex_unlock(&w->mu);
  return rc;
}

/* Stream k is complete: write the buffers of the streams now in turn. */
int sweep_ordered_end(sweep_ordered *w, int k) {
  pthread_mutex_lock(&w->mu);
  w->done[k] = 1;
  while (w->next < w->n && w->done[w->next]) {
    if (++w->next < w->n && w->len[w->next] && emit(w, w->buf[w->next], w->len[w->next]))
      w->failed = 1;
    if (w->next < w->n) {
      free(w->buf[w->next]);
      w->buf[w->next] = NULL;
      w->len[w->next] = w->cap[w->next] = 0;
    }
  }
  int rc = w->failed ? -1 : 0;
  pthread_mutex_unlock(&w->mu);
  return rc;
}

/* Release; -1 when a write failed. */
int sweep_ordered_close(sweep_ordered *w) {
  if (!w) return 0;
  int rc = w->failed ? -1 : 0;
  for (int k = 0; w->buf && k < w->n; k++) free(w->buf[k]);
  free(w->buf);
  free(w->len);
  free(w->cap);
  free(w->done);
  pthread_mutex_destroy(&w->mu);
  free(w);
  return rc;
}

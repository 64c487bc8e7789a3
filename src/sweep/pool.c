/* The threads of a sweep (docs/sweeps.md "Parallel"): each takes the next
 * task not yet done, in index order, and does it; for a sweep a task is a
 * run without a row, run on its own configuration, its row added; for an
 * optimisation a task is one local search (optimize.c).  The library has no
 * global state, so a task gives the same bits whatever thread does it. */
#include <pthread.h>
#include <stdlib.h>

#include "sweep_priv.h"

struct an_pool {
  int ntask;
  sweep_task_fn work;
  sweep_skip_fn skip;
  void *user, *own; /* own: freed with the pool */
  volatile sig_atomic_t *stop;
  pthread_mutex_t mu;
  int next, running, failed, nthread;
  pthread_t *th;
};

/* The next task to do, or -1. */
int an_pool_take(an_pool *p) {
  pthread_mutex_lock(&p->mu);
  while (p->next < p->ntask && p->skip && p->skip(p->user, p->next)) p->next++;
  int i = (p->stop && *p->stop) || p->next >= p->ntask ? -1 : p->next++;
  pthread_mutex_unlock(&p->mu);
  return i;
}

/* A thread: does tasks until none is left, one is stopped or one fails. */
static void *worker(void *arg) {
  an_pool *p = arg;
  int i;
  while ((i = an_pool_take(p)) >= 0) {
    int rc = p->work(p->user, i);
    if (rc > 0) break; /* stopped */
    if (rc < 0) {
      pthread_mutex_lock(&p->mu);
      p->failed = 1;
      p->next = p->ntask; /* no point going on */
      pthread_mutex_unlock(&p->mu);
      break;
    }
  }
  pthread_mutex_lock(&p->mu);
  p->running--;
  pthread_mutex_unlock(&p->mu);
  return NULL;
}

/* Start jobs threads over ntask tasks. */
an_pool *sweep_pool_start(int ntask, int jobs, volatile sig_atomic_t *stop, sweep_task_fn work,
                          sweep_skip_fn skip, void *user, void *own) {
  an_pool *p = calloc(1, sizeof *p);
  if (!p) {
    free(own);
    return NULL;
  }
  *p = (an_pool){.ntask = ntask, .work = work, .skip = skip, .user = user, .own = own,
                 .stop = stop};
  pthread_mutex_init(&p->mu, NULL);
  p->th = calloc((size_t)(jobs > 0 ? jobs : 1), sizeof *p->th);
  if (!p->th) {
    an_pool_finish(p);
    return NULL;
  }
  pthread_mutex_lock(&p->mu);
  for (int k = 0; k < jobs; k++) {
    if (pthread_create(&p->th[p->nthread], NULL, worker, p)) break;
    p->nthread++;
    p->running++;
  }
  pthread_mutex_unlock(&p->mu);
  if (jobs > 0 && p->nthread == 0) {
    an_pool_finish(p);
    return NULL;
  }
  return p;
}

/* A sweep's tasks: its runs, into its table. */
typedef struct {
  const an_sweep *s;
  an_results *r;
  const char *outdir;
  volatile sig_atomic_t *stop;
} sweep_tasks;

/* Whether run i has its row already. */
static int run_has_row(void *user, int i) { return an_results_has(((sweep_tasks *)user)->r, i); }

/* Do run i and add its row: 0, 1 when stopped, -1 when the row was not written. */
static int run_task(void *user, int i) {
  sweep_tasks *t = user;
  char *row = NULL;
  if (an_sweep_do(t->s, i, t->outdir, t->stop, &row)) return 1;
  int bad = !row || an_results_add(t->r, i, row);
  free(row);
  return bad ? -1 : 0;
}

/* Start the threads of a sweep. */
an_pool *an_pool_start(const an_sweep *s, an_results *r, const char *outdir, int jobs,
                       volatile sig_atomic_t *stop) {
  sweep_tasks *t = malloc(sizeof *t);
  if (!t) return NULL;
  *t = (sweep_tasks){s, r, outdir, stop};
  return sweep_pool_start(s->nrun, jobs, stop, run_task, run_has_row, t, t);
}

/* Whether every thread is done. */
int an_pool_idle(an_pool *p) {
  pthread_mutex_lock(&p->mu);
  int idle = p->running == 0;
  pthread_mutex_unlock(&p->mu);
  return idle;
}

/* Join and release. */
int an_pool_finish(an_pool *p) {
  for (int k = 0; k < p->nthread; k++) pthread_join(p->th[k], NULL);
  int rc = p->failed ? -1 : 0;
  pthread_mutex_destroy(&p->mu);
  free(p->th);
  free(p->own);
  free(p);
  return rc;
}

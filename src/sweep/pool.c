/* The threads of a sweep (docs/sweeps.md "Parallel"): each takes the next run
 * without a row, in index order, runs it on its own configuration and adds
 * its row; the library has no global state, so a row is the same bits
 * whatever thread made it. */
#include <pthread.h>
#include <stdlib.h>

#include "sweep_priv.h"

struct an_pool {
  const an_sweep *s;
  an_results *r;
  const char *outdir;
  volatile sig_atomic_t *stop;
  pthread_mutex_t mu;
  int next, running, failed, nthread;
  pthread_t *th;
};

/* The next run to do, or -1. */
int an_pool_take(an_pool *p) {
  pthread_mutex_lock(&p->mu);
  while (p->next < p->s->nrun && an_results_has(p->r, p->next)) p->next++;
  int i = (p->stop && *p->stop) || p->next >= p->s->nrun ? -1 : p->next++;
  pthread_mutex_unlock(&p->mu);
  return i;
}

/* A thread: runs until none is left. */
static void *worker(void *arg) {
  an_pool *p = arg;
  int i;
  while ((i = an_pool_take(p)) >= 0) {
    char *row = NULL;
    if (an_sweep_do(p->s, i, p->outdir, p->stop, &row)) break; /* stopped */
    int bad = !row || an_results_add(p->r, i, row);
    free(row);
    if (bad) {
      pthread_mutex_lock(&p->mu);
      p->failed = 1;
      p->next = p->s->nrun; /* no point going on */
      pthread_mutex_unlock(&p->mu);
      break;
    }
  }
  pthread_mutex_lock(&p->mu);
  p->running--;
  pthread_mutex_unlock(&p->mu);
  return NULL;
}

/* Start the threads. */
an_pool *an_pool_start(const an_sweep *s, an_results *r, const char *outdir, int jobs,
                       volatile sig_atomic_t *stop) {
  an_pool *p = calloc(1, sizeof *p);
  if (!p) return NULL;
  p->s = s;
  p->r = r;
  p->outdir = outdir;
  p->stop = stop;
  pthread_mutex_init(&p->mu, NULL);
  p->th = calloc((size_t)(jobs > 0 ? jobs : 1), sizeof *p->th);
  if (!p->th) {
    free(p);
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
  free(p);
  return rc;
}

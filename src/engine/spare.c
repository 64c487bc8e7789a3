/* 2 MB pages made ahead for the next run's shape slots (an_cache_spare):
 * mapped once a process by an_run_prestart, faulted in by its thread while
 * the configuration is read (their first touch cost the steps 0.6 ms of page
 * clearing), handed out to the slots' blocks (model.c), and released once
 * that run is over (an_cache_spare_close) and its blocks are given back. */
#include <pthread.h>
#include <stdlib.h>
#include <sys/mman.h>

#include "engine.h"

/* The spare, under its lock; a page is faulted in outside it. */
static struct {
  pthread_mutex_t mu;
  char *base;       /* NULL: none yet, or released */
  size_t len;       /* its bytes, whole 2 MB pages */
  size_t used;      /* handed out, from its start */
  size_t faulted;   /* faulted in, from its end */
  int made;         /* an_cache_spare was called: once a process */
  int out;          /* blocks handed out and not given back */
  int closed;       /* none handed out any more: released once out is 0 */
  int faulting;     /* a page is being faulted in */
} sp = {.mu = PTHREAD_MUTEX_INITIALIZER};

/* Release the spare if it is closed and nothing uses it (lock held). */
static void release_locked(void) {
  if (sp.base && sp.closed && !sp.out && !sp.faulting) {
    free(sp.base);
    sp.base = NULL;
  }
}

/* Reserve `bytes` of 2 MB pages for the large caches made next; once a
 * process.  Advice only: 4 kB pages where the kernel refuses. */
void an_cache_spare(size_t bytes) {
  size_t len = (bytes + AN_HUGE_PAGE - 1) / AN_HUGE_PAGE * AN_HUGE_PAGE;
  pthread_mutex_lock(&sp.mu);
  void *p = NULL;
  if (!sp.made && len && !posix_memalign(&p, AN_HUGE_PAGE, len)) {
#ifdef MADV_HUGEPAGE
    madvise(p, len, MADV_HUGEPAGE);
#endif
    sp.base = p;
    sp.len = len;
  }
  sp.made = 1;
  pthread_mutex_unlock(&sp.mu);
}

/* Fault in the spare's next 2 MB page, from the last: the ramp's slots,
 * made after the phase slots, are the first a run touches; 0 when there is
 * none left (or no spare, or it is closed). */
int an_cache_spare_fault(void) {
  pthread_mutex_lock(&sp.mu);
  char *page = NULL;
  if (sp.base && !sp.closed && sp.faulted < sp.len) {
    page = sp.base + sp.len - sp.faulted - AN_HUGE_PAGE;
    sp.faulted += AN_HUGE_PAGE;
    sp.faulting = 1;
  }
  pthread_mutex_unlock(&sp.mu);
  if (!page) return 0;
#ifdef MADV_POPULATE_WRITE
  madvise(page, AN_HUGE_PAGE, MADV_POPULATE_WRITE); /* Linux 5.14; refused before: faulted on use */
#endif
  pthread_mutex_lock(&sp.mu);
  sp.faulting = 0;
  release_locked();
  pthread_mutex_unlock(&sp.mu);
  return 1;
}

/* The spare's next len bytes for a cache, or NULL. */
void *an_cache_spare_take(size_t len) {
  pthread_mutex_lock(&sp.mu);
  void *p = NULL;
  if (sp.base && !sp.closed && sp.used + len <= sp.len) {
    p = sp.base + sp.used;
    sp.used += len;
    sp.out++;
  }
  pthread_mutex_unlock(&sp.mu);
  return p;
}

/* Whether p lies in the spare (lock held). */
static int holds_locked(const void *p) {
  return sp.base && (const char *)p >= sp.base && (const char *)p < sp.base + sp.len;
}

/* Give back block p if it is the spare's (1; 0: not the spare's). */
int an_cache_spare_give(void *p) {
  pthread_mutex_lock(&sp.mu);
  int mine = holds_locked(p);
  if (mine) {
    sp.out--;
    release_locked();
  }
  pthread_mutex_unlock(&sp.mu);
  return mine;
}

/* Whether p lies in the spare. */
int an_cache_spare_holds(const void *p) {
  pthread_mutex_lock(&sp.mu);
  int mine = holds_locked(p);
  pthread_mutex_unlock(&sp.mu);
  return mine;
}

/* No more blocks from the spare (the run it was made for is over): it is
 * released now, or when its last block is given back. */
void an_cache_spare_close(void) {
  pthread_mutex_lock(&sp.mu);
  if (sp.base) sp.closed = 1; /* (a run before any spare closes nothing) */
  release_locked();
  pthread_mutex_unlock(&sp.mu);
}

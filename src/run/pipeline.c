/* The two-thread run loop (pipeline.h): the trajectory's thread steps
 * instance SYS_AHEAD on the grid and puts each state into a ring of RING
 * entries; the loop's thread takes them in order into the main instance.
 * One writer and one reader per index, C11 atomics; a side that must wait
 * spins for up to SPIN_NS (the other side's step is about 20 us), then
 * sleeps on a condition variable that the other side signals only when
 * someone sleeps.  The thread starts on another processor than the
 * caller's (other_cpus). */
#define _GNU_SOURCE /* sched_getcpu, CPU_SET, pthread_attr_setaffinity_np */
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <time.h>

#include "engine.h" /* an_cache_spare */
#include "pipeline.h"

#define RING 256         /* grid states in flight at most (the loop's thread may do 1 ms of sink work) */
#define SPIN_NS 200000LL /* spin this long before sleeping */
#define AHEAD_IDLE 32    /* states ahead of the loop's thread past which the trajectory's does sink work */
#define BEHIND 8         /* states in the ring past which the trajectory's thread computes the rows' momentum */
#define GO_SPIN_NS 5000000LL /* the new thread spins this long for its system (a wake costs 0.1 to 1 ms) */
#define SPARE_BYTES ((size_t)6 << 20) /* shape slots faulted in ahead: the spiral example's 5.2 MB */
#define TAIL_SPIN_NS 200000LL /* the trajectory made, it waits this long for more of the sink's work */

typedef struct {
  an_pipe_kind kind;
  an_status st;
  double x[SYS_STATE_MAX];
} entry;

struct an_pipe {
  an_system *sys;
  volatile sig_atomic_t *stop;
  pthread_t thread;
  _Atomic long long head; /* entries put (the trajectory's thread writes it) */
  _Atomic long long tail; /* entries taken (the loop's thread writes it) */
  _Atomic int quit;       /* the loop is done: the trajectory stops */
  _Atomic int go;         /* sys is set: the trajectory starts */
  _Atomic int orphan;     /* dropped unused: the thread releases p itself */
  int ahead;              /* started by an_run_prestart, before its run's configuration is read */
  an_sink *_Atomic sink;  /* begun: its work ahead, once the trajectory is made */
  _Atomic int sleepers;   /* threads waiting on cv */
  pthread_mutex_t mu;
  pthread_cond_t cv;
  entry ring[RING];
};

/* Nanoseconds on a monotonic clock. */
static long long now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (long long)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

/* A pause in a spin loop. */
static inline void relax(void) {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

/* Whether the trajectory's thread may put an entry (room in the ring, or quit). */
static int can_put(an_pipe *p) {
  return atomic_load(&p->quit) || atomic_load(&p->head) - atomic_load(&p->tail) < RING;
}

/* Whether the loop's thread may take an entry. */
static int can_take(an_pipe *p) { return atomic_load(&p->head) > atomic_load(&p->tail); }

/* Whether the trajectory's thread has its system (or must quit). */
static int can_go(an_pipe *p) { return atomic_load(&p->go) || atomic_load(&p->quit); }

/* Wait until ready(p): spin for up to spin_ns, then sleep on cv. */
static void wait_spin(an_pipe *p, int (*ready)(an_pipe *), long long spin_ns) {
  if (ready(p)) return;
  long long t0 = now_ns();
  for (int i = 0; !ready(p); i++) {
    relax();
    if ((i & 255) == 255 && now_ns() - t0 > spin_ns) break;
  }
  if (ready(p)) return;
  pthread_mutex_lock(&p->mu);
  atomic_fetch_add(&p->sleepers, 1);
  while (!ready(p)) pthread_cond_wait(&p->cv, &p->mu);
  atomic_fetch_sub(&p->sleepers, 1);
  pthread_mutex_unlock(&p->mu);
}

/* Wait until ready(p), the spin of a step. */
static void wait_until(an_pipe *p, int (*ready)(an_pipe *)) { wait_spin(p, ready, SPIN_NS); }

/* Wake the other side if it sleeps (after an atomic store it waits for). */
static void wake(an_pipe *p) {
  if (!atomic_load(&p->sleepers)) return;
  pthread_mutex_lock(&p->mu);
  pthread_cond_broadcast(&p->cv);
  pthread_mutex_unlock(&p->mu);
}

/* Put e into the ring; -1 when the loop has quit. */
static int put(an_pipe *p, const entry *e) {
  wait_until(p, can_put);
  if (atomic_load(&p->quit)) return -1;
  long long h = atomic_load(&p->head);
  p->ring[h % RING] = *e;
  atomic_store(&p->head, h + 1);
  wake(p);
  return 0;
}

/* The trajectory's thread: the main loop's grid (sys_grid_time), step by
 * step on instance SYS_AHEAD, each state into the ring, until t_end, a
 * failed step, the stop flag or the loop's quit. */
static void *trajectory(void *arg) {
  an_pipe *p = arg;
  /* started before its run: that run's shape slots (an_run_prestart
   * reserved them), faulted in while it is set up */
  if (p->ahead) while (!can_go(p) && an_cache_spare_fault()) {}
  wait_spin(p, can_go, GO_SPIN_NS);
  if (atomic_load(&p->quit)) {
    if (atomic_load(&p->orphan)) { /* detached: nobody joins it */
      pthread_mutex_lock(&p->mu);   /* the dropper is done with p */
      pthread_mutex_unlock(&p->mu);
      pthread_cond_destroy(&p->cv);
      pthread_mutex_destroy(&p->mu);
      free(p);
    }
    return NULL;
  }
  an_system *s = p->sys;
  double T = s->cfg->numerics.t_end, dt = s->cfg->numerics.dt;
  entry e0 = {PIPE_STATE, AN_OK, {0}}; /* the initial state first: its shape computed here */
  s->ops->save(s, SYS_AHEAD, e0.x);
  if (put(p, &e0)) return NULL;
  for (long long k = 1; s->t[SYS_AHEAD] < T && !atomic_load(&p->quit); k++) {
    entry e = {PIPE_STATE, AN_OK, {0}};
    if (p->stop && __atomic_load_n(p->stop, __ATOMIC_RELAXED)) { /* set by another thread */
      e.kind = PIPE_STOPPED;
      put(p, &e);
      break;
    }
    double tg = sys_grid_time(k, dt, T);
    /* the row's momentum here only while the loop's thread is the slower one */
    s->loop_behind = atomic_load(&p->head) - atomic_load(&p->tail) > BEHIND;
    an_status st = s->ops->step(s, SYS_AHEAD, tg);
    while (!st && s->t[SYS_AHEAD] < tg) st = s->ops->step(s, SYS_AHEAD, tg);
    s->ops->save(s, SYS_AHEAD, e.x);
    e.kind = st ? PIPE_FAILED : PIPE_STATE;
    e.st = st;
    if (put(p, &e) || st) break;
    /* well ahead of the loop's thread: a slice of the sink's work ahead */
    an_sink *w = atomic_load(&p->sink);
    if (w && w->idle && atomic_load(&p->head) - atomic_load(&p->tail) > AHEAD_IDLE) w->idle(w);
  }
  /* the trajectory made, while the loop's thread catches up and sums up the
   * run: the sink's work ahead, until none has come for TAIL_SPIN_NS (the
   * other thread may hold the sink's lock for a slice).  The work that
   * comes with the last row is the loop's thread's (an_sink.idle), so the
   * processor is not held until the run's end. */
  an_sink *k = atomic_load(&p->sink);
  long long t0 = now_ns();
  while (k && k->idle && !atomic_load(&p->quit)) {
    if (k->idle(k)) {
      t0 = now_ns();
    } else {
      if (now_ns() - t0 > TAIL_SPIN_NS) break;
      for (int i = 0; i < 64; i++) relax();
    }
  }
  return NULL;
}

/* The processors the trajectory's thread may run on: the process's own but
 * the caller's.  A virtual machine's scheduler that packs threads onto busy
 * processors otherwise starts the thread 1 to 2 ms late, behind the caller's
 * own work, and may keep the two on one processor (docs/performance.md
 * "Two threads").  0 when the process has no other processor. */
static int other_cpus(cpu_set_t *set) {
#ifdef CPU_COUNT
  int c = sched_getcpu();
  if (c < 0 || sched_getaffinity(0, sizeof *set, set) || !CPU_ISSET(c, set) ||
      CPU_COUNT(set) < 2)
    return 0;
  CPU_CLR(c, set);
  return 1;
#else
  (void)set;
  return 0;
#endif
}

/* A fixed-step continuous run without a user gait callback. */
int an_pipe_possible(const an_config *c) {
  return c->body.discretization == AN_CONTINUOUS && c->numerics.integrator == AN_INT_RK4 &&
         c->gait.type != AN_GAIT_USER && c->numerics.dt > 0;
}

/* A thread started ahead of the next run (an_run_prestart), not yet claimed. */
static an_pipe *_Atomic prestarted;

/* A new trajectory's thread, waiting for its system; ahead: started before
 * its run (an_run_prestart). */
static an_pipe *pipe_new(int ahead) {
  an_pipe *p = calloc(1, sizeof *p);
  if (!p) return NULL;
  p->ahead = ahead;
  if (pthread_mutex_init(&p->mu, NULL)) {
    free(p);
    return NULL;
  }
  if (pthread_cond_init(&p->cv, NULL)) {
    pthread_mutex_destroy(&p->mu);
    free(p);
    return NULL;
  }
  pthread_attr_t attr;
  cpu_set_t set;
  int have_attr = !pthread_attr_init(&attr);
  if (have_attr && other_cpus(&set)) pthread_attr_setaffinity_np(&attr, sizeof set, &set);
  int rc = pthread_create(&p->thread, have_attr ? &attr : NULL, trajectory, p);
  if (have_attr) pthread_attr_destroy(&attr);
  if (rc) {
    pthread_cond_destroy(&p->cv);
    pthread_mutex_destroy(&p->mu);
    free(p);
    return NULL;
  }
  return p;
}

/* Start the trajectory's thread, which waits for its system (an_pipe_go):
 * the one started ahead, if any. */
an_pipe *an_pipe_spawn(volatile sig_atomic_t *stop) {
  an_pipe *p = atomic_exchange(&prestarted, NULL);
  if (!p) p = pipe_new(0);
  if (p) p->stop = stop; /* read by the thread after an_pipe_go */
  return p;
}

/* The thread started ahead, if any, told to end (a run that does not use
 * it), without waiting for it: it may not have started yet. */
void an_pipe_drop_prestarted(void) {
  an_pipe *p = atomic_exchange(&prestarted, NULL);
  if (!p) return;
  pthread_t t = p->thread;
  pthread_mutex_lock(&p->mu); /* p is the thread's once this is unlocked */
  atomic_store(&p->orphan, 1);
  atomic_store(&p->quit, 1);
  pthread_cond_broadcast(&p->cv);
  pthread_mutex_unlock(&p->mu);
  pthread_detach(t);
}

/* Start the next run's second thread now (an_run_options.threads 2). */
void an_run_prestart(void) {
  if (atomic_load(&prestarted)) return;
  /* the shape slots' pages mapped here, before the configuration is read:
   * the thread's mapping beside the reading's page faults made them wait
   * for the address space's lock (0.19 ms) */
  an_cache_spare(SPARE_BYTES);
  an_pipe *p = pipe_new(1), *none = NULL;
  if (p && !atomic_compare_exchange_strong(&prestarted, &none, p)) an_pipe_end(p);
}

/* Whether the next entry is there (the loop's thread would not wait for it). */
int an_pipe_has_next(an_pipe *p) { return can_take(p); }

/* Wait for the next entry; its kind (the entry stays in the ring). */
an_pipe_kind an_pipe_wait(an_pipe *p) {
  wait_until(p, can_take);
  return p->ring[atomic_load(&p->tail) % RING].kind;
}

/* The next entry's state into the main instance, taken from the ring; its status. */
an_status an_pipe_take(an_pipe *p) {
  wait_until(p, can_take);
  long long t = atomic_load(&p->tail);
  const entry *e = &p->ring[t % RING];
  an_status st = e->st;
  p->sys->ops->load(p->sys, SYS_MAIN, e->x);
  atomic_store(&p->tail, t + 1);
  wake(p);
  return st;
}

/* Hand system s to p's thread, which steps a copy of its main instance
 * (made here); -1 when s has none (out of memory): p is ended. */
int an_pipe_go(an_pipe *p, an_system *s) {
  if (!s->ops->ahead || s->ops->ahead(s)) {
    an_pipe_end(p);
    return -1;
  }
  p->sys = s;
  atomic_store(&p->go, 1);
  wake(p);
  return 0;
}

/* The sink the run writes into, begun: once the trajectory is made, the
 * thread does its work ahead (an_sink.idle) while the loop catches up. */
void an_pipe_sink(an_pipe *p, an_sink *k) { atomic_store(&p->sink, k); }

/* Stop the trajectory's thread, join it, release p. */
void an_pipe_end(an_pipe *p) {
  if (!p) return;
  atomic_store(&p->quit, 1);
  wake(p);
  pthread_join(p->thread, NULL);
  pthread_cond_destroy(&p->cv);
  pthread_mutex_destroy(&p->mu);
  free(p);
}

/* The two-thread run loop (docs/architecture.md "Two threads"): a second
 * thread makes the trajectory on the time grid (instance SYS_AHEAD) and
 * hands each grid state to the loop through a ring, while the loop's thread
 * computes the fields, metrics, warnings and rows of the states before it on
 * the main instance.  The fields depend on the state alone, so the results
 * are those of one thread to the bit. */
#ifndef AN_RUN_PIPELINE_H
#define AN_RUN_PIPELINE_H

#include "system.h"

typedef struct an_pipe an_pipe;

/* What the next grid state is. */
typedef enum {
  PIPE_STATE = 0,   /* a state on the grid, after a good step */
  PIPE_FAILED = 1,  /* the step failed: the state where it stopped, and why */
  PIPE_STOPPED = 2  /* the stop flag was raised before the step */
} an_pipe_kind;

/* Whether configuration c can run on two threads: a fixed-step continuous
 * run whose gait has no user callback (one call per shape, on the caller's
 * thread). */
int an_pipe_possible(const an_config *c);

/* Start the trajectory's thread, watching stop (may be NULL), before the
 * system is built: it starts on another processor meanwhile (a new thread
 * starts 0.1 to 2 ms late on a virtual machine) and waits, spinning, for
 * an_pipe_go; the one an_run_prestart started, if any.  NULL when out of
 * memory or no thread. */
an_pipe *an_pipe_spawn(volatile sig_atomic_t *stop);
/* End the thread an_run_prestart started, if a run did not take it. */
void an_pipe_drop_prestarted(void);
/* Hand system s to p's thread: it steps from the main instance's state
 * (t = 0); -1 (p ended) when it cannot.  The first state it hands over is
 * that initial state (take it before the first fields: the thread computes
 * each state's shape before handing it over, and the main instance reads
 * the thread's periodic shapes). */
int an_pipe_go(an_pipe *p, an_system *s);

/* Sink k, begun: p's thread does its work ahead (an_sink.idle) when the
 * trajectory is made. */
void an_pipe_sink(an_pipe *p, an_sink *k);
/* Whether the next grid state is there already. */
int an_pipe_has_next(an_pipe *p);
/* Wait for the next grid state; its kind (it stays next). */
an_pipe_kind an_pipe_wait(an_pipe *p);
/* The next grid state (PIPE_STATE or PIPE_FAILED) into the main instance,
 * taken; the status of its step. */
an_status an_pipe_take(an_pipe *p);

/* Stop the trajectory's thread (wherever it is), join it, release p. */
void an_pipe_end(an_pipe *p);

#endif

/* Reliability tests (docs/reliability.md): a run stopped by SIGINT or SIGTERM,
 * or by numerics.closure_bound, ends with exit 1 and every file complete;
 * results are bitwise the same run to run and in parallel threads; 1000 s of
 * swimming keep the quaternions unit, the tail closed and (without fluid) the
 * momentum.  The CLI tests run $ANGUILLA (default build/anguilla) from the
 * repository root, each in its own mkdtemp directory under /tmp. */
#define _XOPEN_SOURCE 700 /* nftw, mkdtemp, kill, nanosleep */

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <ftw.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define WAIT_S 60             /* longest wait for a child run */
#define GROWN_BYTES 40000     /* head.csv written before the signal (about 7 s simulated) */
#define LONG_T_END "100000"   /* a run that would take about a minute */
#define EVERY 0.1             /* output.every of the interrupted run */
#define NPROBE 3

/* the scratch directory of each test (tests/scratch.h), the runner
 * (tests/runner.h) and the run-file checks, through tests/clitest.h */
#define SCRATCH_PREFIX "/tmp/anguilla_rel_XXXXXX"
#include "clitest.h"

/* Size of a file in bytes, -1 if absent. */
static long file_size(const char *path) {
  struct stat st;
  return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

/* ------------------------------------------------------------- processes */

/* Start `anguilla run ARGV...` (argv NULL-terminated) in folder cwd (NULL:
 * this one) with stdout and stderr in files of dir; returns the child's pid. */
static pid_t spawn(const char *dir, const char *cwd, const char *const *argv) {
  const char *v[MAX_ARGS + 2];
  int n = 0;
  v[n++] = binary();
  v[n++] = "run";
  for (; *argv; argv++) {
    assert_true(n < MAX_ARGS);
    v[n++] = *argv;
  }
  v[n] = NULL;
  char po[PATH_LEN], pe[PATH_LEN];
  rn_cmd c = {.argv = v, .cwd = cwd, .out = path_join(po, dir, "stdout.txt"),
              .err = path_join(pe, dir, "stderr.txt"), .timeout_s = WAIT_S};
  return rn_start(&c);
}

/* Wait for the child at most WAIT_S seconds (then kill it and fail); its
 * exit status, failing the test unless it exited normally. */
static int wait_exit(pid_t pid) {
  rn_result r = rn_wait(pid, WAIT_S);
  return rn_exit_code(&r, "the run");
}

/* Run in folder cwd (NULL: this one) to the end; the exit status, with
 * stderr into err (malloc'd) if set. */
static int run_wait(const char *dir, const char *cwd, const char *const *argv, char **err) {
  int rc = wait_exit(spawn(dir, cwd, argv));
  char pe[PATH_LEN];
  path_join(pe, dir, "stderr.txt");
  if (err) *err = slurp(pe, NULL);
  return rc;
}

/* ------------------------------------------------------------ file checks */

/* A complete CSV: rows and the first and closure columns of the last one. */
typedef struct {
  int nrows, ncols;
  double first_t, last_t;     /* column 0 of the first and last rows */
  double *col0;               /* column 0 of every row (malloc'd) */
} csv_info;

/* Assert that dir/name is complete: a header, every row ending with a
 * newline with as many fields as the header, every field a finite number. */
static csv_info csv_check(const char *dir, const char *name) {
  char p[PATH_LEN];
  char *text = slurp(path_join(p, dir, name), NULL);
  csv_info c = {0, 1, 0, 0, NULL};
  char *line = strchr(text, '\n');
  if (!line) fail_msg("%s: no header line", p);
  for (const char *s = text; s < line; s++) c.ncols += *s == ',';
  line++;
  size_t cap = 1024;
  c.col0 = malloc(cap * sizeof(double));
  assert_non_null(c.col0);
  while (*line) {
    char *end = strchr(line, '\n');
    if (!end) fail_msg("%s: partial last line after row %d", p, c.nrows);
    *end = '\0';
    int k = 0;
    for (const char *s = line;; k++) {
      char *q;
      double x = strtod(s, &q);
      if (q == s || (*q != ',' && *q != '\0') || !isfinite(x))
        fail_msg("%s: row %d field %d is not a finite number: '%s'", p, c.nrows + 1, k + 1, line);
      if (k == 0) {
        if ((size_t)c.nrows == cap) {
          cap *= 2;
          c.col0 = realloc(c.col0, cap * sizeof(double));
          assert_non_null(c.col0);
        }
        c.col0[c.nrows] = x;
      }
      if (*q == '\0') break;
      s = q + 1;
    }
    if (k + 1 != c.ncols) fail_msg("%s: row %d has %d fields, the header %d", p, c.nrows + 1, k + 1, c.ncols);
    c.nrows++;
    line = end + 1;
  }
  if (c.nrows > 0) {
    c.first_t = c.col0[0];
    c.last_t = c.col0[c.nrows - 1];
  }
  free(text);
  return c;
}

/* The number after "at t = " in a status text. */
static double status_time(const char *status) {
  const char *p = strstr(status, "at t = ");
  if (!p) fail_msg("status '%s' does not say when", status);
  char *end;
  double t = strtod(p + 7, &end);
  if (end == p + 7 || strncmp(end, " s", 2)) fail_msg("status '%s': no time in s", status);
  return t;
}

/* Assert that stderr is exactly one line holding mention. */
static void assert_one_line(const char *err, const char *mention) {
  const char *nl = strchr(err, '\n');
  if (!nl || nl[1] != '\0') fail_msg("stderr is not one line: '%s'", err);
  if (!strstr(err, mention)) fail_msg("stderr does not say '%s': %s", mention, err);
}

/* ============================================================ interrupts */

/* Start a long run, signal it once its head.csv has grown, and check the
 * contract: exit 1, one line on stderr, summary.json "interrupted by NAME at
 * t = T s" with T its t_end, the six files complete up to the last output
 * time and no temporary file. */
static void check_interrupt(const fx *f, int sig, const char *name) {
  char out[PATH_LEN], tmp[PATH_LEN], p[PATH_LEN], status[256];
  path_join(out, f->dir, "out");
  path_join(tmp, out, ".head.csv.tmp");
  const char *argv[] = {"examples/spiral.yaml", "-o", out, "--quiet",
                        "--set", "numerics.t_end=" LONG_T_END,
                        "--set", "output.every=0.1",
                        "--set", "output.snapshots=[0,0.5,1,1.5,2,2.5,3]",
                        "--set", "output.probes=[0.5,1,1.5]", NULL};
  pid_t pid = spawn(f->dir, NULL, argv);
  for (int ms = 0; file_size(tmp) < GROWN_BYTES; ms += 5) {
    int ws;
    if (rn_ended(pid, &ws)) fail_msg("the run ended before the signal");
    if (ms > 1000 * WAIT_S) {
      kill(pid, SIGKILL);
      rn_wait(pid, 0);
      fail_msg("%s did not grow within %d s", tmp, WAIT_S);
    }
    rn_sleep_ms(5);
  }
  assert_int_equal(kill(pid, sig), 0);
  int rc = wait_exit(pid);
  char *err = slurp(path_join(p, f->dir, "stderr.txt"), NULL);
  if (rc != 1) fail_msg("exit %d after %s, expected 1; stderr: %s", rc, name, err);
  char mention[64];
  snprintf(mention, sizeof mention, "interrupted by %s", name);
  assert_one_line(err, mention);
  free(err);

  assert_run_files(out);
  char *js = slurp(path_join(p, out, "summary.json"), NULL);
  json_string(js, "status", status, sizeof status);
  if (strncmp(status, mention, strlen(mention))) fail_msg("summary status '%s'", status);
  double t_stop = status_time(status), t_end = json_number(js, "t_end");
  assert_true(fabs(t_stop - t_end) <= 1e-8 * (1 + t_end));
  assert_true(t_end < atof(LONG_T_END));
  free(js);

  csv_info h = csv_check(out, "head.csv"), fl = csv_check(out, "fields.csv");
  csv_info tq = csv_check(out, "torque.csv"), b = csv_check(out, "body.csv");
  print_message("%s: stopped at t = %.6g s, %d head rows\n", name, t_end, h.nrows);
  assert_true(h.nrows >= 10);
  for (int i = 0; i < h.nrows; i++) /* one row per output time, none missing */
    if (fabs(h.col0[i] - EVERY * i) > 1e-9 * (1 + i)) fail_msg("head.csv row %d: t = %.17g", i + 1, h.col0[i]);
  assert_true(h.last_t <= t_end && t_end < h.last_t + EVERY * (1 + 1e-9));
  assert_int_equal(tq.nrows, NPROBE * h.nrows);
  assert_true(tq.last_t == h.last_t);
  assert_int_equal(fl.nrows, 7 * b.nrows); /* the seven snapshots, every node */
  free(h.col0);
  free(fl.col0);
  free(tq.col0);
  free(b.col0);

  an_config cfg;
  char msg[512];
  if (an_config_load(&cfg, path_join(p, out, "config.yaml"), 0, NULL, msg, sizeof msg))
    fail_msg("config.yaml of the interrupted run: %s", msg);
  assert_true(cfg.numerics.t_end == atof(LONG_T_END));
  an_config_free(&cfg);
}

/* Ctrl-C: SIGINT ends the run with exit 1 and complete files. */
static void test_interrupt_sigint(void **state) {
  check_interrupt(*state, SIGINT, "SIGINT");
}

/* SIGTERM ends the run the same way. */
static void test_interrupt_sigterm(void **state) {
  check_interrupt(*state, SIGTERM, "SIGTERM");
}

/* ========================================================= closure bound */

/* numerics.closure_bound below the residual of the first step stops the run
 * there (the bound is checked at every step, not only at the samples): exit 1, one line and a summary status naming the residual,
 * the bound and the time, every file complete up to the last good sample. */
static void test_closure_bound_stops(void **state) {
  fx *f = *state;
  char out[PATH_LEN], p[PATH_LEN], status[256];
  path_join(out, f->dir, "out");
  const char *argv[] = {"examples/spiral.yaml", "-o", out, "--quiet",
                        "--set", "numerics.t_end=1", "--set", "numerics.nodes=21",
                        "--set", "output.every=0.1", "--set", "output.snapshots=[0,0.5,1]",
                        "--set", "numerics.closure_bound=1e-9", NULL};
  char *err;
  int rc = run_wait(f->dir, NULL, argv, &err);
  if (rc != 1) fail_msg("exit %d, expected 1; stderr: %s", rc, err);
  assert_one_line(err, "numerics.closure_bound");
  free(err);
  assert_run_files(out);
  char *js = slurp(path_join(p, out, "summary.json"), NULL);
  json_string(js, "status", status, sizeof status);
  print_message("status: %s\n", status);
  if (strncmp(status, "failed: tail closure ", 21) || !strstr(status, "numerics.closure_bound = 1e-09"))
    fail_msg("summary status '%s'", status);
  double t_fail = status_time(status);
  assert_true(fabs(t_fail - json_number(js, "t_end")) < 1e-9);
  free(js);
  csv_info h = csv_check(out, "head.csv");
  /* the rows kept are those within the bound: t = 0 (no motion yet); the run
   * stopped at the first step, t = dt, before the next sample */
  assert_true(h.nrows == 1 && h.last_t == 0 && fabs(t_fail - 0.02) < 1e-12);
  free(h.col0);
  const char *names[3] = {"fields.csv", "torque.csv", "body.csv"};
  for (int k = 0; k < 3; k++) free(csv_check(out, names[k]).col0);
}

/* A bound above every residual changes nothing: exit 0 and status ok. */
static void test_closure_bound_loose(void **state) {
  fx *f = *state;
  char out[PATH_LEN], p[PATH_LEN], status[256];
  path_join(out, f->dir, "out");
  const char *argv[] = {"examples/spiral.yaml", "-o", out, "--quiet",
                        "--set", "numerics.t_end=1", "--set", "numerics.nodes=21",
                        "--set", "output.every=0.1", "--set", "output.snapshots=[0,0.5,1]",
                        "--set", "numerics.closure_bound=1e-3", NULL};
  char *err;
  int rc = run_wait(f->dir, NULL, argv, &err);
  if (rc != 0) fail_msg("exit %d, expected 0; stderr: %s", rc, err);
  free(err);
  char *js = slurp(path_join(p, out, "summary.json"), NULL);
  json_string(js, "status", status, sizeof status);
  assert_string_equal(status, "ok");
  assert_true(json_number(js, "closure_torque") <= 1e-3);
  free(js);
}

/* ======================================================== nothing lost */

/* A run of a table gait whose CSV is named relative to the configuration
 * (folder-relative names everywhere) writes a config.yaml that, run again
 * from its own folder's parent, reads the same CSV: bitwise the same files. */
static void test_rerun_relative_table(void **state) {
  fx *f = *state;
  char p[PATH_LEN];
  FILE *fp = fopen(path_join(p, f->dir, "law.csv"), "w");
  assert_non_null(fp);
  fprintf(fp, "X,t,K1,K2,K3\n");
  for (int i = 0; i <= 4; i++)
    for (int j = 0; j <= 6; j++)
      fprintf(fp, "%g,%g,0,0,%.17g\n", 0.5 * i, 0.5 * j, 0.5 * sin(M_PI * (i - j)) + 0.1 * i);
  assert_int_equal(fclose(fp), 0);
  fp = fopen(path_join(p, f->dir, "table.yaml"), "w");
  assert_non_null(fp);
  fputs("gait:\n  type: table\n  file: law.csv\nnumerics:\n  t_end: 2\n  nodes: 21\n"
        "output:\n  every: 0.1\n  snapshots: [0, 2]\n", fp);
  assert_int_equal(fclose(fp), 0);
  char *err;
  const char *first[] = {"table.yaml", "-o", "a", "--quiet", NULL};
  int rc = run_wait(f->dir, f->dir, first, &err);
  if (rc != 0) fail_msg("exit %d: %s", rc, err);
  free(err);
  const char *again[] = {"a/config.yaml", "-o", "b", "--quiet", NULL};
  rc = run_wait(f->dir, f->dir, again, &err);
  if (rc != 0) fail_msg("rerun of a/config.yaml: exit %d: %s", rc, err);
  free(err);
  for (int k = 0; k < 4; k++) {
    char pa[PATH_LEN], pb[PATH_LEN], da[PATH_LEN], db[PATH_LEN];
    size_t la, lb;
    char *x = slurp(path_join(pa, path_join(da, f->dir, "a"), RUN_FILES[k]), &la);
    char *y = slurp(path_join(pb, path_join(db, f->dir, "b"), RUN_FILES[k]), &lb);
    if (la != lb || memcmp(x, y, la)) fail_msg("%s and %s differ", pa, pb);
    free(x);
    free(y);
  }
}

/* =========================================================== determinism */

#define NCFG 6
#define NTHREAD (2 * NCFG)
#define T_DET 12.0 /* past the ramp: the phase cache is in use */

/* Configuration k of the determinism test: the four paper gaits, a twisting
 * propulsion and the spiral with dopri5, 41 nodes. */
static an_config det_config(int k) {
  an_config c;
  an_config_default(&c);
  c.gait.type = (an_gait_kind)(k < 4 ? k : (k == 4 ? AN_GAIT_PROPULSION : AN_GAIT_SPIRAL));
  an_config_gait_defaults(&c);
  c.numerics.nodes = 41;
  if (k == 4) c.gait.k1_amplitude = 0.4;
  if (k == 5) c.numerics.integrator = AN_INT_DOPRI5;
  return c;
}

/* Bytes of the final state of a run: head state and accelerations, tail
 * residuals, power, step counts, and the fields along the body. */
typedef struct {
  size_t len;
  unsigned char *bytes;
} final_state;

/* Append n bytes of src to s. */
static void put_bytes(final_state *s, const void *src, size_t n) {
  memcpy(s->bytes + s->len, src, n);
  s->len += n;
}

/* Run model m from t = 0 to T_DET on a fresh data object; its final state. */
static final_state run_final(const an_model *m) {
  an_data *d = an_data_create(m);
  final_state s = {0, NULL};
  if (!d) return s;
  size_t N = (size_t)m->nnode;
  s.bytes = malloc(sizeof(double) * (32 + 20 * N) + 4 * sizeof(int));
  if (!s.bytes) { an_data_free(d); return s; }
  int st = an_advance(m, d, T_DET);
  if (!st) st = an_fields(m, d);
  put_bytes(&s, &st, sizeof st);
  put_bytes(&s, &d->t, sizeof(double));
  put_bytes(&s, d->r_o, 3 * sizeof(double));
  put_bytes(&s, d->q_o, 4 * sizeof(double));
  put_bytes(&s, d->v_o, 3 * sizeof(double));
  put_bytes(&s, d->w_o, 3 * sizeof(double));
  put_bytes(&s, d->a_o, 3 * sizeof(double));
  put_bytes(&s, d->dw_o, 3 * sizeof(double));
  put_bytes(&s, &d->closure_force, sizeof(double));
  put_bytes(&s, &d->closure_torque, sizeof(double));
  put_bytes(&s, &d->power, sizeof(double));
  put_bytes(&s, &d->nstep, sizeof(int));
  put_bytes(&s, &d->nshape, sizeof(int));
  put_bytes(&s, &d->nfirst, sizeof(int));
  put_bytes(&s, d->r, 3 * N * sizeof(double));
  put_bytes(&s, d->q, 4 * N * sizeof(double));
  put_bytes(&s, d->rdot, 3 * N * sizeof(double));
  put_bytes(&s, d->n, 3 * N * sizeof(double));
  put_bytes(&s, d->M, 3 * N * sizeof(double));
  put_bytes(&s, d->dM, 3 * N * sizeof(double));
  an_data_free(d);
  return s;
}

/* One thread of the parallel runs: its model, a start barrier, its result. */
typedef struct {
  const an_model *m;
  pthread_barrier_t *start;
  final_state out;
} det_job;

/* Thread body: wait for all threads, then run. */
static void *det_thread(void *arg) {
  det_job *j = arg;
  pthread_barrier_wait(j->start);
  j->out = run_final(j->m);
  return NULL;
}

/* Assert two final states are the same bytes. */
static void assert_same_state(const final_state *a, const final_state *b, const char *what, int k) {
  assert_non_null(a->bytes);
  assert_non_null(b->bytes);
  if (a->len != b->len || memcmp(a->bytes, b->bytes, a->len))
    fail_msg("configuration %d: %s differs from the first sequential run", k, what);
}

/* The same configuration gives bitwise the same final state twice in a row,
 * and in NTHREAD threads running at once (two per configuration, sharing its
 * model, one data object each). */
static void test_threads_bitwise(void **state) {
  (void)state;
  an_model *m[NCFG];
  final_state seq[NCFG];
  for (int k = 0; k < NCFG; k++) {
    an_config c = det_config(k);
    m[k] = tu_model(&c);
    seq[k] = run_final(m[k]);
    final_state again = run_final(m[k]);
    assert_same_state(&seq[k], &again, "a second sequential run", k);
    free(again.bytes);
  }
  pthread_barrier_t start;
  assert_int_equal(pthread_barrier_init(&start, NULL, NTHREAD), 0);
  pthread_t th[NTHREAD];
  det_job job[NTHREAD];
  for (int i = 0; i < NTHREAD; i++) {
    job[i].m = m[i % NCFG];
    job[i].start = &start;
    job[i].out.bytes = NULL;
    assert_int_equal(pthread_create(&th[i], NULL, det_thread, &job[i]), 0);
  }
  for (int i = 0; i < NTHREAD; i++) assert_int_equal(pthread_join(th[i], NULL), 0);
  pthread_barrier_destroy(&start);
  for (int i = 0; i < NTHREAD; i++) {
    assert_same_state(&seq[i % NCFG], &job[i].out, "a parallel run", i % NCFG);
    free(job[i].out.bytes);
  }
  print_message("%d configurations, %d threads: bitwise identical final states\n", NCFG, NTHREAD);
  for (int k = 0; k < NCFG; k++) {
    free(seq[k].bytes);
    an_model_free(m[k]);
  }
}

/* ============================================================= endurance */

#define T_LONG 1000.0
#define DT_VACUUM 0.005   /* momentum drift ~ dt^4: 1.2e-7 (P), 3.5e-5 (H) at 1000 s */
#define BOUND_P 1e-6      /* asserted relative drifts at T_LONG */
#define BOUND_H 1e-4
#define BOUND_CLOSURE 1e-6
#define BOUND_QUAT 1e-14

/* Seconds on a monotonic clock. */
static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Largest ||q| - 1| over the head and the node quaternions (after an_fields). */
static double quat_error(const an_model *m, const an_data *d) {
  double e = 0;
  for (int i = -1; i < m->nnode; i++) {
    const double *q = i < 0 ? d->q_o : d->q + 4 * i;
    double s = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (fabs(s - 1) > e) e = fabs(s - 1);
  }
  return e;
}

/* What an endurance run measured. */
typedef struct {
  double wall, dP, dH, closure, quat, speed_early, speed_late;
} endurance;

/* Run the propulsion gait (fluid or not, step dt) to T_LONG, sampling every
 * 10 s: largest relative momentum drift and tail residual, final quaternion
 * error, mean speed over [99, 100] s and over the last second. */
static endurance endure(int fluid, double dt) {
  an_config c;
  an_config_default(&c);
  c.gait.type = AN_GAIT_PROPULSION;
  an_config_gait_defaults(&c);
  c.numerics.dt = dt;
  c.output.every = dt;
  if (!fluid) { /* a 3-D initial motion: P and H not zero, not aligned */
    c.fluid.model = AN_FLUID_VACUUM;
    const double v[3] = {0.3, 0.1, 0.05}, w[3] = {0.02, -0.03, 0.2};
    memcpy(c.initial.velocity, v, sizeof v);
    memcpy(c.initial.angular_velocity, w, sizeof w);
  }
  an_model *m = tu_model(&c);
  an_data *d = an_data_create(m);
  assert_non_null(d);
  endurance e = {0, 0, 0, 0, 0, 0, 0};
  double P0[3], H0[3], P[3], H[3], r99[3] = {0}, r999[3] = {0};
  an_momentum(m, d, P0, H0);
  double t0 = now();
  for (int k = 1; k <= (int)(T_LONG / 10); k++) {
    if (k == 10) {
      assert_int_equal(an_advance(m, d, 99.0), AN_OK);
      memcpy(r99, d->r_o, sizeof r99);
    }
    if (k == (int)(T_LONG / 10)) {
      assert_int_equal(an_advance(m, d, T_LONG - 1), AN_OK);
      memcpy(r999, d->r_o, sizeof r999);
    }
    assert_int_equal(an_advance(m, d, 10.0 * k), AN_OK);
    if (k == 10) e.speed_early = tu_dist3(d->r_o, r99);
    assert_int_equal(an_fields(m, d), AN_OK);
    if (d->closure_force > e.closure) e.closure = d->closure_force;
    if (d->closure_torque > e.closure) e.closure = d->closure_torque;
    an_momentum(m, d, P, H);
    double a = tu_dist3(P, P0) / tu_norm3(P0), b = tu_dist3(H, H0) / tu_norm3(H0);
    if (!fluid && a > e.dP) e.dP = a;
    if (!fluid && b > e.dH) e.dH = b;
  }
  e.wall = now() - t0;
  e.speed_late = tu_dist3(d->r_o, r999);
  e.quat = quat_error(m, d);
  an_data_free(d);
  an_model_free(m);
  return e;
}

/* 1000 s in vacuum at dt = DT_VACUUM: momentum within BOUND_P and BOUND_H
 * (relative), quaternions unit, the tail closed, all along. */
static void test_endurance_vacuum(void **state) {
  (void)state;
  endurance e = endure(0, DT_VACUUM);
  print_message("vacuum, %g s at dt = %g: %.2f s wall, drift P %.2e H %.2e, closure %.2e, "
                "||q| - 1| %.1e\n", T_LONG, DT_VACUUM, e.wall, e.dP, e.dH, e.closure, e.quat);
  assert_true(e.dP < BOUND_P && e.dH < BOUND_H);
  assert_true(e.closure < BOUND_CLOSURE);
  assert_true(e.quat < BOUND_QUAT);
}

/* 1000 s in the Morison fluid at the default dt: quaternions unit, the tail
 * closed, and the steady speed of 100 s (reached to 1e-10 by then) kept to
 * 1e-8 at the end. */
static void test_endurance_fluid(void **state) {
  (void)state;
  endurance e = endure(1, 0.02);
  print_message("morison, %g s at dt = 0.02: %.2f s wall, closure %.2e, ||q| - 1| %.1e, "
                "speed %.12g m/s at 100 s, %.12g m/s at %g s\n", T_LONG, e.wall, e.closure, e.quat,
                e.speed_early, e.speed_late, T_LONG);
  assert_true(e.closure < BOUND_CLOSURE);
  assert_true(e.quat < BOUND_QUAT);
  assert_true(e.speed_early > 0.1 && fabs(e.speed_late - e.speed_early) < 1e-8 * e.speed_early);
}

/* The test list. */
int main(void) {
#define T(fn) cmocka_unit_test_setup_teardown(fn, setup, teardown)
  const struct CMUnitTest tests[] = {
      T(test_interrupt_sigint),
      T(test_interrupt_sigterm),
      T(test_closure_bound_stops),
      T(test_closure_bound_loose),
      T(test_rerun_relative_table),
      cmocka_unit_test(test_threads_bitwise),
      cmocka_unit_test(test_endurance_vacuum),
      cmocka_unit_test(test_endurance_fluid),
  };
#undef T
  return cmocka_run_group_tests_name("reliability", tests, NULL, NULL);
}

/* `anguilla sweep` through the binary: rows equal separate `anguilla run`s
 * to the bit, threads and MPI ranks give the serial table, a sweep stopped
 * by SIGTERM or killed resumes to the same table, failing runs are rows. */
#define _XOPEN_SOURCE 700 /* nftw, mkdtemp */

#include <signal.h>
#include <time.h>

#include "clitest.h"

/* Runs of a few milliseconds. */
static const char *const BASE =
    "gait: {type: propulsion}\n"
    "numerics: {nodes: 11, t_end: 1, dt: 0.02}\n"
    "output: {every: 0.1, snapshots: [0]}\n";

/* A 3 x 2 grid over the wavelength and the third alpha coefficient. */
static const char *const GRID =
    "base: base.yaml\n"
    "set: {gait.t_ramp: 0.5}\n"
    "vary:\n"
    "  gait.wavelength: {min: 0.5, max: 1.5, points: 3}\n"
    "  gait.alpha[2]: [0.5, 1.0]\n";

/* Write base.yaml and the sweep file name with text; its path into p. */
static void write_sweep(const fx *f, const char *name, const char *text, char *p) {
  char b[PATH_LEN];
  fixture(f, "base.yaml", BASE, b);
  fixture(f, name, text, p);
}

/* Run `anguilla sweep SWEEP -o OUT --quiet` with extra arguments; the exit status. */
static int sweep(const fx *f, const char *path, const char *out, const char *extra1,
                 const char *extra2) {
  args a;
  args_init(&a);
  args_add(&a, "sweep", path, "-o", out, "--quiet", NULL);
  if (extra1) args_add(&a, extra1, NULL);
  if (extra2) args_add(&a, extra2, NULL);
  result r = run_args(f, &a);
  int st = r.status;
  if (st != 0) fprintf(stderr, "sweep exit %d: %s", st, r.err);
  result_free(&r);
  return st;
}

/* results.csv of out without its last column (wall_seconds), malloc'd. */
static char *table(const char *out) {
  char p[PATH_LEN];
  path_join(p, out, "results.csv");
  char *t = slurp(p, NULL), *w = t;
  for (char *line = t; *line;) { /* copy each line up to its last comma */
    char *nl = strchr(line, '\n');
    assert_non_null(nl);
    char *comma = nl;
    while (comma > line && *comma != ',') comma--;
    memmove(w, line, (size_t)(comma - line));
    w += comma - line;
    *w++ = '\n';
    line = nl + 1;
  }
  *w = '\0';
  return t;
}

/* Field k (0-based) of line n (0: the header) of a table into buf. */
static const char *field(const char *t, int n, int k, char *buf, size_t len) {
  for (int i = 0; i < n; i++) t = strchr(t, '\n') + 1;
  for (int i = 0; i < k; i++) t = strchr(t, ',') + 1;
  size_t m = strcspn(t, ",\n");
  snprintf(buf, len, "%.*s", (int)(m < len ? m : len - 1), t);
  return buf;
}

/* Column index of name in the header of table t. */
static int column(const char *t, const char *name) {
  char buf[128];
  for (int k = 0;; k++) {
    if (!strcmp(field(t, 0, k, buf, sizeof buf), name)) return k;
    if (strchr(t, ',') > strchr(t, '\n')) break;
    if (k > 200) break;
  }
  fail_msg("no column %s", name);
  return -1;
}

/* The text of a JSON number under key (as written, %.17g) into buf. */
static const char *json_text(const char *json, const char *key, char *buf, size_t n) {
  const char *p = json_find(json, key);
  if (!p) fail_msg("no %s in summary.json", key);
  size_t m = strcspn(p, ",\n}");
  snprintf(buf, n, "%.*s", (int)m, p);
  return buf;
}

/* Every row equals a separate `anguilla run` of the base with the same
 * overrides, and of its --show configuration, metrics to the bit. */
static void test_rows_equal_runs(void **state) {
  fx *f = *state;
  char p[PATH_LEN], out[PATH_LEN], b[PATH_LEN], rd[PATH_LEN], cfgp[PATH_LEN];
  write_sweep(f, "grid.yaml", GRID, p);
  in_dir(f, "out", out);
  in_dir(f, "base.yaml", b);
  assert_int_equal(sweep(f, p, out, "--jobs", "2"), 0);
  char *t = table(out);
  const char *keys[] = {"metrics.forward_speed", "metrics.cost_of_transport", "closure_torque",
                        "metrics.power_mean", "mass"};
  const char *wl[] = {"0.5", "1", "1.5"}, *a3[] = {"[1, -0.75, 0.5]", "[1, -0.75, 1.0]"};
  for (int i = 0; i < 6; i++) {
    char set1[64], set2[64], idx[16];
    snprintf(set1, sizeof set1, "gait.wavelength=%s", wl[i / 2]);
    snprintf(set2, sizeof set2, "gait.alpha=%s", a3[i % 2]);
    in_dir(f, "run", rd);
    args a;
    args_init(&a);
    args_add(&a, "run", b, "-o", rd, "--quiet", "--set", "gait.t_ramp=0.5", "--set", set1,
             "--set", set2, NULL);
    result r = run_args(f, &a);
    assert_int_equal(r.status, 0);
    result_free(&r);
    /* the --show configuration, run again */
    snprintf(idx, sizeof idx, "%d", i);
    args_init(&a);
    args_add(&a, "sweep", p, "--show", idx, NULL);
    r = run_args(f, &a);
    assert_int_equal(r.status, 0);
    fixture(f, "show.yaml", r.out, cfgp);
    result_free(&r);
    char rs[PATH_LEN];
    in_dir(f, "show", rs);
    args_init(&a);
    args_add(&a, "run", cfgp, "-o", rs, "--quiet", NULL);
    r = run_args(f, &a);
    assert_int_equal(r.status, 0);
    result_free(&r);
    char *j1 = summary_of(rd), *j2 = summary_of(rs);
    for (int k = 0; k < 5; k++) {
      char x[64], y[64], z[64];
      const char *leaf = strrchr(keys[k], '.') ? strrchr(keys[k], '.') + 1 : keys[k];
      field(t, i + 1, column(t, keys[k]), x, sizeof x);
      json_text(j1, leaf, y, sizeof y);
      json_text(j2, leaf, z, sizeof z);
      if (strcmp(x, y) || strcmp(x, z))
        fail_msg("run %d %s: row %s, run %s, --show run %s", i, keys[k], x, y, z);
    }
    free(j1);
    free(j2);
  }
  free(t);
}

/* One thread, two threads, two MPI ranks: the same table. */
static void test_parallel_same_table(void **state) {
  fx *f = *state;
  char p[PATH_LEN], o1[PATH_LEN], o2[PATH_LEN], o3[PATH_LEN];
  write_sweep(f, "grid.yaml", GRID, p);
  in_dir(f, "serial", o1);
  in_dir(f, "threads", o2);
  assert_int_equal(sweep(f, p, o1, "--jobs", "1"), 0);
  assert_int_equal(sweep(f, p, o2, "--jobs", "2"), 0);
  char *a = table(o1), *b = table(o2);
  assert_string_equal(a, b);
  const char *mpi = getenv("ANGUILLA_MPI");
  if (mpi && *mpi) {
    in_dir(f, "mpi", o3);
    args x = {{"/usr/bin/mpirun", "-n", "2", "--oversubscribe", mpi, "sweep", p, "-o", o3,
               "--quiet", NULL}, 10};
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    /* under make sanitize: OpenMPI's own allocations (its MCA components,
     * dlopen'ed and closed) are not freed at exit and would read as our leaks;
     * the address and UB checks stay on, and the sweep's own memory is
     * leak-checked by the threaded runs above */
    const char *env = getenv("ASAN_OPTIONS");
    char asan_mpi[600], saved[512], *asan = env ? saved : NULL; /* a copy: setenv frees env */
    if (asan) {
      snprintf(saved, sizeof saved, "%s", env);
      snprintf(asan_mpi, sizeof asan_mpi, "%s:detect_leaks=0", saved);
      setenv("ASAN_OPTIONS", asan_mpi, 1);
    }
    result r = run_args(f, &x);
    if (asan) setenv("ASAN_OPTIONS", asan, 1);
    if (r.status) fail_msg("mpirun: exit %d: %s", r.status, r.err);
    result_free(&r);
    char *c = table(o3);
    assert_string_equal(a, c);
    free(c);
  } else {
    printf("(no build/anguilla-mpi: the MPI case is skipped)\n");
  }
  free(a);
  free(b);
}

/* Lines of a file. */
static int lines(const char *path) {
  size_t n = 0;
  char *t = read_file(path, &n);
  int k = 0;
  for (size_t i = 0; t && i < n; i++) k += t[i] == '\n';
  free(t);
  return k;
}

/* Start a sweep, send sig once rows have come, resume: the table of an
 * uninterrupted sweep. */
static void stop_and_resume(const fx *f, int sig) {
  char p[PATH_LEN], full[PATH_LEN], out[PATH_LEN], res[PATH_LEN + 16];
  write_sweep(f, "long.yaml", "base: base.yaml\nvary:\n  gait.wavelength: {min: 0.5, max: 1.5, "
              "points: 20}\n  gait.period: {min: 0.8, max: 1.2, points: 20}\n", p);
  in_dir(f, "full", full);
  in_dir(f, "stopped", out);
  snprintf(res, sizeof res, "%s/results.csv", out);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    int dn = open("/dev/null", O_WRONLY);
    dup2(dn, 2);
    execl(binary(), binary(), "sweep", p, "-o", out, "--jobs", "2", "--quiet", (char *)NULL);
    _exit(127);
  }
  struct timespec nap = {0, 2000000};
  for (int k = 0; k < 5000 && lines(res) < 30; k++) nanosleep(&nap, NULL);
  kill(pid, sig);
  int ws;
  assert_int_equal(waitpid(pid, &ws, 0), pid);
  if (sig == SIGTERM) assert_true(WIFEXITED(ws) && WEXITSTATUS(ws) == 1);
  else assert_true(WIFSIGNALED(ws));
  int kept = lines(res) - 1;
  if (kept >= 400 || kept < 29) fail_msg("%d rows kept: not stopped mid-sweep", kept);
  assert_int_equal(sweep(f, p, out, NULL, NULL), 0);
  assert_int_equal(sweep(f, p, full, NULL, NULL), 0);
  char *a = table(full), *b = table(out);
  assert_string_equal(a, b);
  free(a);
  free(b);
}

/* SIGTERM in mid-sweep, then the same command. */
static void test_sigterm_resume(void **state) { stop_and_resume(*state, SIGTERM); }

/* kill -9 in mid-sweep, then the same command. */
static void test_kill9_resume(void **state) { stop_and_resume(*state, SIGKILL); }

/* A row cut by a kill in mid-write is dropped and run again. */
static void test_partial_row(void **state) {
  fx *f = *state;
  char p[PATH_LEN], out[PATH_LEN], full[PATH_LEN], res[PATH_LEN + 16];
  write_sweep(f, "grid.yaml", GRID, p);
  in_dir(f, "out", out);
  in_dir(f, "full", full);
  assert_int_equal(sweep(f, p, full, NULL, NULL), 0);
  char *t = table(full);
  /* the header, rows 0 and 1, half of row 2 */
  snprintf(res, sizeof res, "%s/results.csv", full);
  char *raw = slurp(res, NULL), *e = raw;
  for (int k = 0; k < 3; k++) e = strchr(e, '\n') + 1;
  e += strlen(e) / 4;
  mkdir(out, 0777);
  char cut[PATH_LEN + 16];
  snprintf(cut, sizeof cut, "%s/results.csv", out);
  FILE *fp = fopen(cut, "w");
  fwrite(raw, 1, (size_t)(e - raw), fp);
  fclose(fp);
  assert_int_equal(sweep(f, p, out, NULL, NULL), 0);
  char *u = table(out);
  assert_string_equal(t, u);
  free(t);
  free(u);
  free(raw);
}

/* Failing runs are rows with their status; keep: all keeps each run's files;
 * another sweep into the same OUTDIR is refused. */
static void test_failing_runs_and_keep(void **state) {
  fx *f = *state;
  char p[PATH_LEN], out[PATH_LEN], q[PATH_LEN], rd[PATH_LEN + 16];
  write_sweep(f, "fail.yaml", "base: base.yaml\nkeep: all\nvary:\n"
              "  numerics.closure_bound: [0, 1e-9]\n  gait.wavelength: [1, -1]\n", p);
  in_dir(f, "out", out);
  assert_int_equal(sweep(f, p, out, NULL, NULL), 0);
  char *t = table(out), st[512];
  int s = column(t, "status");
  assert_string_equal(field(t, 1, s, st, sizeof st), "ok");
  assert_true(!strncmp(field(t, 2, s, st, sizeof st), "\"invalid: ", 10));
  assert_non_null(strstr(st, "gait.wavelength: must be > 0"));
  assert_true(!strncmp(field(t, 3, s, st, sizeof st), "failed: tail closure", 20));
  assert_true(!strncmp(field(t, 4, s, st, sizeof st), "\"invalid: ", 10));
  snprintf(rd, sizeof rd, "%s/runs/0", out);
  assert_run_files(rd);
  char *j = summary_of(rd), x[64], y[64];
  json_text(j, "forward_speed", y, sizeof y);
  assert_string_equal(field(t, 1, column(t, "metrics.forward_speed"), x, sizeof x), y);
  free(j);
  free(t);
  write_sweep(f, "other.yaml", GRID, q);
  args a;
  args_init(&a);
  args_add(&a, "sweep", q, "-o", out, NULL);
  result r = run_args(f, &a);
  assert_int_equal(r.status, 2);
  assert_non_null(strstr(r.err, "holds another sweep"));
  result_free(&r);
}

/* A bad sweep file: exit 2, one located line, no OUTDIR made. */
static void test_bad_file_cli(void **state) {
  fx *f = *state;
  char p[PATH_LEN], out[PATH_LEN];
  write_sweep(f, "bad.yaml", "base: base.yaml\nvary:\n  gait.wavelenght: [1]\n", p);
  in_dir(f, "out", out);
  args a;
  args_init(&a);
  args_add(&a, "sweep", p, "-o", out, NULL);
  result r = run_args(f, &a);
  assert_int_equal(r.status, 2);
  where w = {p, 3, 3, "vary.gait.wavelenght", NULL};
  assert_message(r.err, &w);
  assert_false(exists(out));
  result_free(&r);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_rows_equal_runs, setup, teardown),
      cmocka_unit_test_setup_teardown(test_parallel_same_table, setup, teardown),
      cmocka_unit_test_setup_teardown(test_sigterm_resume, setup, teardown),
      cmocka_unit_test_setup_teardown(test_kill9_resume, setup, teardown),
      cmocka_unit_test_setup_teardown(test_partial_row, setup, teardown),
      cmocka_unit_test_setup_teardown(test_failing_runs_and_keep, setup, teardown),
      cmocka_unit_test_setup_teardown(test_bad_file_cli, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

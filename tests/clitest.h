/* Helpers of the command-line suites (test_cli.c, test_cli_errors.c,
 * test_plot.c, test_commands.c, test_reliability.c): run the binary (through
 * tests/runner.h), read its CSV and JSON files, check bad-input refusals.
 * Include after #define _XOPEN_SOURCE 700 (nftw, mkdtemp); a suite may
 * #define SCRATCH_PREFIX first for its own scratch directories. */
#ifndef AN_CLITEST_H
#define AN_CLITEST_H

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "testutil.h"
#include "runner.h"

#define MAX_ARGS 64
#define PATH_LEN 512
#define RUN_TIMEOUT_S RN_TIMEOUT_S /* a run that takes longer is killed */

/* Overrides that make every example a run of a few milliseconds. */
__attribute__((unused)) static const char *const FAST[] = {
    "--set", "numerics.t_end=1",  "--set", "numerics.nodes=21",
    "--set", "output.every=0.1",  "--set", "output.snapshots=[0,0.5,1]",
};
#define NFAST ((int)(sizeof FAST / sizeof FAST[0]))

__attribute__((unused)) static const char *const EXAMPLES[] = {"examples/propulsion.yaml", "examples/spiral.yaml",
                                       "examples/submergence.yaml", "examples/turning.yaml"};
#define NEXAMPLES ((int)(sizeof EXAMPLES / sizeof EXAMPLES[0]))

/* The six files of a run, and the streamed ones that must be deterministic. */
__attribute__((unused)) static const char *const RUN_FILES[] = {"head.csv",   "fields.csv",  "torque.csv",
                                        "body.csv",   "config.yaml", "summary.json"};
#define NRUN_FILES 6

__attribute__((unused)) static const char *const HEAD_HEADER = "t,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,Px,Py,Pz,Hx,Hy,Hz";
__attribute__((unused)) static const char *const FIELDS_HEADER =
    "t,X,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,n1,n2,n3,M1,M2,M3";
__attribute__((unused)) static const char *const TORQUE_HEADER = "t,X,M1,M2,M3,n1,n2,n3";
__attribute__((unused)) static const char *const BODY_HEADER = "X,b,c,rhoA,rhoJ1,rhoJ2,rhoJ3,Cld1,Cld2,Cld3,Clm2,Clm3,Cad1,Cam1";

/* ------------------------------------------------------------- fixtures */

/* the scratch directory of each test: tests/scratch.h */
#ifndef SCRATCH_PREFIX
#define SCRATCH_PREFIX "/tmp/anguilla_cli_XXXXXX"
#endif
#include "scratch.h"

/* dir/name of the scratch directory into buf. */
static inline const char *in_dir(const fx *f, const char *name, char *buf) {
  return path_join(buf, f->dir, name);
}

/* ---------------------------------------------------------------- files */

/* Write text into a file (a configuration fixture). */
static inline void spit(const char *path, const char *text) {
  FILE *fp = fopen(path, "w");
  assert_non_null(fp);
  assert_true(fputs(text, fp) >= 0);
  assert_int_equal(fclose(fp), 0);
}

/* Whether a path exists. */
static inline int exists(const char *path) {
  struct stat st;
  return stat(path, &st) == 0;
}

/* Assert that two files exist and hold the same bytes. */
static inline void assert_same_file(const char *a, const char *b) {
  size_t la, lb;
  char *x = slurp(a, &la), *y = slurp(b, &lb);
  if (la != lb || memcmp(x, y, la)) fail_msg("%s and %s differ (%zu vs %zu bytes)", a, b, la, lb);
  free(x);
  free(y);
}

/* Assert that dir holds no hidden (temporary) entry. */
static inline void assert_no_hidden(const char *dir) {
  DIR *d = opendir(dir);
  assert_non_null(d);
  for (struct dirent *e; (e = readdir(d));)
    if (e->d_name[0] == '.' && strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
      fail_msg("temporary entry %s/%s left behind", dir, e->d_name);
  closedir(d);
}

/* Assert that the directory holds all the files of a run and no hidden
 * (temporary) entry. */
static inline void assert_run_files(const char *dir) {
  char p[PATH_LEN];
  for (int k = 0; k < NRUN_FILES; k++) {
    path_join(p, dir, RUN_FILES[k]);
    if (!exists(p)) fail_msg("%s was not written", p);
  }
  assert_no_hidden(dir);
}

/* Every entry of a directory with its content. */
typedef struct {
  int n;
  char name[32][256];
  char *data[32];
  size_t len[32];
} dir_snap;

/* Record the names and contents of the entries of dir. */
static inline void snap_dir(const char *dir, dir_snap *s) {
  s->n = 0;
  DIR *d = opendir(dir);
  assert_non_null(d);
  struct dirent *e;
  while ((e = readdir(d))) {
    if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
    assert_true(s->n < 32);
    char p[PATH_LEN];
    snprintf(s->name[s->n], sizeof s->name[0], "%s", e->d_name);
    path_join(p, dir, e->d_name);
    s->data[s->n] = slurp(p, &s->len[s->n]);
    s->n++;
  }
  closedir(d);
}

/* Release a directory record. */
static inline void snap_free(dir_snap *s) {
  for (int i = 0; i < s->n; i++) free(s->data[i]);
  s->n = 0;
}

/* Assert that dir holds exactly the entries of the record, byte for byte. */
static inline void assert_dir_unchanged(const char *dir, const dir_snap *before) {
  dir_snap now;
  snap_dir(dir, &now);
  for (int i = 0; i < now.n; i++) {
    int j = 0;
    while (j < before->n && strcmp(before->name[j], now.name[i])) j++;
    if (j == before->n) fail_msg("%s/%s appeared", dir, now.name[i]);
    if (now.len[i] != before->len[j] || memcmp(now.data[i], before->data[j], now.len[i]))
      fail_msg("%s/%s was changed", dir, now.name[i]);
  }
  if (now.n != before->n) fail_msg("%s: %d entries before, %d after", dir, before->n, now.n);
  snap_free(&now);
}

/* ------------------------------------------------------------- gnuplot */

/* Whether an executable gnuplot is on PATH. */
static inline int have_gnuplot(void) {
  const char *path = getenv("PATH");
  char dir[PATH_LEN], p[PATH_LEN];
  for (const char *s = path ? path : ""; *s;) {
    size_t n = strcspn(s, ":");
    snprintf(dir, sizeof dir, "%.*s", (int)n, n ? s : ".");
    int len = snprintf(p, sizeof p, "%s/gnuplot", dir);
    if (len > 0 && len < (int)sizeof p && !access(p, X_OK)) return 1;
    s += n + (s[n] == ':');
  }
  return 0;
}

/* Skip the test when gnuplot is not installed. */
static inline void need_gnuplot(void) {
  if (!have_gnuplot()) {
    print_message("gnuplot not on PATH: figure test skipped\n");
    skip();
  }
}

/* An executable fake gnuplot dir/bin/gnuplot running the shell body; returns
 * the PATH that finds it first (in buf). */
static inline const char *fake_gnuplot(const fx *f, const char *body, char *buf) {
  char bin[PATH_LEN], p[PATH_LEN], text[512];
  path_join(bin, f->dir, "bin");
  assert_int_equal(mkdir(bin, 0755), 0);
  snprintf(text, sizeof text, "#!/bin/sh\n%s\n", body);
  spit(path_join(p, bin, "gnuplot"), text);
  assert_int_equal(chmod(p, 0755), 0);
  if (snprintf(buf, PATH_LEN, "%.400s:/usr/bin:/bin", bin) >= PATH_LEN) fail_msg("path too long");
  return buf;
}

/* ------------------------------------------------------------- processes */

/* A command line for the binary under test. */
typedef struct {
  const char *v[MAX_ARGS + 1];
  int n;
} args;

/* Exit status and captured output of one run. */
typedef struct {
  int status; /* exit status */
  char *out, *err;
} result;

/* Start a command line with the binary name. */
static inline void args_init(args *a) {
  a->n = 0;
  a->v[a->n++] = binary();
  a->v[a->n] = NULL;
}

/* Append arguments, up to a NULL. */
static inline void args_add(args *a, ...) {
  va_list ap;
  va_start(ap, a);
  for (const char *s; (s = va_arg(ap, const char *));) {
    assert_true(a->n < MAX_ARGS);
    a->v[a->n++] = s;
  }
  va_end(ap);
  a->v[a->n] = NULL;
}

/* Append the overrides that make a run short. */
static inline void args_fast(args *a) {
  for (int i = 0; i < NFAST; i++) args_add(a, FAST[i], NULL);
}

/* Run the command line with PATH replaced by path (NULL: inherited) and
 * stdout, stderr captured (tests/runner.h); fails the test if the program
 * does not exit by itself within timeout_s seconds. */
static inline result run_args_within(const fx *f, const args *a, const char *path, int timeout_s) {
  (void)f;
  rn_cmd c = {.argv = a->v, .path = path, .timeout_s = timeout_s};
  rn_result x = rn_run(&c);
  result r = {rn_exit_code(&x, a->v[0]), x.out, x.err};
  return r;
}

/* Run the command line with PATH path, stdout and stderr captured, within
 * RUN_TIMEOUT_S. */
static inline result run_args_path(const fx *f, const args *a, const char *path) {
  return run_args_within(f, a, path, RUN_TIMEOUT_S);
}

/* Run the command line with PATH path and ANGUILLA_GNUPLOT_TIMEOUT = limit
 * (seconds) for its gnuplot children; fails the test unless it ends by itself
 * within 20 s (a hung fake gnuplot sleeps 30 s). */
static inline result run_args_gnuplot_limit(const fx *f, const args *a, const char *path,
                                            const char *limit) {
  assert_int_equal(setenv("ANGUILLA_GNUPLOT_TIMEOUT", limit, 1), 0);
  result r = run_args_within(f, a, path, 20);
  unsetenv("ANGUILLA_GNUPLOT_TIMEOUT");
  return r;
}

/* Run the command line with stdout and stderr captured; fails the test if the
 * program does not exit normally. */
static inline result run_args(const fx *f, const args *a) { return run_args_path(f, a, NULL); }

/* Release a result. */
static inline void result_free(result *r) {
  free(r->out);
  free(r->err);
}

/* Run `anguilla run CONFIG -o OUT` with the fast overrides and then extra
 * arguments (NULL-terminated); asserts exit 0 and the complete file set. */
static inline void run_ok(const fx *f, const char *config, const char *out, ...) {
  args a;
  args_init(&a);
  args_add(&a, "run", config, "-o", out, "--quiet", NULL);
  args_fast(&a);
  va_list ap;
  va_start(ap, out);
  for (const char *s; (s = va_arg(ap, const char *));) args_add(&a, s, NULL);
  va_end(ap);
  result r = run_args(f, &a);
  if (r.status != 0) fail_msg("%s: exit %d, stderr: %s", config, r.status, r.err);
  result_free(&r);
  assert_run_files(out);
}

/* ------------------------------------------------------------------ CSV */

/* A CSV file read whole: its header, columns and numeric rows. */
typedef struct {
  char *header; /* the first line, without the newline */
  int ncols, nrows;
  double *v; /* nrows x ncols */
} csv;

/* Read a CSV file; fails the test unless every data row has as many fields
 * as the header and every field is a finite number. */
static inline void csv_load(const char *path, csv *c) {
  char *text = slurp(path, NULL);
  char *nl = strchr(text, '\n');
  if (!nl) fail_msg("%s: no header line", path);
  *nl = '\0';
  c->header = strdup(text);
  assert_non_null(c->header);
  c->ncols = 1;
  for (const char *s = c->header; *s; s++) c->ncols += *s == ',';
  c->nrows = 0;
  size_t cap = 64;
  c->v = malloc(cap * (size_t)c->ncols * sizeof(double));
  assert_non_null(c->v);
  char *line = nl + 1;
  while (*line) {
    char *end = strchr(line, '\n');
    if (!end) fail_msg("%s: row %d does not end with a newline", path, c->nrows + 1);
    *end = '\0';
    if ((size_t)c->nrows == cap) {
      cap *= 2;
      c->v = realloc(c->v, cap * (size_t)c->ncols * sizeof(double));
      assert_non_null(c->v);
    }
    double *row = c->v + (size_t)c->nrows * (size_t)c->ncols;
    const char *p = line;
    int k = 0;
    for (;;) {
      char *q;
      errno = 0;
      double x = strtod(p, &q);
      if (q == p || (*q != ',' && *q != '\0'))
        fail_msg("%s: row %d field %d is not a number: '%s'", path, c->nrows + 1, k + 1, line);
      if (!isfinite(x)) fail_msg("%s: row %d field %d is not finite", path, c->nrows + 1, k + 1);
      if (k == c->ncols) fail_msg("%s: row %d has more fields than the header", path, c->nrows + 1);
      row[k++] = x;
      if (*q == '\0') break;
      p = q + 1;
    }
    if (k != c->ncols)
      fail_msg("%s: row %d has %d fields, the header %d", path, c->nrows + 1, k, c->ncols);
    c->nrows++;
    line = end + 1;
  }
  free(text);
}

/* Value of row i, column j. */
static inline double csv_at(const csv *c, int i, int j) {
  return c->v[(size_t)i * (size_t)c->ncols + (size_t)j];
}

/* Index of a named column (fails the test if absent). */
static inline int csv_col(const csv *c, const char *name) {
  size_t n = strlen(name);
  int j = 0;
  for (const char *s = c->header;; j++) {
    const char *e = strchr(s, ',');
    size_t len = e ? (size_t)(e - s) : strlen(s);
    if (len == n && !memcmp(s, name, n)) return j;
    if (!e) break;
    s = e + 1;
  }
  fail_msg("no column '%s' in '%s'", name, c->header);
  return -1;
}

/* Release a CSV. */
static inline void csv_free(csv *c) {
  free(c->header);
  free(c->v);
}

/* Load dir/name as CSV. */
static inline void csv_load_in(const char *dir, const char *name, csv *c) {
  char p[PATH_LEN];
  path_join(p, dir, name);
  csv_load(p, c);
}

/* Assert that a header starts with the given columns (more may follow after a comma). */
static inline void assert_header_prefix(const char *file, const char *header, const char *prefix) {
  size_t n = strlen(prefix);
  if (strncmp(header, prefix, n) || (header[n] != '\0' && header[n] != ','))
    fail_msg("%s header '%s' does not start with '%s'", file, header, prefix);
}

/* ----------------------------------------------------------------- JSON */

/* The text just after `"key":` in a JSON object, or NULL when the key is absent. */
static inline const char *json_find(const char *json, const char *key) {
  char pat[128];
  snprintf(pat, sizeof pat, "\"%s\"", key);
  for (const char *p = strstr(json, pat); p; p = strstr(p + 1, pat)) {
    const char *q = p + strlen(pat);
    while (*q == ' ' || *q == '\t' || *q == '\n' || *q == '\r') q++;
    if (*q != ':') continue;
    q++;
    while (*q == ' ' || *q == '\t' || *q == '\n' || *q == '\r') q++;
    return q;
  }
  return NULL;
}

/* A finite number under key (fails the test otherwise). */
static inline double json_number(const char *json, const char *key) {
  const char *p = json_find(json, key);
  if (!p) fail_msg("summary.json has no key '%s'", key);
  char *end;
  double x = strtod(p, &end);
  if (end == p || !isfinite(x)) fail_msg("summary.json: '%s' is not a finite number", key);
  return x;
}

/* A string under key into buf (no escapes expected); fails the test otherwise. */
static inline void json_string(const char *json, const char *key, char *buf, size_t n) {
  const char *p = json_find(json, key);
  if (!p || *p != '"') fail_msg("summary.json: '%s' is not a string", key);
  const char *e = strchr(p + 1, '"');
  assert_non_null(e);
  snprintf(buf, n, "%.*s", (int)(e - p - 1), p + 1);
}

/* An array of n finite numbers under key into x; fails the test otherwise. */
static inline void json_vector(const char *json, const char *key, double *x, int n) {
  const char *p = json_find(json, key);
  if (!p || *p != '[') fail_msg("summary.json: '%s' is not an array", key);
  p++;
  for (int i = 0; i < n; i++) {
    char *end;
    x[i] = strtod(p, &end);
    if (end == p || !isfinite(x[i])) fail_msg("summary.json: '%s'[%d] is not a number", key, i);
    p = end;
    while (*p == ' ' || *p == '\n') p++;
    if (*p != (i + 1 < n ? ',' : ']')) fail_msg("summary.json: '%s' is not %d numbers", key, n);
    p++;
  }
}

/* The summary.json of a run directory, malloc'd. */
static inline char *summary_of(const char *dir) {
  char p[PATH_LEN];
  path_join(p, dir, "summary.json");
  return slurp(p, NULL);
}

/* ------------------------------------------------------- bad input checks */

/* What the one line of a bad-input message must say: it starts with
 * "FILE:LINE:COLUMN: KEY: " (line or col 0: any number; key NULL: no key
 * part checked; line < 0: just "FILE: "), and contains mention if set. */
typedef struct {
  const char *file;
  int line, col;
  const char *key;
  const char *mention;
} where;

/* Assert that msg is exactly one line and locates the error as w says. */
static inline void assert_message(const char *msg, const where *w) {
  size_t n = strlen(msg);
  if (n == 0) fail_msg("no message on stderr");
  const char *nl = strchr(msg, '\n');
  if (!nl || nl[1] != '\0') fail_msg("stderr is not exactly one line: '%s'", msg);
  if (w->mention && !strstr(msg, w->mention))
    fail_msg("message does not mention '%s': %s", w->mention, msg);
  if (!w->file) return;
  size_t fl = strlen(w->file);
  if (strncmp(msg, w->file, fl) || msg[fl] != ':')
    fail_msg("message does not start with '%s:': %s", w->file, msg);
  const char *p = msg + fl + 1;
  if (w->line >= 0) {
    char *e;
    long line = strtol(p, &e, 10);
    if (e == p || *e != ':') fail_msg("no LINE after '%s:': %s", w->file, msg);
    p = e + 1;
    long col = strtol(p, &e, 10);
    if (e == p || *e != ':') fail_msg("no COLUMN after the line: %s", msg);
    if (w->line > 0 && line != w->line) fail_msg("line %ld, expected %d: %s", line, w->line, msg);
    if (w->col > 0 && col != w->col) fail_msg("column %ld, expected %d: %s", col, w->col, msg);
    p = e + 1;
  }
  if (*p != ' ') fail_msg("no space after the location: %s", msg);
  p++;
  if (w->key) {
    size_t kl = strlen(w->key);
    if (strncmp(p, w->key, kl) || strncmp(p + kl, ": ", 2))
      fail_msg("message does not name key '%s' after the location: %s", w->key, msg);
  }
}

/* Assert that `anguilla run ARGV... -o OUTDIR` is refused as bad input: exit 2,
 * one message line as w says, and nothing written, both for an OUTDIR that
 * does not exist (nor its parent) and one holding an earlier run's files. */
static inline void check_bad(const fx *f, const char *const *argv, int argc, const where *w) {
  char absent[PATH_LEN], parent[PATH_LEN], prev[PATH_LEN];
  in_dir(f, "absent/out", absent);
  in_dir(f, "absent", parent);
  in_dir(f, "prev", prev);

  args a;
  args_init(&a);
  args_add(&a, "run", NULL);
  for (int i = 0; i < argc; i++) args_add(&a, argv[i], NULL);
  args_add(&a, "-o", absent, NULL);
  result r = run_args(f, &a);
  if (r.status != 2) fail_msg("exit %d, expected 2; stderr: %s", r.status, r.err);
  assert_message(r.err, w);
  if (exists(parent)) fail_msg("%s was created by a refused run", parent);
  result_free(&r);

  run_ok(f, "examples/spiral.yaml", prev, NULL);
  dir_snap before;
  snap_dir(prev, &before);
  a.v[a.n - 1] = prev;
  r = run_args(f, &a);
  if (r.status != 2) fail_msg("exit %d, expected 2; stderr: %s", r.status, r.err);
  assert_message(r.err, w);
  assert_dir_unchanged(prev, &before);
  snap_free(&before);
  result_free(&r);
}

/* Write a configuration fixture into the scratch directory; returns its path in buf. */
static inline const char *fixture(const fx *f, const char *name, const char *text, char *buf) {
  in_dir(f, name, buf);
  spit(buf, text);
  return buf;
}

/* Bad-input check of a fixture configuration file with the given text. */
static inline void check_bad_file(const fx *f, const char *text, int line, int col, const char *key) {
  char p[PATH_LEN];
  fixture(f, "bad.yaml", text, p);
  const char *argv[] = {p};
  where w = {p, line, col, key, NULL};
  check_bad(f, argv, 1, &w);
}

/* ================================================================= tests */

#endif

/* The HDF5 sink through the library (src/io/sink_hdf5.c): run.h5 read back
 * by an_hdf5_read_table equals the memory sink bit for bit, table by table,
 * for a continuous and a discrete run; its attributes are config.yaml's and
 * summary.json's texts; nothing is left behind when the file cannot be
 * written. */
#define _XOPEN_SOURCE 700
#define SCRATCH_PREFIX "/tmp/test_hdf5_XXXXXX"
#include <unistd.h>

#include "testutil.h"
#include "scratch.h"

/* cfg into run.h5 in DIR/h5, CSV files in DIR/csv and into memory; every
 * table read back equals memory, the attribute config equals config.yaml. */
static void check_round_trip(const char *top, an_config *cfg, int tables) {
  char dir[PATH_LEN], dir2[PATH_LEN], err[512], path[PATH_LEN], cpath[PATH_LEN];
  path_join(dir, top, "h5");
  path_join(dir2, top, "csv");
  an_sink *mem = an_sink_memory(), *h5 = an_sink_hdf5(dir, err, sizeof err);
  assert_non_null(h5);
  an_run_summary s1, s2;
  assert_int_equal(an_run(cfg, mem, NULL, &s1, err, sizeof err), 0);
  assert_int_equal(an_run(cfg, h5, NULL, &s2, err, sizeof err), 0);
  path_join(path, dir, "run.h5");
  int found = 0;
  for (int k = 0; k < AN_NTAB; k++) {
    int nr, nc, hr, hc;
    const char *const *cols;
    const double *v = an_sink_memory_table(mem, (an_table)k, &nr, &nc, &cols);
    char **names;
    double *w;
    int rc = an_hdf5_read_table(path, (an_table)k, &hr, &hc, &names, &w, err, sizeof err);
    if (!v) { assert_int_equal(rc, 1); continue; }
    if (rc) fail_msg("%s: %s", an_table_name((an_table)k), err);
    found++;
    assert_int_equal(hr, nr);
    assert_int_equal(hc, nc);
    for (int j = 0; j < nc; j++) assert_string_equal(names[j], cols[j]);
    assert_memory_equal(w, v, sizeof(double) * (size_t)nr * (size_t)nc);
    free(names);
    free(w);
  }
  assert_int_equal(found, tables);
  /* the configuration the CSV files' config.yaml holds for the same run */
  an_sink *files = an_sink_files(dir2, err, sizeof err);
  an_run_summary s3;
  assert_int_equal(an_run(cfg, files, NULL, &s3, err, sizeof err), 0);
  an_run_summary_free(&s3);
  an_sink_free(files);
  char *want = slurp(path_join(cpath, dir2, "config.yaml"), NULL);
  char *yaml = an_hdf5_read_attr(path, "config", err, sizeof err);
  char *json = an_hdf5_read_attr(path, "summary", err, sizeof err);
  assert_non_null(yaml);
  assert_non_null(json);
  assert_string_equal(yaml, want);
  assert_non_null(strstr(json, "\"status\": \"ok\""));
  assert_non_null(strstr(json, "\"wall_seconds\""));
  assert_null(an_hdf5_read_attr(path, "nothing", err, sizeof err));
  assert_non_null(strstr(err, "no string attribute 'nothing'"));
  free(yaml), free(want), free(json);
  an_run_summary_free(&s1);
  an_run_summary_free(&s2);
  an_sink_free(mem);
  an_sink_free(h5);
}

/* A short continuous run: head, torque, fields, body. */
static void test_continuous_round_trip(void **state) {
  an_config c = tu_paper(AN_GAIT_SPIRAL);
  c.numerics.nodes = 21;
  c.numerics.t_end = 1.0;
  c.output.nsnapshots = 2;
  c.output.snapshots = malloc(2 * sizeof(double)); /* owned by c */
  assert_non_null(c.output.snapshots);
  c.output.snapshots[0] = 0.5, c.output.snapshots[1] = 1.0;
  an_config_resolve(&c);
  check_round_trip(((fx *)*state)->dir, &c, 4);
  an_config_free(&c);
}

/* A short discrete run: the joints table too. */
static void test_discrete_round_trip(void **state) {
  an_config c = tu_paper(AN_GAIT_SPIRAL);
  c.body.discretization = 1;
  c.numerics.t_end = 0.5;
  c.output.nsnapshots = 1;
  c.output.snapshots = malloc(sizeof(double)); /* owned by c */
  assert_non_null(c.output.snapshots);
  c.output.snapshots[0] = 0.5;
  an_config_resolve(&c);
  check_round_trip(((fx *)*state)->dir, &c, 5);
  an_config_free(&c);
}

/* A directory that is a file, and a file that is not HDF5: messages, nothing made. */
static void test_errors(void **state) {
  char err[512], path[PATH_LEN];
  path_join(path, ((fx *)*state)->dir, "plain");
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  fputs("not hdf5\n", f);
  fclose(f);
  an_config c = tu_paper(AN_GAIT_SPIRAL);
  c.numerics.t_end = 0.1;
  an_config_resolve(&c);
  an_sink *h5 = an_sink_hdf5(path, err, sizeof err); /* a file where the directory goes */
  an_run_summary s;
  assert_int_equal(an_run(&c, h5, NULL, &s, err, sizeof err), 2);
  assert_non_null(strstr(err, "cannot create the output directory"));
  an_sink_free(h5);
  int nr, nc;
  char **names;
  double *v;
  assert_int_equal(an_hdf5_read_table(path, AN_TAB_HEAD, &nr, &nc, &names, &v, err, sizeof err), -1);
  assert_non_null(strstr(err, "not an HDF5 file"));
  assert_null(names);
  assert_null(v);
  an_config_free(&c);
}

int main(void) {
  (void)binary; /* scratch.h's, for the suites that run the program */
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup_teardown(test_continuous_round_trip, setup, teardown),
      cmocka_unit_test_setup_teardown(test_discrete_round_trip, setup, teardown),
      cmocka_unit_test_setup_teardown(test_errors, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/* A program outside the tree, built against the installed library through
 * pkg-config (tests/install_check.sh): loads a configuration, runs it to
 * t_end into memory and prints the final head position and the table sizes. */
#include <stdio.h>

#include <anguilla.h>

/* Run the configuration of argv[1] for 0.2 s; 0 when it reached its end. */
int main(int argc, char **argv) {
  if (argc < 2) return 2;
  an_config cfg;
  char err[1024];
  char *sets[] = {"numerics.t_end=0.2", "output.snapshots=[0.2]"};
  if (an_config_load(&cfg, argv[1], 2, sets, err, sizeof err)) {
    fprintf(stderr, "%s\n", err);
    return 2;
  }
  an_config_resolve(&cfg);
  an_sink *mem = an_sink_memory();
  an_run_summary sum;
  int rc = an_run(&cfg, mem, NULL, &sum, err, sizeof err);
  int nrow = 0, ncol = 0;
  an_sink_memory_table(mem, AN_TAB_HEAD, &nrow, &ncol, NULL);
  printf("%s %d %d %.17g %.17g %.17g\n", sum.status, nrow, ncol, sum.final_position[0],
         sum.final_position[1], sum.final_position[2]);
  an_run_summary_free(&sum);
  an_sink_free(mem);
  an_config_free(&cfg);
  return rc;
}

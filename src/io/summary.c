/* summary.json (README "summary.json"): the run's status, its end state, the
 * swimming metrics and the warnings. */
#include <math.h>
#include <stdio.h>

#include "anguilla.h"

/* JSON string with quotes, backslashes and control characters escaped. */
static void put_json_string(FILE *f, const char *s) {
  fputc('"', f);
  for (; *s; s++) {
    if (*s == '"' || *s == '\\') fputc('\\', f);
    if ((unsigned char)*s < 0x20) { fprintf(f, "\\u%04x", *s); continue; }
    fputc(*s, f);
  }
  fputc('"', f);
}

/* A number at full precision, or null when not finite. */
static void put_num(FILE *f, double x) {
  if (isfinite(x)) fprintf(f, "%.17g", x);
  else fputs("null", f);
}

/* "key": [x0, ..., xn-1],\n */
static void put_vec(FILE *f, const char *key, const double *x, int n) {
  fprintf(f, "  \"%s\": [", key);
  for (int k = 0; k < n; k++) {
    if (k) fputs(", ", f);
    put_num(f, x[k]);
  }
  fputs("],\n", f);
}

/* "key": x,\n */
static void put_key(FILE *f, const char *key, double x) {
  fprintf(f, "  \"%s\": ", key);
  put_num(f, x);
  fputs(",\n", f);
}

/* Write the summary as JSON. */
int an_run_summary_write_json(const an_run_summary *s, FILE *f, int with_wall) {
  fprintf(f, "{\n  \"status\": ");
  put_json_string(f, s->status);
  fprintf(f, ",\n  \"version\": \"%s\",\n", AN_VERSION);
  fprintf(f, "  \"discretization\": \"%s\",\n", s->discrete ? "discrete" : "continuous");
  if (s->discrete)
    fprintf(f, "  \"joints\": %d,\n  \"joint\": \"%s\",\n  \"control\": \"%s\",\n", s->nodes,
            s->joint, s->control);
  put_key(f, "t_end", s->t);
  put_key(f, "t_end_requested", s->t_end_requested);
  if (!s->discrete) fprintf(f, "  \"nodes\": %d,\n", s->nodes);
  fprintf(f, "  \"steps\": %d,\n", s->steps);
  put_key(f, "mass", s->mass);
  put_key(f, "closure_force", s->closure_force);
  put_key(f, "closure_torque", s->closure_torque);
  put_vec(f, "mean_velocity", s->mean_velocity, 3);
  put_key(f, "mean_speed", s->mean_speed);
  put_vec(f, "final_position", s->final_position, 3);
  put_vec(f, "final_orientation", s->final_orientation, 4);
  an_metrics_write_json(&s->metrics, f);
  fprintf(f, ",\n  \"warnings\": [");
  for (int i = 0; i < s->nwarnings; i++) {
    fputs(i ? ",\n    " : "\n    ", f);
    put_json_string(f, s->warnings[i]);
  }
  fputs(s->nwarnings ? "\n  ]" : "]", f);
  if (with_wall)
    fprintf(f, ",\n  \"wall_seconds\": %.6g,\n  \"real_time_factor\": %.6g", s->wall_seconds,
            s->real_time_factor);
  fputs("\n}\n", f);
  return ferror(f) ? -1 : 0;
}

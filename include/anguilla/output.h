/* anguilla: the files of a run (part of the anguilla.h umbrella). */
#ifndef ANGUILLA_OUTPUT_H
#define ANGUILLA_OUTPUT_H

#include "anguilla/metrics.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------ output files */

/* The files of a run (docs/files.md): head.csv, fields.csv, torque.csv while
 * the run goes, then body.csv, config.yaml and summary.json.  Each is written
 * under a temporary name and renamed when complete. */
typedef struct an_output an_output;

/* Open the run files in directory dir (created if absent); NULL on error. */
an_output *an_output_open(const an_model *m, const char *dir, char *err, size_t errlen);
/* Write the rows of the current state, after an_fields: a head.csv and
 * torque.csv row when sample is set, the fields.csv rows when snapshot is set. */
int an_output_sample(an_output *o, const an_model *m, an_data *d, int sample, int snapshot);
/* Write body.csv, config.yaml, summary.json (status "ok" or what failed), close
 * and rename everything; frees o.  Returns 0 or -1 on an I/O error. */
int an_output_close(an_output *o, const an_model *m, const an_data *d, const char *status,
                    double wall_seconds, char *err, size_t errlen);
/* Largest tail residuals seen, and the mean head velocity over the last gait
 * period (earth frame), from the samples written so far. */
void an_output_metrics(const an_output *o, const an_model *m, double *closure_force,
                       double *closure_torque, double mean_velocity[3]);
/* The swimming metrics accumulator of the run, fed by an_output_sample. */
const an_metrics *an_output_swim_metrics(const an_output *o);
/* Text of an an_status. */
const char *an_status_text(an_status st);

#ifdef __cplusplus
}
#endif

#ifdef __cplusplus
}
#endif
#endif

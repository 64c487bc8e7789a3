/* anguilla: the swimming metrics (part of the anguilla.h umbrella). */
#ifndef ANGUILLA_METRICS_H
#define ANGUILLA_METRICS_H

#include "anguilla/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* -------------------------------------------------------- swimming metrics */

/* Accumulator of the swimming metrics of a run (src/metrics.c, README "The
 * files", docs/model.md "Swimming metrics"): fed by the run loop at every
 * time step after an_fields, whatever output.every; its history grows. */
typedef struct an_metrics an_metrics;

/* The metrics.  NAN where a value is not defined (JSON null).  The window is
 * the whole gait periods T ending at the last sample, as many as fit after
 * t_ramp, at least one. */
typedef struct an_metrics_result {
  int nsample;             /* samples seen */
  double t_first, t_last;  /* first and last sample times [s] */
  int nperiod;             /* whole periods in the window */
  double window[2];        /* [t_last - nperiod T, t_last], clipped to t_first [s] */
  double speed;            /* mean forward speed |r(t1) - r(t0)| / (t1 - t0), head [m/s] */
  double speed_bl;         /* speed / L [body lengths/s] */
  double forward[3];       /* unit mean displacement direction over the window */
  double distance;         /* head path over the window, one chord per period [m] */
  double path_speed;       /* distance / (t1 - t0) [m/s] */
  double lateral_drift;    /* (r_last - r_first) . (E3 x h0), h0 the initial heading [m] */
  double heading_change;   /* of the per-period horizontal direction of motion,
                            * unwrapped, first to last period of the window [deg] */
  double heading_rate;     /* heading_change / ((nperiod - 1) T) [deg/s] */
  double turning_radius;   /* circle fitted to the head once per period [m]; NAN
                            * below AN_METRICS_MIN_TURN degrees of heading change */
  double turning_centre[2];/* its centre (E1, E2) [m] */
  double depth_change;     /* z_last - z_first of the head, E3 up [m] */
  double power_mean;       /* mean of d->power over the window [W] */
  double power_mean_run;   /* mean over the whole run [W] */
  double power_peak, power_peak_t; /* largest d->power and its time [W], [s] */
  double energy, energy_positive;  /* integral of P and of max(P, 0), whole run [J] */
  double energy_positive_window;   /* integral of max(P, 0) over the window [J] */
  double cost_of_transport;/* energy_positive_window / (mass 9.81 distance) */
  double M_peak[3];        /* max |M_k| over nodes and samples [N m] */
  double M_peak_X[3], M_peak_t[3]; /* where and when [m], [s] */
  double M_rms[3];         /* sqrt(window mean of (1/L) int M_k^2 dX), trapezoid [N m] */
  int nforce;              /* actuated force components: 1 (n1, extensible), 3 (reissner), 0 */
  double n_peak[3], n_peak_X[3], n_peak_t[3]; /* max |n_k|, k < nforce, where, when; else NAN */
  double n_rms[3];         /* as M_rms for n_k, k < nforce [N]; else NAN */
  double closure_force, closure_force_t;   /* largest |n(L)|/max|n| and when */
  double closure_torque, closure_torque_t; /* largest |M(L)|/max|M| and when */
  double mean_velocity[3]; /* mean head velocity over the last gait period of the run [m/s] */
  /* Energy of the wake (fluid.model lighthill only, else NAN; docs/model.md
   * "Wake power and Froude efficiency"), over the window: */
  double wake_power_mean;  /* mean of the power shed into the wake, -V1 e at X = L [W] */
  double thrust_mean;      /* mean over the periods of <F_L> . u_j, u_j the unit chord
                            * velocity of period j relative to the water [N] */
  double thrust_power_mean;/* mean over the periods of <F_L> . U_j, U_j that velocity:
                            * the useful power T U [W] */
  double froude_efficiency;/* thrust_power / (thrust_power + wake_power), where the
                            * thrust power is > 0 and the wake power >= 0 [-] */
} an_metrics_result;

#define AN_METRICS_MIN_TURN 5.0 /* degrees of heading change for a turning radius */

/* One sample of a body for an_metrics_add: the head state, the power, the
 * torques M (nM x 3) at the abscissas X[0], X[Xstride], ... */
typedef struct an_metrics_point {
  double t, r_o[3], v_o[3], q_o[4];
  double power;
  int nM, Xstride;
  const double *X, *M;
  double closure_force, closure_torque; /* NAN where not defined (discrete) */
  const double *n;   /* the internal forces (nM x 3, section frame), or NULL */
  int nforce;        /* how many of n1, n2, n3 are actuated (0: none, the default) */
  int wake;          /* 1: the fluid has a wake model (lighthill), the next three hold */
  double tail_force[3]; /* Lighthill's trailing-edge force on the body, earth frame [N] */
  double wake_power; /* the power shed into the wake [W] */
  double current[3]; /* the water's steady current, earth frame [m/s] */
} an_metrics_point;

#define AN_METRICS_MAX_ROWS (1 << 18) /* history rows; past them one sample in 2, 4, ... is kept */

/* An accumulator for runs of model m; NULL when out of memory.  The history
 * grows with the samples up to AN_METRICS_MAX_ROWS, then keeps one in 2^k. */
an_metrics *an_metrics_create(const an_model *m);
/* The same for any body: gait period T, its ramp t_ramp, length L, mass. */
an_metrics *an_metrics_create_for(double T, double t_ramp, double L, double mass);
/* Record one sample of any body (continuous or discrete). */
void an_metrics_add(an_metrics *a, const an_metrics_point *p);
/* Record the current sample (after an_fields), in increasing time (one at the
 * time of the last replaces it); beyond the capacity they count in the peaks only. */
void an_metrics_sample(an_metrics *a, const an_model *m, const an_data *d);
/* The metrics of the samples recorded so far (a is left unchanged). */
void an_metrics_finish(const an_metrics *a, an_metrics_result *r);
void an_metrics_free(an_metrics *a);
/* Write r as the JSON member "metrics": {...} (no trailing comma or newline). */
void an_metrics_write_json(const an_metrics_result *r, FILE *f);
/* Print r as a short table with units. */
void an_metrics_print(const an_metrics_result *r, FILE *f);
/* Kinetic energy of the body, fluid excluded, with the quadrature weights of
 * the model: 1/2 int (rho A |r-dot|^2 + omega . rho I omega) dX [J]. */
double an_kinetic_energy(const an_model *m, an_data *d);

#ifdef __cplusplus
}
#endif
#endif

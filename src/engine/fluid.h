/* The Morison drag law of one slice (eq. 14), inline for the space loops;
 * the coefficients are computed by fluid.c. */
#ifndef AN_FLUID_H
#define AN_FLUID_H

#include <math.h>

/* Drag force (section frame) -C_ld1 |V1| V1 t1 - sum_{i=2,3} C_ldi |v_n| V_i t_i
 * and torque -C_ad1 |Om1| Om1 along t1, for section velocity V and spin Om1. */
static inline void an_drag_density(const double Cld[3], double Cad1, const double V[3],
                                   double Om1, double fd[3], double *cd1) {
  double vn = sqrt(V[1] * V[1] + V[2] * V[2]);
  fd[0] = -Cld[0] * fabs(V[0]) * V[0];
  fd[1] = -Cld[1] * vn * V[1];
  fd[2] = -Cld[2] * vn * V[2];
  *cd1 = -Cad1 * fabs(Om1) * Om1;
}

#endif

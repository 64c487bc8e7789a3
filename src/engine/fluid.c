/* Fluid: the Morison-type slice model of section IV (eqs. 9-16) with the
 * elliptic-section coefficients of section IX.A, or the vacuum. */
#include <math.h>

#include "engine.h"
#include "fluid.h"

/* Perimeter of an ellipse of semi-axes b, c (Ramanujan's first formula:
 * exact for a circle, 0.4 % low for a flat plate b = 0). */
static double ellipse_perimeter(double b, double c) {
  return M_PI * (3.0 * (b + c) - sqrt((3.0 * b + c) * (b + 3.0 * c)));
}

/* Coefficients C_ld1..3, C_ad1, C_lm2, C_lm3, C_am1 at every point (section
 * IX.A; C_ld1 with the perimeter of the Appendix), and the head's (eq. 16). */
void an_fluid_coefficients(an_model *m) {
  const an_config *cfg = &m->cfg;
  int on = cfg->fluid.model != AN_FLUID_VACUUM; /* lighthill: the same coefficients */
  double rf = cfg->fluid.density;
  const double *C = cfg->fluid.C;
  m->fluid_on = on;
  for (int p = 0; p < m->npoint; p++) {
    double b = m->b[p], c = m->c[p];
    double d2 = (b * b - c * c) * (b * b - c * c);
    m->Cld[3 * p + 0] = on ? 0.5 * rf * C[0] * ellipse_perimeter(b, c) : 0;
    m->Cld[3 * p + 1] = on ? 0.5 * rf * C[1] * 2.0 * c : 0; /* along t2: width 2c */
    m->Cld[3 * p + 2] = on ? 0.5 * rf * C[2] * 2.0 * b : 0; /* along t3: width 2b */
    m->Cad1[p] = on ? 0.5 * rf * C[3] * d2 : 0;
    m->Clm[2 * p + 0] = on ? rf * M_PI * c * c * C[4] : 0;
    m->Clm[2 * p + 1] = on ? rf * M_PI * b * b * C[5] : 0;
    m->Cam1[p] = on ? rf * (M_PI / 8.0) * d2 * C[6] : 0;
  }
  m->Cd_head = on ? cfg->fluid.head_drag : 0;
  m->Cm_head = on ? cfg->fluid.head_added_mass : 0;
}

/* Resultant force (earth frame) of the water on the rigid straight body held
 * in a steady flow of speed v at angle of attack alpha (section IV, Fig. 2):
 * the body along t1 = (cos alpha, 0, -sin alpha), t3 = (sin alpha, 0, cos alpha)
 * (tilted by alpha about E2), the water moving at +v E1 past it (rdot = -v E1
 * relative to the water).  Then F = -C_d v^2 E1 - C_l v^2 E3 with the seed's
 * C_d, C_l; nose adds the head drag of eq. 16. */
void an_steady_force(const an_model *m, double v, double alpha, int nose, double F[3]) {
  const double ca = cos(alpha), sa = sin(alpha);
  const double t1[3] = {ca, 0, -sa}, t3[3] = {sa, 0, ca};
  const double V[3] = {-v * ca, 0, -v * sa}; /* rdot = -v E1 in the section frame */
  double Fs[3] = {0, 0, 0};
  for (int p = 0; p < m->npoint; p++) {
    double fd[3], cd1;
    an_drag_density(m->Cld + 3 * p, m->Cad1[p], V, 0, fd, &cd1);
    for (int k = 0; k < 3; k++) Fs[k] += m->W[p] * fd[k];
  }
  if (nose) Fs[0] += an_fluid_head_drag(m, V[0]);
  for (int k = 0; k < 3; k++) F[k] = Fs[0] * t1[k] + Fs[2] * t3[k]; /* t2 = E2 carries none */
}

/* Nose drag along t1o (eq. 16): -C_d,head V1(0) |V1(0)|. */
double an_fluid_head_drag(const an_model *m, double V1) {
  return -m->Cd_head * V1 * fabs(V1);
}

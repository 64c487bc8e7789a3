/* Helpers of the chain tests (test_chain.c, test_chain_prismatic.c). */
#ifndef AN_CHAINUTIL_H
#define AN_CHAINUTIL_H

#include "anguilla_chain.h"
#include "testutil.h"

/* Largest relative drift of P and H over [0, T] at step dt (prescribed joints). */
static inline void chain_drift(const an_chain *ch, double dt, double T, double *dP, double *dH) {
  an_chain_data *cd = an_chain_data_create(ch);
  an_chain_reset(ch, cd);
  double P0[3], H0[3], P[3], H[3];
  an_chain_momentum(ch, cd, P0, H0);
  *dP = *dH = 0;
  int ns = (int)lround(T / dt);
  for (int k = 1; k <= ns; k++) {
    assert_int_equal(an_chain_step(ch, cd, dt), AN_OK);
    an_chain_momentum(ch, cd, P, H);
    double a = tu_dist3(P, P0) / tu_norm3(P0), b = tu_dist3(H, H0) / tu_norm3(H0);
    if (a > *dP) *dP = a;
    if (b > *dH) *dH = b;
  }
  an_chain_data_free(cd);
}

#endif

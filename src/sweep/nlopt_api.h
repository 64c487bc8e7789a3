/* The NLopt functions anguilla optimize calls (src/sweep/optimize.c), as one
 * table loaded when an optimisation first needs it (nlopt_api.c): a program
 * that links libanguilla does not load libnlopt at every start. */
#ifndef AN_NLOPT_API_H
#define AN_NLOPT_API_H

#include <stddef.h>

#include <nlopt.h>

#define AN_NLOPT_FUNCTIONS(X)                                                                \
  X(nlopt_create) X(nlopt_destroy) X(nlopt_set_lower_bounds) X(nlopt_set_upper_bounds)     \
  X(nlopt_set_min_objective) X(nlopt_add_inequality_mconstraint) X(nlopt_set_maxeval)      \
  X(nlopt_set_xtol_abs1) X(nlopt_set_initial_step1) X(nlopt_optimize)

#define AN_NLOPT_POINTER(f) __typeof__(f) *f;
struct an_nlopt_api {
  AN_NLOPT_FUNCTIONS(AN_NLOPT_POINTER)
};

/* libnlopt's table, loaded once (any thread): NULL with why in err when the
 * library or one of its functions is missing. */
const struct an_nlopt_api *an_nlopt(char *err, size_t errlen);

#endif

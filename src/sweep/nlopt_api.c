/* libnlopt loaded when an optimisation first needs it (nlopt_api.h): the
 * soname the build found, then the usual ones. */
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>

#include "nlopt_api.h"

#ifndef AN_NLOPT_SONAME
#define AN_NLOPT_SONAME "libnlopt.so.0"
#endif

static struct an_nlopt_api api;
static int state; /* 1 loaded, -1 not found (after load_once) */
static char why[300];
static pthread_once_t once = PTHREAD_ONCE_INIT;

/* dlopen libnlopt and resolve the table's functions, once. */
static void load_once(void) {
  const char *names[] = {AN_NLOPT_SONAME, "libnlopt.so.0", "libnlopt.so"};
  void *lib = NULL;
  for (size_t i = 0; !lib && i < sizeof names / sizeof names[0]; i++)
    lib = dlopen(names[i], RTLD_LAZY | RTLD_LOCAL);
  if (!lib) {
    snprintf(why, sizeof why, "anguilla optimize needs libnlopt (%s), not found: %s",
             AN_NLOPT_SONAME, dlerror());
    state = -1;
    return;
  }
  int bad = 0;
#define NL_RESOLVE(fn) bad |= !(*(void **)&api.fn = dlsym(lib, #fn));
  AN_NLOPT_FUNCTIONS(NL_RESOLVE)
#undef NL_RESOLVE
  if (bad) {
    snprintf(why, sizeof why, "anguilla optimize: %s lacks a function it needs", AN_NLOPT_SONAME);
    state = -1;
    return;
  }
  state = 1;
}

/* The table (loaded once), or NULL with why in err. */
const struct an_nlopt_api *an_nlopt(char *err, size_t errlen) {
  pthread_once(&once, load_once);
  if (state == 1) return &api;
  if (err && errlen) snprintf(err, errlen, "%s", why);
  return NULL;
}

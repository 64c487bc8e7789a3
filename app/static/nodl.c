/* The static program's dlopen, dlsym, dlclose and dlerror, in place of the C
 * library's (linked into the static program only, its calls of them turned
 * into calls of these by ld --wrap: Makefile APP_STATIC): a
 * shared library loaded into a static program runs with a second copy of
 * the C library, whose thread-local storage crashes (app/twin.c), so nothing
 * is loaded; a caller (libhdf5's filter plugins, src/sweep/nlopt_api.c) gets
 * the failure it reports.  No reference to the C library's dlopen is left,
 * nor the linker's warning about one in a static program. */
#include <stddef.h>

void *__wrap_dlopen(const char *file, int mode);
void *__wrap_dlsym(void *restrict handle, const char *restrict name);
int __wrap_dlclose(void *handle);
char *__wrap_dlerror(void);

static char why[] = "a statically linked anguilla loads no shared library (anguilla-dynamic does)";
static int failed; /* a call failed since the last dlerror */

/* No library: NULL. */
void *__wrap_dlopen(const char *file, int mode) {
  (void)file, (void)mode;
  failed = 1;
  return NULL;
}

/* No symbol: NULL. */
void *__wrap_dlsym(void *restrict handle, const char *restrict name) {
  (void)handle, (void)name;
  failed = 1;
  return NULL;
}

/* Nothing to close: -1. */
int __wrap_dlclose(void *handle) {
  (void)handle;
  failed = 1;
  return -1;
}

/* Why the last call failed, once; NULL when none did. */
char *__wrap_dlerror(void) {
  if (!failed) return NULL;
  failed = 0;
  return why;
}

/* The program is linked statically where the C library's .a is (a start
 * without the dynamic loader, 0.7 ms sooner: docs/performance.md); a library
 * loaded at run time (libnlopt, for `anguilla optimize`) does not work in
 * such a program (its thread-local storage crashes in the C library's other
 * copy), so that command runs in the twin anguilla-dynamic, the same program
 * linked with the shared libraries (Makefile APP_STATIC). */
#define _GNU_SOURCE
#include "twin.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* The dynamic section: defined by the linker in a dynamically linked program
 * only. */
extern const char _DYNAMIC[] __attribute__((weak));

/* 1 when this program has no dynamic section. */
int app_linked_statically(void) { return _DYNAMIC == NULL; }

/* execv the twin at dir/rel when it is there; its errno otherwise. */
static int try_twin(const char *dir, const char *rel, char **argv, char *path, size_t len) {
  if ((size_t)snprintf(path, len, "%s/%s", dir, rel) >= len) return ENAMETOOLONG;
  execv(path, argv);
  return errno;
}

/* The twin in place of this process, from this program's own directory. */
int app_exec_twin(const char *cmd, char **argv) {
  char self[PATH_MAX], path[PATH_MAX + 64];
  ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0 && strchr(argv[0], '/')) { /* no /proc: the name it was started by */
    snprintf(self, sizeof self, "%s", argv[0]);
    n = (ssize_t)strlen(self);
  }
  if (n <= 0) {
    fprintf(stderr, "anguilla %s: cannot find this program's directory for anguilla-dynamic\n", cmd);
    return 2;
  }
  self[n] = '\0';
  char *slash = strrchr(self, '/');
  if (slash) *slash = '\0';
  else snprintf(self, sizeof self, ".");
  int e = try_twin(self, "anguilla-dynamic", argv, path, sizeof path);
  if (e == ENOENT) e = try_twin(self, "../libexec/anguilla/anguilla-dynamic", argv, path, sizeof path);
  fprintf(stderr,
          "anguilla %s: this program is linked statically and runs %s in its twin "
          "anguilla-dynamic, beside it in %s or at %s: %s\n",
          cmd, cmd, self, path, strerror(e));
  return 2;
}

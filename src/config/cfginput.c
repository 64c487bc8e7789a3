/* Bounded reading of input files: regular files and pipes up to a size cap,
 * so that /dev/zero, an endless pipe or a huge file is refused at once or as
 * soon as the cap is passed, in bounded memory (docs/reliability.md). */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cfginput.h"

/* Write "PATH: KEY: message" into err (KEY dropped when NULL); returns -1. */
static int input_fail(char *err, size_t errlen, const char *path, const char *key,
                      const char *fmt, ...) {
  if (!err || errlen == 0) return -1;
  int k = snprintf(err, errlen, "%s: %s%s", path, key ? key : "", key ? ": " : "");
  size_t n = k < 0 ? 0 : (size_t)k < errlen ? (size_t)k : errlen - 1;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err + n, errlen - n, fmt, ap);
  va_end(ap);
  for (char *p = err; *p; p++) /* one line, whatever the path holds */
    if ((unsigned char)*p < 0x20 || *p == 0x7f) *p = ' ';
  return -1;
}

/* A size in bytes for messages: "4 MiB", "512 KiB" or "100 bytes". */
static const char *size_text(size_t n, char *buf, size_t len) {
  if (n >= (1u << 20) && n % (1u << 20) == 0)
    snprintf(buf, len, "%zu MiB", n >> 20);
  else if (n >= 1024 && n % 1024 == 0)
    snprintf(buf, len, "%zu KiB", n >> 10);
  else
    snprintf(buf, len, "%zu bytes", n);
  return buf;
}

/* Whether st is the device /dev/null (always empty: read as an empty file). */
static int is_dev_null(const struct stat *st) {
  struct stat null;
  return S_ISCHR(st->st_mode) && stat("/dev/null", &null) == 0 && S_ISCHR(null.st_mode) &&
         st->st_rdev == null.st_rdev;
}

/* Read the whole file at path (a regular file or a pipe), at most cap bytes. */
int an_read_input(const char *path, size_t cap, const char *key, char **buf, size_t *len,
                  char *err, size_t errlen) {
  char sz[32];
  *buf = NULL;
  *len = 0;
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC); /* no wait on a FIFO without writer */
  if (fd < 0) return input_fail(err, errlen, path, key, "cannot open: %s", strerror(errno));
  struct stat st;
  if (fstat(fd, &st) != 0) {
    int e = errno;
    close(fd);
    return input_fail(err, errlen, path, key, "cannot open: %s", strerror(e));
  }
  if (S_ISDIR(st.st_mode)) {
    close(fd);
    return input_fail(err, errlen, path, key, "cannot open: %s", strerror(EISDIR));
  }
  if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode) && !is_dev_null(&st)) {
    close(fd);
    return input_fail(err, errlen, path, key,
                      "not a regular file or a pipe (a device may never end)");
  }
  if (S_ISREG(st.st_mode) && (unsigned long long)st.st_size > (unsigned long long)cap) {
    close(fd);
    return input_fail(err, errlen, path, key, "larger than %s, the limit of this file",
                      size_text(cap, sz, sizeof sz));
  }
  int flags = fcntl(fd, F_GETFL);
  if (flags >= 0) fcntl(fd, F_SETFL, flags & ~O_NONBLOCK); /* now read blocking */
  size_t n = 0, size = 4096;
  char *b = malloc(size);
  int rc = 0;
  while (b) {
    if (n == size - 1) { /* grow, up to cap + 2 bytes: one more than cap says too big */
      size_t bigger = size > cap / 2 ? cap + 2 : 2 * size;
      if (bigger <= size) {
        rc = input_fail(err, errlen, path, key, "larger than %s, the limit of this file",
                        size_text(cap, sz, sizeof sz));
        break;
      }
      char *nb = realloc(b, bigger);
      if (!nb) break;
      b = nb;
      size = bigger;
    }
    ssize_t got = read(fd, b + n, size - 1 - n);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      rc = input_fail(err, errlen, path, key, "cannot read: %s", strerror(errno));
      break;
    }
    if (got == 0) break;
    n += (size_t)got;
    if (n > cap) {
      rc = input_fail(err, errlen, path, key, "larger than %s, the limit of this file",
                      size_text(cap, sz, sizeof sz));
      break;
    }
  }
  close(fd);
  if (!b) return input_fail(err, errlen, path, key, "out of memory");
  if (rc) {
    free(b);
    return -1;
  }
  b[n] = '\0';
  *buf = b;
  *len = n;
  return 0;
}

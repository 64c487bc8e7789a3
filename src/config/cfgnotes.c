/* What the loader notes in a configuration besides the values: where each key
 * was set (an_config_where, for messages raised after loading) and the
 * warnings of a load (summary.json's warnings); both owned by the config. */
#define _POSIX_C_SOURCE 200809L

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfgtree.h"

/* Record that key was set at (file, line, col); a key set again moves. */
int cfg_note_origin(an_config *cfg, const char *key, const char *file, int line, int col) {
  char where[AN_PATH + 128];
  snprintf(where, sizeof where, "%s:%d:%d", file, line, col);
  char *w = strdup(where);
  if (!w) return -1;
  for (int i = 0; i < cfg->norigins; i++)
    if (!strcmp(cfg->origins[i].key, key)) {
      free(cfg->origins[i].where);
      cfg->origins[i].where = w;
      return 0;
    }
  an_origin *o = realloc(cfg->origins, sizeof *o * (size_t)(cfg->norigins + 1));
  char *k = strdup(key);
  if (o) cfg->origins = o;
  if (!o || !k) {
    free(w);
    free(k);
    return -1;
  }
  o[cfg->norigins].key = k;
  o[cfg->norigins++].where = w;
  return 0;
}

/* Where key was set, "FILE:LINE:COLUMN" in buf: 0, or -1 (buf "") for a default. */
int an_config_where(const an_config *cfg, const char *key, char *buf, size_t n) {
  if (n) buf[0] = '\0';
  for (int i = 0; i < cfg->norigins; i++)
    if (!strcmp(cfg->origins[i].key, key)) {
      if (n) snprintf(buf, n, "%s", cfg->origins[i].where);
      return 0;
    }
  return -1;
}

/* Append a formatted warning line to cfg->warnings. */
int an_config_warn(an_config *cfg, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  int len = vsnprintf(NULL, 0, fmt, ap);
  va_end(ap);
  if (len < 0) return -1;
  char *line = malloc((size_t)len + 1);
  char **w = line ? realloc(cfg->warnings, sizeof *w * (size_t)(cfg->nwarnings + 1)) : NULL;
  if (!w) {
    free(line);
    return -1;
  }
  cfg->warnings = w;
  va_start(ap, fmt);
  vsnprintf(line, (size_t)len + 1, fmt, ap);
  va_end(ap);
  for (char *p = line; *p; p++) /* one line */
    if ((unsigned char)*p < 0x20 || *p == 0x7f) *p = ' ';
  w[cfg->nwarnings++] = line;
  return 0;
}

/* Free the notes of cfg (origins and warnings). */
void cfg_notes_free(an_config *cfg) {
  for (int i = 0; i < cfg->norigins; i++) {
    free(cfg->origins[i].key);
    free(cfg->origins[i].where);
  }
  free(cfg->origins);
  cfg->origins = NULL;
  cfg->norigins = 0;
  for (int i = 0; i < cfg->nwarnings; i++) free(cfg->warnings[i]);
  free(cfg->warnings);
  cfg->warnings = NULL;
  cfg->nwarnings = 0;
}

/* Deep copy of the notes of src into dst, whose note pointers are not owned
 * yet (a struct copy of src); -1 (dst's notes empty) when out of memory. */
int cfg_notes_copy(an_config *dst, const an_config *src) {
  dst->origins = NULL;
  dst->warnings = NULL;
  dst->norigins = dst->nwarnings = 0;
  for (int i = 0; i < src->norigins; i++) {
    an_origin *o = realloc(dst->origins, sizeof *o * (size_t)(i + 1));
    if (!o) goto oom;
    dst->origins = o;
    o[i].key = strdup(src->origins[i].key);
    o[i].where = strdup(src->origins[i].where);
    dst->norigins = i + 1;
    if (!o[i].key || !o[i].where) goto oom;
  }
  if (src->nwarnings > 0) {
    dst->warnings = calloc((size_t)src->nwarnings, sizeof *dst->warnings);
    if (!dst->warnings) goto oom;
    for (int i = 0; i < src->nwarnings; i++) {
      dst->nwarnings = i + 1;
      if (!(dst->warnings[i] = strdup(src->warnings[i]))) goto oom;
    }
  }
  return 0;
oom:
  cfg_notes_free(dst);
  return -1;
}

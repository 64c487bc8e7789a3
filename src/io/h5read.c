/* Reading run.h5 (anguilla plot, anguilla.read_run, the tests): its root's
 * string attributes and each table's columns back into rows. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "anguilla.h"
#include "h5lib.h"

/* Attribute name ("config", "summary") of the root of run file path, malloc'd;
 * NULL with a message in err. */
char *an_hdf5_read_attr(const char *path, const char *name, char *err, size_t errlen) {
  if (an_h5_ready(err, errlen)) return NULL;
  pthread_mutex_lock(&an_h5_lock);
  an_h5.f.H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
  hid_t f = an_h5.f.H5Fopen(path, 0x0000u /* H5F_ACC_RDONLY */, H5P_DEFAULT);
  char *s = f >= 0 ? an_h5_get_string(f, name) : NULL;
  if (f >= 0) an_h5_fclose(f);
  pthread_mutex_unlock(&an_h5_lock);
  if (f < 0) {
    snprintf(err, errlen, "%s: not an HDF5 file that can be read", path);
    return NULL;
  }
  if (!s) snprintf(err, errlen, "%s: no string attribute '%s' at the root", path, name);
  return s;
}

/* Table k of run file path: *nrow x *ncol doubles, row-major, and the column
 * names (*cols, one malloc'd block, an array of ncol pointers then the
 * text), both released with free.  0; 1 when the file has no such table;
 * -1 with a message in err. */
static int read_table(const char *path, an_table k, int *nrow, int *ncol, char ***cols,
                      double **v, char *err, size_t errlen) {
  an_h5.f.H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
  hid_t f = an_h5.f.H5Fopen(path, 0x0000u /* H5F_ACC_RDONLY */, H5P_DEFAULT);
  if (f < 0) {
    snprintf(err, errlen, "%s: not an HDF5 file that can be read", path);
    return -1;
  }
  const char *gname = an_table_name(k);
  if (an_h5.f.H5Lexists(f, gname, H5P_DEFAULT) <= 0) { an_h5_fclose(f); return 1; }
  hid_t g = an_h5.f.H5Gopen2(f, gname, H5P_DEFAULT);
  char *names = g >= 0 ? an_h5_get_string(g, "columns") : NULL;
  int rc = -1;
  if (!names) {
    snprintf(err, errlen, "%s: group %s: no attribute 'columns'", path, gname);
    goto out;
  }
  int n = 1;
  for (const char *p = names; *p; p++) n += *p == ',';
  size_t tl = strlen(names) + 1;
  char **c = malloc(sizeof(char *) * (size_t)n + tl);
  if (!c) { snprintf(err, errlen, "out of memory"); goto out; }
  char *text = memcpy((char *)(c + n), names, tl);
  for (int j = 0; j < n; j++) {
    c[j] = text;
    text += strcspn(text, ",");
    if (*text) *text++ = '\0';
  }
  *cols = c;
  *ncol = n;
  for (int j = 0; j < n; j++) {
    hid_t d = an_h5.f.H5Dopen2(g, c[j], H5P_DEFAULT), sp = d >= 0 ? an_h5.f.H5Dget_space(d) : -1;
    hsize_t dim = 0;
    int ok = sp >= 0 && an_h5.f.H5Sget_simple_extent_ndims(sp) == 1 &&
             an_h5.f.H5Sget_simple_extent_dims(sp, &dim, NULL) == 1;
    if (ok && j == 0) {
      *nrow = (int)dim;
      if (!(*v = malloc(sizeof(double) * (dim ? dim : 1) * (size_t)n))) ok = 0;
    }
    double *col = ok && (int)dim == *nrow ? malloc(sizeof(double) * (dim ? dim : 1)) : NULL;
    ok = col && an_h5.f.H5Dread(d, an_h5.native_double, H5S_ALL, H5S_ALL, H5P_DEFAULT, col) >= 0;
    for (hsize_t i = 0; ok && i < dim; i++) (*v)[i * (size_t)n + (size_t)j] = col[i];
    free(col);
    if (sp >= 0) an_h5.f.H5Sclose(sp);
    if (d >= 0) an_h5.f.H5Dclose(d);
    if (!ok) {
      snprintf(err, errlen, "%s: %s/%s: not a readable 1-D dataset of %d numbers", path, gname,
               c[j], *nrow);
      goto out;
    }
  }
  rc = 0;
out:
  if (rc) {
    free(*cols);
    free(*v);
    *cols = NULL;
    *v = NULL;
    *nrow = *ncol = 0;
  }
  free(names);
  if (g >= 0) an_h5.f.H5Gclose(g);
  an_h5_fclose(f);
  return rc;
}

/* read_table holding the library's lock. */
int an_hdf5_read_table(const char *path, an_table k, int *nrow, int *ncol, char ***cols,
                       double **v, char *err, size_t errlen) {
  *nrow = *ncol = 0;
  *cols = NULL;
  *v = NULL;
  if (an_h5_ready(err, errlen)) return -1;
  pthread_mutex_lock(&an_h5_lock);
  int rc = read_table(path, k, nrow, ncol, cols, v, err, errlen);
  pthread_mutex_unlock(&an_h5_lock);
  return rc;
}

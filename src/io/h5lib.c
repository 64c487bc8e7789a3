/* libhdf5 for the HDF5 sink and the readers of run.h5 (h5lib.h): the
 * program's own (app/h5linked.c) or loaded when first needed, started once,
 * one thread in it at a time; string attributes. */
#include <dlfcn.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "h5lib.h"

/* libhdf5: the program's own (h5api.h), or loaded when a run first needs it
 * (dlopen): linked into the library, its 35 libraries would cost every start
 * of a program that uses it 20 ms. */
struct an_h5_lib an_h5;
static int state;     /* 0 not tried, 1 loaded, -1 not found (h5_load) */
static char why[300]; /* why not found */
static pthread_once_t h5_once = PTHREAD_ONCE_INIT, h5_open_once = PTHREAD_ONCE_INIT;
static int h5_open_rc; /* H5open's outcome (h5_open) */
/* one thread in libhdf5 at a time (Debian's serial build is not thread-safe) */
pthread_mutex_t an_h5_lock = PTHREAD_MUTEX_INITIALIZER;

#ifndef AN_HDF5_SONAME
#define AN_HDF5_SONAME "libhdf5_serial.so.103"
#endif

/* A file's close failed (h5_teardown). */
static _Atomic int close_failed;

/* libhdf5's teardown at exit (H5close) while any of its objects is open, to
 * flush and close them, unless a close failed: after a close that failed to
 * write (a full disk), HDF5 1.10's teardown crashed on the half-closed file.
 * With none open, it would only free memory that goes with the process
 * (0.27 ms of a run's end, docs/performance.md). */
static void h5_teardown(void) {
  if (!atomic_load(&close_failed) &&
      an_h5.f.H5Fget_obj_count((hid_t)H5F_OBJ_ALL, H5F_OBJ_ALL) != 0)
    an_h5.f.H5close();
}

/* The table's functions work and its type ids are read (after H5open), with
 * libhdf5's own teardown at exit replaced by h5_teardown (H5dont_atexit,
 * before its start; where another user started it first, theirs stays). */
static int h5_init(void) {
  if (an_h5.f.H5dont_atexit() >= 0) atexit(h5_teardown);
  if (an_h5.f.H5open() < 0) return -1;
  an_h5.c_s1 = *an_h5.f.c_s1;
  an_h5.f64le = *an_h5.f.f64le;
  an_h5.native_double = *an_h5.f.native_double;
  an_h5.dcpl_class = *an_h5.f.dcpl_class;
  an_h5.fapl_class = *an_h5.f.fapl_class;
  return 0;
}

/* libhdf5 started (h5_init, once). */
static void h5_open(void) { h5_open_rc = h5_init(); }

/* libhdf5: the program's (an_h5_linked), else dlopen'ed (the soname the
 * build found, then the usual ones) and what the sink uses resolved; not
 * yet started (an_h5_ready). */
static void h5_load(void) {
  if (&an_h5_linked) {
    an_h5.f = an_h5_linked;
    state = 1;
    return;
  }
  const char *names[] = {AN_HDF5_SONAME, "libhdf5_serial.so.103", "libhdf5.so.103",
                         "libhdf5_serial.so", "libhdf5.so"};
  void *lib = NULL;
  for (size_t i = 0; !lib && i < sizeof names / sizeof names[0]; i++)
    lib = dlopen(names[i], RTLD_LAZY | RTLD_LOCAL);
  if (!lib) {
    snprintf(why, sizeof why, "output.format: hdf5 needs libhdf5 (%s), not found: %s",
             AN_HDF5_SONAME, dlerror());
    state = -1;
    return;
  }
  int bad = 0;
#define H5_RESOLVE(fn) bad |= !(*(void **)&an_h5.f.fn = dlsym(lib, #fn));
  AN_H5_FUNCTIONS(H5_RESOLVE)
#undef H5_RESOLVE
  bad |= !(an_h5.f.c_s1 = dlsym(lib, "H5T_C_S1_g")) || !(an_h5.f.f64le = dlsym(lib, "H5T_IEEE_F64LE_g")) ||
         !(an_h5.f.native_double = dlsym(lib, "H5T_NATIVE_DOUBLE_g")) ||
         !(an_h5.f.dcpl_class = dlsym(lib, "H5P_CLS_DATASET_CREATE_ID_g")) ||
         !(an_h5.f.fapl_class = dlsym(lib, "H5P_CLS_FILE_ACCESS_ID_g"));
  if (bad) {
    snprintf(why, sizeof why, "output.format: hdf5: %s lacks a function anguilla needs",
             AN_HDF5_SONAME);
    state = -1;
    return;
  }
  state = 1;
}

/* libhdf5 there (loaded once); 0, or -1 with why in err. */
int an_h5_found(char *err, size_t errlen) {
  pthread_once(&h5_once, h5_load);
  if (state == 1) return 0;
  snprintf(err, errlen, "%s", why);
  return -1;
}

/* libhdf5 there and started (H5open, once: 1 ms, which a run does in its
 * first slice of work ahead); 0, or -1 with why in err. */
int an_h5_ready(char *err, size_t errlen) {
  if (an_h5_found(err, errlen)) return -1;
  pthread_once(&h5_open_once, h5_open);
  if (!h5_open_rc) return 0;
  snprintf(err, errlen, "output.format: hdf5: H5open failed");
  return -1;
}

/* Attribute name = the string value on object obj; 0 or -1. */
int an_h5_put_string(hid_t obj, const char *name, const char *value) {
  hid_t ty = an_h5.f.H5Tcopy(an_h5.c_s1), sp = an_h5.f.H5Screate(H5S_SCALAR), a = -1;
  int rc = -1;
  if (ty >= 0 && sp >= 0 && an_h5.f.H5Tset_size(ty, H5T_VARIABLE) >= 0 &&
      an_h5.f.H5Tset_cset(ty, H5T_CSET_UTF8) >= 0 &&
      (a = an_h5.f.H5Acreate2(obj, name, ty, sp, H5P_DEFAULT, H5P_DEFAULT)) >= 0)
    rc = an_h5.f.H5Awrite(a, ty, &value) < 0 ? -1 : 0;
  if (a >= 0) an_h5.f.H5Aclose(a);
  if (sp >= 0) an_h5.f.H5Sclose(sp);
  if (ty >= 0) an_h5.f.H5Tclose(ty);
  return rc;
}

/* The string attribute name of object obj (malloc'd), or NULL. */
char *an_h5_get_string(hid_t obj, const char *name) {
  if (an_h5.f.H5Aexists(obj, name) <= 0) return NULL;
  hid_t a = an_h5.f.H5Aopen(obj, name, H5P_DEFAULT), ty = a >= 0 ? an_h5.f.H5Aget_type(a) : -1, mt = -1;
  char *out = NULL;
  if (ty >= 0 && an_h5.f.H5Tget_class(ty) == H5T_STRING && an_h5.f.H5Tis_variable_str(ty) > 0) {
    mt = an_h5.f.H5Tcopy(an_h5.c_s1);
    an_h5.f.H5Tset_size(mt, H5T_VARIABLE);
    an_h5.f.H5Tset_cset(mt, an_h5.f.H5Tget_cset(ty));
    char *p = NULL;
    if (an_h5.f.H5Aread(a, mt, &p) >= 0 && p) {
      out = strdup(p);
      an_h5.f.H5free_memory(p);
    }
  }
  if (mt >= 0) an_h5.f.H5Tclose(mt);
  if (ty >= 0) an_h5.f.H5Tclose(ty);
  if (a >= 0) an_h5.f.H5Aclose(a);
  return out;
}

/* H5Fclose(f), a failure remembered (h5_teardown); its result. */
herr_t an_h5_fclose(hid_t f) {
  herr_t rc = an_h5.f.H5Fclose(f);
  if (rc < 0) atomic_store(&close_failed, 1);
  return rc;
}

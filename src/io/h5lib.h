/* libhdf5 as the HDF5 sink (sink_hdf5.c) and the readers of run.h5
 * (h5read.c) use it (h5lib.c): its functions' table, loaded once (the
 * program's own, or dlopen'ed), started once, and one lock. */
#ifndef AN_H5LIB_H
#define AN_H5LIB_H

#include <pthread.h>
#include <stddef.h>

#include "h5api.h"

struct an_h5_lib {
  struct an_h5_api f;
  hid_t c_s1, f64le, native_double; /* H5T_C_S1, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE */
  hid_t dcpl_class, fapl_class;     /* H5P_DATASET_CREATE, H5P_FILE_ACCESS */
};
/* the table (after an_h5_found), its ids (after an_h5_ready) */
extern struct an_h5_lib an_h5;
/* one thread in libhdf5 at a time (Debian's serial build is not thread-safe) */
extern pthread_mutex_t an_h5_lock;

/* libhdf5 there (loaded once); 0, or -1 with why in err. */
int an_h5_found(char *err, size_t errlen);
/* libhdf5 there and started (H5open, once); 0, or -1 with why in err. */
int an_h5_ready(char *err, size_t errlen);
/* Attribute name = the string value (variable length, UTF-8) on object obj; 0 or -1. */
int an_h5_put_string(hid_t obj, const char *name, const char *value);
/* The string attribute name of object obj (malloc'd), or NULL. */
char *an_h5_get_string(hid_t obj, const char *name);
/* H5Fclose(f); a failure keeps libhdf5's teardown at exit from running. */
herr_t an_h5_fclose(hid_t f);

#endif

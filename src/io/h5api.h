/* The libhdf5 functions the HDF5 sink calls (src/io/sink_hdf5.c), as one
 * table: filled by dlopen, or given by a program that links libhdf5 in
 * (app/h5linked.c, the anguilla program: no 35-library load per run). */
#ifndef AN_H5API_H
#define AN_H5API_H

#include <hdf5.h>

#define AN_H5_FUNCTIONS(X)                                                               \
  X(H5open) X(H5Tcopy) X(H5Screate) X(H5Tset_size) X(H5Tset_cset) X(H5Acreate2)          \
  X(H5Awrite) X(H5Aclose) X(H5Sclose) X(H5Tclose) X(H5Gcreate2) X(H5Screate_simple)      \
  X(H5Dcreate2) X(H5Dwrite) X(H5Dclose) X(H5Gclose) X(H5Eset_auto2) X(H5Fcreate)         \
  X(H5Fclose) X(H5Aexists) X(H5Aopen) X(H5Aget_type) X(H5Tget_class)                    \
  X(H5Tis_variable_str) X(H5Tget_cset) X(H5Aread) X(H5free_memory) X(H5Fopen)           \
  X(H5Lexists) X(H5Gopen2) X(H5Dopen2) X(H5Dget_space) X(H5Sget_simple_extent_ndims)    \
  X(H5Sget_simple_extent_dims) X(H5Dread) X(H5Pcreate) X(H5Pclose) X(H5Pset_alloc_time)   \
  X(H5Pset_fill_time) X(H5Pset_meta_block_size) X(H5Dget_offset) X(H5Fflush)             \
  X(H5dont_atexit) X(H5close) X(H5Fget_obj_count)

#define AN_H5_POINTER(f) __typeof__(f) *f;
struct an_h5_api {
  AN_H5_FUNCTIONS(AN_H5_POINTER)
  /* the library's global ids H5T_C_S1, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE and
   * the property list classes H5P_DATASET_CREATE, H5P_FILE_ACCESS (set by H5open) */
  const hid_t *c_s1, *f64le, *native_double, *dcpl_class, *fapl_class;
};

/* The table of a program that links libhdf5 in; absent (NULL) otherwise. */
extern const struct an_h5_api an_h5_linked __attribute__((weak));

#endif

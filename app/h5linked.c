/* libhdf5 linked into the anguilla program (Debian's libhdf5.a, when the
 * build finds it): the HDF5 sink takes this table instead of loading the
 * shared library and its 35 dependencies, 20 ms of every hdf5 run
 * (docs/performance.md, "The Python package and the command line end to
 * end").  Without AN_HDF5_LINKED, nothing. */
#ifdef AN_HDF5_LINKED
#include "h5api.h"

#define AN_H5_ADDRESS(f) .f = f,
const struct an_h5_api an_h5_linked = {AN_H5_FUNCTIONS(AN_H5_ADDRESS) .c_s1 = &H5T_C_S1_g,
                                       .f64le = &H5T_IEEE_F64LE_g,
                                       .native_double = &H5T_NATIVE_DOUBLE_g,
                                       .dcpl_class = &H5P_CLS_DATASET_CREATE_ID_g,
                                       .fapl_class = &H5P_CLS_FILE_ACCESS_ID_g};
#else
typedef int an_h5_not_linked; /* ISO C: a translation unit is not empty */
#endif

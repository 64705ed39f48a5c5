/** @file h5util.c  HDF5 helpers for checkpoints and snapshots. */
#include "h5util.h"

#include <stdlib.h>
#include <string.h>

#include "sd_error.h"

hid_t sd_h5_type(sd_dtype t) {
  switch (t) {
  case SD_F64:
    return H5T_NATIVE_DOUBLE;
  case SD_F32:
    return H5T_NATIVE_FLOAT;
  case SD_I64:
    return H5T_NATIVE_INT64;
  case SD_I32:
    return H5T_NATIVE_INT32;
  case SD_I8:
    return H5T_NATIVE_INT8;
  }
  return H5T_NATIVE_DOUBLE;
}

/* HDF5 1.10 closes, at exit, a file whose H5Fclose failed (a full disk) and
 * crashes in doing so: a run that had reported the failure would then die
 * of a signal.  Every file is closed by its writer, so the library's own
 * exit handler has nothing to do; H5dont_atexit takes effect only before
 * the library's first use, which is why main calls this first. */
void sd_h5_quiet(void) {
  H5dont_atexit();
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

int sd_h5_write(hid_t loc, const char *name, sd_dtype t, size_t rows,
                size_t cols, const void *data) {
  hsize_t dims[2] = {rows, cols};
  hid_t space = H5Screate_simple(cols > 1 ? 2 : 1, dims, NULL);
  if (space < 0)
    return -1;
  hid_t ds = H5Dcreate2(loc, name, sd_h5_type(t), space, H5P_DEFAULT,
                        H5P_DEFAULT, H5P_DEFAULT);
  herr_t st = -1;
  if (ds >= 0) {
    st = (rows * cols == 0)
             ? 0
             : H5Dwrite(ds, sd_h5_type(t), H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    H5Dclose(ds);
  }
  H5Sclose(space);
  return st < 0 ? -1 : 0;
}

long sd_h5_size(hid_t loc, const char *name) {
  if (H5Lexists(loc, name, H5P_DEFAULT) <= 0)
    return -1;
  hid_t ds = H5Dopen2(loc, name, H5P_DEFAULT);
  if (ds < 0)
    return -1;
  hid_t sp = H5Dget_space(ds);
  long n = (long)H5Sget_simple_extent_npoints(sp);
  H5Sclose(sp);
  H5Dclose(ds);
  return n;
}

long sd_h5_read(hid_t loc, const char *name, sd_dtype t, void *data,
                size_t max_elems) {
  long n = sd_h5_size(loc, name);
  if (n < 0 || (size_t)n > max_elems)
    return -1;
  if (n == 0)
    return 0;
  hid_t ds = H5Dopen2(loc, name, H5P_DEFAULT);
  herr_t st = H5Dread(ds, sd_h5_type(t), H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  H5Dclose(ds);
  return st < 0 ? -1 : n;
}

int sd_h5_attr_write_double(hid_t loc, const char *name, double v) {
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a =
      H5Acreate2(loc, name, H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT);
  herr_t st = a >= 0 ? H5Awrite(a, H5T_NATIVE_DOUBLE, &v) : -1;
  if (a >= 0)
    H5Aclose(a);
  H5Sclose(sp);
  return st < 0 ? -1 : 0;
}

int sd_h5_attr_read_double(hid_t loc, const char *name, double *v) {
  if (H5Aexists(loc, name) <= 0)
    return -1;
  hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  herr_t st = H5Aread(a, H5T_NATIVE_DOUBLE, v);
  H5Aclose(a);
  return st < 0 ? -1 : 0;
}

int sd_h5_write_string(hid_t loc, const char *name, const char *s) {
  return sd_h5_write(loc, name, SD_I8, strlen(s) + 1, 1, s);
}

char *sd_h5_read_string(hid_t loc, const char *name) {
  long n = sd_h5_size(loc, name);
  /* A damaged file may claim any length: none longer than the file. */
  hid_t file = H5Iget_file_id(loc);
  hsize_t fsize = 0;
  const int sized = file >= 0 && H5Fget_filesize(file, &fsize) >= 0;
  if (file >= 0)
    H5Fclose(file);
  if (n <= 0 || !sized || (hsize_t)n > fsize)
    return NULL;
  char *s = sd_malloc((size_t)n + 1);
  if (sd_h5_read(loc, name, SD_I8, s, (size_t)n) != n) {
    free(s);
    return NULL;
  }
  s[n] = '\0';
  return s;
}

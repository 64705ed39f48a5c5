/**
 * @file h5util.h
 * @brief Small HDF5 helpers shared by the checkpoint and the snapshot
 * writer: arrays of the store's types, scalar attributes, strings.
 * Each returns 0 on success and -1 on an HDF5 failure.
 */
#ifndef SD_H5UTIL_H
#define SD_H5UTIL_H

#include <hdf5.h>
#include <stddef.h>

#include "particles.h"

hid_t sd_h5_type(sd_dtype t);
/** Write data (rows x cols, row-major) as a new dataset; cols 1 -> 1D. */
int sd_h5_write(hid_t loc, const char *name, sd_dtype t, size_t rows,
                size_t cols, const void *data);
/** Read a whole dataset into data (caller sized it); returns elements or -1. */
long sd_h5_read(hid_t loc, const char *name, sd_dtype t, void *data,
                size_t max_elems);
/** Number of elements of a dataset, or -1. */
long sd_h5_size(hid_t loc, const char *name);
int sd_h5_attr_write_double(hid_t loc, const char *name, double v);
int sd_h5_attr_read_double(hid_t loc, const char *name, double *v);
int sd_h5_write_string(hid_t loc, const char *name, const char *s);
/** Read a string dataset; returns a malloc'd string or NULL. */
char *sd_h5_read_string(hid_t loc, const char *name);
/** Silence HDF5's own error stack printing (we report errors ourselves) and
 *  keep its exit handler off (h5util.c says why); main calls it first. */
void sd_h5_quiet(void);

#endif

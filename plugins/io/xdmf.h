/**
 * @file xdmf.h
 * @brief The XDMF index that makes particles.h5 a ParaView time series.
 *
 * Written for both ParaView 5.11 readers (shared/tools/xdmf-check README):
 * a temporal collection of Uniform grids, each with its own <Time>, a
 * Polyvertex topology WITH connectivity (a hyperslab of one shared
 * 0..NMAX-1 dataset), NumberType/Precision matching the data, and the file
 * replaced atomically (written to a temporary name, then renamed) after
 * the HDF5 file is closed.
 */
#ifndef SD_XDMF_H
#define SD_XDMF_H

#include <stddef.h>

typedef struct sd_xdmf_step {
  double t;
  size_t n;
  int index; /**< group /step_%06d */
} sd_xdmf_step;

/** Rewrite the index `path` for h5 file `h5name` (relative to it). */
int sd_xdmf_write(const char *path, const char *h5name,
                  const sd_xdmf_step *steps, int nsteps);

#endif

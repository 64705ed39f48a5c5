/**
 * @file xdmf.h
 * @brief The XDMF index that makes particles.h5 a ParaView time series.
 *
 * Written for both ParaView 5.11 readers (XDMF and Xdmf3;
 * docs/validation/dem.md checks a run with each): a temporal collection of
 * Uniform grids, each with its own <Time>, a Polyvertex topology WITH
 * connectivity (a hyperslab of one shared 0..NMAX-1 dataset),
 * NumberType/Precision matching the data, and the file replaced atomically
 * (written to a temporary name, then renamed) after the HDF5 file is closed.
 */
#ifndef SD_XDMF_H
#define SD_XDMF_H

#include <stddef.h>

typedef struct sd_xdmf_step {
  double t;
  size_t n;
  int index; /**< group /step_%06d */
} sd_xdmf_step;

/** One array of a snapshot: its dataset name and XDMF type. */
typedef struct sd_xdmf_attr {
  const char *name, *type; /**< "Float", "Int", "Char" */
  int prec, ncomp;         /**< bytes; 1 or 3 components */
} sd_xdmf_attr;

/** What a series' snapshots hold: /step_N/<sub>position plus attrs. */
typedef struct sd_xdmf_layout {
  const char *grid; /**< name of the temporal collection */
  const char *sub;  /**< "" or "bodies/": group inside each step */
  const sd_xdmf_attr *attrs;
  int nattrs;
} sd_xdmf_layout;

/** The particle snapshots (position, velocity, density, pressure, kind,
 *  body, id) and the body surface spheres (position, velocity, body,
 *  radius). */
extern const sd_xdmf_layout sd_xdmf_particles, sd_xdmf_bodies;

/** Rewrite the index `path` for h5 file `h5name` (relative to it). */
int sd_xdmf_write(const char *path, const char *h5name,
                  const sd_xdmf_step *steps, int nsteps,
                  const sd_xdmf_layout *layout);

#endif

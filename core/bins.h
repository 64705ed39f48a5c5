/**
 * @file bins.h
 * @brief A small uniform grid of points over a box, for the searches
 * around one body (a body's surface points against the fluid or against
 * another body's points): a counting sort, stable, so the points of a
 * cell come in their original order and sums over them do not depend on
 * anything but the input.
 */
#ifndef SD_BINS_H
#define SD_BINS_H

#include <stddef.h>

/** Points binned in cells of at least `cell` along each axis over
 *  [lo, hi); the points of cell c are order[start[c] .. start[c + 1]). */
typedef struct sd_bins {
  double lo[3], hi[3], size[3]; /**< box and cell sides */
  int n[3];                     /**< cells per axis (at most 1024) */
  size_t ncell;
  size_t *start; /**< ncell + 1 offsets */
  size_t *order; /**< point indices, cell by cell */
} sd_bins;

/**
 * Bin the points p[3k..3k+2], k < npts, that lie in [lo, hi) (points
 * outside are left out).  order[] holds k.  Returns the number binned.
 */
size_t sd_bins_build(sd_bins *b, const double *p, size_t npts,
                     const double lo[3], const double hi[3], double cell);
void sd_bins_free(sd_bins *b);

/** The cell coordinates of x (each may be out of [0, n), when x is
 *  outside the box; a neighbour loop then skips them). */
static inline void sd_bins_coords(const sd_bins *b, const double x[3],
                                  int c[3]) {
  for (int d = 0; d < 3; d++)
    c[d] = (int)((x[d] - b->lo[d]) / b->size[d]);
}

/** Index of the cell (x, y, z), or -1 outside the grid. */
static inline long sd_bins_index(const sd_bins *b, int x, int y, int z) {
  if (x < 0 || y < 0 || z < 0 || x >= b->n[0] || y >= b->n[1] || z >= b->n[2])
    return -1;
  return ((long)z * b->n[1] + y) * b->n[0] + x;
}

/**
 * Run `body` for every point K (size_t, the index given to sd_bins_build)
 * in the 27 cells around the point X (double[3]) of the bins B, cell by
 * cell in increasing index, each cell's points in their original order:
 * with cells at least the search radius, a superset of the points within
 * it (the body tests the distance).  The search of a body's points (the
 * DEM's sphere pairs, the contact potential, the film's patch), written
 * once; the particle store has its own, core/neighbours.h.
 */
#define SD_FOR_BINS_NEAR(B, X, K, ...)                                         \
  do {                                                                         \
    int sd_bc_[3];                                                             \
    sd_bins_coords((B), (X), sd_bc_);                                          \
    for (int sd_bz_ = sd_bc_[2] - 1; sd_bz_ <= sd_bc_[2] + 1; sd_bz_++)        \
      for (int sd_by_ = sd_bc_[1] - 1; sd_by_ <= sd_bc_[1] + 1; sd_by_++)      \
        for (int sd_bx_ = sd_bc_[0] - 1; sd_bx_ <= sd_bc_[0] + 1; sd_bx_++) {  \
          const long sd_bq_ = sd_bins_index((B), sd_bx_, sd_by_, sd_bz_);      \
          if (sd_bq_ < 0)                                                      \
            continue;                                                          \
          for (size_t sd_bs_ = (B)->start[sd_bq_];                             \
               sd_bs_ < (B)->start[sd_bq_ + 1]; sd_bs_++) {                    \
            const size_t K = (B)->order[sd_bs_];                               \
            __VA_ARGS__                                                        \
          }                                                                    \
        }                                                                      \
  } while (0)

#endif

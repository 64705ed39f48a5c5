/**
 * @file grid.h
 * @brief Uniform cell grid with a stable, OpenMP-parallel counting sort.
 *
 * sd_grid_build() bins the particles into cubic cells of side >= the
 * interaction radius and reorders the whole particle store by cell, so that
 * each cell's particles are the contiguous range [start[c], start[c+1]) and
 * neighbours are near in memory.  Every stage that needs neighbours walks
 * the same cells: for each particle in cell c, the candidates are the
 * particles of the (at most 27) cells adjacent to c.  The sort is stable,
 * so a run is reproducible for any thread count (restart equivalence rests
 * on this).  In 2D (x-z) the y extent is one cell.
 */
#ifndef SD_GRID_H
#define SD_GRID_H

#include <stddef.h>
#include <stdint.h>

#include "particles.h"

typedef struct sd_grid {
  double origin[3]; /**< lower corner of cell (0,0,0) */
  double cell;      /**< cell side (m): the radius asked for, or larger
                         when the particles spread so far that the cells
                         would outnumber them 8 to 1 */
  int nc[3];        /**< cells per axis */
  size_t ncells;
  size_t *start;     /**< ncells + 1 offsets into the sorted store */
  uint32_t *cell_of; /**< cell index of each particle (sorted order) */
  size_t *perm;      /**< scratch: the permutation of the last sort */
  size_t *hist;      /**< scratch: per-thread histograms */
  size_t cap_n, cap_cells, cap_hist;
  int built; /**< 1 after a successful build */
} sd_grid;

void sd_grid_init(sd_grid *g);
void sd_grid_free(sd_grid *g);

/**
 * Sort the store by cell of side `cell` over the particles' bounding box
 * and record the cell ranges.  Reorders every field of p.  Returns 0, or -1
 * when a position is not finite or the grid would exceed 2^31 cells.
 */
int sd_grid_build(sd_grid *g, sd_particles *p, double cell);

/**
 * The cells adjacent to cell c, c itself included, in increasing index
 * order (so a pair loop visits j in storage order).  Returns the count.
 */
static inline int sd_grid_adjacent(const sd_grid *g, size_t c, size_t out[27]) {
  const int nx = g->nc[0], ny = g->nc[1], nz = g->nc[2];
  const int iz = (int)(c / ((size_t)nx * ny));
  const int iy = (int)((c / nx) % ny);
  const int ix = (int)(c % nx);
  int k = 0;
  for (int z = iz - 1; z <= iz + 1; z++) {
    if (z < 0 || z >= nz)
      continue;
    for (int y = iy - 1; y <= iy + 1; y++) {
      if (y < 0 || y >= ny)
        continue;
      for (int x = ix - 1; x <= ix + 1; x++) {
        if (x < 0 || x >= nx)
          continue;
        out[k++] = ((size_t)z * ny + y) * nx + x;
      }
    }
  }
  return k;
}

#endif

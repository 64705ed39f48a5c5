/**
 * @file grid.h
 * @brief Uniform cell grid with a stable, OpenMP-parallel counting sort.
 *
 * sd_grid_build() bins the particles into cubic cells of side radius/reach
 * and reorders the whole particle store by (part, cell, x): all fluid
 * particles first, by cell, then all the others (walls, bodies) by cell,
 * each cell's particles by x (so each row of cells is sorted by x):
 *   cell c, fluid particles:     [start[c],          start[c + 1])
 *   cell c, all other kinds:     [start[ncells + c], start[ncells + c + 1])
 * (sd_grid_start()).  Every neighbour within `radius` of a particle in
 * cell c lies in the cells within `reach` cells of c along each axis.
 * Those cells form rows along x whose particles of one part are contiguous
 * in memory: sd_grid_rows() gives each row's first and last cell, so a
 * pair loop runs over at most 2 (2 reach + 1)^2 contiguous ranges.  With
 * reach 2 (cells of half the radius) a particle tests 125 h^3 of
 * candidates instead of 216 h^3 for cells of the full radius.  The parts
 * let a boundary particle, which only sees fluid, skip its boundary
 * neighbours, and a fluid particle take its fluid neighbours after itself
 * in one range per row (sph.forces' pairs evaluated once).
 *
 * The sort is stable, so a run is reproducible for any thread count
 * (restart equivalence rests on this).  In 2D (x-z) the y extent is one
 * cell.
 */
#ifndef SD_GRID_H
#define SD_GRID_H

#include <stddef.h>
#include <stdint.h>

#include "particles.h"

/** Cells per radius used by the core (sd_sim_eval_rates). */
#define SD_GRID_REACH 2

typedef struct sd_grid {
  double origin[3]; /**< lower corner of cell (0,0,0) */
  double cell;      /**< cell side (m): radius/reach, or larger when the
                         particles spread so far that the cells would
                         outnumber them 8 to 1 */
  double inv_cell;  /**< 1 / cell, as the sort computes cell indices */
  int reach;        /**< cells to search on each side */
  int nc[3];        /**< cells per axis */
  size_t ncells;
  size_t *start;     /**< 2 ncells + 1 offsets into the sorted store */
  size_t nfluid;     /**< fluid particles: [0, nfluid) of the store */
  uint32_t *cell_of; /**< cell index of each particle (sorted order) */
  size_t *perm;      /**< scratch: the permutation of the last sort */
  size_t *hist;      /**< scratch: per-thread histograms */
  uint32_t *key;     /**< scratch: sort keys */
  size_t cap_n, cap_cells, cap_hist;
  int built; /**< 1 after a successful build */
} sd_grid;

void sd_grid_init(sd_grid *g);
void sd_grid_free(sd_grid *g);

/**
 * Sort the store by part and cell (fluid first) for neighbours within
 * `radius`, with cells of side radius/reach over the particles' bounding
 * box.  Reorders every field of p.  Returns 0, or -1 when a position is
 * not finite.
 */
int sd_grid_build(sd_grid *g, sd_particles *p, double radius, int reach);

/** The two parts of the store. */
enum { SD_GRID_FLUID = 0, SD_GRID_OTHER = 1 };

/** First particle of part `part` in cell c, for c up to ncells: the
 *  part's particles in cells c0..c1 (a row, or one cell) are
 *  [sd_grid_start(g, part, c0), sd_grid_start(g, part, c1 + 1)). */
static inline size_t sd_grid_start(const sd_grid *g, int part, size_t c) {
  return g->start[(size_t)part * g->ncells + c];
}

/* Run the body for every particle I (size_t) of part PART in the cells
 * [LO[d], HI[d]) along each axis d (int[3] each, within the grid), in
 * store order: one contiguous range per row.  Names ending in _ are its
 * own. */
#define SD_FOR_CELLS(G, PART, LO, HI, I, ...)                                  \
  do {                                                                         \
    for (int sd_z_ = (LO)[2]; sd_z_ < (HI)[2]; sd_z_++)                        \
      for (int sd_y_ = (LO)[1]; sd_y_ < (HI)[1]; sd_y_++) {                    \
        const size_t sd_row_ =                                                 \
            ((size_t)sd_z_ * (G)->nc[1] + sd_y_) * (G)->nc[0];                 \
        const size_t sd_e_ = sd_grid_start((G), (PART), sd_row_ + (HI)[0]);    \
        for (size_t I = sd_grid_start((G), (PART), sd_row_ + (LO)[0]);         \
             I < sd_e_; I++) {                                                 \
          __VA_ARGS__                                                          \
        }                                                                      \
      }                                                                        \
  } while (0)

/** Most rows sd_grid_rows() can return (reach up to 4). */
#define SD_GRID_MAX_ROWS 81

/**
 * The rows of cells within reach of cell c, as first[k]..last[k] (cell
 * indices, contiguous in x), in increasing order.  The particles of one
 * part of row k are [sd_grid_start(part, first[k]),
 * sd_grid_start(part, last[k] + 1)).  Returns the count.
 */
static inline int sd_grid_rows(const sd_grid *g, size_t c,
                               size_t first[SD_GRID_MAX_ROWS],
                               size_t last[SD_GRID_MAX_ROWS]) {
  const int nx = g->nc[0], ny = g->nc[1], nz = g->nc[2], R = g->reach;
  const int iz = (int)(c / ((size_t)nx * ny));
  const int iy = (int)((c / nx) % ny);
  const int ix = (int)(c % nx);
  const int x0 = ix - R < 0 ? 0 : ix - R;
  const int x1 = ix + R >= nx ? nx - 1 : ix + R;
  int k = 0;
  for (int z = iz - R; z <= iz + R; z++) {
    if (z < 0 || z >= nz)
      continue;
    for (int y = iy - R; y <= iy + R; y++) {
      if (y < 0 || y >= ny)
        continue;
      const size_t row = ((size_t)z * ny + y) * nx;
      first[k] = row + x0;
      last[k] = row + x1;
      k++;
    }
  }
  return k;
}

/**
 * wet[c] = 1 where a cell within `reach` cells of c (along each axis)
 * holds fluid, else 0: a boundary particle of a dry cell has no fluid
 * neighbour, so pair loops over boundary particles skip it without a
 * search.  wet has g->ncells entries; scratch, ncells more.
 */
void sd_grid_wet(const sd_grid *g, uint8_t *wet, uint8_t *scratch);

/** Cell holding point x, clamped to the grid (probes at any point). */
static inline size_t sd_grid_cell_of_point(const sd_grid *g,
                                           const double x[3]) {
  size_t idx[3];
  for (int d = 0; d < 3; d++) {
    double f = (x[d] - g->origin[d]) / g->cell;
    long i = f < 0 ? 0 : (long)f;
    idx[d] = (size_t)(i >= g->nc[d] ? g->nc[d] - 1 : i);
  }
  return (idx[2] * (size_t)g->nc[1] + idx[1]) * (size_t)g->nc[0] + idx[0];
}

#endif

/**
 * @file neighbours.h
 * @brief The core's one neighbour iterator: every particle of the store
 * within a radius of a point, each stage supplying only the body of the
 * pair (SWIFT's pattern, as a macro: the body is inlined, never called).
 *
 * SD_FOR_NEAR(G, XS, P, R2MAX, SELF, WHICH, J, R2, body) runs `body` for
 * each particle J (size_t) of the sorted store with squared distance R2
 * (double) to the point P (double[3]) below R2MAX, in increasing J: the
 * order every sum of the project has always used, so moving a stage onto
 * it changes no bit.  P may be a particle's position (the pair loops), a
 * ghost node or wall point (mDBC, dry walls) or a probe's point.
 *   SELF  SD_NEAR_NOT_SELF: leave out R2 <= 1e-24 R2MAX (the particle at P
 *         itself, whose pair terms are 0/0); SD_NEAR_WITH_SELF: keep it
 *         (Shepard's self term, a probe at a lattice point).
 *   WHICH SD_NEAR_ALL: fluid and boundary particles; SD_NEAR_FLUID: fluid
 *         only; SD_NEAR_OTHER: boundary only (the parts of the store,
 *         core/grid.h).
 * `continue` in the body moves to the next pair.
 *
 * How it finds them.  sd_near_rows() lists the rows of cells along x that
 * the sphere of radius sqrt(R2MAX) about P touches, each trimmed to the
 * cells its chord spans: a row at distance d (in y and z) from P needs
 * only the cells within sqrt(R^2 - d^2) of P in x, and a row with
 * d >= R none.  With cells of half the radius this leaves about 60 % of
 * the 5 x 5 x 5 block of candidates (measured: docs/benchmarks.md).  The
 * trimming is made conservative by a relative margin of 1e-9 on R^2, far
 * above the round-off of the distances (1e-16), so it never drops a pair
 * the filter would keep.  Each range is then filtered a chunk at a time
 * (core/grid_filter.h: distances and a compaction, eight candidates per
 * instruction with AVX-512) and the body runs on the hits only.
 */
#ifndef SD_NEIGHBOURS_H
#define SD_NEIGHBOURS_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "grid.h"
#include "grid_filter.h"

enum { SD_NEAR_NOT_SELF = 0, SD_NEAR_WITH_SELF = 1 };
enum { SD_NEAR_ALL = 0, SD_NEAR_FLUID = 1, SD_NEAR_OTHER = 2 };

/** Most rows sd_near_rows() returns for a radius up to the grid's: a
 *  sphere of radius reach cells touches at most 2 reach + 2 cells per axis
 *  (2 reach + 1, and one more where the margin crosses a face). */
#define SD_NEAR_MAX_ROWS ((2 * SD_GRID_REACH + 2) * (2 * SD_GRID_REACH + 2))

/** Lower and upper face of cell k of an axis with n cells; the first and
 *  last cells are open outwards (the sort clamps round-off at the top). */
static inline void sd_near_slab(double origin, double cell, int k, int n,
                                double *a, double *b) {
  *a = k == 0 ? -INFINITY : origin + k * cell;
  *b = k == n - 1 ? INFINITY : origin + (k + 1) * cell;
}

/** Distance from v to the interval [a, b] (0 inside). */
static inline double sd_near_gap(double v, double a, double b) {
  return v < a ? a - v : (v > b ? v - b : 0.0);
}

/** First and last cell index on axis d that [a, b] touches, clamped to
 *  the grid, with the arithmetic of the sort (grid.c) so that a particle
 *  within the span is in a returned cell.  0 when none. */
static inline int sd_near_cells(const sd_grid *g, int d, double a, double b,
                                int *k0, int *k1) {
  const double inv = g->inv_cell, n = g->nc[d];
  const double f0 = (a - g->origin[d]) * inv, f1 = (b - g->origin[d]) * inv;
  if (!(f1 >= 0) || !(f0 < n))
    return 0; /* off the grid (or not finite) */
  *k0 = f0 <= 0 ? 0 : (int)f0;
  *k1 = f1 >= n - 1 ? g->nc[d] - 1 : (int)f1;
  return 1;
}

/** The same for [v - w, v + w]. */
static inline int sd_near_span(const sd_grid *g, int d, double v, double w,
                               int *k0, int *k1) {
  return sd_near_cells(g, d, v - w, v + w, k0, k1);
}

/**
 * The rows of cells touched by the sphere about P of squared radius r2max
 * (at most the grid's radius squared), each as its first and last cell,
 * in increasing order, leaving out the rows (z, y) with z ny + y below
 * row_min (0: none).  Returns the count (0: none).
 */
static inline int sd_near_rows(const sd_grid *g, const double P[3],
                               double r2max, size_t row_min,
                               size_t first[SD_NEAR_MAX_ROWS],
                               size_t last[SD_NEAR_MAX_ROWS]) {
  const double R2 = r2max * (1.0 + 1e-9), R = sqrt(R2);
  int z0, z1, y0, y1;
  if (!sd_near_span(g, 2, P[2], R, &z0, &z1) ||
      !sd_near_span(g, 1, P[1], R, &y0, &y1))
    return 0;
  const int nx = g->nc[0], ny = g->nc[1], nz = g->nc[2];
  /* the rows from (z, y) = (zmin, ymin) on, the first z row from ymin */
  const int zmin = (int)(row_min / (size_t)ny),
            ymin = (int)(row_min % (size_t)ny);
  double a, b, dy2[SD_NEAR_MAX_ROWS]; /* each y's squared gap, once */
  for (int y = y0; y <= y1; y++) {
    sd_near_slab(g->origin[1], g->cell, y, ny, &a, &b);
    const double dy = sd_near_gap(P[1], a, b);
    dy2[y - y0] = dy * dy;
  }
  int k = 0;
  for (int z = z0 > zmin ? z0 : zmin; z <= z1; z++) {
    sd_near_slab(g->origin[2], g->cell, z, nz, &a, &b);
    const double dz = sd_near_gap(P[2], a, b), dz2 = dz * dz;
    for (int y = z == zmin && ymin > y0 ? ymin : y0; y <= y1; y++) {
      const double d2 = dz2 + dy2[y - y0];
      int c0, c1; /* the chord's cells: within P[0] -+ R, the spans being
                     monotone in their half-width */
      if (d2 >= R2 || k == SD_NEAR_MAX_ROWS ||
          !sd_near_span(g, 0, P[0], sqrt(R2 - d2), &c0, &c1))
        continue;
      const size_t row = ((size_t)z * ny + y) * nx;
      first[k] = row + (size_t)c0;
      last[k] = row + (size_t)c1;
      k++;
    }
  }
  return k;
}

/** One chunk's hits: the candidates j0 + off[u] (u < n, increasing) with
 *  r2[u]. */
typedef struct sd_near_hits {
  size_t j0;
  int n, nc; /* hits, candidates */
  int32_t off[SD_NEAR_CAP];
  double r2[SD_NEAR_CAP];
} sd_near_hits;

/* The iterator one range at a time (see the top of the file): `body`
 * runs with J0 and J1 (size_t) for every non-empty range [J0, J1) of
 * candidates, in increasing order, leaving out the particles below JMIN
 * (0: none; a particle's index + 1: only those after it in the store, the
 * half of the pairs that a loop evaluating each pair once takes).  The
 * candidates are not filtered: a pair loop whose terms run as one vector
 * loop over a contiguous range (sph.forces) tests r^2 in its body, with
 * no gather of the neighbours' fields.  Names ending in _ are its own. */
#define SD_FOR_NEAR_RANGES(G, P, R2MAX, WHICH, JMIN, J0, J1, ...)              \
  do {                                                                         \
    size_t sd_rf_[SD_NEAR_MAX_ROWS], sd_rl_[SD_NEAR_MAX_ROWS];                 \
    const size_t sd_jmin_ = (JMIN);                                            \
    /* fluid from a fluid particle on: its cell's row first (the fluid is      \
     * sorted by cell, z first) */                                             \
    const size_t sd_row0_ =                                                    \
        (WHICH) == SD_NEAR_FLUID && sd_jmin_ > 0 && sd_jmin_ <= (G)->nfluid    \
            ? (G)->cell_of[sd_jmin_ - 1] / (size_t)(G)->nc[0]                  \
            : 0;                                                               \
    const int sd_nr_ =                                                         \
        sd_near_rows((G), (P), (R2MAX), sd_row0_, sd_rf_, sd_rl_);             \
    /* the fluid part's rows, then the other part's: J increases */            \
    for (int sd_p_ = (WHICH) == SD_NEAR_OTHER ? SD_GRID_OTHER : SD_GRID_FLUID; \
         sd_p_ <= ((WHICH) == SD_NEAR_FLUID ? SD_GRID_FLUID : SD_GRID_OTHER);  \
         sd_p_++)                                                              \
      for (int sd_q_ = 0; sd_q_ < sd_nr_; sd_q_++) {                           \
        const size_t sd_a_ = sd_grid_start((G), sd_p_, sd_rf_[sd_q_]);         \
        const size_t J0 = sd_a_ > sd_jmin_ ? sd_a_ : sd_jmin_;                 \
        const size_t J1 = sd_grid_start((G), sd_p_, sd_rl_[sd_q_] + 1);        \
        if (J0 >= J1)                                                          \
          continue;                                                            \
        __VA_ARGS__                                                            \
      }                                                                        \
  } while (0)

/* The iterator one chunk of hits at a time, on the ranges above: `body`
 * runs with H (const sd_near_hits *) for every chunk that has hits, the
 * chunks in increasing order.  SD_FOR_NEAR below runs over each chunk's
 * hits.  `continue` in the body moves to the next chunk. */
#define SD_FOR_NEAR_HITS(G, XS, P, R2MAX, SELF, WHICH, JMIN, H, ...)           \
  do {                                                                         \
    const double sd_r2max_ = (R2MAX);                                          \
    const double sd_r2min_ =                                                   \
        (SELF) == SD_NEAR_WITH_SELF ? -1.0 : 1e-24 * sd_r2max_;                \
    sd_near_hits sd_h_;                                                        \
    SD_FOR_NEAR_RANGES((G), (P), sd_r2max_, (WHICH), (JMIN), sd_j0_, sd_j1_, { \
      for (size_t sd_jc_ = sd_j0_; sd_jc_ < sd_j1_; sd_jc_ += SD_NEAR_CHUNK) { \
        sd_h_.j0 = sd_jc_;                                                     \
        sd_h_.nc = (int)(sd_j1_ - sd_jc_ < SD_NEAR_CHUNK ? sd_j1_ - sd_jc_     \
                                                         : SD_NEAR_CHUNK);     \
        sd_h_.n = sd_near_filter((XS)[0], (XS)[1], (XS)[2], (P)[0], (P)[1],    \
                                 (P)[2], sd_r2max_, sd_r2min_, sd_jc_,         \
                                 sd_h_.nc, sd_h_.off, sd_h_.r2);               \
        if (sd_h_.n == 0)                                                      \
          continue;                                                            \
        const sd_near_hits *const H = &sd_h_;                                  \
        __VA_ARGS__                                                            \
      }                                                                        \
    });                                                                        \
  } while (0)

/* The iterator pair by pair (see the top of the file). */
#define SD_FOR_NEAR(G, XS, P, R2MAX, SELF, WHICH, J, R2, ...)                  \
  SD_FOR_NEAR_HITS(G, XS, P, R2MAX, SELF, WHICH, 0, sd_hp_, {                  \
    for (int sd_u_ = 0; sd_u_ < sd_hp_->n; sd_u_++) {                          \
      const size_t J = sd_hp_->j0 + (size_t)sd_hp_->off[sd_u_];                \
      const double R2 = sd_hp_->r2[sd_u_];                                     \
      __VA_ARGS__                                                              \
    }                                                                          \
  })

/* Run the body for every fluid particle I (size_t) of the cells that the
 * box [LO, HI] (double[3] each) overlaps, in store order: the particles
 * near a body, which a stage then tests against the body's own points
 * (fsi.contact_potential).  A box off the grid has none. */
#define SD_FOR_FLUID_IN_BOX(G, LO, HI, I, ...)                                 \
  do {                                                                         \
    int sd_b0_[3] = {0, 0, 0}, sd_b1_[3] = {0, 0, 0}, sd_in_ = 1;              \
    for (int sd_d_ = 0; sd_d_ < 3 && sd_in_; sd_d_++) {                        \
      sd_in_ = sd_near_cells((G), sd_d_, (LO)[sd_d_], (HI)[sd_d_],             \
                             &sd_b0_[sd_d_], &sd_b1_[sd_d_]);                  \
      sd_b1_[sd_d_]++; /* past the last cell */                                \
    }                                                                          \
    if (sd_in_)                                                                \
      SD_FOR_CELLS((G), SD_GRID_FLUID, sd_b0_, sd_b1_, I, __VA_ARGS__);        \
  } while (0)

#endif

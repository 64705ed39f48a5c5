/** @file grid.c  Cell binning and the stable parallel counting sort. */
#include "grid.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "sd_error.h"

void sd_grid_init(sd_grid *g) { memset(g, 0, sizeof *g); }

void sd_grid_free(sd_grid *g) {
  free(g->start);
  free(g->cell_of);
  free(g->perm);
  free(g->hist);
  free(g->key);
  memset(g, 0, sizeof *g);
}

static int max_threads(void) {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/* Bounding box of the positions; returns 0 if all are finite. */
static int bounding_box(const sd_particles *p, double lo[3], double hi[3]) {
  int bad = 0;
  for (int d = 0; d < 3; d++) {
    const double *restrict x = sd_f64(p, SD_POS, d);
    double a = INFINITY, b = -INFINITY;
#pragma omp parallel for reduction(min                                         \
                                   : a) reduction(max                          \
                                                  : b) reduction(|             \
                                                                 : bad)
    for (size_t i = 0; i < p->n; i++) {
      /* fmin() would be a libm call; isless() is quiet on a NaN, which
       * the check below reports */
      a = isless(x[i], a) ? x[i] : a;
      b = isgreater(x[i], b) ? x[i] : b;
      bad |= !isfinite(x[i]);
    }
    lo[d] = a;
    hi[d] = b;
  }
  return bad ? -1 : 0;
}

int sd_grid_build(sd_grid *g, sd_particles *p, double radius, int reach) {
  const size_t n = p->n;
  g->built = 0;
  g->reach = reach;
  double cell = radius / reach;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  if (n && bounding_box(p, lo, hi))
    return -1;
  /* A few particles flung far away must not make a grid of billions of
   * empty cells: cap the count near the particle count by growing the
   * cells (any side >= the radius finds every neighbour; larger ones only
   * add candidates). */
  const double max_cells = 8.0 * (double)n + 4096.0;
  double total = INFINITY;
  for (int grow = 0; total > max_cells; grow++, cell *= 1.25) {
    total = 1;
    for (int d = 0; d < 3; d++) {
      double span = hi[d] - lo[d];
      g->origin[d] = lo[d];
      g->nc[d] = (int)fmin(floor(span / cell) + 1, 2e9);
      total *= g->nc[d];
    }
  }
  g->cell = cell;
  g->inv_cell = 1.0 / cell;
  g->ncells = (size_t)total;

  const int nt = max_threads();
  if (n > g->cap_n) {
    g->cap_n = n + n / 4;
    g->cell_of = sd_realloc(g->cell_of, g->cap_n * sizeof *g->cell_of);
    g->key = sd_realloc(g->key, g->cap_n * sizeof *g->key);
    g->perm = sd_realloc(g->perm, g->cap_n * sizeof *g->perm);
  }
  /* Keys: the fluid of cell c is c, the other kinds of it ncells + c. */
  const size_t nkeys = 2 * g->ncells;
  if (nkeys + 1 > g->cap_cells) {
    g->cap_cells = nkeys + 1;
    g->start = sd_realloc(g->start, g->cap_cells * sizeof *g->start);
  }
  /* Per-thread histograms make the scatter both parallel and stable; when
   * cells far outnumber particles one histogram is cheaper. */
  const int nh = (nkeys > 4 * n + 1024) ? 1 : nt;
  if ((size_t)nh * nkeys > g->cap_hist) {
    g->cap_hist = (size_t)nh * nkeys;
    g->hist = sd_realloc(g->hist, g->cap_hist * sizeof *g->hist);
  }

  const double inv = g->inv_cell;
  const int nx = g->nc[0], ny = g->nc[1], nz = g->nc[2];
  const double *restrict px = sd_f64(p, SD_POS, 0);
  const double *restrict py = sd_f64(p, SD_POS, 1);
  const double *restrict pz = sd_f64(p, SD_POS, 2);
  const int8_t *restrict kind = sd_i8(p, SD_KINDF);
  uint32_t *restrict key = g->key;
  size_t *restrict hist = g->hist;
  size_t *restrict perm = g->perm;
  const size_t ncells = nkeys; /* histogram bins */

#pragma omp parallel num_threads(nh)
  {
#ifdef _OPENMP
    const int t = omp_get_thread_num(), tn = omp_get_num_threads();
#else
    const int t = 0, tn = 1;
#endif
    /* Contiguous chunk per thread: the same in the count and the scatter. */
    const size_t i0 = n * (size_t)t / tn, i1 = n * (size_t)(t + 1) / tn;
    size_t *restrict h = hist + (size_t)t * ncells;
    memset(h, 0, ncells * sizeof *h);
    for (size_t i = i0; i < i1; i++) {
      int ix = (int)((px[i] - lo[0]) * inv);
      int iy = (int)((py[i] - lo[1]) * inv);
      int iz = (int)((pz[i] - lo[2]) * inv);
      ix = ix < nx ? ix : nx - 1; /* guard the top face against round-off */
      iy = iy < ny ? iy : ny - 1;
      iz = iz < nz ? iz : nz - 1;
      size_t c = ((size_t)iz * ny + iy) * nx + ix;
      uint32_t k = (uint32_t)(c + (kind[i] != SD_KIND_FLUID) * g->ncells);
      key[i] = k;
      h[k]++;
    }
#pragma omp barrier
    /* Exclusive prefix sum, cell-major then thread: the scatter below then
     * keeps the original order inside each cell.  Serial: it costs
     * O(threads x cells), small beside the O(n) passes. */
#pragma omp single
    {
      size_t run = 0;
      for (size_t c = 0; c < ncells; c++) {
        g->start[c] = run;
        for (int s = 0; s < tn; s++) {
          size_t k = hist[(size_t)s * ncells + c];
          hist[(size_t)s * ncells + c] = run;
          run += k;
        }
      }
      g->start[ncells] = run;
    }
    for (size_t i = i0; i < i1; i++)
      perm[h[key[i]]++] = i;
#pragma omp barrier
      /* Each cell's particles by x (insertion sort: a cell holds a few, and
       * it keeps the order of equal x), so a row's particles are sorted by
       * x: a particle's neighbours in a row are then contiguous but for the
       * row's cross-section, and a vector pair loop finds more of its
       * vectors wholly beyond the radius (skipped: sph_forces_pairs.h).
       * Measured on bench_dambreak3d, 1 thread: 1.17 -> 1.07 s (min of 12),
       * where trimming each row to its chord, particle by particle, cost
       * more than the lanes it saved. */
#pragma omp for schedule(static)
    for (size_t k = 0; k < ncells; k++)
      for (size_t a = g->start[k] + 1; a < g->start[k + 1]; a++) {
        const size_t q = perm[a];
        const double xq = px[q];
        size_t b = a;
        for (; b > g->start[k] && px[perm[b - 1]] > xq; b--)
          perm[b] = perm[b - 1];
        perm[b] = q;
      }
  }

  sd_particles_permute(p, perm);
  /* Sorted: key k owns [start[k], start[k + 1]). */
  uint32_t *restrict cell_of = g->cell_of;
  const size_t nc = g->ncells;
#pragma omp parallel for schedule(static)
  for (size_t k = 0; k < nkeys; k++)
    for (size_t i = g->start[k]; i < g->start[k + 1]; i++)
      cell_of[i] = (uint32_t)(k < nc ? k : k - nc);
  g->nfluid = g->start[nc];
  g->built = 1;
  return 0;
}

/* One pass of the dilation: out[c] = max of in[] over the cells within R
 * of c along the axis of stride `stride` and length n (a running count of
 * the wet cells in the window keeps it O(ncells) whatever R).  Line l of
 * the axis starts at the cell with that axis' index 0 and the other two
 * indices of l: (l / stride) * stride * n + l % stride. */
static void dilate(const uint8_t *in, uint8_t *out, size_t ncells,
                   size_t stride, int n, int R) {
  const size_t lines = ncells / (size_t)n;
#pragma omp parallel for schedule(static)
  for (size_t l = 0; l < lines; l++) {
    const size_t base = l / stride * stride * (size_t)n + l % stride;
    int cnt = 0;
    for (int k = 0; k <= R && k < n; k++)
      cnt += in[base + (size_t)k * stride];
    for (int k = 0; k < n; k++) {
      out[base + (size_t)k * stride] = cnt > 0;
      if (k + R + 1 < n)
        cnt += in[base + (size_t)(k + R + 1) * stride];
      if (k - R >= 0)
        cnt -= in[base + (size_t)(k - R) * stride];
    }
  }
}

void sd_grid_wet(const sd_grid *g, uint8_t *wet, uint8_t *scratch) {
  const size_t nc = g->ncells;
#pragma omp parallel for schedule(static)
  for (size_t c = 0; c < nc; c++)
    wet[c] = sd_grid_start(g, SD_GRID_FLUID, c + 1) >
             sd_grid_start(g, SD_GRID_FLUID, c);
  const size_t nx = (size_t)g->nc[0], nxy = nx * (size_t)g->nc[1];
  dilate(wet, scratch, nc, 1, g->nc[0], g->reach);
  dilate(scratch, wet, nc, nx, g->nc[1], g->reach);
  dilate(wet, scratch, nc, nxy, g->nc[2], g->reach);
  memcpy(wet, scratch, nc);
}

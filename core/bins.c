/** @file bins.c  The small point grid of bins.h. */
#include "bins.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sd_error.h"

size_t sd_bins_build(sd_bins *b, const double *p, size_t npts,
                     const double lo[3], const double hi[3], double cell) {
  for (int d = 0; d < 3; d++) {
    b->lo[d] = lo[d];
    b->hi[d] = hi[d];
    /* Cells at least `cell` wide, so that the 27 around a point hold
     * every point within `cell` of it; capped (larger cells stay
     * correct, they only bin less finely). */
    const double n = floor((hi[d] - lo[d]) / cell);
    b->n[d] = n < 1 ? 1 : n > 1024 ? 1024 : (int)n;
    b->size[d] = (hi[d] - lo[d]) / b->n[d];
  }
  b->ncell = (size_t)b->n[0] * b->n[1] * b->n[2];
  b->start = sd_calloc(b->ncell + 1, sizeof *b->start);
  size_t *cellof = sd_malloc((npts ? npts : 1) * sizeof *cellof);
  size_t nin = 0;
  for (size_t k = 0; k < npts; k++) {
    const double *x = p + 3 * k;
    int in = 1, c[3];
    for (int d = 0; d < 3 && in; d++) {
      in = x[d] >= lo[d] && x[d] < hi[d];
      c[d] = (int)((x[d] - lo[d]) / b->size[d]);
      if (c[d] >= b->n[d]) /* round-off at hi */
        c[d] = b->n[d] - 1;
    }
    cellof[k] =
        in ? ((size_t)c[2] * b->n[1] + c[1]) * b->n[0] + c[0] : b->ncell;
    if (in) {
      b->start[cellof[k] + 1]++;
      nin++;
    }
  }
  for (size_t c = 0; c < b->ncell; c++)
    b->start[c + 1] += b->start[c];
  b->order = sd_malloc((nin ? nin : 1) * sizeof *b->order);
  size_t *fill = sd_malloc(b->ncell * sizeof *fill);
  memcpy(fill, b->start, b->ncell * sizeof *fill);
  for (size_t k = 0; k < npts; k++)
    if (cellof[k] < b->ncell)
      b->order[fill[cellof[k]]++] = k;
  free(fill);
  free(cellof);
  return nin;
}

void sd_bins_free(sd_bins *b) {
  free(b->start);
  free(b->order);
  memset(b, 0, sizeof *b);
}

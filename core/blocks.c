/** @file blocks.c  Blocks of cells in colours (see blocks.h). */
#include "blocks.h"

#include <stdlib.h>

#include "sd_error.h"

void sd_blocks_free(sd_blocks *B) {
  free(B->plan);
  B->plan = NULL;
  B->cap = 0;
}

static size_t blocks_in_colour(const sd_blocks *B, int c) {
  return (size_t)B->per[0][c & 1] * (size_t)B->per[1][c >> 1 & 1] *
         (size_t)B->per[2][c >> 2];
}

void sd_blocks_box(const sd_blocks *B, const sd_grid *g, int c, int b,
                   int lo[3], int hi[3]) {
  for (int d = 0; d < 3; d++) {
    const int p = c >> d & 1, n = B->per[d][p];
    const int k = 2 * (b % n) + p; /* the block's index along axis d */
    b /= n;
    lo[d] = B->side[d] * k;
    hi[d] = lo[d] + B->side[d] < g->nc[d] ? lo[d] + B->side[d] : g->nc[d];
  }
}

static int heavier_first(const void *pa, const void *pb) {
  const sd_block_load *a = pa, *b = pb;
  if (a->n != b->n)
    return a->n < b->n ? 1 : -1;
  return (a->b > b->b) - (a->b < b->b);
}

void sd_blocks_plan(sd_blocks *B, const sd_grid *g, int part, int up_only) {
  const int R = g->reach;
  B->side[0] = B->side[1] = 2 * R;
  B->side[2] = up_only ? R : 2 * R;
  for (int d = 0; d < 3; d++) {
    const int nb = (g->nc[d] + B->side[d] - 1) / B->side[d];
    B->per[d][0] = (nb + 1) / 2;
    B->per[d][1] = nb / 2;
  }
  size_t total = 0;
  for (int c = 0; c < SD_BLOCK_COLOURS; c++)
    total += blocks_in_colour(B, c);
  if (total > B->cap) {
    B->cap = total + total / 4;
    B->plan = sd_realloc(B->plan, B->cap * sizeof *B->plan);
  }
  size_t k = 0;
  B->least = 0;
  for (int c = 0; c < SD_BLOCK_COLOURS; c++) {
    const size_t k0 = k, nb = blocks_in_colour(B, c);
    for (size_t b = 0; b < nb; b++) {
      int lo[3], hi[3];
      size_t n = 0;
      sd_blocks_box(B, g, c, (int)b, lo, hi);
      for (int z = lo[2]; z < hi[2]; z++)
        for (int y = lo[1]; y < hi[1]; y++) {
          const size_t row = ((size_t)z * g->nc[1] + y) * g->nc[0];
          n += sd_grid_start(g, part, row + hi[0]) -
               sd_grid_start(g, part, row + lo[0]);
        }
      if (n)
        B->plan[k++] = (sd_block_load){(int)b, n};
    }
    B->start[c] = k0;
    if (k > k0 && (B->least == 0 || k - k0 < B->least))
      B->least = k - k0;
    qsort(B->plan + k0, k - k0, sizeof *B->plan, heavier_first);
  }
  B->start[SD_BLOCK_COLOURS] = k;
}

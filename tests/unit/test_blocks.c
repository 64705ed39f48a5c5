/**
 * @file test_blocks.c
 * @brief Blocks of cells in colours (core/blocks.h): what the pair loops
 * that write to both particles of a pair rest on.  Two blocks of one
 * colour never reach the same cell (R cells around each block, upwards
 * only in z where the loop writes upwards only); the plan lists every
 * block with particles of the part once, in its colour, with its count,
 * the heaviest first; SD_FOR_BLOCK visits each particle of the part once.
 */
#include <stdlib.h>
#include <string.h>

#include "blocks.h"
#include "grid.h"
#include "test_util.h"

/* Random particles in a box of sides L (y = 0 in 2D), a third walls. */
static void fill(sd_particles *p, size_t n, int dim, const double L[3],
                 uint64_t seed) {
  sd_particles_init(p);
  sd_particles_resize(p, n);
  for (size_t i = 0; i < n; i++) {
    for (int d = 0; d < 3; d++)
      sd_f64(p, SD_POS, d)[i] =
          (dim == 2 && d == 1) ? 0.0 : L[d] * sd_test_rand(&seed);
    sd_i64(p, SD_ID)[i] = (int64_t)i;
    sd_i8(p, SD_KINDF)[i] = i % 3 == 0 ? SD_KIND_WALL : SD_KIND_FLUID;
  }
}

/* Cells that a block's particles may write to: R around it along x and
 * y, and along z R around it or, up_only, R above it. */
static void reach_box(const sd_blocks *B, const sd_grid *g, int c, int b,
                      int up_only, int lo[3], int hi[3]) {
  sd_blocks_box(B, g, c, b, lo, hi);
  for (int d = 0; d < 3; d++) {
    lo[d] -= (d == 2 && up_only) ? 0 : g->reach;
    hi[d] += g->reach;
  }
}

static int overlap(const int alo[3], const int ahi[3], const int blo[3],
                   const int bhi[3]) {
  for (int d = 0; d < 3; d++)
    if (ahi[d] <= blo[d] || bhi[d] <= alo[d])
      return 0;
  return 1;
}

static void one_grid(int dim, const double L[3], int up_only, int part) {
  sd_particles p;
  fill(&p, 4000, dim, L, 7u + (uint64_t)dim);
  sd_grid g;
  sd_grid_init(&g);
  assert_int_equal(sd_grid_build(&g, &p, 0.1, SD_GRID_REACH), 0);
  sd_blocks B;
  memset(&B, 0, sizeof B);
  sd_blocks_plan(&B, &g, part, up_only);
  /* the blocks tile the grid */
  for (int d = 0; d < 3; d++)
    assert_true((size_t)(B.per[d][0] + B.per[d][1]) * (size_t)B.side[d] >=
                (size_t)g.nc[d]);
  size_t seen = 0, least = 0;
  unsigned char *visited = calloc(p.n, 1);
  for (int c = 0; c < SD_BLOCK_COLOURS; c++) {
    const size_t q0 = B.start[c], q1 = B.start[c + 1];
    if (q1 > q0 && (least == 0 || q1 - q0 < least))
      least = q1 - q0;
    for (size_t q = q0; q < q1; q++) {
      if (q > q0) /* heaviest first */
        assert_true(B.plan[q - 1].n >= B.plan[q].n);
      int alo[3], ahi[3];
      reach_box(&B, &g, c, B.plan[q].b, up_only, alo, ahi);
      for (size_t r = q0; r < q1; r++) { /* no two of a colour meet */
        int blo[3], bhi[3];
        reach_box(&B, &g, c, B.plan[r].b, up_only, blo, bhi);
        if (r != q)
          assert_false(overlap(alo, ahi, blo, bhi));
      }
      size_t n = 0;
      SD_FOR_BLOCK(&g, &B, c, q, part, i, {
        assert_int_equal(visited[i], 0);
        visited[i] = 1;
        n++;
      });
      assert_int_equal(n, B.plan[q].n);
      assert_true(n > 0);
      seen += n;
    }
  }
  assert_int_equal(least, B.least);
  /* every particle of the part, in some block */
  const size_t first = part == SD_GRID_FLUID ? 0 : g.nfluid;
  const size_t last = part == SD_GRID_FLUID ? g.nfluid : p.n;
  assert_int_equal(seen, last - first);
  for (size_t i = first; i < last; i++)
    assert_int_equal(visited[i], 1);
  free(visited);
  sd_blocks_free(&B);
  sd_grid_free(&g);
  sd_particles_free(&p);
}

static void colours_keep_blocks_apart(void **state) {
  (void)state;
  const double boxes[3][3] = {
      {1.7, 0.9, 1.1}, {0.23, 0.31, 0.17}, {2.3, 0.05, 0.6}};
  for (int dim = 2; dim <= 3; dim++)
    for (int k = 0; k < 3; k++)
      for (int up_only = 0; up_only <= 1; up_only++)
        for (int part = SD_GRID_FLUID; part <= SD_GRID_OTHER; part++)
          one_grid(dim, boxes[k], up_only, part);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(colours_keep_blocks_apart),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

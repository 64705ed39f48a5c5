/**
 * @file test_grid.c
 * @brief The cell grid against brute force, in 2D and 3D: every particle
 * must see exactly the neighbours an O(n^2) search finds; the sort must be
 * stable and the same for any thread count.
 */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "bins.h"
#include "grid.h"
#include "grid_filter.h"
#include "neighbours.h"
#include "test_util.h"

/* Random particles in a box (y = 0 in 2D), with ids 0..n-1. */
static void fill(sd_particles *p, size_t n, int dim, uint64_t seed) {
  sd_particles_init(p);
  sd_particles_resize(p, n);
  for (size_t i = 0; i < n; i++) {
    for (int d = 0; d < 3; d++)
      sd_f64(p, SD_POS, d)[i] =
          (dim == 2 && d == 1) ? 0.0 : 1.7 * sd_test_rand(&seed) - 0.3;
    sd_i64(p, SD_ID)[i] = (int64_t)i;
  }
}

/* For each id: neighbour count and sum of neighbour ids within r. */
static void brute(const sd_particles *p, double r, long *cnt, long *sum) {
  const double *x = sd_f64(p, SD_POS, 0), *y = sd_f64(p, SD_POS, 1),
               *z = sd_f64(p, SD_POS, 2);
  const int64_t *id = sd_i64(p, SD_ID);
  for (size_t i = 0; i < p->n; i++)
    for (size_t j = 0; j < p->n; j++) {
      double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
      if (i != j && dx * dx + dy * dy + dz * dz < r * r) {
        cnt[id[i]]++;
        sum[id[i]] += id[j];
      }
    }
}

static void with_grid(const sd_grid *g, const sd_particles *p, double r,
                      long *cnt, long *sum) {
  const double *x = sd_f64(p, SD_POS, 0), *y = sd_f64(p, SD_POS, 1),
               *z = sd_f64(p, SD_POS, 2);
  const int64_t *id = sd_i64(p, SD_ID);
  for (size_t c = 0; c < g->ncells; c++) {
    size_t rf[SD_GRID_MAX_ROWS], rl[SD_GRID_MAX_ROWS];
    int nr = sd_grid_rows(g, c, rf, rl);
    for (int pi = 0; pi < 2; pi++) /* both parts of the store */
      for (size_t i = sd_grid_start(g, pi, c); i < sd_grid_start(g, pi, c + 1);
           i++)
        for (int pj = 0; pj < 2; pj++)
          for (int a = 0; a < nr; a++)
            for (size_t j = sd_grid_start(g, pj, rf[a]);
                 j < sd_grid_start(g, pj, rl[a] + 1); j++) {
              double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
              if (i != j && dx * dx + dy * dy + dz * dz < r * r) {
                cnt[id[i]]++;
                sum[id[i]] += id[j];
              }
            }
  }
}

static void compare(int dim, size_t n, double r, int outlier, int reach) {
  sd_particles p;
  fill(&p, n, dim, 12345u + (uint64_t)dim);
  if (outlier) /* one particle flung far away: the grid must stay small */
    sd_f64(&p, SD_POS, 0)[7] = 1e5;
  long *c1 = calloc(n, sizeof(long)), *s1 = calloc(n, sizeof(long));
  long *c2 = calloc(n, sizeof(long)), *s2 = calloc(n, sizeof(long));
  brute(&p, r, c1, s1);
  sd_grid g;
  sd_grid_init(&g);
  /* A third of the particles are walls: they must sort after the fluid
   * of their cell, and be found like any other neighbour. */
  for (size_t i = 0; i < n; i += 3)
    sd_i8(&p, SD_KINDF)[i] = SD_KIND_WALL;
  assert_int_equal(sd_grid_build(&g, &p, r, reach), 0);
  assert_int_equal(g.start[2 * g.ncells], n);
  assert_true(g.cell * reach >= r * (1 - 1e-12));
  assert_true((double)g.ncells <= 8.0 * (double)n + 4096.0);
  if (dim == 2)
    assert_int_equal(g.nc[1], 1);
  /* Every particle lies in its cell's box, and cells are in order. */
  for (size_t i = 0; i < n; i++) {
    size_t c = g.cell_of[i];
    int fluid = sd_i8(&p, SD_KINDF)[i] == SD_KIND_FLUID;
    const int part = fluid ? SD_GRID_FLUID : SD_GRID_OTHER;
    /* in its cell's range of its part; the fluid part first */
    assert_true(sd_grid_start(&g, part, c) <= i &&
                i < sd_grid_start(&g, part, c + 1));
    assert_int_equal(fluid, i < g.nfluid);
    int ix = (int)(c % g.nc[0]);
    double x = sd_f64(&p, SD_POS, 0)[i];
    assert_true(x >= g.origin[0] + ix * g.cell - 1e-12);
    assert_true(x <= g.origin[0] + (ix + 1) * g.cell + 1e-9 * g.cell);
  }
  with_grid(&g, &p, r, c2, s2);
  long total = 0;
  for (size_t i = 0; i < n; i++) {
    assert_int_equal(c1[i], c2[i]);
    assert_int_equal(s1[i], s2[i]);
    total += c1[i];
  }
  assert_true(total > (long)n); /* the test has neighbours to find */
  sd_grid_free(&g);
  sd_particles_free(&p);
  free(c1);
  free(s1);
  free(c2);
  free(s2);
}

static void grid_matches_brute_force_3d(void **state) {
  (void)state;
  compare(3, 3000, 0.09, 0, 2);
  compare(3, 3000, 0.09, 0, 1);
}

static void far_outlier_keeps_grid_small_and_correct(void **state) {
  (void)state;
  compare(3, 3000, 0.09, 1, 2);
}

static void grid_matches_brute_force_2d(void **state) {
  (void)state;
  compare(2, 3000, 0.05, 0, 2);
  compare(2, 3000, 0.05, 0, 3);
}

/* Stable and thread-independent: the order after sorting is the same for
 * 1 and 2 threads, and within a cell the particles are by x, those of
 * equal x in their input order (half of them put on a coarse lattice in x
 * so that ties are common). */
static void sort_is_stable_and_thread_independent(void **state) {
  (void)state;
  const size_t n = 20000;
  int64_t *order[2];
  for (int t = 0; t < 2; t++) {
    omp_set_num_threads(t + 1);
    sd_particles p;
    fill(&p, n, 3, 99);
    double *x = sd_f64(&p, SD_POS, 0);
    for (size_t i = 0; i < n; i += 2)
      x[i] = floor(x[i] * 100.0) / 100.0;
    sd_grid g;
    sd_grid_init(&g);
    assert_int_equal(sd_grid_build(&g, &p, 0.1, 2), 0);
    x = sd_f64(&p, SD_POS, 0); /* the sort may have swapped the storage */
    order[t] = malloc(n * sizeof(int64_t));
    memcpy(order[t], sd_i64(&p, SD_ID), n * sizeof(int64_t));
    size_t ties = 0;
    for (int part = 0; part < 2; part++)
      for (size_t c = 0; c < g.ncells; c++)
        for (size_t i = sd_grid_start(&g, part, c) + 1;
             i < sd_grid_start(&g, part, c + 1); i++) {
          assert_true(x[i - 1] <= x[i]);
          if (x[i - 1] == x[i]) {
            assert_true(order[t][i - 1] < order[t][i]);
            ties++;
          }
        }
    assert_true(ties > 100);
    sd_grid_free(&g);
    sd_particles_free(&p);
  }
  assert_memory_equal(order[0], order[1], n * sizeof(int64_t));
  free(order[0]);
  free(order[1]);
}

/* sd_bins (core/bins.h): the 27 cells around any point hold every binned
 * point within `cell` of it (brute force), points outside the box are
 * left out, and each cell keeps the input order. */
static void bins_find_every_near_point(void **state) {
  (void)state;
  enum { N = 3000 };
  static double p[3 * N];
  uint64_t s = 5;
  for (size_t k = 0; k < 3 * N; k++)
    p[k] = 1.2 * sd_test_rand(&s) - 0.1; /* some outside [0, 1) */
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1}, cell = 0.07;
  sd_bins b;
  size_t inside = 0;
  for (size_t k = 0; k < N; k++)
    inside += p[3 * k] >= 0 && p[3 * k] < 1 && p[3 * k + 1] >= 0 &&
              p[3 * k + 1] < 1 && p[3 * k + 2] >= 0 && p[3 * k + 2] < 1;
  assert_int_equal(sd_bins_build(&b, p, N, lo, hi, cell), inside);
  for (size_t c = 0; c < b.ncell; c++)
    for (size_t q = b.start[c] + 1; q < b.start[c + 1]; q++)
      assert_true(b.order[q - 1] < b.order[q]);
  for (int t = 0; t < 200; t++) {
    const double x[3] = {sd_test_rand(&s), sd_test_rand(&s), sd_test_rand(&s)};
    long want = 0, got = 0;
    for (size_t k = 0; k < N; k++) {
      const double *y = p + 3 * k;
      const int in = y[0] >= 0 && y[0] < 1 && y[1] >= 0 && y[1] < 1 &&
                     y[2] >= 0 && y[2] < 1;
      const double d2 = (x[0] - y[0]) * (x[0] - y[0]) +
                        (x[1] - y[1]) * (x[1] - y[1]) +
                        (x[2] - y[2]) * (x[2] - y[2]);
      want += in && d2 < cell * cell;
    }
    int c[3];
    sd_bins_coords(&b, x, c);
    for (int z = c[2] - 1; z <= c[2] + 1; z++)
      for (int y = c[1] - 1; y <= c[1] + 1; y++)
        for (int xx = c[0] - 1; xx <= c[0] + 1; xx++) {
          const long q = sd_bins_index(&b, xx, y, z);
          if (q < 0)
            continue;
          for (size_t r = b.start[q]; r < b.start[q + 1]; r++) {
            const double *y3 = p + 3 * b.order[r];
            const double d2 = (x[0] - y3[0]) * (x[0] - y3[0]) +
                              (x[1] - y3[1]) * (x[1] - y3[1]) +
                              (x[2] - y3[2]) * (x[2] - y3[2]);
            got += d2 < cell * cell;
          }
        }
    assert_int_equal(got, want);
  }
  sd_bins_free(&b);
}

/* sd_near_filter (the vector path where the build has AVX-512) and the
 * portable sd_near_filter_scalar against a plain loop, for every range
 * length 0..SD_NEAR_CHUNK (the vector path's tails) and unaligned starts:
 * the same offsets in the same order, r^2 to round-off, the point itself
 * and a particle on top of it left out. */
static void near_filter_matches_plain_loop(void **state) {
  (void)state;
  enum { N = 3 * SD_NEAR_CHUNK };
  double x[N], y[N], z[N];
  uint64_t seed = 7;
  for (int i = 0; i < N; i++) {
    x[i] = sd_test_rand(&seed);
    y[i] = sd_test_rand(&seed);
    z[i] = sd_test_rand(&seed);
  }
  x[11] = x[10], y[11] = y[10], z[11] = z[10]; /* on top of point 10 */
  const double r2max = 0.16;
  for (int start = 0; start < 9; start++)
    for (int nc = 0; nc <= SD_NEAR_CHUNK; nc++) {
      const size_t j0 = (size_t)start;
      const double xi = x[10], yi = y[10], zi = z[10];
      int32_t want[SD_NEAR_CAP], o1[SD_NEAR_CAP], o2[SD_NEAR_CAP];
      double w2[SD_NEAR_CAP], r1[SD_NEAR_CAP], r2[SD_NEAR_CAP];
      int nw = 0;
      for (int t = 0; t < nc; t++) {
        const double dx = xi - x[j0 + t], dy = yi - y[j0 + t],
                     dz = zi - z[j0 + t];
        const double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < r2max && d2 > 0) {
          want[nw] = t;
          w2[nw++] = d2;
        }
      }
      const int n1 = sd_near_filter(x, y, z, xi, yi, zi, r2max, 1e-24 * r2max,
                                    j0, nc, o1, r1);
      const int n2 = sd_near_filter_scalar(x, y, z, xi, yi, zi, r2max,
                                           1e-24 * r2max, j0, nc, o2, r2);
      assert_int_equal(n1, nw);
      assert_int_equal(n2, nw);
      for (int u = 0; u < nw; u++) {
        assert_int_equal(o1[u], want[u]);
        assert_int_equal(o2[u], want[u]);
        assert_true(fabs(r1[u] - w2[u]) <= 1e-15 * r2max);
        assert_true(r2[u] == w2[u]);
      }
    }
}

/* SD_FOR_NEAR, the core's one neighbour iterator, against a loop over the
 * whole sorted store: for particles and for arbitrary points (also outside
 * the grid), 2D and 3D, all kinds, fluid only or boundary only, with and
 * without the point itself, from the start of the store or after a given
 * particle, the same J in the same (increasing) order and the same
 * r^2 up to the contraction into fused multiply-adds.  Points on a lattice (the
 * shipped cases' starts) put neighbours exactly at cell faces and at the
 * radius. */
static void near_iterator_matches_plain_rows(void **state) {
  (void)state;
  enum { N = 1500, MAXJ = 2048 };
  for (int dim = 2; dim <= 3; dim++)
    for (int lattice = 0; lattice <= 1; lattice++) {
      sd_particles p;
      fill(&p, N, dim, 99u + (uint64_t)dim);
      /* r^2 = 11.56 dp^2: no lattice pair at the radius itself, where FMA
       * and plain sums may round either way; cell faces at lattice planes */
      const double dp = 0.05, r = 0.17;
      if (lattice) /* a cubic lattice of spacing dp, as geometry.c lays */
        for (size_t i = 0; i < N; i++) {
          const size_t nxl = 12, nyl = dim == 3 ? 12 : 1;
          /* the lattice indices, whole by intent */
          const size_t ix = i % nxl, iy = i / nxl % nyl, iz = i / (nxl * nyl);
          sd_f64(&p, SD_POS, 0)[i] = dp * (double)ix;
          sd_f64(&p, SD_POS, 1)[i] = dim == 3 ? dp * (double)iy : 0;
          sd_f64(&p, SD_POS, 2)[i] = dp * (double)iz;
        }
      for (size_t i = 0; i < N; i += 4)
        sd_i8(&p, SD_KINDF)[i] = SD_KIND_WALL;
      sd_grid g;
      sd_grid_init(&g);
      assert_int_equal(sd_grid_build(&g, &p, r, SD_GRID_REACH), 0);
      const double *const xs[3] = {sd_f64(&p, SD_POS, 0), sd_f64(&p, SD_POS, 1),
                                   sd_f64(&p, SD_POS, 2)};
      const int8_t *kind = sd_i8(&p, SD_KINDF);
      uint64_t seed = 5;
      for (int t = 0; t < 400; t++) {
        double X[3];
        size_t after = N / 2; /* JMIN of the half modes */
        if (t % 2 == 0) {     /* a particle */
          const size_t i = (size_t)t * 7 % N;
          for (int d = 0; d < 3; d++)
            X[d] = xs[d][i];
          after = i + 1; /* the pairs a particle evaluates once */
        } else           /* anywhere round the grid, some points outside it */
          for (int d = 0; d < 3; d++)
            X[d] = (dim == 2 && d == 1) ? 0 : 2.4 * sd_test_rand(&seed) - 0.6;
        static const int whiches[3] = {SD_NEAR_ALL, SD_NEAR_FLUID,
                                       SD_NEAR_OTHER};
        for (int mode = 0; mode < 12; mode++) {
          const int self = mode & 1 ? SD_NEAR_WITH_SELF : SD_NEAR_NOT_SELF;
          const int which = whiches[(mode >> 1) % 3];
          const size_t jmin = mode >= 6 ? after : 0;
          const double r2max = r * r, r2min = self ? -1.0 : 1e-24 * r2max;
          size_t want[MAXJ], got[MAXJ];
          double w2[MAXJ], g2[MAXJ];
          int nw = 0, ng = 0;
          for (size_t j = 0; j < p.n; j++) {
            const double dx = X[0] - xs[0][j], dy = X[1] - xs[1][j],
                         dz = X[2] - xs[2][j];
            const double d2 = dx * dx + dy * dy + dz * dz;
            const int fl = kind[j] == SD_KIND_FLUID;
            if (d2 < r2max && d2 > r2min && j >= jmin &&
                (which == SD_NEAR_ALL || fl == (which == SD_NEAR_FLUID))) {
              want[nw] = j;
              w2[nw++] = d2;
            }
          }
          if (jmin == 0)
            SD_FOR_NEAR(&g, xs, X, r2max, self, which, j, d2, {
              assert_true(ng < MAXJ);
              got[ng] = j;
              g2[ng++] = d2;
            });
          else /* the chunks, from jmin on */
            SD_FOR_NEAR_HITS(&g, xs, X, r2max, self, which, jmin, H, {
              for (int u = 0; u < H->n; u++) {
                assert_true(ng < MAXJ);
                got[ng] = H->j0 + (size_t)H->off[u];
                g2[ng++] = H->r2[u];
              }
            });
          assert_int_equal(ng, nw);
          for (int u = 0; u < nw; u++) {
            assert_int_equal(got[u], want[u]);
            assert_true(fabs(g2[u] - w2[u]) <= 1e-15 * r2max);
          }
        }
      }
      sd_grid_free(&g);
      sd_particles_free(&p);
    }
}

static void non_finite_position_is_refused(void **state) {
  (void)state;
  sd_particles p;
  fill(&p, 10, 3, 1);
  /* Written as a bit pattern: computing it would trip the FP trap. */
  uint64_t bits = 0x7ff8000000000000ull;
  memcpy(&sd_f64(&p, SD_POS, 2)[4], &bits, sizeof bits);
  sd_grid g;
  sd_grid_init(&g);
  assert_int_equal(sd_grid_build(&g, &p, 0.1, 2), -1);
  sd_grid_free(&g);
  sd_particles_free(&p);
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(grid_matches_brute_force_3d),
      cmocka_unit_test(grid_matches_brute_force_2d),
      cmocka_unit_test(far_outlier_keeps_grid_small_and_correct),
      cmocka_unit_test(sort_is_stable_and_thread_independent),
      cmocka_unit_test(non_finite_position_is_refused),
      cmocka_unit_test(bins_find_every_near_point),
      cmocka_unit_test(near_filter_matches_plain_loop),
      cmocka_unit_test(near_iterator_matches_plain_rows),
  };
  return cmocka_run_group_tests_name("grid", tests, NULL, NULL);
}

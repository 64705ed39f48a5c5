/**
 * @file bench_neighbours.c
 * @brief Benchmark of the neighbour search: build the cell grid (bin,
 * stable counting sort, reorder every core field) and visit every pair
 * closer than the radius, for N random particles in a unit cube.
 *
 * usage: bench_neighbours N RADIUS_OVER_DP THREADS REPS [REACH]
 * (REACH: cells per radius, default SD_GRID_REACH as in the solver)
 * Prints one JSON line: medians (s) of the build, the visit and their
 * sum per repetition, and the number of ordered pairs found.
 */
#include <math.h>
#include <omp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "grid.h"

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, cmp);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int main(int argc, char **argv) {
  if (argc != 5 && argc != 6) {
    fprintf(stderr, "usage: %s N RADIUS_OVER_DP THREADS REPS [REACH]\n",
            argv[0]);
    return 2;
  }
  const int reach = argc == 6 ? atoi(argv[5]) : SD_GRID_REACH;
  const size_t n = (size_t)atol(argv[1]);
  const double r_over_dp = atof(argv[2]);
  const int threads = atoi(argv[3]), reps = atoi(argv[4]);
  omp_set_num_threads(threads);
  /* dp: the spacing of n particles filling the unit cube. */
  const double dp = 1.0 / cbrt((double)n), r = r_over_dp * dp, r2 = r * r;
  sd_particles p;
  sd_particles_init(&p);
  sd_particles_resize(&p, n);
  uint64_t s = 42;
  for (size_t i = 0; i < n; i++)
    for (int d = 0; d < 3; d++) {
      s ^= s >> 12, s ^= s << 25, s ^= s >> 27;
      sd_f64(&p, SD_POS, d)[i] =
          (double)((s * 2685821657736338717ull) >> 11) * 0x1.0p-53;
    }
  double tb[64], tv[64], tt[64];
  long pairs = 0;
  sd_grid g;
  sd_grid_init(&g);
  for (int k = 0; k < reps && k < 64; k++) {
    /* Shuffle the order back to random so each build sorts for real. */
    for (size_t i = n - 1; i > 0; i--) {
      s ^= s >> 12, s ^= s << 25, s ^= s >> 27;
      size_t j = (size_t)((s * 2685821657736338717ull) % (i + 1));
      for (int d = 0; d < 3; d++) {
        double *x = sd_f64(&p, SD_POS, d), t = x[i];
        x[i] = x[j];
        x[j] = t;
      }
    }
    double t0 = now();
    if (sd_grid_build(&g, &p, r, reach) != 0)
      return 1;
    double t1 = now();
    const double *x = sd_f64(&p, SD_POS, 0), *y = sd_f64(&p, SD_POS, 1),
                 *z = sd_f64(&p, SD_POS, 2);
    double *acc = sd_f64(&p, SD_ACC, 0);
    long np = 0;
    /* The loop shape of an SPH pair stage: per cell, per particle, over
     * the adjacent cells; a kernel-like weight so the work is not elided. */
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : np)
    for (size_t c = 0; c < g.ncells; c++) {
      size_t rf[SD_GRID_MAX_ROWS], rl[SD_GRID_MAX_ROWS];
      const int nr = sd_grid_rows(&g, c, rf, rl);
      for (int pi = 0; pi < 2; pi++) /* both parts of the store */
        for (size_t i = sd_grid_start(&g, pi, c);
             i < sd_grid_start(&g, pi, c + 1); i++) {
          double w = 0;
          for (int pj = 0; pj < 2; pj++)
            for (int a = 0; a < nr; a++) {
              const size_t j1 = sd_grid_start(&g, pj, rl[a] + 1);
              for (size_t j = sd_grid_start(&g, pj, rf[a]); j < j1; j++) {
                double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
                double q2 = dx * dx + dy * dy + dz * dz;
                if (q2 < r2 && j != i) {
                  np++;
                  double u = 1.0 - q2 / r2;
                  w += u * u * u;
                }
              }
            }
          acc[i] = w;
        }
    }
    double t2 = now();
    tb[k] = t1 - t0;
    tv[k] = t2 - t1;
    tt[k] = t2 - t0;
    pairs = np;
  }
  printf("{\"n\": %zu, \"radius_over_dp\": %g, \"threads\": %d, \"reps\": %d, "
         "\"build_s\": %.6f, \"visit_s\": %.6f, \"total_s\": %.6f, "
         "\"ordered_pairs\": %ld, \"neighbours_per_particle\": %.1f, "
         "\"reach\": %d}\n",
         n, r_over_dp, threads, reps, median(tb, reps), median(tv, reps),
         median(tt, reps), pairs, (double)pairs / (double)n, reach);
  sd_grid_free(&g);
  sd_particles_free(&p);
  return 0;
}

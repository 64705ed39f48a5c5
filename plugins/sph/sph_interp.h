/**
 * @file sph_interp.h
 * @brief Kernel interpolation of the fluid at an arbitrary point (probes):
 * S0 = sum_f V_f W(X - x_f) and Sp = sum_f V_f p_f W(X - x_f) over fluid
 * particles f within 2h of X, V_f = m_f/rho_f, and, when asked, the first
 * moment Sx = sum_f V_f x_f W(X - x_f) (with it a caller can carry each
 * p_f to X along the hydrostatic gradient).  Needs a fresh cell grid (call
 * sd_sim_sort first).
 */
#ifndef SD_SPH_INTERP_H
#define SD_SPH_INTERP_H

#include "../../core/kernel.h"
#include "../../core/neighbours.h"
#include "../../core/sim.h"

/** Init shared by the kernel probes: the case's kernel, its neighbour
 *  radius and the probes.csv column.  Returns SD_OK or SD_ERR_INPUT (err
 *  set). */
static inline int sph_probe_init(sd_sim *sim, const void *priv, sd_kernel *k,
                                 int *column, sd_error *err) {
  *k = sim->kernel; /* physics.kernel */
  sd_sim_need_radius(sim, k->support);
  *column = sd_sim_probe_column(sim, priv, err);
  return *column < 0 ? SD_ERR_INPUT : SD_OK;
}

static inline void sph_point_sums(const sd_sim *sim, const sd_kernel *k,
                                  const double X[3], double *S0, double *Sp,
                                  double Sx[3]) {
  const sd_particles *P = &sim->P;
  const sd_grid *g = &sim->grid;
  const double *const xs[3] = {sd_f64(P, SD_POS, 0), sd_f64(P, SD_POS, 1),
                               sd_f64(P, SD_POS, 2)};
  const double *rho = sd_f64(P, SD_RHO, 0), *m = sd_f64(P, SD_MASS, 0),
               *p = sd_f64(P, SD_PRESS, 0);
  double s0 = 0, sp = 0, sx[3] = {0, 0, 0};
  if (g->built && P->n) {
    const double r2max = k->support * k->support;
    /* with the particle at X, if any: X may be a lattice point.  The
     * filter writes the offsets it returns; the analyzer does not follow
     * its compaction */
    // NOLINTNEXTLINE(clang-analyzer-core.UndefinedBinaryOperatorResult)
    SD_FOR_NEAR(g, xs, X, r2max, SD_NEAR_WITH_SELF, SD_NEAR_FLUID, j, r2, {
      const double vw = m[j] / rho[j] * sd_kernel_w(k, sqrt(r2));
      s0 += vw;
      sp += vw * p[j];
      sx[0] += vw * xs[0][j];
      sx[1] += vw * xs[1][j];
      sx[2] += vw * xs[2][j];
    });
  }
  *S0 = s0;
  *Sp = sp;
  if (Sx)
    for (int d = 0; d < 3; d++)
      Sx[d] = sx[d];
}

#endif

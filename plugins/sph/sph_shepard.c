/**
 * @file sph_shepard.c
 * @brief Stage sph.shepard: the Shepard density filter every N steps
 * (paper sec. 2; docs/method.md §2),
 *   rho_i <- sum_j m_j W_ij / sum_j (m_j/rho_j) W_ij,
 * self term included, volumes from the densities before the filter, over
 * fluid and (by default, as recommended with DBC) boundary neighbours;
 * only fluid densities change.
 */
#include <stddef.h>
#include <string.h>

#include "../../core/kernel.h"
#include "../../core/neighbours.h"
#include "../../core/sim.h"

typedef struct sph_shepard {
  int every;
  int with_boundary;
  sd_kernel k;
  int f_new;
} sph_shepard;

/* clang-format off */
static const sd_option sph_shepard_options[] = {
    {"every", "steps between filters", "1", SD_OPT_INT, offsetof(sph_shepard, every), 30, 1,
      1000000, 0, NULL, {0}},
    {"boundary", "include boundary particles in the sums", "", SD_OPT_BOOL,
      offsetof(sph_shepard, with_boundary), 1, 0, 1, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int sph_shepard_init(sd_sim *sim, void *priv, sd_error *err) {
  sph_shepard *s = priv;
  s->k = sim->kernel; /* physics.kernel */
  sd_sim_need_radius(sim, s->k.support);
  s->f_new = sd_particles_add_field(&sim->P, "shepard.rho", SD_F64, 1,
                                    SD_FIELD_SCRATCH); /* within one call */
  return s->f_new < 0 ? sd_error_set(err, SD_ERR_FAIL, "sph.shepard: field")
                      : SD_OK;
}

static inline __attribute__((always_inline)) void
shepard_loop(sd_sim *sim, const sph_shepard *s, const int KT) {
  const sd_particles *P = &sim->P;
  const sd_grid *g = &sim->grid;
  const double *restrict x = sd_f64(P, SD_POS, 0),
                         *restrict y = sd_f64(P, SD_POS, 1),
                         *restrict z = sd_f64(P, SD_POS, 2);
  const double *restrict rho = sd_f64(P, SD_RHO, 0), *restrict m =
                                                         sd_f64(P, SD_MASS, 0);
  double *restrict out = sd_f64(P, s->f_new, 0);
  const double a = s->k.alpha, inv_h = s->k.inv_h, r2max = 4 * s->k.h * s->k.h;
  const int wb = s->with_boundary;
  const double *const xs[3] = {x, y, z};
#pragma omp parallel for schedule(dynamic, 64)
  for (size_t i = 0; i < g->nfluid; i++) { /* the store's fluid part */
    const double X[3] = {x[i], y[i], z[i]};
    double num = 0, den = 0;
    SD_FOR_NEAR(g, xs, X, r2max, SD_NEAR_WITH_SELF,
                wb ? SD_NEAR_ALL : SD_NEAR_FLUID, j, r2, {
                  const double w = sd_kernel_w_t(KT, a, sqrt(r2) * inv_h);
                  num += m[j] * w;
                  den += m[j] / rho[j] * w;
                });
    out[i] = num / den; /* den > 0: the self term is in it */
  }
}

static int sph_shepard_run(sd_sim *sim, void *priv) {
  const sph_shepard *s = priv;
  if (sim->step % s->every != 0)
    return SD_OK;
  int rc = sd_sim_sort(sim); /* positions moved since the last sort */
  if (rc)
    return rc;
  if (s->k.type == SD_KERNEL_CUBIC)
    shepard_loop(sim, s, SD_KERNEL_CUBIC);
  else
    shepard_loop(sim, s, SD_KERNEL_WENDLAND);
  sd_particles *P = &sim->P;
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  double *restrict rho = sd_f64(P, SD_RHO, 0);
  const double *restrict out = sd_f64(P, s->f_new, 0);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < P->n; i++)
    if (kind[i] == SD_KIND_FLUID)
      rho[i] = out[i];
  return SD_OK;
}

const sd_stage sd_stage_sph_shepard = {
    .version = SD_STAGE_V1,
    .name = "sph.shepard",
    .description = "Shepard density filter every N steps: rho_i = sum m_j W "
                   "/ sum (m_j/rho_j) W (paper sec. 2)",
    .options = sph_shepard_options,
    .priv_size = sizeof(sph_shepard),
    .phases = 1u << SD_PHASE_AFTER_STEP,
    .init = sph_shepard_init,
    .run = sph_shepard_run,
};

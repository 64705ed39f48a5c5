/**
 * @file sph_density_floor.c
 * @brief Stage sph.density_floor: after each step, every fluid density
 * below `ratio` rho0 is raised to it.
 *
 * Why: under the paper's clamped EOS (p = 0 for rho <= rho0) nothing pulls
 * a fluid particle's density back up once continuity has let it fall:
 * spray and the thin tip of a front, whose kernels are half empty, drift
 * to a few hundred kg/m^3 with p = 0.  Such a particle must then be
 * compressed by that whole deficit before it exerts any pressure, so it
 * falls onto a wall or a body as if neither were there.  DBC walls do not
 * notice (their own density rises as it comes), but an mDBC wall or body
 * takes its density from the fluid beside it, sees rho0 and pushes with
 * p = 0: the fluid goes through it.  A liquid does not stretch: with the
 * clamp, a density below rho0 carries no pressure and only stores that
 * deficit, and the floor removes it.  Masses stay; only the volumes m/rho
 * of the raised particles shrink back to those of water at rest.
 */
#include <stddef.h>

#include "../../core/sim.h"

typedef struct sph_density_floor {
  double ratio;
} sph_density_floor;

/* clang-format off */
static const sd_option sph_density_floor_options[] = {
    {"ratio", "the floor, as a fraction of rho0", "1", SD_OPT_DOUBLE,
      offsetof(sph_density_floor, ratio), 1, 0.5, 1, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int sph_density_floor_run(sd_sim *sim, void *priv) {
  const sph_density_floor *s = priv;
  sd_particles *P = &sim->P;
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  double *restrict rho = sd_f64(P, SD_RHO, 0);
  const double floor_rho = s->ratio * sim->rho0;
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < P->n; i++)
    if (kind[i] == SD_KIND_FLUID && rho[i] < floor_rho)
      rho[i] = floor_rho;
  return SD_OK;
}

const sd_stage sd_stage_sph_density_floor = {
    .version = SD_STAGE_V1,
    .name = "sph.density_floor",
    .description = "fluid densities kept >= ratio rho0 after each step (with "
                   "the clamped EOS: no stored expansion under p = 0)",
    .options = sph_density_floor_options,
    .priv_size = sizeof(sph_density_floor),
    .phases = 1u << SD_PHASE_AFTER_STEP,
    .run = sph_density_floor_run,
};

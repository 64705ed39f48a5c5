/**
 * @file gravity.c
 * @brief Body force: adds physics.gravity to the acceleration of every
 * fluid particle (walls do not move; bodies get gravity in the DEM).
 */
#include <stddef.h>

#include "../../core/sim.h"

static int gravity_run(sd_sim *sim, void *priv) {
  (void)priv;
  sd_particles *P = &sim->P;
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  for (int d = 0; d < 3; d++) { /* 2D: gravity[1] is 0 */
    const double g = sim->gravity[d];
    if (g == 0)
      continue;
    double *restrict a = sd_f64(P, SD_ACC, d);
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < P->n; i++)
      if (kind[i] == SD_KIND_FLUID)
        a[i] += g;
  }
  return SD_OK;
}

const sd_stage sd_stage_gravity = {
    .version = SD_STAGE_V1,
    .name = "gravity",
    .description = "uniform gravity physics.gravity on fluid particles "
                   "(the g of momentum eq. 2.4)",
    .options = NULL,
    .priv_size = 0,
    .phases = 1u << SD_PHASE_RATES,
    .run = gravity_run,
};

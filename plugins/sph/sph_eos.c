/**
 * @file sph_eos.c
 * @brief Stage sph.eos: pressure of every fluid and wall particle from its
 * density (Tait, sph_eos.h), clamped at p = 0 as in the paper or not; and,
 * at init, the hydrostatic initial density rho(z) = rho0 [1 + rho0 |g|
 * (H - z)/B]^(1/gamma) (docs/method.md §2, DualSPHysics' rhopgradient 2) so
 * that a tank at rest starts at rest.
 */
#include <math.h>
#include <stddef.h>

#include "../../core/sim.h"
#include "sph_eos.h"

typedef struct sph_eos {
  int clamp;
  int hydrostatic;
  int hydrostatic_walls;
  double surface_z;
} sph_eos;

/* clang-format off */
static const sd_option sph_eos_options[] = {
    {"clamp", "p = 0 for rho <= rho0 (the paper's variant); false: Tait unclamped, suction allowed",
      "", SD_OPT_BOOL, offsetof(sph_eos, clamp), 1, 0, 1, 0, NULL, {0}},
    {"hydrostatic", "start fluid and walls at the hydrostatic density of a column at rest", "",
      SD_OPT_BOOL, offsetof(sph_eos, hydrostatic), 0, 0, 1, 0, NULL, {0}},
    {"hydrostatic_walls", "with hydrostatic: walls below the surface height start at the hydrostatic density "
      "of their depth, dry ones too (a floor past a gate); false: at rho0 (DualSPHysics' way, better with a "
      "single wall layer)", "", SD_OPT_BOOL,
      offsetof(sph_eos, hydrostatic_walls), 1, 0, 1, 0, NULL, {0}},
    {"surface_z",
      "free-surface height for the hydrostatic start; below -1e9: the top of the fluid (highest particle + dp/2)",
      "m", SD_OPT_DOUBLE, offsetof(sph_eos, surface_z), -2e9, -2e9, 1e9, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int sph_eos_init(sd_sim *sim, void *priv, sd_error *err) {
  sph_eos *e = priv;
  if (!(sim->c0 > 0))
    return sd_error_set(err, SD_ERR_INPUT,
                        "sph.eos: physics.c0 is 0 and there is no fluid column "
                        "to derive it from: set physics.c0");
  if (!e->hydrostatic)
    return SD_OK;
  sd_particles *P = &sim->P;
  const int8_t *kind = sd_i8(P, SD_KINDF);
  const double *z = sd_f64(P, SD_POS, 2);
  double *rho = sd_f64(P, SD_RHO, 0);
  double H = e->surface_z;
  if (H < -1e9) {
    H = -INFINITY;
    for (size_t i = 0; i < P->n; i++)
      if (kind[i] == SD_KIND_FLUID)
        H = fmax(H, z[i] + 0.5 * sim->dp);
  }
  const double g = fabs(sim->gravity[2]);
  for (size_t i = 0; i < P->n; i++)
    if ((kind[i] == SD_KIND_FLUID ||
         (kind[i] == SD_KIND_WALL && e->hydrostatic_walls)) &&
        z[i] < H)
      rho[i] = sph_tait_density(sim->rho0 * g * (H - z[i]), sim->rho0, sim->B,
                                sim->gamma);
  return SD_OK;
}

static int sph_eos_run(sd_sim *sim, void *priv) {
  const sph_eos *e = priv;
  sd_particles *P = &sim->P;
  const double *restrict rho = sd_f64(P, SD_RHO, 0);
  double *restrict p = sd_f64(P, SD_PRESS, 0);
  const double rho0 = sim->rho0, B = sim->B, gamma = sim->gamma;
  const int clamp = e->clamp;
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < P->n; i++)
    p[i] = sph_tait_pressure(rho[i], rho0, B, gamma, clamp);
  return SD_OK;
}

const sd_stage sd_stage_sph_eos = {
    .version = SD_STAGE_V1,
    .name = "sph.eos",
    .description = "Tait equation of state p = B[(rho/rho0)^7 - 1], clamped "
                   "at p = 0 (paper sec. 2) or not; hydrostatic start",
    .options = sph_eos_options,
    .priv_size = sizeof(sph_eos),
    .phases = 1u << SD_PHASE_RATES,
    .init = sph_eos_init,
    .run = sph_eos_run,
};

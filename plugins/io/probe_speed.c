/**
 * @file probe_speed.c
 * @brief Probe: the largest or the mean speed |v| (m/s) of the fluid
 * particles, e.g. the spurious currents of water that should be at rest.
 * Reads velocity and kind; writes nothing but its probe column.
 */
#include <math.h>
#include <stddef.h>

#include "../../core/sim.h"

typedef struct probe_speed {
  int stat; /* 0 max, 1 mean */
  int column;
} probe_speed;

/* clang-format off */
static const sd_option probe_speed_options[] = {
    {"stat", "statistic over the fluid particles", "", SD_OPT_CHOICE, offsetof(probe_speed, stat),
      0, 0, 0, 0, "max|mean", {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int probe_speed_init(sd_sim *sim, void *priv, sd_error *err) {
  probe_speed *p = priv;
  p->column = sd_sim_probe_column(sim, priv, err);
  return p->column < 0 ? SD_ERR_INPUT : SD_OK;
}

static int probe_speed_run(sd_sim *sim, void *priv) {
  probe_speed *ps = priv;
  const sd_particles *P = &sim->P;
  const double *restrict vx = sd_f64(P, SD_VEL, 0),
                         *restrict vy = sd_f64(P, SD_VEL, 1),
                         *restrict vz = sd_f64(P, SD_VEL, 2);
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  double top = 0, sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < P->n; i++)
    if (kind[i] == SD_KIND_FLUID) {
      const double s = sqrt(vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]);
      top = s > top ? s : top;
      sum += s;
      n++;
    }
  sim->probe_value[ps->column] = ps->stat ? (n ? sum / (double)n : 0) : top;
  return SD_OK;
}

const sd_stage sd_stage_probe_speed = {
    .version = SD_STAGE_V1,
    .name = "probe.speed",
    .description = "probe: largest or mean speed |v| of the fluid particles "
                   "(m/s)",
    .options = probe_speed_options,
    .priv_size = sizeof(probe_speed),
    .phases = 1u << SD_PHASE_OUTPUT,
    .flags = SD_STAGE_PROBE,
    .init = probe_speed_init,
    .run = probe_speed_run,
};

/**
 * @file probe_momentum.c
 * @brief Probe: one component of the total momentum of the fluid
 * particles plus the bodies (sum m v + sum M V), for conservation checks.
 * Wall and body boundary particles carry no momentum of their own (walls
 * are fixed, body particles follow their body).  Summed serially in store
 * order, so the value does not depend on the thread count.
 */
#include <stddef.h>

#include "../../core/sim.h"

typedef struct probe_momentum {
  int axis;
  int column;
} probe_momentum;

/* clang-format off */
static const sd_option probe_momentum_options[] = {
    {"axis", "component", "", SD_OPT_CHOICE, offsetof(probe_momentum, axis), 0, 0, 0, 0, "x|y|z", {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int probe_momentum_init(sd_sim *sim, void *priv, sd_error *err) {
  probe_momentum *p = priv;
  p->column = sd_sim_probe_column(sim, priv, err);
  return p->column < 0 ? SD_ERR_INPUT : SD_OK;
}

static int probe_momentum_run(sd_sim *sim, void *priv) {
  probe_momentum *p = priv;
  const sd_particles *P = &sim->P;
  const double *restrict v = sd_f64(P, SD_VEL, p->axis);
  const double *restrict m = sd_f64(P, SD_MASS, 0);
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  double s = 0;
  for (size_t i = 0; i < P->n; i++)
    if (kind[i] == SD_KIND_FLUID)
      s += m[i] * v[i];
  for (size_t b = 0; b < sim->bodies.n; b++)
    s += sim->bodies.b[b].mass * sim->bodies.b[b].v[p->axis];
  sim->probe_value[p->column] = s;
  return SD_OK;
}

const sd_stage sd_stage_probe_momentum = {
    .version = SD_STAGE_V1,
    .name = "probe.momentum",
    .description = "probe: one component of the total momentum of fluid "
                   "and bodies (kg m/s)",
    .options = probe_momentum_options,
    .priv_size = sizeof(probe_momentum),
    .phases = 1u << SD_PHASE_OUTPUT,
    .flags = SD_STAGE_PROBE,
    .init = probe_momentum_init,
    .run = probe_momentum_run,
};

/**
 * @file probe_position.c
 * @brief Probe: a statistic (mean, min or max) of one coordinate over the
 * particles of a kind, e.g. the centroid height of the fluid, or the surge
 * front (max x of fluid).  One column, named by the instance's "name".
 */
#include <math.h>
#include <stddef.h>

#include "../../core/sim.h"

typedef struct probe_position {
  int axis, stat, kind; /* choice indices */
  int column;
} probe_position;

enum { STAT_MEAN, STAT_MIN, STAT_MAX };

/* clang-format off */
static const sd_option probe_position_options[] = {
    {"axis", "coordinate to probe", "", SD_OPT_CHOICE, offsetof(probe_position, axis), 0, 0, 0, 0,
      "x|y|z", {0}},
    {"stat", "statistic over the particles", "", SD_OPT_CHOICE, offsetof(probe_position, stat), 0,
      0, 0, 0, "mean|min|max", {0}},
    {"kind", "which particles", "", SD_OPT_CHOICE, offsetof(probe_position, kind), 0, 0, 0, 0,
      "fluid|wall|body", {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int probe_position_init(sd_sim *sim, void *priv, sd_error *err) {
  probe_position *p = priv;
  p->column = sd_sim_probe_column(sim, priv, err);
  return p->column < 0 ? SD_ERR_INPUT : SD_OK;
}

static int probe_position_run(sd_sim *sim, void *priv) {
  probe_position *p = priv;
  const sd_particles *P = &sim->P;
  const double *restrict x = sd_f64(P, SD_POS, p->axis);
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  const int8_t want = (int8_t)p->kind;
  double sum = 0, lo = INFINITY, hi = -INFINITY;
  size_t count = 0;
#pragma omp parallel for reduction(+ : sum, count) reduction(min : lo) reduction(max : hi)
  for (size_t i = 0; i < P->n; i++)
    if (kind[i] == want) {
      sum += x[i];
      count++;
      lo = fmin(lo, x[i]);
      hi = fmax(hi, x[i]);
    }
  double v = NAN;
  if (count)
    v = p->stat == STAT_MEAN ? sum / (double)count
                             : (p->stat == STAT_MIN ? lo : hi);
  sim->probe_value[p->column] = v;
  return SD_OK;
}

const sd_stage sd_stage_probe_position = {
    .version = SD_STAGE_V1,
    .name = "probe.position",
    .description = "probe: mean, min or max of one coordinate over the "
                   "particles of one kind (e.g. surge front = max x of fluid)",
    .options = probe_position_options,
    .priv_size = sizeof(probe_position),
    .phases = 1u << SD_PHASE_OUTPUT,
    .flags = SD_STAGE_PROBE,
    .init = probe_position_init,
    .run = probe_position_run,
};

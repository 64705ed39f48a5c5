/**
 * @file probe_pressure.c
 * @brief Probe probe.pressure: the fluid pressure at a point, kernel
 * interpolated and normalised, p = sum V_f p_f W / sum V_f W over fluid
 * particles (so a sensor on a wall face sees the water beside it), clipped
 * at 0; 0 when less than `min_fraction` of a kernel of water is near (a
 * sensor on a DBC wall sees the water beyond the wall's stand-off of about
 * h, only a few percent of a kernel: hence the low default).
 */
#include <math.h>
#include <stddef.h>

#include "../../core/sim.h"
#include "sph_interp.h"

typedef struct probe_pressure {
  double point[3];
  double min_fraction;
  sd_kernel k;
  int column;
} probe_pressure;

/* clang-format off */
static const sd_option probe_pressure_options[] = {
    {"point", "sensor position", "m", SD_OPT_VEC3, offsetof(probe_pressure, point), 0, -1e9, 1e9,
      1, NULL, {0}},
    {"min_fraction", "below this sum V W the sensor is dry (reads 0)", "1", SD_OPT_DOUBLE,
      offsetof(probe_pressure, min_fraction), 0.01, 0, 1, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int probe_pressure_init(sd_sim *sim, void *priv, sd_error *err) {
  probe_pressure *p = priv;
  return sph_probe_init(sim, priv, &p->k, &p->column, err);
}

static int probe_pressure_run(sd_sim *sim, void *priv) {
  probe_pressure *p = priv;
  int rc = sd_sim_sort(sim);
  if (rc)
    return rc;
  double X[3] = {p->point[0], sim->dim == 2 ? 0.0 : p->point[1], p->point[2]};
  double s0, sp;
  sph_point_sums(sim, &p->k, X, &s0, &sp, NULL);
  double v = s0 >= p->min_fraction ? sp / s0 : 0.0;
  sim->probe_value[p->column] = v > 0 ? v : 0.0;
  return SD_OK;
}

const sd_stage sd_stage_probe_pressure = {
    .version = SD_STAGE_V1,
    .name = "probe.pressure",
    .description = "probe: fluid pressure at a point, normalised kernel "
                   "interpolation over fluid particles, clipped at 0",
    .options = probe_pressure_options,
    .priv_size = sizeof(probe_pressure),
    .phases = 1u << SD_PHASE_OUTPUT,
    .flags = SD_STAGE_PROBE,
    .init = probe_pressure_init,
    .run = probe_pressure_run,
};

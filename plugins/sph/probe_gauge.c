/**
 * @file probe_gauge.c
 * @brief Probe probe.gauge: water height at (x, y): going up the vertical
 * segment [z_min, z_max], the top of the first run of samples where the
 * kernel-interpolated fluid volume fraction sum_f V_f W reaches
 * `threshold` (0.5: half a kernel of water, the free surface), linearly
 * interpolated between samples dp/4 apart; z_min when dry.  It reads the
 * z coordinate (the depth above a floor at z = 0, as SPHERIC Test 2's
 * gauges do).
 */
#include <math.h>
#include <stddef.h>

#include "../../core/sim.h"
#include "sph_interp.h"

typedef struct probe_gauge {
  double x, y, z_min, z_max, threshold;
  sd_kernel k;
  int column;
} probe_gauge;

/* clang-format off */
static const sd_option probe_gauge_options[] = {
    {"x", "x of the gauge", "m", SD_OPT_DOUBLE, offsetof(probe_gauge, x), 0, -1e9, 1e9, 1, NULL,
      {0}},
    {"y", "y of the gauge (ignored in 2D)", "m", SD_OPT_DOUBLE, offsetof(probe_gauge, y), 0, -1e9,
      1e9, 0, NULL, {0}},
    {"z_min", "bottom of the scanned segment", "m", SD_OPT_DOUBLE, offsetof(probe_gauge, z_min),
      0, -1e9, 1e9, 0, NULL, {0}},
    {"z_max", "top of the scanned segment", "m", SD_OPT_DOUBLE, offsetof(probe_gauge, z_max), 1,
      -1e9, 1e9, 0, NULL, {0}},
    {"threshold", "volume fraction sum V W that counts as water", "1", SD_OPT_DOUBLE,
      offsetof(probe_gauge, threshold), 0.5, 0.01, 0.99, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int probe_gauge_init(sd_sim *sim, void *priv, sd_error *err) {
  probe_gauge *p = priv;
  if (!(p->z_max > p->z_min))
    return sd_error_set(err, SD_ERR_INPUT,
                        "probe.gauge@%s: z_max = %g is not above z_min = %g",
                        sd_sim_instance_name(sim, priv), p->z_max, p->z_min);
  return sph_probe_init(sim, priv, &p->k, &p->column, err);
}

static int probe_gauge_run(sd_sim *sim, void *priv) {
  probe_gauge *p = priv;
  int rc = sd_sim_sort(sim);
  if (rc)
    return rc;
  const double step = 0.25 * sim->dp;
  const int n = (int)ceil((p->z_max - p->z_min) / step);
  /* Up from z_min: the column is the first run of wet samples (the DBC
   * stand-off under the water reads dry and is skipped), and it ends where
   * the volume fraction falls below the threshold; spray detached above
   * does not count.  The crossing is interpolated between samples. */
  double height = p->z_min, prev = NAN;
  int wet = 0;
  for (int k = 0; k <= n; k++) {
    const double X[3] = {p->x, sim->dim == 2 ? 0.0 : p->y, p->z_min + k * step};
    double s0, sp;
    sph_point_sums(sim, &p->k, X, &s0, &sp, NULL);
    if (s0 >= p->threshold) {
      wet = 1;
      height = X[2];
    } else if (wet) {
      height = X[2] - step * (p->threshold - s0) / (prev - s0);
      break;
    }
    prev = s0;
  }
  sim->probe_value[p->column] = height;
  return SD_OK;
}

const sd_stage sd_stage_probe_gauge = {
    .version = SD_STAGE_V1,
    .name = "probe.gauge",
    .description =
        "probe: water height at (x, y), the top of the lowest column where "
        "the interpolated volume fraction sum V W >= 0.5",
    .options = probe_gauge_options,
    .priv_size = sizeof(probe_gauge),
    .phases = 1u << SD_PHASE_OUTPUT,
    .flags = SD_STAGE_PROBE,
    .init = probe_gauge_init,
    .run = probe_gauge_run,
};

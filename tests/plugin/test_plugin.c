/**
 * @file test_plugin.c
 * @brief A user plugin, built outside the core as a shared object: it
 * exports `sd_plugin` with two stages: "test.repulsion", a soft pairwise
 * repulsion a_i += k m_j (1 - r/R)^2 r_ij/r between fluid particles closer
 * than R, and a NaN on demand (poison_at) to test the guard; "test.thin",
 * which sets the density of the particle stored first to a given value
 * from a given time on, to test the guard's density bound.  The first is
 * antisymmetric (momentum is conserved) and changes
 * neighbours as the block expands, which makes it a demanding check of the
 * cell grid, the dlopen path and restart equivalence.
 */
#include <math.h>
#include <stddef.h>

#include "sim.h"

typedef struct repulsion {
  double k;         /* strength (m^4/(kg s^2)) */
  double r_over_h;  /* R / h */
  double poison_at; /* from this time on, particle 0 gets a NaN force */
} repulsion;

/* clang-format off */
static const sd_option repulsion_options[] = {
    {"k", "strength", "m^4/(kg s^2)", SD_OPT_DOUBLE, offsetof(repulsion, k), 1.0, 0, 1e12, 0, NULL,
      {0}},
    {"r_over_h", "cut-off radius over h", "1", SD_OPT_DOUBLE, offsetof(repulsion, r_over_h), 2.0,
      0.1, 4, 0, NULL, {0}},
    {"poison_at",
      "time from which particle 0 gets a NaN force (tests the ""guard); negative: never", "s",
      SD_OPT_DOUBLE, offsetof(repulsion, poison_at), -1, -1, 1e9, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int repulsion_init(sd_sim *sim, void *priv, sd_error *err) {
  (void)err;
  repulsion *r = priv;
  sd_sim_need_radius(sim, r->r_over_h * sim->h);
  return SD_OK;
}

static int repulsion_run(sd_sim *sim, void *priv) {
  const repulsion *rp = priv;
  const sd_particles *P = &sim->P;
  const sd_grid *g = &sim->grid;
  const double R = rp->r_over_h * sim->h, R2 = R * R, k = rp->k;
  const double *restrict x = sd_f64(P, SD_POS, 0),
                         *restrict y = sd_f64(P, SD_POS, 1),
                         *restrict z = sd_f64(P, SD_POS, 2),
                         *restrict m = sd_f64(P, SD_MASS, 0);
  double *restrict ax = sd_f64(P, SD_ACC, 0),
                   *restrict ay = sd_f64(P, SD_ACC, 1),
                   *restrict az = sd_f64(P, SD_ACC, 2);
  double amax = 0;
#pragma omp parallel for schedule(dynamic, 16) reduction(max : amax)
  for (size_t c = 0; c < g->ncells; c++) {
    size_t rf[SD_GRID_MAX_ROWS], rl[SD_GRID_MAX_ROWS];
    int nr = sd_grid_rows(g, c, rf, rl);
    /* the fluid of cell c, against the fluid of the rows around it */
    const int F = SD_GRID_FLUID;
    for (size_t i = sd_grid_start(g, F, c); i < sd_grid_start(g, F, c + 1);
         i++) {
      double fx = 0, fy = 0, fz = 0;
      for (int a = 0; a < nr; a++)
        for (size_t j = sd_grid_start(g, F, rf[a]);
             j < sd_grid_start(g, F, rl[a] + 1); j++) {
          double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
          double r2 = dx * dx + dy * dy + dz * dz;
          if (j == i || r2 >= R2)
            continue;
          double r = sqrt(r2), s = 1.0 - r / R;
          double f = k * m[j] * s * s / r;
          fx += f * dx;
          fy += f * dy;
          fz += f * dz;
        }
      ax[i] += fx;
      ay[i] += fy;
      az[i] += fz;
      double a2 = fx * fx + fy * fy + fz * fz;
      amax = fmax(amax, a2);
    }
  }
  if (rp->poison_at >= 0 && sim->t >= rp->poison_at && P->n)
    ax[0] = NAN;
  if (amax > 0)
    sd_sim_limit_dt(sim, 0.25 * sqrt(sim->h / sqrt(amax)), "test.force");
  return SD_OK;
}

static const sd_stage repulsion_stage = {
    .version = SD_STAGE_V1,
    .name = "test.repulsion",
    .description = "test plugin: soft pairwise repulsion between fluid "
                   "particles (dlopen, grid and restart tests)",
    .options = repulsion_options,
    .priv_size = sizeof(repulsion),
    .phases = 1u << SD_PHASE_RATES,
    .init = repulsion_init,
    .run = repulsion_run,
};

typedef struct thin {
  double at;  /* from this time on ... */
  double rho; /* ... particle 0's density is this */
} thin;

/* clang-format off */
static const sd_option thin_options[] = {
    {"at", "time from which the first stored particle's density is set", "s", SD_OPT_DOUBLE,
      offsetof(thin, at), 0, 0, 1e9, 0, NULL, {0}},
    {"rho", "the density it is set to", "kg/m^3", SD_OPT_DOUBLE, offsetof(thin, rho), -1, -1e9,
      1e9, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

/* After a step, so that no integrator update overwrites it before the
 * guard looks. */
static int thin_run(sd_sim *sim, void *priv) {
  const thin *th = priv;
  if (sim->t >= th->at && sim->P.n)
    sd_f64(&sim->P, SD_RHO, 0)[0] = th->rho;
  return SD_OK;
}

static const sd_stage thin_stage = {
    .version = SD_STAGE_V1,
    .name = "test.thin",
    .description = "test plugin: the first stored particle's density set to "
                   "a value from a time on (guard tests)",
    .options = thin_options,
    .priv_size = sizeof(thin),
    .phases = 1u << SD_PHASE_AFTER_STEP,
    .run = thin_run,
};

static const sd_stage *const stages[] = {&repulsion_stage, &thin_stage, NULL};
const sd_plugin_table sd_plugin = {.version = SD_STAGE_V1, .stages = stages};

/**
 * @file probe_energy.c
 * @brief Probe: the mechanical energy of the fluid and the bodies (J), or
 * one part of it, for stability bounds (a run may lose energy to viscosity
 * and contacts but never gain more than gravity gave it).
 *
 * kinetic    sum m v^2 / 2 over fluid particles, plus each body's
 *            M V^2 / 2 + sum_k I_k w_k^2 / 2 (w in the body's frame);
 * potential  -sum m g.x over fluid particles and bodies (zero at the origin);
 * elastic    sum m e(rho), e(rho) = integral of p / rho^2 d rho from rho0
 *            for the Tait law (docs/method.md, eq. 3; the sum is eq. 23):
 *            e = (B / rho0) [(r^(gamma-1) - 1) / (gamma - 1) + 1/r - 1],
 *            r = rho / rho0; zero where the clamped law holds p = 0 below
 *            rho0 (it stores nothing there);
 * total      their sum.
 * Reads position, velocity, mass, density, pressure and kind; writes
 * nothing but its probe column.  Summed serially in store order, so the
 * value does not depend on the thread count.
 */
#include <math.h>
#include <stddef.h>

#include "../../core/sim.h"

enum { E_KINETIC, E_POTENTIAL, E_ELASTIC, E_TOTAL };

typedef struct probe_energy {
  int part;
  int column;
} probe_energy;

/* clang-format off */
static const sd_option probe_energy_options[] = {
    {"part", "which energy", "", SD_OPT_CHOICE, offsetof(probe_energy, part), 0, 0, 0, 0,
      "kinetic|potential|elastic|total", {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int probe_energy_init(sd_sim *sim, void *priv, sd_error *err) {
  probe_energy *p = priv;
  p->column = sd_sim_probe_column(sim, priv, err);
  return p->column < 0 ? SD_ERR_INPUT : SD_OK;
}

/* Tait's stored energy per unit mass at density ratio r (J/kg). */
static double tait_energy(const sd_sim *sim, double r, double p) {
  if (r < 1 && p >= 0)
    return 0; /* the clamped law: no stored tension */
  const double g = sim->gamma;
  return sim->B / sim->rho0 * ((pow(r, g - 1) - 1) / (g - 1) + 1 / r - 1);
}

static int probe_energy_run(sd_sim *sim, void *priv) {
  probe_energy *pe = priv;
  const sd_particles *P = &sim->P;
  const double *restrict m = sd_f64(P, SD_MASS, 0);
  const double *restrict rho = sd_f64(P, SD_RHO, 0);
  const double *restrict p = sd_f64(P, SD_PRESS, 0);
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  const double *g = sim->gravity;
  double e[3] = {0, 0, 0};
  for (size_t i = 0; i < P->n; i++) {
    if (kind[i] != SD_KIND_FLUID)
      continue;
    double v2 = 0, gx = 0;
    for (int d = 0; d < 3; d++) {
      const double v = sd_f64(P, SD_VEL, d)[i];
      v2 += v * v;
      gx += g[d] * sd_f64(P, SD_POS, d)[i];
    }
    e[E_KINETIC] += 0.5 * m[i] * v2;
    e[E_POTENTIAL] -= m[i] * gx;
    e[E_ELASTIC] += m[i] * tait_energy(sim, rho[i] / sim->rho0, p[i]);
  }
  for (size_t k = 0; k < sim->bodies.n; k++) {
    const sd_body *b = &sim->bodies.b[k];
    double R[3][3];
    sd_quat_matrix(b->q, R);
    for (int d = 0; d < 3; d++) {
      /* w in the body frame: R^T w */
      const double wb =
          R[0][d] * b->w[0] + R[1][d] * b->w[1] + R[2][d] * b->w[2];
      e[E_KINETIC] +=
          0.5 * (b->mass * b->v[d] * b->v[d] + b->inertia[d] * wb * wb);
      e[E_POTENTIAL] -= b->mass * g[d] * b->x[d];
    }
  }
  sim->probe_value[pe->column] =
      pe->part == E_TOTAL ? e[0] + e[1] + e[2] : e[pe->part];
  return SD_OK;
}

const sd_stage sd_stage_probe_energy = {
    .version = SD_STAGE_V1,
    .name = "probe.energy",
    .description = "probe: mechanical energy (J) of fluid and bodies, or one "
                   "part: kinetic, potential (zero at the origin), elastic "
                   "(Tait), total",
    .options = probe_energy_options,
    .priv_size = sizeof(probe_energy),
    .phases = 1u << SD_PHASE_OUTPUT,
    .flags = SD_STAGE_PROBE,
    .init = probe_energy_init,
    .run = probe_energy_run,
};

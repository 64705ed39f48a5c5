/**
 * @file symplectic.c
 * @brief Symplectic position-Verlet (predictor-corrector) integrator.
 *
 * After Leimkuhler/Monaghan as used by DualSPHysics (docs/method.md §4):
 *   predictor  x' = x + dt/2 v,  v' = v + dt/2 a(x),  rho' = rho + dt/2 D
 *   corrector  v1 = v + dt a(x'),  x1 = x + dt/2 (v + v1),
 *              rho1 = rho (2 - e)/(2 + e),  e = -(D'/rho') dt
 * Only fluid particles move; boundary particles keep their position and
 * get the density updates kept >= rho0 (DBC, boundary/dbc.h).
 * Body particles are placed by the body stages.  With XSPH (field xsph.dv
 * from sph.forces) the corrector adds dt times the correction to x.  Constant
 * accelerations are integrated exactly (the ballistic test relies on it).
 */
#include <math.h>
#include <stddef.h>

#include "../../core/run.h"
#include "../../core/sim.h"
#include "../boundary/dbc.h"

typedef struct symplectic_priv {
  int f_x0, f_v0, f_rho0; /* start-of-step copies (fields: they are sorted) */
} symplectic_priv;

static int symplectic_init(sd_sim *sim, void *priv, sd_error *err) {
  symplectic_priv *s = priv;
  s->f_x0 = sd_particles_add_field(&sim->P, "symplectic.x0", SD_F64, 3, 0);
  s->f_v0 = sd_particles_add_field(&sim->P, "symplectic.v0", SD_F64, 3, 0);
  s->f_rho0 = sd_particles_add_field(&sim->P, "symplectic.rho0", SD_F64, 1, 0);
  if (s->f_x0 < 0 || s->f_v0 < 0 || s->f_rho0 < 0)
    return sd_error_set(err, SD_ERR_FAIL, "symplectic: cannot register fields");
  return SD_OK;
}

static int symplectic_step(sd_sim *sim, void *priv) {
  symplectic_priv *s = priv;
  int rc = sd_sim_eval_rates(sim);
  if (rc)
    return rc;
  const double dt = sd_sim_choose_dt(sim), rho_ref = sim->rho0;
  sd_particles *P = &sim->P;
  size_t n = P->n;
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  double *restrict rho = sd_f64(P, SD_RHO, 0);
  double *restrict r0 = sd_f64(P, s->f_rho0, 0);
  const double *restrict drho = sd_f64(P, SD_DRHO, 0);
  for (int d = 0; d < 3; d++) {
    double *restrict x = sd_f64(P, SD_POS, d), *restrict v =
                                                   sd_f64(P, SD_VEL, d);
    double *restrict x0 = sd_f64(P, s->f_x0, d), *restrict v0 =
                                                     sd_f64(P, s->f_v0, d);
    const double *restrict a = sd_f64(P, SD_ACC, d);
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++) {
      x0[i] = x[i];
      v0[i] = v[i];
      if (kind[i] == SD_KIND_FLUID) {
        x[i] += 0.5 * dt * v[i];
        v[i] += 0.5 * dt * a[i];
      }
    }
  }
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; i++) {
    r0[i] = rho[i];
    rho[i] = sd_dbc_density(kind[i], rho[i] + 0.5 * dt * drho[i], rho_ref);
  }

  if ((rc = sd_sim_eval_rates(sim)))
    return rc;
  /* XSPH (eq. 2.5) moves positions in the corrector only (docs/method.md §4).
   */
  const int fxs = sd_particles_find(P, "xsph.dv");
  /* The sort inside eval_rates reordered every field: re-read pointers. */
  n = P->n;
  kind = sd_i8(P, SD_KINDF);
  rho = sd_f64(P, SD_RHO, 0);
  r0 = sd_f64(P, s->f_rho0, 0);
  drho = sd_f64(P, SD_DRHO, 0);
  for (int d = 0; d < 3; d++) {
    double *restrict x = sd_f64(P, SD_POS, d), *restrict v =
                                                   sd_f64(P, SD_VEL, d);
    const double *restrict x0 = sd_f64(P, s->f_x0, d);
    const double *restrict v0 = sd_f64(P, s->f_v0, d);
    const double *restrict a = sd_f64(P, SD_ACC, d);
    const double *restrict xs = fxs >= 0 ? sd_f64(P, fxs, d) : NULL;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++)
      if (kind[i] == SD_KIND_FLUID) {
        v[i] = v0[i] + dt * a[i];
        x[i] = x0[i] + 0.5 * dt * (v0[i] + v[i]) + (xs ? dt * xs[i] : 0.0);
      }
  }
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; i++) {
    /* Crank-Nicolson in ln(rho): stays positive for any rate. */
    double e = -(drho[i] / rho[i]) * dt;
    rho[i] = sd_dbc_density(kind[i], r0[i] * (2.0 - e) / (2.0 + e), rho_ref);
  }
  return SD_OK;
}

const sd_integrator sd_integrator_symplectic = {
    .version = SD_STAGE_V1,
    .name = "symplectic",
    .description = "symplectic position-Verlet predictor-corrector, two force "
                   "evaluations per step (docs/method.md §4; Monaghan 2005)",
    .options = NULL,
    .priv_size = sizeof(symplectic_priv),
    .init = symplectic_init,
    .step = symplectic_step,
    .uninit = NULL,
};

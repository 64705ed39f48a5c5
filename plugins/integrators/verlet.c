/**
 * @file verlet.c
 * @brief Verlet integrator with a corrective step every N steps
 * (Verlet 1967 as used by DualSPHysics; docs/method.md §4), one force
 * evaluation per step:
 *   x^{n+1}   = x^n + dt v^n + dt^2/2 a^n (+ dt XSPH correction)
 *   v^{n+1}   = v^{n-1} + 2 dt a^n,   rho^{n+1} = rho^{n-1} + 2 dt D^n
 * and every N-th step (and the first) the one-sided form
 *   v^{n+1}   = v^n + dt a^n,         rho^{n+1} = rho^n + dt D^n
 * which re-couples the odd and even leapfrog chains.  Walls keep their
 * place; their density follows the same updates, kept >= rho0 (DBC).
 *
 * Bodies: the fluid's momentum changes by -(2 dt F^n - J^{n-1}) over a
 * normal step (F the fluid's load on a body, J the last step's impulse),
 * not by -dt F^n, so the body, which the DEM moves one-sidedly under a
 * load held over the step, is handed J^n = 2 dt F^n - J^{n-1} (dt F^n on a
 * corrective step) as the load J^n/dt: the momentum of fluid plus bodies
 * is then conserved pair by pair, as with the symplectic scheme.
 */
#include <math.h>
#include <stddef.h>

#include "../../core/run.h"
#include "../../core/sim.h"
#include "../boundary/dbc.h"

typedef struct verlet {
  int every;
  int f_vm1, f_rm1;
} verlet;

/* clang-format off */
static const sd_option verlet_options[] = {
    {"corrective_every", "steps between corrective (one-sided) steps", "1", SD_OPT_INT,
      offsetof(verlet, every), 40, 1, 100000, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int verlet_init(sd_sim *sim, void *priv, sd_error *err) {
  verlet *s = priv;
  /* Previous-step values are state: checkpointed with the particles. */
  s->f_vm1 = sd_particles_add_field(&sim->P, "verlet.v_prev", SD_F64, 3,
                                    SD_FIELD_CHECKPOINT);
  s->f_rm1 = sd_particles_add_field(&sim->P, "verlet.rho_prev", SD_F64, 1,
                                    SD_FIELD_CHECKPOINT);
  if (s->f_vm1 < 0 || s->f_rm1 < 0)
    return sd_error_set(err, SD_ERR_FAIL, "verlet: cannot register fields");
  return SD_OK;
}

/* A body's load F (force or torque) becomes J/dt, J = 2 dt F - J_prev
 * (dt F on a corrective step): the impulse the fluid's update took. */
static void hand_impulse(double F[3], double J[3], double dt, int corrective) {
  for (int d = 0; d < 3; d++) {
    J[d] = corrective ? dt * F[d] : 2.0 * dt * F[d] - J[d];
    F[d] = J[d] / dt;
  }
}

static int verlet_step(sd_sim *sim, void *priv) {
  const verlet *s = priv;
  int rc = sd_sim_eval_rates(sim);
  if (rc)
    return rc;
  const double dt = sd_sim_choose_dt(sim), rho_ref = sim->rho0;
  sd_particles *P = &sim->P;
  const size_t n = P->n;
  const int corrective = sim->step % s->every == 0;
  const int fx = sd_particles_find(P, "xsph.dv");
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  for (int d = 0; d < 3; d++) {
    double *restrict x = sd_f64(P, SD_POS, d), *restrict v =
                                                   sd_f64(P, SD_VEL, d);
    double *restrict vm1 = sd_f64(P, s->f_vm1, d);
    const double *restrict a = sd_f64(P, SD_ACC, d);
    const double *restrict xs = fx >= 0 ? sd_f64(P, fx, d) : NULL;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++) {
      if (kind[i] != SD_KIND_FLUID)
        continue;
      const double vn = v[i];
      x[i] += dt * (vn + (xs ? xs[i] : 0.0)) + 0.5 * dt * dt * a[i];
      v[i] = corrective ? vn + dt * a[i] : vm1[i] + 2.0 * dt * a[i];
      vm1[i] = vn;
    }
  }
  double *restrict rho = sd_f64(P, SD_RHO, 0), *restrict rm1 =
                                                   sd_f64(P, s->f_rm1, 0);
  const double *restrict D = sd_f64(P, SD_DRHO, 0);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; i++) {
    const double rn = rho[i];
    const double r = corrective ? rn + dt * D[i] : rm1[i] + 2.0 * dt * D[i];
    rho[i] = sd_dbc_density(kind[i], r, rho_ref);
    rm1[i] = rn;
  }
  for (size_t k = 0; k < sim->bodies.n; k++) {
    sd_body *b = &sim->bodies.b[k];
    hand_impulse(b->f_fluid, b->j_fluid, dt, corrective);
    hand_impulse(b->t_fluid, b->jt_fluid, dt, corrective);
  }
  return SD_OK;
}

const sd_integrator sd_integrator_verlet = {
    .version = SD_STAGE_V1,
    .name = "verlet",
    .description = "Verlet with a corrective step every corrective_every "
                   "steps, one force evaluation per step (docs/method.md §4)",
    .options = verlet_options,
    .priv_size = sizeof(verlet),
    .init = verlet_init,
    .step = verlet_step,
};

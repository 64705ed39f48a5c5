/**
 * @file fsi_boundary_particles.c
 * @brief Stage fsi.boundary_particles: bodies carry boundary particles
 * that take part in the fluid's continuity and momentum as DBC walls do
 * (Canelas et al. 2015; docs/method.md §6b, eq. (22)).  sph.forces gives each
 * body particle the mirror of its fluid neighbours' momentum terms; this stage
 * sums them into the body's fluid load (with boundary.mdbc before sph.eos
 * the particles' densities are mDBC ones, otherwise DBC):
 *   F_body = sum_k m_k a_k,   T_body = sum_k (x_k - X) x m_k a_k.
 * Run it in `rates` after sph.forces.  The body stage (dem.bodies) makes
 * the particles because this stage asks for them (SD_STAGE_BODY_PARTICLES)
 * and places them from the pose after every step.  Solid-solid forces stay
 * the DEM's: sph.forces gives body particles no term from walls or other
 * bodies.
 */
#include <cJSON.h>

#include "../../core/sim.h"

static int fsi_bp_init(sd_sim *sim, void *priv, sd_error *err) {
  const char *path = sd_sim_instance_path(sim, priv);
  if (!cJSON_GetObjectItemCaseSensitive(sim->case_json, "bodies"))
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s: fsi.boundary_particles: the case has no "
                        "\"bodies\"",
                        path);
  if (sd_particles_find(&sim->P, "sph.p_over_rho2") < 0)
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s: fsi.boundary_particles must come after "
                        "sph.forces in pipeline.rates (it sums the forces "
                        "sph.forces puts on the body particles)",
                        path);
  return SD_OK;
}

static int fsi_bp_run(sd_sim *sim, void *priv) {
  (void)priv;
  const sd_particles *P = &sim->P;
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  const int32_t *restrict body = sd_i32(P, SD_BODY);
  const double *restrict m = sd_f64(P, SD_MASS, 0);
  const double *x[3], *a[3];
  for (int d = 0; d < 3; d++) {
    x[d] = sd_f64(P, SD_POS, d);
    a[d] = sd_f64(P, SD_ACC, d);
  }
  /* Serial, in store order: the sums do not depend on the thread count. */
  for (size_t i = 0; i < P->n; i++) {
    if (kind[i] != SD_KIND_BODY)
      continue;
    const double f[3] = {m[i] * a[0][i], m[i] * a[1][i], m[i] * a[2][i]};
    const double xi[3] = {x[0][i], x[1][i], x[2][i]};
    sd_body_add_fluid_load(&sim->bodies.b[body[i]], xi, f);
  }
  return SD_OK;
}

const sd_stage sd_stage_fsi_boundary_particles = {
    .version = SD_STAGE_V2,
    .name = "fsi.boundary_particles",
    .description =
        "bodies carry boundary particles (DBC, or mDBC with "
        "boundary.mdbc); the fluid's pair forces on them, summed, "
        "load the body (Canelas et al. 2015; docs/method.md §6b, eq. (22))",
    .priv_size = 1,
    .phases = 1u << SD_PHASE_RATES,
    .flags = SD_STAGE_BODY_PARTICLES | SD_STAGE_COUPLING,
    .init = fsi_bp_init,
    .run = fsi_bp_run,
};

/**
 * @file probe_body_force.c
 * @brief Probe: one component of the fluid's load on a body (force or
 * torque about its centre of mass, world frame), e.g. the drag on a block
 * swept by a surge, or the lift of the water under it.
 *
 * The load is the one the body moved under over the last step: what the
 * coupling stages summed (the pair forces of its boundary particles or of
 * the contact potential, fsi.seepage's film), as the integrator handed it
 * to the DEM (Verlet hands the impulse its fluid update gave, so the
 * figure is the body's side of that impulse over dt).  Contacts with walls
 * and other bodies are not in it: with the body's mass and acceleration
 * (bodies.csv) they are M dV/dt - F_fluid - M g.
 */
#include <stddef.h>
#include <string.h>

#include "../../core/sim.h"

typedef struct probe_body_force {
  char body[SD_OPT_STR_MAX];
  int axis, torque;
  int column;
  size_t index; /* the body's place in sim->bodies */
} probe_body_force;

/* clang-format off */
static const sd_option probe_body_force_options[] = {
    {"body", "the body's name (bodies[].name)", "", SD_OPT_STRING, offsetof(probe_body_force, body),
      0, 0, 0, 1, "", {0}},
    {"axis", "component (world frame)", "", SD_OPT_CHOICE, offsetof(probe_body_force, axis), 0, 0, 0,
      0, "x|y|z", {0}},
    {"torque", "the torque about the centre of mass (N m) instead of the force (N)", "",
      SD_OPT_BOOL, offsetof(probe_body_force, torque), 0, 0, 1, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int probe_body_force_init(sd_sim *sim, void *priv, sd_error *err) {
  probe_body_force *p = priv;
  const char *path = sd_sim_instance_path(sim, priv);
  size_t b = 0;
  while (b < sim->bodies.n && strcmp(sim->bodies.b[b].name, p->body) != 0)
    b++;
  if (b == sim->bodies.n)
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s.body: \"%s\" is no body of this case (%zu bodies)",
                        path, p->body, sim->bodies.n);
  p->index = b;
  p->column = sd_sim_probe_column(sim, priv, err);
  return p->column < 0 ? SD_ERR_INPUT : SD_OK;
}

static int probe_body_force_run(sd_sim *sim, void *priv) {
  const probe_body_force *p = priv;
  const sd_body *b = &sim->bodies.b[p->index];
  sim->probe_value[p->column] =
      p->torque ? b->t_fluid[p->axis] : b->f_fluid[p->axis];
  return SD_OK;
}

const sd_stage sd_stage_probe_body_force = {
    .version = SD_STAGE_V1,
    .name = "probe.body_force",
    .description = "probe: one component of the fluid's force (N) or torque "
                   "(N m) on a body, as it moved under it over the last step",
    .options = probe_body_force_options,
    .priv_size = sizeof(probe_body_force),
    .phases = 1u << SD_PHASE_OUTPUT,
    .flags = SD_STAGE_PROBE,
    .init = probe_body_force_init,
    .run = probe_body_force_run,
};

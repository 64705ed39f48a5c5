/**
 * @file boundary_motion.c
 * @brief Stage boundary.motion: the boundary particles of one "particles"
 * entry (a tank or a box obstacle) follow a prescribed motion, as moving
 * DBC walls (docs/method.md §3.1: a wall particle moves as its wall does).
 *
 * Laws, with tau the time since `start` (held at `stop`):
 *   linear  d = U tau,                       u = U
 *   sine    d = A [sin(w tau + phi) - sin phi], u = A w cos(w tau + phi),
 *           w = 2 pi / period
 * and u = 0 outside [start, stop).  Each particle sits at x_ref + d(t)
 * with velocity u(t), x_ref its position at t = 0 (field motion.x_ref).
 * The stage places the particles after every step, as dem.bodies places
 * the bodies' particles: the fluid sees the walls where they are at the
 * start of each step (exact for Verlet; for the symplectic midpoint
 * evaluation the wall lags by dt/2).  The particles of entry k are those
 * with ids in the range the generator gave it (ids are creation indices
 * and survive sorts and removals).  DEM walls do not move: an entry that
 * is also a DEM wall (walls[].from) is refused.
 */
#include <cJSON.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "../../core/options.h"
#include "../../core/sim.h"

enum { LAW_LINEAR, LAW_SINE };

typedef struct boundary_motion {
  char target[SD_OPT_STR_MAX];
  int law;
  double velocity[3];
  double amplitude[3];
  double period, phase_deg;
  double start, stop;
  int64_t id0, id1; /**< the entry's particles: ids in [id0, id1) */
  int f_ref;
} boundary_motion;

/* clang-format off */
static const sd_option boundary_motion_options[] = {
    {"target", "the \"particles\" entry (tank or box) that moves, by name", "", SD_OPT_STRING,
      offsetof(boundary_motion, target), 0, 0, 0, 1, "", {0}},
    {"law", "linear (constant velocity) or sine (oscillation)", "", SD_OPT_CHOICE,
      offsetof(boundary_motion, law), 0, 0, 0, 0, "linear|sine", {0}},
    {"velocity", "linear: the velocity U", "m/s", SD_OPT_VEC3, offsetof(boundary_motion, velocity),
      0, -1e4, 1e4, 0, NULL, {0, 0, 0}},
    {"amplitude", "sine: the displacement amplitude A", "m", SD_OPT_VEC3,
      offsetof(boundary_motion, amplitude), 0, -1e4, 1e4, 0, NULL, {0, 0, 0}},
    {"period", "sine: the period", "s", SD_OPT_DOUBLE, offsetof(boundary_motion, period), 1, 1e-9,
      1e9, 0, NULL, {0}},
    {"phase_deg", "sine: the phase phi", "deg", SD_OPT_DOUBLE, offsetof(boundary_motion, phase_deg),
      0, -360, 360, 0, NULL, {0}},
    {"start", "time the motion starts", "s", SD_OPT_DOUBLE, offsetof(boundary_motion, start), 0, 0,
      1e30, 0, NULL, {0}},
    {"stop", "time the motion stops (the wall then stays where it is)", "s", SD_OPT_DOUBLE,
      offsetof(boundary_motion, stop), 1e30, 0, 1e30, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

/* Displacement d and velocity u at time t (the laws above). */
static void motion_at(const boundary_motion *m, double t, double d[3],
                      double u[3]) {
  const double tau = fmin(t, m->stop) - m->start;
  const int moving = t >= m->start && t < m->stop;
  for (int a = 0; a < 3; a++)
    d[a] = u[a] = 0.0;
  if (tau <= 0.0)
    return;
  if (m->law == LAW_LINEAR) {
    for (int a = 0; a < 3; a++) {
      d[a] = m->velocity[a] * tau;
      u[a] = moving ? m->velocity[a] : 0.0;
    }
    return;
  }
  const double w = 2.0 * M_PI / m->period, phi = m->phase_deg * M_PI / 180.0;
  for (int a = 0; a < 3; a++) {
    d[a] = m->amplitude[a] * (sin(w * tau + phi) - sin(phi));
    u[a] = moving ? m->amplitude[a] * w * cos(w * tau + phi) : 0.0;
  }
}

static void place(const boundary_motion *m, sd_sim *sim) {
  sd_particles *P = &sim->P;
  double d[3], u[3];
  motion_at(m, sim->t, d, u);
  const int64_t *restrict id = sd_i64(P, SD_ID);
  for (int a = 0; a < 3; a++) {
    const double *restrict ref = sd_f64(P, m->f_ref, a);
    double *restrict x = sd_f64(P, SD_POS, a), *restrict v =
                                                   sd_f64(P, SD_VEL, a);
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < P->n; i++)
      if (id[i] >= m->id0 && id[i] < m->id1) {
        x[i] = ref[i] + d[a];
        v[i] = u[a];
      }
  }
  sim->grid_fresh = 0;
}

static int boundary_motion_init(sd_sim *sim, void *priv, sd_error *err) {
  boundary_motion *m = priv;
  int k = 0;
  while (k < sim->ngeom && strcmp(sim->geom[k].name, m->target) != 0)
    k++;
  if (k == sim->ngeom || sim->geom[k].type == SD_GEOM_FLUID_BOX)
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s.target = \"%s\": no tank or box entry of that "
                        "name in \"particles\"",
                        sd_sim_instance_path(sim, priv), m->target);
  const cJSON *walls =
      cJSON_GetObjectItemCaseSensitive(sim->case_json, "walls");
  int w = 0;
  for (const cJSON *it = walls ? walls->child : NULL; it; it = it->next, w++) {
    const cJSON *from = cJSON_GetObjectItemCaseSensitive(it, "from");
    if (cJSON_IsString(from) && !strcmp(from->valuestring, m->target))
      return sd_error_set(err, SD_ERR_INPUT,
                          "walls[%d].from = \"%s\": %s (boundary.motion) "
                          "moves that entry, but DEM walls do not move",
                          w, m->target, sd_sim_instance_path(sim, priv));
  }
  m->id0 = sd_geom_first_id(sim, k);
  m->id1 = sd_geom_first_id(sim, k + 1);
  if (sim->dim == 2) /* the x-z plane */
    m->velocity[1] = m->amplitude[1] = 0.0;
  if ((m->f_ref = sd_particles_add_field(&sim->P, "motion.x_ref", SD_F64, 3,
                                         SD_FIELD_CHECKPOINT)) < 0)
    return sd_error_set(err, SD_ERR_FAIL,
                        "boundary.motion: cannot add a field");
  sd_particles *P = &sim->P;
  const int64_t *id = sd_i64(P, SD_ID);
  for (int a = 0; a < 3; a++)
    for (size_t i = 0; i < P->n; i++)
      if (id[i] >= m->id0 && id[i] < m->id1)
        sd_f64(P, m->f_ref, a)[i] = sd_f64(P, SD_POS, a)[i];
  place(m, sim);
  return SD_OK;
}

static int boundary_motion_run(sd_sim *sim, void *priv) {
  place(priv, sim);
  return SD_OK;
}

const sd_stage sd_stage_boundary_motion = {
    .version = SD_STAGE_V1,
    .name = "boundary.motion",
    .description = "prescribed motion (linear or sine) of the boundary "
                   "particles of one tank or box entry: moving DBC walls",
    .options = boundary_motion_options,
    .priv_size = sizeof(boundary_motion),
    .phases = 1u << SD_PHASE_AFTER_STEP,
    .init = boundary_motion_init,
    .run = boundary_motion_run,
};

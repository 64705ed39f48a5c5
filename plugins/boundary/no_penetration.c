/**
 * @file no_penetration.c
 * @brief Stage boundary.no_penetration: after each step a fluid particle
 * found behind a fixed wall's surface is mirrored back through it and
 * its velocity into the wall removed.
 *
 * Why: a boundary particle method (DBC, mDBC, boundary.dry_walls) stops
 * the fluid by the pressure its wall particles reach, which rises only as
 * a particle comes within their kernels.  A lone splash particle with its
 * support mostly empty meets a dry wall whose pressure rises too late for
 * its speed and passes between the wall particles (measured: 49 to 70
 * particles of canelas1 at dp 0.04 m through a floor whose dry particles
 * do not push from afar).  The wall's surface is known exactly here (the
 * case's tank and box entries: geometry.h), so the kinematic condition
 * v.n >= 0 at it can be imposed where the pressure failed to.
 *
 * The surface: a tank's inner box (its open top, if it has one, excluded),
 * for fluid within the tank's outer box (its walls' layers round it: the
 * fluid of another tank is not this one's), a box obstacle's faces.  A particle
 * behind a surface by s is put at s in front of it (the mirror image), and the
 * normal component of its velocities (v, and the Verlet scheme's v^{n-1}) into
 * the wall set to 0: a perfectly inelastic impact, the tangential motion kept.
 * Walls moved by boundary.motion are not covered (refused at init).  Fluid that
 * never crosses a surface is not touched, so a run in which the walls hold
 * everything is the same with or without this stage.
 */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "../../core/geometry.h"
#include "../../core/sd_error.h"
#include "../../core/sim.h"

typedef struct no_penetration {
  int f_vm1;       /* verlet.v_prev, or -1 */
  double *pad;     /* per entry: its walls' thickness (tanks) */
  long mirrored;   /* particles put back over the run (checkpointed) */
  double reported; /* sim time of the last log line (checkpointed) */
} no_penetration;

/* clang-format off */
static const sd_option no_penetration_options[] = {
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int no_penetration_init(sd_sim *sim, void *priv, sd_error *err) {
  no_penetration *s = priv;
  const char *path = sd_sim_instance_path(sim, priv);
  for (int ph = 0; ph < SD_NPHASES; ph++)
    for (int k = 0; k < sim->npipe[ph]; k++)
      if (strcmp(sim->pipe[ph][k].stage->name, "boundary.motion") == 0)
        return sd_error_set(err, SD_ERR_INPUT,
                            "%s: boundary.no_penetration covers fixed walls "
                            "only, and %s moves one",
                            path, sim->pipe[ph][k].path);
  for (int e = 0; e < sim->ngeom; e++)
    if (sim->geom[e].type == SD_GEOM_MESH_OBSTACLE)
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s: boundary.no_penetration covers tanks and box "
                          "obstacles, not the mesh obstacle %s",
                          path, sim->geom[e].path);
  s->f_vm1 = sd_particles_find(&sim->P, "verlet.v_prev");
  if (!(s->pad = calloc((size_t)sim->ngeom + 1, sizeof *s->pad)))
    return sd_error_set(err, SD_ERR_FAIL, "%s: out of memory", path);
  for (int e = 0; e < sim->ngeom; e++)
    s->pad[e] = sim->dp * sd_geom_layers(&sim->geom[e], sim);
  return SD_OK;
}

/* The run's count, one line: at most every 0.1 s while it grows
 * (no_penetration_run) and once at the end (uninit), so a log's last such
 * line holds the whole run's. */
static void report(const sd_sim *sim, no_penetration *s) {
  sd_log_detail("%s: t = %.4f s: %ld fluid particles put back in front of a "
                "wall so far",
                sd_sim_instance_path(sim, s), sim->t, s->mirrored);
  s->reported = sim->t;
}

static void no_penetration_uninit(sd_sim *sim, void *priv) {
  no_penetration *s = priv;
  if (s->mirrored && s->reported < sim->t)
    report(sim, s);
  free(s->pad);
}

/* State for a restart: the count goes on over the legs of a run. */
static size_t no_penetration_state_size(const sd_sim *sim, const void *priv) {
  (void)sim;
  (void)priv;
  return 2;
}

static void no_penetration_save(const sd_sim *sim, const void *priv,
                                double *out) {
  (void)sim;
  const no_penetration *s = priv;
  out[0] = (double)s->mirrored;
  out[1] = s->reported;
}

static int no_penetration_load(sd_sim *sim, void *priv, const double *in,
                               size_t n) {
  (void)sim;
  no_penetration *s = priv;
  if (n != 2 || in[0] < 0)
    return SD_ERR_INPUT;
  s->mirrored = (long)in[0];
  s->reported = in[1];
  return SD_OK;
}

/* Whether x lies within tank g's outer box (grown by pad; no lid when open). */
static inline int in_tank(const sd_geom *g, double pad, const int axes[3],
                          const double *const x[3], size_t i) {
  for (int q = 0; q < 3; q++) {
    const int d = axes[q];
    if (d < 0)
      continue;
    if (x[d][i] < g->min[d] - pad ||
        (!(d == 2 && g->open_top) && x[d][i] > g->max[d] + pad))
      return 0;
  }
  return 1;
}

/* Put coordinate *x on the side of `face` that `sign` (+1: x >= face) says,
 * mirrored; the velocity components into the wall are zeroed. */
static inline int keep_side(double *x, double *v, double *vm1, double face,
                            double sign) {
  if (sign * (*x - face) >= 0)
    return 0;
  *x = 2.0 * face - *x;
  if (sign * *v < 0)
    *v = 0;
  if (vm1 && sign * *vm1 < 0)
    *vm1 = 0;
  return 1;
}

static int no_penetration_run(sd_sim *sim, void *priv) {
  no_penetration *s = priv;
  sd_particles *P = &sim->P;
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  double *x[3], *v[3], *vm1[3];
  for (int d = 0; d < 3; d++) {
    x[d] = sd_f64(P, SD_POS, d);
    v[d] = sd_f64(P, SD_VEL, d);
    vm1[d] = s->f_vm1 >= 0 ? sd_f64(P, s->f_vm1, d) : NULL;
  }
  const int axes[3] = {0, sim->dim == 3 ? 1 : -1, 2};
  long moved = 0;
#pragma omp parallel for schedule(static) reduction(+ : moved)
  for (size_t i = 0; i < P->n; i++) {
    if (kind[i] != SD_KIND_FLUID)
      continue;
    for (int e = 0; e < sim->ngeom; e++) {
      const sd_geom *g = &sim->geom[e];
      if (g->type == SD_GEOM_TANK) {
        if (!in_tank(g, s->pad[e], axes, (const double *const *)x, i))
          continue;
        for (int q = 0; q < 3; q++) {
          const int d = axes[q];
          if (d < 0)
            continue;
          double *vm = vm1[d] ? &vm1[d][i] : NULL;
          moved += keep_side(&x[d][i], &v[d][i], vm, g->min[d], +1.0);
          if (!(d == 2 && g->open_top))
            moved += keep_side(&x[d][i], &v[d][i], vm, g->max[d], -1.0);
        }
      } else if (g->type == SD_GEOM_BOX_OBSTACLE) {
        /* Inside the box: out through its nearest face. */
        int inside = 1, best = -1;
        double gap = INFINITY, face = 0, sign = 0;
        for (int q = 0; q < 3 && inside; q++) {
          const int d = axes[q];
          if (d < 0)
            continue;
          const double lo = x[d][i] - g->min[d], hi = g->max[d] - x[d][i];
          inside = lo > 0 && hi > 0;
          if (lo < gap)
            gap = lo, best = d, face = g->min[d], sign = -1.0;
          if (hi < gap)
            gap = hi, best = d, face = g->max[d], sign = +1.0;
        }
        if (inside && best >= 0)
          moved += keep_side(&x[best][i], &v[best][i],
                             vm1[best] ? &vm1[best][i] : NULL, face, sign);
      }
    }
  }
  s->mirrored += moved;
  if (moved && sim->t - s->reported >= 0.1)
    report(sim, s);
  return SD_OK;
}

const sd_stage sd_stage_boundary_no_penetration = {
    .version = SD_STAGE_V2,
    .name = "boundary.no_penetration",
    .description = "fluid behind a fixed wall's surface (the tank and box "
                   "entries) mirrored back after each step, its velocity "
                   "into the wall removed",
    .options = no_penetration_options,
    .priv_size = sizeof(no_penetration),
    .phases = 1u << SD_PHASE_AFTER_STEP,
    .init = no_penetration_init,
    .run = no_penetration_run,
    .uninit = no_penetration_uninit,
    .state_size = no_penetration_state_size,
    .save = no_penetration_save,
    .load = no_penetration_load,
};

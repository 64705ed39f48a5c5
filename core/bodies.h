/**
 * @file bodies.h
 * @brief The rigid-body store owned by the core (filled by DEM stages).
 *
 * A case without bodies has n = 0 and allocates nothing.  The pose is the
 * centre of mass and a unit quaternion taking body-frame vectors to the
 * world frame; writers (bodies.csv, summary.json, snapshots) read it here.
 */
#ifndef SD_BODIES_H
#define SD_BODIES_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#define SD_BODY_NAME_MAX 64

typedef struct sd_body {
  char name[SD_BODY_NAME_MAX];
  double mass;            /**< kg */
  double volume;          /**< m^3 */
  double inertia[3];      /**< principal moments (kg m^2) */
  double bbox_body[2][3]; /**< extent in the body frame (m) */
  double x[3];            /**< centre of mass, world (m) */
  double q[4];            /**< orientation (w, x, y, z) */
  double v[3];            /**< velocity of the centre of mass (m/s) */
  double w[3];            /**< angular velocity, world (rad/s) */
  /* Fluid load, summed by coupling stages in the rates phase (the core
   * zeroes it before each force evaluation); the DEM holds it fixed over
   * its sub-steps.  Not state: recomputed at every evaluation (Verlet
   * then replaces it by the load j_fluid/dt it hands the DEM, below). */
  double f_fluid[3]; /**< force (N) */
  double t_fluid[3]; /**< torque about the centre of mass (N m) */
  /* The fluid's impulse on the body over the last step (N s, N m s), kept
   * by an integrator whose fluid update spans two steps (Verlet) to hand
   * the body the impulse that update gave the fluid: state, checkpointed. */
  double j_fluid[3], jt_fluid[3];
  size_t pt0, npts; /**< its surface points in sd_bodies */
  double pt_radius; /**< their radius (m) */
  double pt_volume; /**< volume each stands for (lattice cell, m^3) */
} sd_body;

/** An analytic wall the bodies touch (the DEM's case section "walls"): a
 *  half-space behind a plane, or a solid box obstacle. */
typedef enum sd_wall_type { SD_WALL_PLANE = 0, SD_WALL_BOX } sd_wall_type;

typedef struct sd_wall {
  int type; /**< sd_wall_type */
  double p[3],
      n[3]; /**< plane: a point and the unit normal into the free side */
  double lo[3], hi[3]; /**< box */
} sd_wall;

/**
 * The store.  Besides the poses it holds each body's surface points (the
 * DEM clump's outer spheres) in the body frame and in the world, placed
 * from the pose by the stage that moves the bodies: writers show them,
 * and contact and coupling stages read them.  Body i owns points
 * [b[i].pt0, b[i].pt0 + b[i].npts), all of radius b[i].pt_radius.
 */
typedef struct sd_bodies {
  size_t n;
  sd_body *b;
  size_t npts;
  double *pts;        /**< npts x 3, body frame (about the centre of mass) */
  double *pts_world;  /**< npts x 3, world */
  uint32_t *pts_body; /**< npts: owning body */
  int nwalls;         /**< the walls' geometry, copied by the DEM stage */
  sd_wall *walls;
} sd_bodies;

/**
 * Signed distance of point c from wall W's surface (negative behind it:
 * inside the box, past the plane), and into n the unit normal at the
 * nearest surface point, pointing to c's side (for a centre inside a box:
 * out through the nearest face).
 */
static inline double sd_wall_distance(const sd_wall *W, const double c[3],
                                      double n[3]) {
  if (W->type == SD_WALL_PLANE) {
    for (int d = 0; d < 3; d++)
      n[d] = W->n[d];
    return (c[0] - W->p[0]) * W->n[0] + (c[1] - W->p[1]) * W->n[1] +
           (c[2] - W->p[2]) * W->n[2];
  }
  double v[3];
  for (int d = 0; d < 3; d++)
    v[d] = c[d] - fmin(fmax(c[d], W->lo[d]), W->hi[d]);
  const double dist = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (dist > 0) {
    for (int d = 0; d < 3; d++)
      n[d] = v[d] / dist;
    return dist;
  }
  double best = INFINITY;
  int bd = 0, bs = 1;
  for (int d = 0; d < 3; d++) {
    if (c[d] - W->lo[d] < best)
      best = c[d] - W->lo[d], bd = d, bs = -1;
    if (W->hi[d] - c[d] < best)
      best = W->hi[d] - c[d], bd = d, bs = 1;
  }
  n[0] = n[1] = n[2] = 0;
  n[bd] = bs;
  return -best;
}

/** Velocity of body b's material point x: V + omega x (x - X). */
static inline void sd_body_point_velocity(const sd_body *b, const double x[3],
                                          double v[3]) {
  const double r[3] = {x[0] - b->x[0], x[1] - b->x[1], x[2] - b->x[2]};
  v[0] = b->v[0] + b->w[1] * r[2] - b->w[2] * r[1];
  v[1] = b->v[1] + b->w[2] * r[0] - b->w[0] * r[2];
  v[2] = b->v[2] + b->w[0] * r[1] - b->w[1] * r[0];
}

/** Add force F (N) acting at world point x to body b's fluid load: the
 *  force, and its torque about the centre of mass. */
static inline void sd_body_add_fluid_load(sd_body *b, const double x[3],
                                          const double F[3]) {
  const double r[3] = {x[0] - b->x[0], x[1] - b->x[1], x[2] - b->x[2]};
  for (int d = 0; d < 3; d++)
    b->f_fluid[d] += F[d];
  b->t_fluid[0] += r[1] * F[2] - r[2] * F[1];
  b->t_fluid[1] += r[2] * F[0] - r[0] * F[2];
  b->t_fluid[2] += r[0] * F[1] - r[1] * F[0];
}

/** Rotation matrix R(q) of a unit quaternion q = (w, x, y, z): body-frame
 *  vectors to the world, v_world = R v_body. */
static inline void sd_quat_matrix(const double q[4], double R[3][3]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  R[0][0] = 1 - 2 * (y * y + z * z);
  R[0][1] = 2 * (x * y - w * z);
  R[0][2] = 2 * (x * z + w * y);
  R[1][0] = 2 * (x * y + w * z);
  R[1][1] = 1 - 2 * (x * x + z * z);
  R[1][2] = 2 * (y * z - w * x);
  R[2][0] = 2 * (x * z - w * y);
  R[2][1] = 2 * (y * z + w * x);
  R[2][2] = 1 - 2 * (x * x + y * y);
}

/** Free the store (bodies and points). */
void sd_bodies_free(sd_bodies *B);

#endif

/**
 * @file rigid.h
 * @brief Quaternions, 3x3 matrices and the rigid-body rotation step
 * (docs/method.md §5), as static inline functions.
 *
 * q = (w, x, y, z) is a unit quaternion taking body-frame vectors to the
 * world frame: v_world = R(q) v_body.  Rotation is integrated on the
 * world-frame angular momentum L (dL/dt = torque), with
 * omega = R I_b^-1 R^T L: the gyroscopic term is then implicit, and L is
 * conserved exactly when no torque acts.
 */
#ifndef SD_DEM_RIGID_H
#define SD_DEM_RIGID_H

#include <math.h>

#include "../../core/bodies.h"
#include "../../core/vec3.h"

static inline void q_normalize(double q[4]) {
  const double s =
      1.0 / sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int k = 0; k < 4; k++)
    q[k] *= s;
}

/** out = a (x) b (Hamilton product); out may alias neither. */
static inline void q_mul(const double a[4], const double b[4], double out[4]) {
  out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

/** Rotation matrix of a unit quaternion (the core's, for the DEM's
 *  short names). */
static inline void q_to_mat(const double q[4], double R[3][3]) {
  sd_quat_matrix(q, R);
}

/** Unit quaternion of a rotation matrix (Shepperd's method: divide by the
 *  largest of the four candidates, never by a small number). */
static inline void mat_to_q(const double R[3][3], double q[4]) {
  const double tr = R[0][0] + R[1][1] + R[2][2];
  if (tr >= R[0][0] && tr >= R[1][1] && tr >= R[2][2]) {
    const double s = 2.0 * sqrt(1.0 + tr);
    q[0] = 0.25 * s;
    q[1] = (R[2][1] - R[1][2]) / s;
    q[2] = (R[0][2] - R[2][0]) / s;
    q[3] = (R[1][0] - R[0][1]) / s;
  } else if (R[0][0] >= R[1][1] && R[0][0] >= R[2][2]) {
    const double s = 2.0 * sqrt(1.0 + R[0][0] - R[1][1] - R[2][2]);
    q[0] = (R[2][1] - R[1][2]) / s;
    q[1] = 0.25 * s;
    q[2] = (R[0][1] + R[1][0]) / s;
    q[3] = (R[0][2] + R[2][0]) / s;
  } else if (R[1][1] >= R[2][2]) {
    const double s = 2.0 * sqrt(1.0 + R[1][1] - R[0][0] - R[2][2]);
    q[0] = (R[0][2] - R[2][0]) / s;
    q[1] = (R[0][1] + R[1][0]) / s;
    q[2] = 0.25 * s;
    q[3] = (R[1][2] + R[2][1]) / s;
  } else {
    const double s = 2.0 * sqrt(1.0 + R[2][2] - R[0][0] - R[1][1]);
    q[0] = (R[1][0] - R[0][1]) / s;
    q[1] = (R[0][2] + R[2][0]) / s;
    q[2] = (R[1][2] + R[2][1]) / s;
    q[3] = 0.25 * s;
  }
  if (q[0] < 0)
    for (int k = 0; k < 4; k++)
      q[k] = -q[k];
  q_normalize(q);
}

static inline void mat_vec(const double R[3][3], const double v[3],
                           double o[3]) {
  for (int i = 0; i < 3; i++)
    o[i] = R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2];
}

static inline void mat_tvec(const double R[3][3], const double v[3],
                            double o[3]) {
  for (int i = 0; i < 3; i++)
    o[i] = R[0][i] * v[0] + R[1][i] * v[1] + R[2][i] * v[2];
}

/** omega = R(q) I_b^-1 R(q)^T L: angular velocity from angular momentum. */
static inline void rigid_omega(const double q[4], const double Ib[3],
                               const double L[3], double w[3]) {
  double R[3][3], lb[3];
  q_to_mat(q, R);
  mat_tvec(R, L, lb);
  for (int k = 0; k < 3; k++)
    lb[k] /= Ib[k];
  mat_vec(R, lb, w);
}

/** L = R(q) I_b R(q)^T omega. */
static inline void rigid_momentum(const double q[4], const double Ib[3],
                                  const double w[3], double L[3]) {
  double R[3][3], wb[3];
  q_to_mat(q, R);
  mat_tvec(R, w, wb);
  for (int k = 0; k < 3; k++)
    wb[k] *= Ib[k];
  mat_vec(R, wb, L);
}

/* q += dt/2 (0, w) (x) q, then normalise. */
static inline void q_advance(const double q[4], const double w[3], double dt,
                             double out[4]) {
  const double wq[4] = {0, w[0], w[1], w[2]};
  double d[4];
  q_mul(wq, q, d);
  for (int k = 0; k < 4; k++)
    out[k] = q[k] + 0.5 * dt * d[k];
  q_normalize(out);
}

/**
 * Rotate q over dt at fixed angular momentum L (the drift of the
 * velocity-Verlet step on L): Richardson extrapolation of one full and two
 * half Euler steps of dq/dt = 1/2 (0, omega) (x) q, omega recomputed from L
 * at the half-step orientation (as LAMMPS' richardson; second order).
 */
static inline void rigid_rotate(double q[4], const double Ib[3],
                                const double L[3], double dt) {
  double w[3], qf[4], qh[4], qh2[4];
  rigid_omega(q, Ib, L, w);
  q_advance(q, w, dt, qf);
  q_advance(q, w, 0.5 * dt, qh);
  rigid_omega(qh, Ib, L, w);
  q_advance(qh, w, 0.5 * dt, qh2);
  for (int k = 0; k < 4; k++)
    q[k] = 2.0 * qh2[k] - qf[k];
  q_normalize(q);
}

#endif

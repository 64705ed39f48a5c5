/**
 * @file vec3.h
 * @brief The two products of 3-vectors the geometry and the rigid motion
 * share (core/mesh.c, plugins/dem).
 */
#ifndef SD_VEC3_H
#define SD_VEC3_H

static inline void sd_cross(const double a[3], const double b[3], double o[3]) {
  o[0] = a[1] * b[2] - a[2] * b[1];
  o[1] = a[2] * b[0] - a[0] * b[2];
  o[2] = a[0] * b[1] - a[1] * b[0];
}

static inline double sd_dot(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

#endif

/**
 * @file clump.h
 * @brief Body shapes and the clumps of spheres P(dim, R) that stand for
 * them (paper sec. 3), with the mass properties of the union of the
 * spheres or of the exact shape.
 *
 * Definition used here (the paper gives only the names): the shape's
 * largest extent L is cut into `dim` voxels, Delta = L / dim, which is the
 * spacing of the sphere centres; the sparsity R is the centre spacing over
 * the sphere radius, r = Delta / R (capped at the shape's in-radius).  So
 * R = 2 gives touching spheres, R < 2 overlapping ones, and R <= 2/sqrt(3)
 * fills the interior without holes.  The centres lie on a lattice that
 * spans the shape eroded by r, so that the spheres reach the shape's
 * surface (for a box exactly at its faces); the lattice spacing along each
 * axis is adjusted to span the eroded extent exactly.
 */
#ifndef SD_DEM_CLUMP_H
#define SD_DEM_CLUMP_H

#include <stddef.h>

#include "../../core/mesh.h"
#include "../../core/sd_error.h"

typedef enum dem_shape_type {
  DEM_SHAPE_BOX = 0,
  DEM_SHAPE_SPHERE,
  DEM_SHAPE_CYLINDER,
  DEM_SHAPE_MESH,
} dem_shape_type;

/** A shape in its own frame: box, sphere and cylinder (axis z) centred at
 *  the origin; a mesh in its file's coordinates. */
typedef struct dem_shape {
  int type;       /**< dem_shape_type */
  double size[3]; /**< box edges */
  double radius;  /**< sphere, cylinder */
  double length;  /**< cylinder */
  sd_mesh mesh;
} dem_shape;

/** Spheres of a clump (centres in the frame the caller chose). */
typedef struct dem_clump {
  size_t n;
  double *c;              /**< n * 3 centres */
  double r;               /**< radius (all spheres alike) */
  unsigned char *surface; /**< 1: on the surface (takes part in contacts) */
} dem_clump;

/** Mass properties about the centre of mass. */
typedef struct dem_massprops {
  double volume, mass;
  double com[3];
  double I[3][3]; /**< inertia tensor about com, shape frame */
} dem_massprops;

void dem_shape_bbox(const dem_shape *s, double lo[3], double hi[3]);

/** Depth of p inside the shape: distance to its surface, negative outside
 *  (box and cylinder: exact inside, a lower bound outside). */
double dem_shape_depth(const dem_shape *s, const double p[3]);

/** Mirror image g = 2c - p of a point p inside the shape through the
 *  nearest point c of its surface: the ghost node of a boundary particle
 *  at p (mDBC, English et al. 2021; docs/method.md §3.2).  Box and cylinder
 *  points equally near two faces (within 1e-9 of the size) are mirrored
 *  through the edge or corner. */
void dem_shape_mirror(const dem_shape *s, const double p[3], double g[3]);

/**
 * Boundary particles of a shape for the fluid: a lattice of spacing about
 * dp (adjusted to divide the bounding box exactly) at (i + 1/2) spacing
 * from its faces, the points inside the shape within `depth` of its
 * surface.  Returns their number; centres in *pts (n x 3, shape frame,
 * malloc'd) and the volume of one lattice cell in *cell_volume.
 */
size_t dem_shape_lattice(const dem_shape *s, double dp, double depth,
                         double **pts, double *cell_volume);

/** The lattice dem_shape_lattice lays: n[d] cells along each axis of the
 *  bounding box, of length step[d] (the nearest whole number of dp). */
void dem_shape_lattice_step(const dem_shape *s, double dp, int n[3],
                            double step[3]);

/** Build P(dim, R).  Errors (no sphere fits) name `path`. */
int dem_clump_build(const dem_shape *s, int dim, double sparsity,
                    const char *path, dem_clump *c, sd_error *err);
void dem_clump_free(dem_clump *c);

/** Mass properties of the union of the spheres (overlaps counted once),
 *  density rho: integrated over columns along z, exactly in z and by the
 *  midpoint rule across (columns of r/16). */
void dem_clump_union_mass(const dem_clump *c, double rho, dem_massprops *mp);

/** Mass properties of the exact shape. */
void dem_shape_mass(const dem_shape *s, double rho, dem_massprops *mp);

/**
 * Principal axes: I = R0 diag(Ip) R0^T with det R0 = +1 (GSL's symmetric
 * eigensolver).  A tensor that is diagonal to 1e-12 of its trace keeps the
 * shape's axes (R0 = identity), so that a cube's frame stays its own.
 */
void dem_principal(const double I[3][3], double Ip[3], double R0[3][3]);

#endif

/**
 * @file mesh.h
 * @brief Closed triangle meshes from STL files (ASCII or binary) for DEM
 * body shapes: reading, the closedness check, inside tests, distances and
 * exact mass properties.
 */
#ifndef SD_DEM_MESH_H
#define SD_DEM_MESH_H

#include <stddef.h>

#include "../../core/sd_error.h"

typedef struct dem_mesh {
  size_t ntri;
  double *v; /**< ntri * 9 coordinates: three corners per triangle */
  double lo[3], hi[3];
} dem_mesh;

/**
 * Read an STL file, scaled by `scale`.  The mesh must be closed and
 * consistently oriented (every edge shared by exactly two triangles, in
 * opposite directions) with no degenerate triangle; inward-facing meshes
 * are flipped.  Errors name `path` (the JSON path) and the file.
 */
int dem_mesh_read(const char *file, double scale, const char *path, dem_mesh *m,
                  sd_error *err);
void dem_mesh_free(dem_mesh *m);

/** Winding number of the mesh around p (1 inside, 0 outside). */
double dem_mesh_winding(const dem_mesh *m, const double p[3]);

/** Distance from p to the mesh surface. */
double dem_mesh_distance(const dem_mesh *m, const double p[3]);

/** Distance from p to the mesh surface, and the closest surface point c. */
double dem_mesh_closest(const dem_mesh *m, const double p[3], double c[3]);

/** Volume, centroid and second moments C_ab = int x_a x_b dV (about the
 *  origin) of the solid, exact (divergence theorem over tetrahedra). */
void dem_mesh_moments(const dem_mesh *m, double *vol, double c[3],
                      double C[3][3]);

#endif

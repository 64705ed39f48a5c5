/**
 * @file mesh.h
 * @brief Closed triangle meshes from STL files (ASCII or binary), for DEM
 * body shapes and fixed obstacles: reading, the closedness check, inside
 * tests, distances and exact mass properties.
 */
#ifndef SD_MESH_H
#define SD_MESH_H

#include <stddef.h>

#include "sd_error.h"

typedef struct sd_mesh {
  size_t ntri;
  double *v; /**< ntri * 9 coordinates: three corners per triangle */
  double lo[3], hi[3];
} sd_mesh;

/**
 * Read an STL file, scaled by `scale`.  The mesh must be closed and
 * consistently oriented (every edge shared by exactly two triangles, in
 * opposite directions) with no degenerate triangle; inward-facing meshes
 * are flipped.  Errors name `path` (the JSON path) and the file.
 */
int sd_mesh_read(const char *file, double scale, const char *path, sd_mesh *m,
                 sd_error *err);
void sd_mesh_free(sd_mesh *m);

/** Winding number of the mesh around p (1 inside, 0 outside). */
double sd_mesh_winding(const sd_mesh *m, const double p[3]);

/** Distance from p to the mesh surface. */
double sd_mesh_distance(const sd_mesh *m, const double p[3]);

/** Distance from p to the mesh surface, and the closest surface point c. */
double sd_mesh_closest(const sd_mesh *m, const double p[3], double c[3]);

/** Volume, centroid and second moments C_ab = int x_a x_b dV (about the
 *  origin) of the solid, exact (divergence theorem over tetrahedra). */
void sd_mesh_moments(const sd_mesh *m, double *vol, double c[3],
                     double C[3][3]);

#endif

/**
 * @file geometry.h
 * @brief Particle generators for the case's "particles" list: fluid boxes
 * on a lattice of spacing dp, tanks, box obstacles and mesh obstacles (a
 * closed STL surface: a pier, a building) made of layers of boundary
 * particles.  2D cases live in the x-z plane (y = 0).
 *
 * Placement: a fluid box [min, max] holds particles at min + (i + 1/2) dp.
 * A wall's surface is the region's face: tank layers lie outside the inner
 * box, obstacle layers inside the obstacle, their first layer dp/2 from the
 * face.  Wall lattices use the spacing along each axis that divides the
 * box exactly (within dp/(2n) of dp), so walls sit on the faces for any dp.
 * A mesh obstacle keeps the points of the lattice min + (i + 1/2) dp over
 * its bounding box that lie inside the surface less than `layers` dp from
 * it (for a box mesh, the box obstacle's particles); fluid boxes may
 * overlap one, and lose their points inside it or within dp/2 of it.
 */
#ifndef SD_GEOMETRY_H
#define SD_GEOMETRY_H

#include <stddef.h>
#include <stdint.h>

#include "sd_error.h"

struct cJSON;
struct sd_sim;

typedef enum sd_geom_type {
  SD_GEOM_FLUID_BOX,
  SD_GEOM_TANK,
  SD_GEOM_BOX_OBSTACLE,
  SD_GEOM_MESH_OBSTACLE,
} sd_geom_type;

struct sd_mesh;

typedef struct sd_geom {
  int type; /**< sd_geom_type, as a choice index */
  char name[256];
  double min[3], max[3];
  double velocity[3]; /**< fluid_box: initial velocity */
  int open_top;       /**< tank: no lid */
  int layers;         /**< walls: particle layers (0: enough for 2h) */
  char path[128];     /**< JSON path of this entry */
  char file[256];     /**< mesh_obstacle: the STL file, as the case names it */
  double scale;       /**< mesh_obstacle: factor on the file's coordinates */
  double offset[3];   /**< mesh_obstacle: added to them after the scale (m) */
  struct sd_mesh *mesh; /**< mesh_obstacle: the surface, placed; min and max
                             are its bounding box */
  size_t count;         /**< particles, once sd_geom_prepare has counted them
                             (mesh obstacles, fluid boxes a mesh carves) */
  int counted;          /**< count holds */
} sd_geom;

/** Read entry `obj` (at `path`) of the "particles" list (a mesh file
 *  relative to the case's folder); sd_geom_free releases it. */
int sd_geom_parse(const struct cJSON *obj, const char *path,
                  const struct sd_sim *sim, sd_geom *g, sd_error *err);
void sd_geom_free(sd_geom *g);

/** Count, once, the particles of the entries no closed form counts: mesh
 *  obstacles, and fluid boxes that overlap one (after sd_geom_check). */
void sd_geom_prepare(sd_geom *g, int n, const struct sd_sim *sim);

/** Check the list: non-empty regions, no overlaps, all inside the domain. */
int sd_geom_check(const sd_geom *g, int n, const struct sd_sim *sim,
                  sd_error *err);

/**
 * Generate the particles of one entry into sim->P (write = 1), or only
 * count them: in closed form, or as sd_geom_prepare counted them (write =
 * 0), or by visiting the lattice (write = 2, what sd_geom_prepare does).
 * Returns the number of particles.
 */
size_t sd_geom_generate(const sd_geom *g, struct sd_sim *sim, int write);

/** The wall layers entry g is laid with: its "layers", or 0: ceil(2h/dp). */
int sd_geom_layers(const sd_geom *g, const struct sd_sim *sim);

/**
 * The id of the first particle entry k of sim->geom made (0 <= k <=
 * ngeom): ids are given in generation order, entry after entry, so entry
 * k holds ids [sd_geom_first_id(k), sd_geom_first_id(k + 1)).
 */
int64_t sd_geom_first_id(struct sd_sim *sim, int k);

/**
 * The point of the surface of the box [lo, hi] nearest to p, into c.  For p
 * outside, the clamp of p to the box; for p inside, its projection on the
 * nearest face, or, when two or three faces are as near (within 1e-9 of
 * the box's size: the edges and corners of a lattice), on their edge or
 * corner, so that mirror images never hang on round-off and a symmetric
 * lattice gets symmetric mirrors.  In 2D (dim 2) the y axis is left as is.
 */
void sd_box_surface_point(const double lo[3], const double hi[3], int dim,
                          const double p[3], double c[3]);

/**
 * For boundary particle p of wall entry g: the vector from p to its ghost
 * node, its mirror image through the wall's surface, 2 (c - p) with c the
 * surface point nearest p: sd_box_surface_point() for tanks and box
 * obstacles (the region's faces, see above), the mesh's for a mesh
 * obstacle.  Fluid boxes: zero.
 */
void sd_geom_ghost(const sd_geom *g, int dim, const double p[3], double off[3]);

/**
 * Whether point p lies where the fluid could go but none was placed at the
 * start: inside one of the tanks of the n entries g, if there are any
 * (above its top too when it has none), and outside every box obstacle,
 * mesh obstacle and fluid box.  In 2D (dim 2) the y axis is left out.
 */
int sd_geom_unfilled(const sd_geom *g, int n, int dim, const double p[3]);

#endif

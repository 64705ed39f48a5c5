/**
 * @file geometry.h
 * @brief Particle generators for the case's "particles" list: fluid boxes
 * on a lattice of spacing dp, tanks and box obstacles made of layers of
 * boundary particles.  2D cases live in the x-z plane (y = 0).
 *
 * Placement: a fluid box [min, max] holds particles at min + (i + 1/2) dp.
 * A wall's surface is the region's face: tank layers lie outside the inner
 * box, obstacle layers inside the obstacle, their first layer dp/2 from the
 * face.  Wall lattices use the spacing along each axis that divides the
 * box exactly (within dp/(2n) of dp), so walls sit on the faces for any dp.
 */
#ifndef SD_GEOMETRY_H
#define SD_GEOMETRY_H

#include <stddef.h>

#include "sd_error.h"

struct cJSON;
struct sd_sim;

typedef enum sd_geom_type {
  SD_GEOM_FLUID_BOX,
  SD_GEOM_TANK,
  SD_GEOM_BOX_OBSTACLE,
} sd_geom_type;

typedef struct sd_geom {
  int type; /**< sd_geom_type, as a choice index */
  char name[256];
  double min[3], max[3];
  double velocity[3]; /**< fluid_box: initial velocity */
  int open_top;       /**< tank: no lid */
  int layers;         /**< walls: particle layers (0: enough for 2h) */
  char path[128];     /**< JSON path of this entry */
} sd_geom;

/** Read entry `obj` (at `path`) of the "particles" list. */
int sd_geom_parse(const struct cJSON *obj, const char *path, int dim,
                  sd_geom *g, sd_error *err);

/** Check the list: non-empty regions, no overlaps, all inside the domain. */
int sd_geom_check(const sd_geom *g, int n, const struct sd_sim *sim,
                  sd_error *err);

/**
 * Generate the particles of one entry into sim->P (write = 1), or only
 * count them, in closed form (write = 0).  Returns the number of particles.
 */
size_t sd_geom_generate(const sd_geom *g, struct sd_sim *sim, int write);

#endif

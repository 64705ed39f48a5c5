/**
 * @file dem.h
 * @brief State shared by the DEM stage's files (dem_bodies.c: case,
 * sub-stepping; dem_contact.c: contact search and forces).  Not a public
 * interface: other stages see bodies only through sim->bodies.
 */
#ifndef SD_DEM_H
#define SD_DEM_H

#include <stdint.h>
#include <stdio.h>

#include "../../core/bodies.h"
#include "../../core/options.h"
#include "../../core/stage.h"
#include "hertz_mindlin.h"

#define DEM_MAX_MATERIALS 32
#define DEM_NAME_MAX 64

/** A wall: its geometry (bodies.h, copied into sim->bodies.walls for
 *  other stages) and its material. */
typedef struct dem_wall {
  sd_wall g;
  int mat;
  char label[128]; /**< JSON path and face, for messages */
} dem_wall;

/** DEM data of one body (sim->bodies.b[i] holds its pose, velocity and
 *  surface spheres: pt0, npts, pt_radius). */
typedef struct dem_body {
  int mat;
  double Ib[3];        /**< principal moments (kg m^2) */
  double rbound;       /**< max |sphere centre - com| + r */
  double L[3];         /**< angular momentum, world (kg m^2/s) */
  double F[3], T[3];   /**< contact force and torque of the last evaluation */
  double lo[3], hi[3]; /**< world bounding box of its spheres */
} dem_body;

/** One open contact's tangential spring, keyed by its two members. */
typedef struct dem_spring {
  uint64_t key; /**< 0: empty slot */
  double xi[3];
} dem_spring;

typedef struct dem_history {
  size_t cap, n; /**< power of two; entries in use */
  dem_spring *e;
} dem_history;

/** A pair of surface spheres (global indices ka < kb of bodies i < j), or
 *  a sphere k of body i and wall w, that may touch before the list is
 *  made again (the broad phase, dem_contact.c). */
typedef struct dem_cand {
  uint32_t i, j, ka, kb;
} dem_cand;
typedef struct dem_wcand {
  uint32_t i, k;
  int w;
} dem_wcand;

typedef struct dem_state {
  /* Options (dem.bodies's table). */
  double steps_per_contact;
  double v_ref;
  int contact_log;
  char energy_probe[SD_OPT_STR_MAX];

  /* Materials. */
  int nmat;
  char mat_name[DEM_MAX_MATERIALS][DEM_NAME_MAX];
  hm_material mat[DEM_MAX_MATERIALS];
  double mat_density[DEM_MAX_MATERIALS];

  /* Bodies; their surface spheres are sim->bodies' points (body frame
   * pts, world pts_world). */
  size_t nb;
  dem_body *b;

  int nw;
  dem_wall *w;

  /* Boundary particles for the fluid (only when a coupling stage asks):
   * their offset in the body frame is the field f_offset, the vector to
   * their ghost node (the mirror through the surface, for mDBC) the field
   * f_ghost, also in the body frame.  bp (offsets), bg (ghost vectors)
   * and bm (masses) hold them while the bodies are built. */
  int f_offset, f_ghost;
  double *bp, *bg, *bm;
  int32_t *bp_body;
  size_t nbp;

  dem_history hist,
      next;         /**< springs of the last evaluation, the one being built */
  double th1;       /**< min Hertz contact time at a closing speed of 1 m/s */
  int primed;       /**< forces of the current pose are known */
  double e_elastic; /**< energy stored in the open contacts (J) */
  int energy_col;
  FILE *log;
  size_t n_substeps; /**< sub-steps taken so far (summary) */

  /* Broad phase (derived state, not checkpointed: rebuilt on demand). */
  double skin;    /**< search margin beyond contact (m) */
  double *moved;  /**< per body: bound on any of its spheres' travel
                       since the lists were made (m) */
  int lists_ok;   /**< 0: make the lists at the next evaluation */
  dem_cand *cand; /**< sphere pairs, sorted by (i, j, ka, kb) */
  size_t ncand, cap_cand;
  dem_wcand *wcand; /**< spheres near walls, by (i, w, k) */
  size_t nwcand, cap_wcand;
  uint32_t *active; /**< the spheres the lists name (body, sphere), by
                         sphere: the only ones a sub-step places */
  size_t nactive, cap_active;
  size_t n_builds; /**< times the lists were made (log) */
} dem_state;

/**
 * Read the case's "materials", "walls" and "bodies" (dem_case.c): fill
 * sim->bodies and D's bodies, spheres and walls, remove the fluid inside
 * the bodies and, when D->f_offset >= 0, add their boundary particles
 * (placed afterwards by the stage).  Errors name the JSON path.
 */
int dem_read_case(dem_state *D, struct sd_sim *sim, sd_error *err);

/**
 * The start as the case lays it out, checked once the spheres are placed
 * (dem_place): no body outside the domain, none overlapping a wall or
 * another body by more than START_OVERLAP of its sphere radius (a contact
 * at rest overlaps by micrometres; more is a body placed into the wall,
 * which the contact would fire out at the first step); a warning where
 * bodies share the case with fluid but no stage couples them.  Errors
 * name the JSON paths and the move that clears them.
 */
int dem_check_start(const dem_state *D, const struct sd_sim *sim,
                    sd_error *err);

/** The case sections dem.bodies reads, documented with it. */
extern const sd_stage_section dem_sections[];

/** Place every body's spheres from its pose (sw, and the bounding boxes). */
void dem_place(dem_state *D, const struct sd_sim *sim);

/** Place the spheres a sub-step needs: all of them (dem_place) when the
 *  lists are to be made again, else only those the lists name. */
void dem_place_substep(dem_state *D, const struct sd_sim *sim);

/**
 * Contact forces at the current pose and velocities into dem_body F and T:
 * sphere-sphere between different bodies, sphere-wall.  Each open
 * contact's spring grows by v_t * h (h = 0: evaluate only).  Writes the
 * contact log when asked (time t).
 */
void dem_contacts(dem_state *D, struct sd_sim *sim, double h, double t);

/** Add a sub-step's travel bound h (|V| + |w| rbound) to each body's
 *  `moved` (after the drift): the lists are made again once two bodies
 *  together may have closed the skin. */
void dem_moved(dem_state *D, const struct sd_sim *sim, double h);

/** Free the broad phase's lists. */
void dem_lists_free(dem_state *D);

/** Free the history tables. */
void dem_history_free(dem_history *h);
/** Spring of key in h, or NULL. */
dem_spring *dem_history_find(const dem_history *h, uint64_t key);
/** Insert key into h (which has room), returns the new entry (xi = 0). */
dem_spring *dem_history_insert(dem_history *h, uint64_t key);
/** Make h empty with room for at least n entries at load <= 1/2. */
void dem_history_reset(dem_history *h, size_t n);

#endif

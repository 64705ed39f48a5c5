/**
 * @file particles.h
 * @brief The particle store: a structure of arrays with named fields.
 *
 * Every per-particle quantity lives in a field: one contiguous array per
 * component (x, y, z are three arrays).  The core creates the fields every
 * scene needs (sd_core_field); stages register their own by name at init.
 * The store owns every field: it grows them, reorders them after the cell
 * sort, compacts them when particles are removed, and checkpoints them.  A
 * stage must therefore keep no per-particle data outside a field: after the
 * next sort its own array would be in the wrong order.
 */
#ifndef SD_PARTICLES_H
#define SD_PARTICLES_H

#include <stddef.h>
#include <stdint.h>

#define SD_MAX_FIELDS 48
#define SD_FIELD_NAME_MAX 32

typedef enum sd_dtype { SD_F64, SD_F32, SD_I64, SD_I32, SD_I8 } sd_dtype;

/** Field flags. */
enum {
  SD_FIELD_CHECKPOINT =
      1u << 0, /**< saved in checkpoints (state, not scratch) */
  /** Not carried through a sort: its owner writes every element after each
   * sort before anything reads it (values computed afresh in each force
   * evaluation).  The sort leaves such a field's contents stale. */
  SD_FIELD_SCRATCH = 1u << 1,
};

/** Particle kinds (stored in the int8 field "kind"). */
enum sd_kind { SD_KIND_FLUID = 0, SD_KIND_WALL = 1, SD_KIND_BODY = 2 };

/** Fields that exist in every store, at these indices. */
enum sd_core_field {
  SD_POS = 0, /**< position (m), double[3] */
  SD_VEL,     /**< velocity (m/s), double[3] */
  SD_ACC,     /**< acceleration (m/s^2), double[3]: rates are summed here */
  SD_RHO,     /**< density (kg/m^3) */
  SD_DRHO,    /**< density rate (kg/m^3/s) */
  SD_PRESS,   /**< pressure (Pa) */
  SD_MASS,    /**< mass (kg) */
  SD_KINDF,   /**< particle kind, int8 (enum sd_kind) */
  SD_BODY,    /**< body id, int32 (-1: none) */
  SD_ID,      /**< id given at creation, int64: stable across sorts */
  SD_NCORE
};

typedef struct sd_field {
  char name[SD_FIELD_NAME_MAX];
  sd_dtype type;
  int ncomp;      /**< 1 or 3 */
  unsigned flags; /**< SD_FIELD_* */
  void *comp[3];  /**< one array per component, each of cap elements */
} sd_field;

typedef struct sd_particles {
  size_t n;   /**< particles in use */
  size_t cap; /**< allocated per array */
  int nfields;
  sd_field field[SD_MAX_FIELDS];
  void *scratch; /**< cap * 8 bytes, for reordering */
} sd_particles;

size_t sd_dtype_size(sd_dtype t);
const char *sd_dtype_name(sd_dtype t);

/** Create an empty store with the core fields. */
void sd_particles_init(sd_particles *p);
void sd_particles_free(sd_particles *p);

/**
 * Register a field (or find it if it exists with the same type and
 * components).  New elements are zero.  Returns its index, or -1 when the
 * name exists with another type or the table is full.
 */
int sd_particles_add_field(sd_particles *p, const char *name, sd_dtype type,
                           int ncomp, unsigned flags);
/** Index of a field by name, or -1. */
int sd_particles_find(const sd_particles *p, const char *name);

/** Set the particle count, growing every field; new elements are zero. */
void sd_particles_resize(sd_particles *p, size_t n);

/** Reorder all fields but the SD_FIELD_SCRATCH ones: new element i is old
 * element perm[i].  An 8-byte field's array is traded for the scratch
 * buffer, not copied back, so its address changes: take field pointers
 * after a sort, never keep them. */
void sd_particles_permute(sd_particles *p, const size_t *perm);

/** Keep only the particles with keep[i] != 0 (order preserved); returns n. */
size_t sd_particles_compact(sd_particles *p, const unsigned char *keep);

/** Make dst a copy of what a checkpoint keeps of src (the guard's last
 *  good state): the same fields, in the same order, with storage and
 *  values for the SD_FIELD_CHECKPOINT ones only (the others' comp[] are
 *  NULL: scratch and values recomputed each step need no second copy). */
void sd_particles_copy_kept(sd_particles *dst, const sd_particles *src);

/** Bytes per particle over the fields registered so far that carry all
 *  of `flags` (0: every field; SD_FIELD_CHECKPOINT: what a checkpoint and
 *  the guard's good copy keep). */
size_t sd_particles_bytes_per_particle(const sd_particles *p, unsigned flags);

static inline double *sd_f64(const sd_particles *p, int f, int c) {
  return (double *)p->field[f].comp[c];
}
static inline float *sd_f32(const sd_particles *p, int f, int c) {
  return (float *)p->field[f].comp[c];
}
static inline int32_t *sd_i32(const sd_particles *p, int f) {
  return (int32_t *)p->field[f].comp[0];
}
static inline int64_t *sd_i64(const sd_particles *p, int f) {
  return (int64_t *)p->field[f].comp[0];
}
static inline int8_t *sd_i8(const sd_particles *p, int f) {
  return (int8_t *)p->field[f].comp[0];
}

#endif

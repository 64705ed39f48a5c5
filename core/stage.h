/**
 * @file stage.h
 * @brief The stage interface: everything physical or written to disk is a
 * stage, a const struct of function pointers registered by name.
 *
 * Life cycle (the core guarantees this order):
 *  1. The core allocates priv_size zeroed bytes and writes the defaults of
 *     `options`, then the case's keys, into them (options.h).
 *  2. init(sim, priv, err) runs once, after every stage's options are read
 *     and the particles exist.  It may register fields
 *     (sd_particles_add_field), ask for a neighbour radius
 *     (sd_sim_need_radius) and register probe columns.  On failure it fills
 *     err and returns its code; uninit still runs.
 *  3. run(sim, priv) runs in its phase (rates: at each force evaluation of
 *     the integrator, after the cell sort; after_step: once per step;
 *     output: on its schedule, also at t = 0 and at the end).  It works on
 *     whole arrays, reports time-step limits with sd_sim_limit_dt and
 *     returns SD_OK or an error code (with sd_sim_fail).
 *  4. uninit(sim, priv) runs once at the end, also after a failed init.
 *     The core frees priv.
 *
 * Versioning: `version` comes first and fields are only ever appended; a
 * stage built against an older header keeps working, and the core checks
 * `version` before it reads a field newer than that.
 */
#ifndef SD_STAGE_H
#define SD_STAGE_H

#include <stddef.h>

#include "options.h"
#include "sd_error.h"

struct sd_sim;

#define SD_STAGE_V1 1
/** V2 appends the state hooks (state_size, save, load). */
#define SD_STAGE_V2 2

/** Phases of a step, in the order the core runs them. */
typedef enum sd_phase {
  SD_PHASE_RATES = 0,  /**< accelerations and density rates */
  SD_PHASE_AFTER_STEP, /**< filters, corrections, checks after each step */
  SD_PHASE_OUTPUT,     /**< probes and writers, on a sim-time schedule */
  SD_NPHASES
} sd_phase;

/** sd_stage.flags */
enum {
  SD_STAGE_PROBE = 1u << 0,          /**< computes a probe column named by the
                                          instance name (output phase) */
  SD_STAGE_BODIES = 1u << 1,         /**< reads the case's "bodies" (and
                                          "materials", "walls") and fills
                                          sim->bodies; a case with bodies needs one */
  SD_STAGE_BODY_PARTICLES = 1u << 2, /**< needs the bodies' boundary
                                          particles (kind SD_KIND_BODY) in
                                          the store: the body stage makes
                                          them */
  SD_STAGE_COUPLING = 1u << 3,       /**< puts the fluid's load on the bodies
                                          (and theirs on the fluid): a case
                                          with fluid and bodies wants one */
};

/** A top-level section of the case a stage reads itself (V2): documented
 *  with the stage by `sphdem plugins`. */
typedef struct sd_stage_section {
  const char *key;          /**< top-level key, e.g. "bodies" */
  const char *form;         /**< how the entries sit: "list" or "map" */
  const char *help;         /**< one line */
  const sd_option *options; /**< the keys of one entry */
} sd_stage_section;

typedef struct sd_stage {
  int version;              /**< SD_STAGE_V1 */
  const char *name;         /**< "group.name", lowercase, stable */
  const char *description;  /**< one line: what and from where (eq., paper) */
  const sd_option *options; /**< NULL-key terminated, or NULL */
  size_t priv_size;         /**< bytes of private state, options included */
  unsigned phases;          /**< bit (1u << phase) for each allowed phase */
  unsigned flags;
  int (*init)(struct sd_sim *sim, void *priv, sd_error *err);
  int (*run)(struct sd_sim *sim, void *priv);
  void (*uninit)(struct sd_sim *sim, void *priv);
  /* ---- SD_STAGE_V2 ---- */
  /**
   * State that is not per particle and not in sim->bodies (DEM contact
   * history, ...), so that a restart continues bit for bit.  state_size
   * gives the number of doubles save() writes; load() gets them back after
   * init on a restart and returns SD_OK or SD_ERR_INPUT.  All three NULL:
   * the stage keeps no such state.
   */
  size_t (*state_size)(const struct sd_sim *sim, const void *priv);
  void (*save)(const struct sd_sim *sim, const void *priv, double *out);
  int (*load)(struct sd_sim *sim, void *priv, const double *in, size_t n);
  /** Case sections this stage reads (NULL-key terminated, or NULL). */
  const sd_stage_section *sections;
} sd_stage;

/**
 * The integrator advances the state by one step: it calls
 * sd_sim_eval_rates() for each force evaluation it needs, picks the step
 * with sd_sim_choose_dt() after the first one (sim->dt).  The core then
 * advances sim->t, landing exactly on output and end times.
 */
typedef struct sd_integrator {
  int version; /**< SD_STAGE_V1 */
  const char *name;
  const char *description;
  const sd_option *options;
  size_t priv_size;
  int (*init)(struct sd_sim *sim, void *priv, sd_error *err);
  int (*step)(struct sd_sim *sim, void *priv);
  void (*uninit)(struct sd_sim *sim, void *priv);
} sd_integrator;

/** What a plugin shared object exports under the symbol "sd_plugin". */
typedef struct sd_plugin_table {
  int version;                             /**< SD_STAGE_V1 */
  const sd_stage *const *stages;           /**< NULL-terminated */
  const sd_integrator *const *integrators; /**< NULL-terminated or NULL */
} sd_plugin_table;

/** 1 when the stage has the V2 state hooks (save/restore in checkpoints). */
static inline int sd_stage_has_state(const sd_stage *st) {
  return st->version >= SD_STAGE_V2 && st->state_size && st->save && st->load;
}

/** The built-in stages and integrators (generated list, NULL-terminated). */
extern const sd_stage *const sd_builtin_stages[];
extern const sd_integrator *const sd_builtin_integrators[];

/** Search loaded plugins (newest first) then the built-ins. */
const sd_stage *sd_stage_find(const char *name);
const sd_integrator *sd_integrator_find(const char *name);

/**
 * dlopen a shared object exporting `sd_plugin`; its stages are then found
 * by name.  Returns SD_OK or SD_ERR_INPUT (message names `path`).
 */
int sd_plugin_load(const char *file, const char *json_path, sd_error *err);
/** Unload all plugins (at exit). */
void sd_plugins_unload(void);

/** Call f for every known stage, plugins first, in list order. */
void sd_stage_foreach(void (*f)(const sd_stage *, void *), void *ctx);
void sd_integrator_foreach(void (*f)(const sd_integrator *, void *), void *ctx);

#endif

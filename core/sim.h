/**
 * @file sim.h
 * @brief The simulation: scene constants, particle store, cell grid,
 * bodies, clock and the stage pipeline; and the core services stages call.
 */
#ifndef SD_SIM_H
#define SD_SIM_H

#include <stddef.h>

#include "bodies.h"
#include "geometry.h"
#include "grid.h"
#include "kernel.h"
#include "particles.h"
#include "stage.h"

struct cJSON;

/** One stage in the pipeline: the stage, its private block and schedule. */
typedef struct sd_instance {
  const sd_stage *stage;
  void *priv;
  char label[96]; /**< "stage@name" or "stage" */
  char name[64];  /**< the case's "name" (probe column), or "" */
  char path[128]; /**< JSON path, for messages */
  double every;   /**< output phase: interval in sim time (s) */
  long next_k;    /**< output phase: next output is at next_k * every */
  int inited;
  double wall_s; /**< wall time in run() during this run (s), summary.json */
  long calls;    /**< run() calls during this run */
} sd_instance;

#define SD_MAX_PROBES 128

typedef struct sd_sim {
  /* Scene (read from the case, constant during a run). */
  int dim;           /**< 2 (x-z plane) or 3 */
  double dp;         /**< particle spacing (m) */
  double h;          /**< smoothing length (m) */
  double rho0;       /**< reference density (kg/m^3) */
  double c0;         /**< numerical speed of sound (m/s) */
  double gamma;      /**< Tait exponent */
  double B;          /**< Tait stiffness rho0 c0^2 / gamma (Pa) */
  double h_swl;      /**< height of the initial fluid column (m) */
  double gravity[3]; /**< m/s^2 */
  sd_kernel kernel;  /**< physics.kernel at h: the one kernel of every pair
                          sum (stages have no kernel of their own) */
  double domain_min[3], domain_max[3];
  char name[128];

  /* Clock. */
  double t, t_end;
  double dt; /**< the step being taken (s) */
  double dt_max, dt_min;
  long step;
  double dt_limit;    /**< min of the limits reported this step */
  char dt_reason[32]; /**< which limit set dt_limit */
  char dt_reason_used[32];

  /* State. */
  sd_particles P;
  sd_grid grid;
  double radius;      /**< neighbour radius asked by stages (0: none) */
  int grid_fresh;     /**< 1 while no particle moved since the last sort */
  double sort_wall_s; /**< wall time in the cell sort during this run (s) */
  sd_bodies bodies;
  size_t n_lost;       /**< fluid removed by the guard: out of the domain,
                             too fast or too thin (run.c guard_check) */
  size_t n_lost_by[3]; /**< n_lost by cause: out of the domain, faster
                            than guard.max_mach c0, at or below
                            guard.min_density_ratio rho0 */
  /** Bit 1u << kind, set at init by a stage that writes the density of
   *  every boundary particle of that kind itself at each rates evaluation
   *  (boundary.mdbc or boundary.dry_walls on walls): the pair loop then
   *  skips their continuity sum, which that stage would overwrite.  Set
   *  through sd_sim_claim_density, which records the owner. */
  unsigned density_by_stage;
  const void
      *density_owner[3]; /**< priv of the stage holding each kind's bit */

  /* Pipeline. */
  const sd_integrator *integrator;
  void *integrator_priv;
  sd_instance *pipe[SD_NPHASES];
  int npipe[SD_NPHASES];

  /* Probe columns (probes.csv): names and the latest values. */
  int nprobes;
  char probe_name[SD_MAX_PROBES][64];
  double probe_value[SD_MAX_PROBES];

  /* Geometry of the case (particles are generated from it). */
  sd_geom *geom;
  int ngeom;
  size_t n_planned; /**< particles the geometry will make */

  /* Guard against unphysical states (exit status 3). */
  int guard_check_every;    /**< steps between checks */
  int guard_good_every;     /**< steps between in-memory good copies */
  double guard_max_lost;    /**< fraction of fluid allowed to leave */
  double guard_max_mach;    /**< fluid faster than this times c0 is
                                 removed as lost (0: no bound) */
  double guard_min_density; /**< fluid at or below this times rho0 is
                                 removed as lost */
  sd_particles good;        /**< last state that passed the check */
  sd_body *good_bodies;     /**< the bodies of that state */
  double good_t;
  long good_step;

  /* Run. */
  int restarted;      /**< 1 when continued from a checkpoint */
  double t_start;     /**< simulated time this run started from (s) */
  double wall_before; /**< wall time of the runs up to the checkpoint this
                           one restarted from (s); -1: not recorded */
  double wall_start;  /**< monotonic clock at this run's start (s) */
  char out_dir[1024];
  int threads;
  sd_error err;            /**< first failure of a stage during the run */
  struct cJSON *case_json; /**< the resolved case (after --set) */
  char case_path[1024];
} sd_sim;

/** Ask for a neighbour search of at least this radius (init only). */
void sd_sim_need_radius(sd_sim *sim, double r);

/** Report a time-step limit from a stage's run (thread-unsafe: call once
 *  per run, after the stage's own reduction). */
void sd_sim_limit_dt(sd_sim *sim, double dt, const char *reason);

/** Register a probe column; returns its index or -1 (table full / dup). */
int sd_sim_add_probe(sd_sim *sim, const char *name);

/** For probe stages at init: the column named by the instance's "name".
 *  Returns it, or -1 with err set (name used twice, table full). */
int sd_sim_probe_column(sd_sim *sim, const void *priv, sd_error *err);

/** The case's "name" of the instance owning priv ("" if none). */
const char *sd_sim_instance_name(const sd_sim *sim, const void *priv);

/** How many stages in the pipeline carry `flag` (SD_STAGE_*); the last of
 *  them in *last when last is not NULL and there is one. */
int sd_sim_count_flag(const sd_sim *sim, unsigned flag,
                      const sd_instance **last);

/** The JSON path of the instance owning priv, e.g. "pipeline.rates[1]"
 *  ("" if none), for messages. */
const char *sd_sim_instance_path(const sd_sim *sim, const void *priv);

/** Position in pipeline.rates of the instance owning priv (name NULL) or
 *  of the first stage called name; -1 if absent.  For stages at init that
 *  must run before or after another. */
int sd_sim_rates_index(const sd_sim *sim, const char *name, const void *priv);

/** SD_OK if the instance owning priv comes before (before = 1) or after
 *  (before = 0) the first stage called other in pipeline.rates, and other
 *  is there; else an SD_ERR_INPUT error "PATH: STAGE must come before|after
 *  OTHER in pipeline.rates (WHY)". */
int sd_sim_rates_order(const sd_sim *sim, const void *priv, const char *other,
                       int before, const char *why, sd_error *err);

/** The instance owning priv takes the density of every particle of kind
 *  (SD_KIND_WALL or SD_KIND_BODY) at each rates evaluation (sets its bit of
 *  density_by_stage).  SD_ERR_INPUT if another stage holds it already: two
 *  stages writing one density would have the later silently undo the
 *  earlier; the message names both. */
int sd_sim_claim_density(sd_sim *sim, const void *priv, int kind,
                         sd_error *err);

/** Record a failure during run(); returns code. */
int sd_sim_fail(sd_sim *sim, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/**
 * One force evaluation: zero accelerations and density rates, re-sort the
 * cells if any stage asked for neighbours, run the rates pipeline.
 */
int sd_sim_eval_rates(sd_sim *sim);

/** Sort the cells unless no particle moved since the last sort (stages
 *  that need neighbours outside the rates phase: filters, probes).  No-op
 *  when no stage asked for a radius. */
int sd_sim_sort(sd_sim *sim);

/** Wall time of all stage calls in this run (s). */
double sd_sim_stage_wall(const sd_sim *sim);
/** Wall time from the run's first start to now, across restarts (s); -1
 *  when a checkpoint on the way did not record it. */
double sd_sim_wall_total(const sd_sim *sim);

/** Number of particles of each kind (fluid, wall, body). */
void sd_sim_count_kinds(const sd_sim *sim, size_t count[3]);

#endif

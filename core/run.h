/**
 * @file run.h
 * @brief The time loop: steps, output schedule, guard, checkpoints,
 * progress line and signals.
 */
#ifndef SD_RUN_H
#define SD_RUN_H

#include "sim.h"

typedef struct sd_run_opts {
  double checkpoint_every; /**< wall seconds between checkpoints (0: off) */
  long max_steps;          /**< stop after this many steps, checkpointed */
  int progress;            /**< 1: a progress line on stderr if a terminal */
} sd_run_opts;

/** Outcome of a run, for summary.json. */
typedef struct sd_run_result {
  const char *status;  /**< "done", "interrupted", "stopped", "unphysical",
                            "failed"; "running" in the summary written at
                            the start */
  double wall_s;       /**< this invocation's wall time (s) */
  double wall_s_total; /**< from the first start, across restarts (s); -1
                            after a checkpoint that did not record it */
  long steps;          /**< steps taken by this invocation */
  double dt_min_used, dt_max_used;
} sd_run_result;

/** Run from sim->t to sim->t_end.  Returns the exit status. */
int sd_sim_run(sd_sim *sim, const sd_run_opts *o, sd_run_result *res,
               sd_error *err);

/** Choose this step's dt from the limits reported so far (integrators). */
double sd_sim_choose_dt(sd_sim *sim);

/** Run the output pipeline for instances that are due (force: all). */
int sd_sim_run_outputs(sd_sim *sim, int force);

/**
 * For `sphdem check`'s cost estimate: two steps to warm the caches and
 * threads, then up to n more (the integrator and the after-step phase, no
 * outputs, the clock advanced) or as many as max_wall seconds allow.
 * Returns the mean wall time of a timed step (s), negative if a step
 * failed (sim->err says why).  The state is left wherever they took it.
 */
double sd_sim_time_steps(sd_sim *sim, int n, double max_wall);

/**
 * The progress line's text for a terminal `cols` characters wide: the
 * clock, the share done, the time left, the rate, the step and the dt, in
 * that order, cut at whole fields so that it fits in cols - 1 (the cursor
 * stays on the line).  Writes at most n bytes to buf; returns its length.
 */
int sd_run_progress_text(double t, double t_end, double frac, double eta_s,
                         double steps_per_s, long step, double dt,
                         const char *why, int cols, char *buf, size_t n);

#endif

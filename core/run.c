/** @file run.c  The time loop and the core services stages call. */
#include "run.h"

#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

#include "checkpoint.h"

/* ---- Services for stages (sim.h) ---- */

void sd_sim_need_radius(sd_sim *sim, double r) {
  if (r > sim->radius)
    sim->radius = r;
}

void sd_sim_limit_dt(sd_sim *sim, double dt, const char *reason) {
  if (dt < sim->dt_limit) {
    sim->dt_limit = dt;
    snprintf(sim->dt_reason, sizeof sim->dt_reason, "%s", reason);
  }
}

int sd_sim_add_probe(sd_sim *sim, const char *name) {
  for (int k = 0; k < sim->nprobes; k++)
    if (strcmp(sim->probe_name[k], name) == 0)
      return -1;
  if (sim->nprobes == SD_MAX_PROBES)
    return -1;
  snprintf(sim->probe_name[sim->nprobes], sizeof sim->probe_name[0], "%s",
           name);
  sim->probe_value[sim->nprobes] = NAN;
  return sim->nprobes++;
}

int sd_sim_probe_column(sd_sim *sim, const void *priv, sd_error *err) {
  const char *name = sd_sim_instance_name(sim, priv);
  int col = sd_sim_add_probe(sim, name);
  if (col < 0)
    sd_error_set(err, SD_ERR_INPUT,
                 "probe name \"%s\" is used twice (or more than %d probes)",
                 name, SD_MAX_PROBES);
  return col;
}

static const sd_instance *instance_of(const sd_sim *sim, const void *priv) {
  for (int p = 0; p < SD_NPHASES; p++)
    for (int k = 0; k < sim->npipe[p]; k++)
      if (sim->pipe[p][k].priv == priv)
        return &sim->pipe[p][k];
  return NULL;
}

int sd_sim_count_flag(const sd_sim *sim, unsigned flag,
                      const sd_instance **last) {
  int n = 0;
  for (int p = 0; p < SD_NPHASES; p++)
    for (int k = 0; k < sim->npipe[p]; k++)
      if (sim->pipe[p][k].stage->flags & flag) {
        n++;
        if (last)
          *last = &sim->pipe[p][k];
      }
  return n;
}

const char *sd_sim_instance_name(const sd_sim *sim, const void *priv) {
  const sd_instance *in = instance_of(sim, priv);
  return in ? in->name : "";
}

const char *sd_sim_instance_path(const sd_sim *sim, const void *priv) {
  const sd_instance *in = instance_of(sim, priv);
  return in ? in->path : "";
}

int sd_sim_rates_index(const sd_sim *sim, const char *name, const void *priv) {
  for (int k = 0; k < sim->npipe[SD_PHASE_RATES]; k++) {
    const sd_instance *in = &sim->pipe[SD_PHASE_RATES][k];
    if (name ? strcmp(in->stage->name, name) == 0 : in->priv == priv)
      return k;
  }
  return -1;
}

int sd_sim_rates_order(const sd_sim *sim, const void *priv, const char *other,
                       int before, const char *why, sd_error *err) {
  const int me = sd_sim_rates_index(sim, NULL, priv),
            it = sd_sim_rates_index(sim, other, priv);
  if (it >= 0 && me >= 0 && (before ? me < it : me > it))
    return SD_OK;
  const sd_instance *in = me >= 0 ? &sim->pipe[SD_PHASE_RATES][me] : NULL;
  return sd_error_set(err, SD_ERR_INPUT,
                      "%s: %s must come %s %s in pipeline.rates (%s)",
                      in ? in->path : "", in ? in->stage->name : "?",
                      before ? "before" : "after", other, why);
}

int sd_sim_claim_density(sd_sim *sim, const void *priv, int kind,
                         sd_error *err) {
  const unsigned bit = 1u << kind;
  if (sim->density_by_stage & bit) {
    const void *owner = sim->density_owner[kind];
    const sd_instance *me = instance_of(sim, priv),
                      *it = owner ? instance_of(sim, owner) : NULL;
    return sd_error_set(
        err, SD_ERR_INPUT,
        "%s: %s would set the %s particles' density, which %s (%s) sets "
        "already: keep one of the two",
        me ? me->path : "", me ? me->stage->name : "?",
        kind == SD_KIND_WALL ? "wall" : "body", it ? it->path : "?",
        it ? it->stage->name : "?");
  }
  sim->density_by_stage |= bit;
  sim->density_owner[kind] = priv;
  return SD_OK;
}

int sd_sim_fail(sd_sim *sim, int code, const char *fmt, ...) {
  if (sim->err.code)
    return sim->err.code;
  va_list ap;
  va_start(ap, fmt);
  char msg[sizeof sim->err.msg];
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  return sd_error_set(&sim->err, code, "%s", msg);
}

double sd_sim_stage_wall(const sd_sim *sim) {
  double w = 0;
  for (int p = 0; p < SD_NPHASES; p++)
    for (int k = 0; k < sim->npipe[p]; k++)
      w += sim->pipe[p][k].wall_s;
  return w;
}

void sd_sim_count_kinds(const sd_sim *sim, size_t count[3]) {
  size_t a = 0, b = 0, c = 0;
  const int8_t *restrict kind = sd_i8(&sim->P, SD_KINDF);
#pragma omp parallel for reduction(+ : a, b, c)
  for (size_t i = 0; i < sim->P.n; i++) {
    a += kind[i] == SD_KIND_FLUID;
    b += kind[i] == SD_KIND_WALL;
    c += kind[i] == SD_KIND_BODY;
  }
  count[0] = a;
  count[1] = b;
  count[2] = c;
}

static double wall_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double sd_sim_wall_total(const sd_sim *sim) {
  if (sim->wall_before < 0)
    return -1;
  return sim->wall_before + wall_now() - sim->wall_start;
}

/* Every stage call goes through here: its wall time and count end up in
 * summary.json, so a user sees where a run spends its time (two clock
 * reads per call, next to calls that take micro- to milliseconds). */
static int run_instance(sd_sim *sim, sd_instance *in) {
  const double t0 = wall_now();
  const int rc = in->stage->run(sim, in->priv);
  in->wall_s += wall_now() - t0;
  in->calls++;
  return rc;
}

static int sort_now(sd_sim *sim) {
  const double t0 = wall_now();
  sim->grid_fresh = 0;
  if (sim->radius > 0 &&
      sd_grid_build(&sim->grid, &sim->P, sim->radius, SD_GRID_REACH) != 0)
    return sd_sim_fail(sim, SD_ERR_UNPHYSICAL,
                       "a particle position is not finite at t = %.9g s "
                       "(step %ld): cannot sort into cells",
                       sim->t, sim->step);
  sim->grid_fresh = 1;
  sim->sort_wall_s += wall_now() - t0;
  return SD_OK;
}

int sd_sim_sort(sd_sim *sim) { return sim->grid_fresh ? SD_OK : sort_now(sim); }

int sd_sim_eval_rates(sd_sim *sim) {
  sd_particles *P = &sim->P;
  /* Always: the integrator may have moved particles since. */
  int rc = sort_now(sim);
  if (rc)
    return rc;
  /* After the sort: the rates are scratch fields it does not carry. */
  for (int d = 0; d < 3; d++)
    memset(sd_f64(P, SD_ACC, d), 0, P->n * sizeof(double));
  memset(sd_f64(P, SD_DRHO, 0), 0, P->n * sizeof(double));
  for (size_t b = 0; b < sim->bodies.n; b++) {
    memset(sim->bodies.b[b].f_fluid, 0, sizeof sim->bodies.b[b].f_fluid);
    memset(sim->bodies.b[b].t_fluid, 0, sizeof sim->bodies.b[b].t_fluid);
  }
  for (int k = 0; k < sim->npipe[SD_PHASE_RATES]; k++) {
    sd_instance *in = &sim->pipe[SD_PHASE_RATES][k];
    int rc = run_instance(sim, in);
    if (rc)
      return sd_sim_fail(sim, rc, "%s failed at t = %g s", in->label, sim->t);
  }
  return SD_OK;
}

/* ---- Output schedule ---- */

/* Time of instance in's next output. */
static double next_output(const sd_instance *in) {
  return (double)in->next_k * in->every;
}

/* Instances due at the current time (within round-off of the clock). */
int sd_sim_run_outputs(sd_sim *sim, int force) {
  for (int k = 0; k < sim->npipe[SD_PHASE_OUTPUT]; k++) {
    sd_instance *in = &sim->pipe[SD_PHASE_OUTPUT][k];
    double tol = 1e-9 * in->every;
    if (!force && sim->t < next_output(in) - tol)
      continue;
    int rc = run_instance(sim, in);
    if (rc)
      return sd_sim_fail(sim, rc, "%s failed at t = %g s", in->label, sim->t);
    in->next_k = (long)floor(sim->t / in->every + 1e-9) + 1;
  }
  return SD_OK;
}

/* The next time the clock must land on exactly: an output or the end. */
static double next_event(const sd_sim *sim) {
  double te = sim->t_end;
  for (int k = 0; k < sim->npipe[SD_PHASE_OUTPUT]; k++) {
    double tn = next_output(&sim->pipe[SD_PHASE_OUTPUT][k]);
    if (tn < te)
      te = tn;
  }
  return te;
}

double sd_sim_choose_dt(sd_sim *sim) {
  double dt = sim->dt_max;
  snprintf(sim->dt_reason_used, sizeof sim->dt_reason_used, "dt_max");
  if (sim->dt_limit < dt) {
    dt = sim->dt_limit;
    snprintf(sim->dt_reason_used, sizeof sim->dt_reason_used, "%s",
             sim->dt_reason);
  }
  /* Land exactly on the next output or end time, spreading the remainder
   * over the steps before it rather than taking one tiny step. */
  double gap = next_event(sim) - sim->t;
  if (gap > 0) {
    double steps = ceil(gap / dt - 1e-9);
    if (steps < 1)
      steps = 1;
    dt = gap / steps;
  }
  sim->dt = dt;
  return dt;
}

/* ---- Guard: non-finite values and particles leaving the domain ---- */

/* Whether particle i lies in the domain box (bounds included). */
static inline int in_domain(const sd_sim *sim, const double *const x[3],
                            size_t i) {
  int inside = 1;
  for (int d = 0; d < 3; d++)
    inside &= x[d][i] >= sim->domain_min[d] && x[d][i] <= sim->domain_max[d];
  return inside;
}

/* What guard_check tests each fluid particle against. */
typedef struct guard_bounds {
  double v2max;   /* square of the largest speed (m^2/s^2) */
  double rho_min; /* the density at or below which it goes (kg/m^3) */
} guard_bounds;

/* Why guard_check removes fluid particle i: 0 (it stays), 1 (outside
 * the domain), 2 (faster than v2max^(1/2)), 3 (at or below rho_min). */
static int removal(const sd_sim *sim, const double *const x[3],
                   const double *const v[3], const double *rho,
                   const guard_bounds *b, size_t i) {
  if (!in_domain(sim, x, i))
    return 1;
  if (v[0][i] * v[0][i] + v[1][i] * v[1][i] + v[2][i] * v[2][i] > b->v2max)
    return 2;
  return rho[i] <= b->rho_min ? 3 : 0;
}

static int guard_check(sd_sim *sim, size_t n_fluid0) {
  sd_particles *P = &sim->P;
  const int8_t *kind = sd_i8(P, SD_KINDF);
  size_t bad_i = (size_t)-1, out = 0, fast = 0, thin = 0;
  const double *x[3], *v[3];
  for (int d = 0; d < 3; d++) {
    x[d] = sd_f64(P, SD_POS, d);
    v[d] = sd_f64(P, SD_VEL, d);
  }
  const double *rho = sd_f64(P, SD_RHO, 0);
  /* Weak compressibility needs speeds well below c0 (Mach 0.1 at the
   * flow's speeds, by the choice of c0): a fluid particle faster than
   * sound has no physical reading, only a local blow-up's (which would
   * otherwise drag the whole run down to ever smaller steps).  It is
   * removed and counted as a lost one, as DualSPHysics excludes one.
   * So is one whose density has fallen to nothing: its volume m/rho is
   * then infinite or negative and turns the sign of every sum it enters
   * (the clamped EOS leaves a stretched particle's density unchecked). */
  const double vmax = sim->guard_max_mach * sim->c0;
  const guard_bounds b = {.v2max = vmax > 0 ? vmax * vmax : INFINITY,
                          .rho_min = sim->guard_min_density * sim->rho0};
#pragma omp parallel for reduction(min : bad_i) reduction(+ : out, fast, thin)
  for (size_t i = 0; i < P->n; i++) {
    int finite = isfinite(rho[i]);
    for (int d = 0; d < 3; d++)
      finite &= isfinite(x[d][i]) && isfinite(v[d][i]);
    if (!finite && i < bad_i)
      bad_i = i;
    if (finite && kind[i] == SD_KIND_FLUID) {
      const int why = removal(sim, x, v, rho, &b, i);
      out += why == 1;
      fast += why == 2;
      thin += why == 3;
    }
  }
  if (bad_i != (size_t)-1) {
    size_t i = bad_i;
    static const char *const kn[] = {"fluid", "wall", "body"};
    return sd_sim_fail(
        sim, SD_ERR_UNPHYSICAL,
        "non-finite state of %s particle id %lld at x = (%g, %g, %g), v = "
        "(%g, %g, %g), rho = %g, at t = %.9g s, step %ld",
        kn[kind[i] % 3], (long long)sd_i64(P, SD_ID)[i], x[0][i], x[1][i],
        x[2][i], v[0][i], v[1][i], v[2][i], rho[i], sim->t, sim->step);
  }
  if (!out && !fast && !thin)
    return SD_OK;
  unsigned char *keep = sd_malloc(P->n);
  /* the first removed for each reason, in store order: named */
  size_t first[4] = {P->n, P->n, P->n, P->n};
  for (size_t i = 0; i < P->n; i++) {
    const int why =
        kind[i] == SD_KIND_FLUID ? removal(sim, x, v, rho, &b, i) : 0;
    keep[i] = !why;
    if (why && first[why] == P->n)
      first[why] = i;
  }
  sim->n_lost += out + fast + thin;
  sim->n_lost_by[0] += out;
  sim->n_lost_by[1] += fast;
  sim->n_lost_by[2] += thin;
  /* Where the fluid goes out says why (a splash over a wall, a leak
   * through one): named before the particles are gone. */
  char how[3][160];
  snprintf(how[0], sizeof how[0], "left the domain");
  snprintf(how[1], sizeof how[1],
           "moved faster than guard.max_mach = %g times the sound speed c0 = "
           "%g m/s",
           sim->guard_max_mach, sim->c0);
  snprintf(how[2], sizeof how[2],
           "fell to a density at or below guard.min_density_ratio = %g times "
           "rho0 = %g kg/m^3",
           sim->guard_min_density, sim->rho0);
  const size_t count[4] = {0, out, fast, thin};
  for (int w = 1; w < 4; w++) {
    const size_t i = first[w];
    if (count[w])
      sd_warning("t = %.6g s: %zu fluid particle(s) %s and were removed (%zu "
                 "in all); the first, id %lld, at x = (%g, %g, %g) with v = "
                 "(%g, %g, %g), rho = %g kg/m^3",
                 sim->t, count[w], how[w - 1], sim->n_lost,
                 (long long)sd_i64(P, SD_ID)[i], x[0][i], x[1][i], x[2][i],
                 v[0][i], v[1][i], v[2][i], rho[i]);
  }
  sd_particles_compact(P, keep);
  free(keep);
  sim->grid_fresh = 0;
  if ((double)sim->n_lost > sim->guard_max_lost * (double)n_fluid0) {
    const size_t *by = sim->n_lost_by;
    return sd_sim_fail(
        sim, SD_ERR_UNPHYSICAL,
        "%zu of %zu fluid particles lost by t = %.9g s (step %ld), more than "
        "guard.max_lost_fraction = %g: %zu left the domain "
        "[%g,%g]x[%g,%g]x[%g,%g], %zu moved faster than guard.max_mach c0, "
        "%zu fell to a density at or below guard.min_density_ratio rho0",
        sim->n_lost, n_fluid0, sim->t, sim->step, sim->guard_max_lost, by[0],
        sim->domain_min[0], sim->domain_max[0], sim->domain_min[1],
        sim->domain_max[1], sim->domain_min[2], sim->domain_max[2], by[1],
        by[2]);
  }
  return SD_OK;
}

static void keep_good(sd_sim *sim) {
  sd_particles_copy_kept(&sim->good, &sim->P);
  if (sim->bodies.n) {
    if (!sim->good_bodies)
      sim->good_bodies = sd_calloc(sim->bodies.n, sizeof(sd_body));
    memcpy(sim->good_bodies, sim->bodies.b, sim->bodies.n * sizeof(sd_body));
  }
  sim->good_t = sim->t;
  sim->good_step = sim->step;
}

/* ---- Signals and clocks ---- */

static volatile sig_atomic_t got_signal;
static void on_signal(int s) { got_signal = s; }

static void format_hms(double s, char *buf, size_t n) {
  if (!isfinite(s) || s < 0)
    s = 0;
  long t = (long)(s + 0.5);
  snprintf(buf, n, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
}

int sd_run_progress_text(double t, double t_end, double frac, double eta_s,
                         double steps_per_s, long step, double dt,
                         const char *why, int cols, char *buf, size_t n) {
  char eta[32], f[6][96];
  format_hms(eta_s, eta, sizeof eta);
  snprintf(f[0], sizeof f[0], "  t = %.4f / %.4f s", t, t_end);
  snprintf(f[1], sizeof f[1], "  %5.1f%%", 100.0 * frac);
  snprintf(f[2], sizeof f[2], "  ETA %s", eta);
  snprintf(f[3], sizeof f[3], "  %.0f steps/s", steps_per_s);
  snprintf(f[4], sizeof f[4], "  step %ld", step);
  snprintf(f[5], sizeof f[5], "  dt %.2e (%s)", dt, why);
  int len = 0;
  if (n)
    buf[0] = 0;
  for (int k = 0; k < 6; k++) {
    const int w = (int)strlen(f[k]);
    /* whole fields only, the first always (cut to the width if need be) */
    if (k > 0 && len + w > cols - 1)
      break;
    len += snprintf(buf + len, n - (size_t)len, "%s", f[k]);
    if ((size_t)len >= n) {
      len = (int)n - 1;
      break;
    }
  }
  if (cols > 1 && len > cols - 1) {
    len = cols - 1;
    buf[len] = 0;
  }
  return len;
}

/* The terminal's width: the window's, else $COLUMNS, else 80. */
static int terminal_cols(void) {
  struct winsize ws;
  if (ioctl(2, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0)
    return ws.ws_col;
  const char *c = getenv("COLUMNS");
  const int v = c ? atoi(c) : 0;
  return v > 0 ? v : 80;
}

/* Rewritten in place: carriage return, the text, clear to the line's end
 * (a line longer than the terminal would wrap and leave a line per
 * update). */
static void progress_line(const sd_sim *sim, double t0, double wall0,
                          long steps) {
  double el = wall_now() - wall0;
  double frac = (sim->t - t0) / (sim->t_end - t0 > 0 ? sim->t_end - t0 : 1);
  char line[512];
  sd_run_progress_text(sim->t, sim->t_end, sim->t / sim->t_end,
                       frac > 0 ? el * (1 - frac) / frac : 0,
                       steps / (el > 0 ? el : 1), sim->step, sim->dt,
                       sim->dt_reason_used, terminal_cols(), line, sizeof line);
  fprintf(stderr, "\r%s\033[K", line);
  fflush(stderr);
}

static void checkpoint_path(const sd_sim *sim, char *buf, size_t n) {
  snprintf(buf, n, "%s/checkpoint.h5", sim->out_dir);
}

/* One step of the integrator, its time-step limit started afresh. */
static int integrate(sd_sim *sim) {
  sim->dt_limit = INFINITY;
  snprintf(sim->dt_reason, sizeof sim->dt_reason, "none");
  int rc = sim->integrator->step(sim, sim->integrator_priv);
  sim->grid_fresh = 0; /* the integrator moved the particles */
  return rc == SD_OK && sim->err.code ? sim->err.code : rc;
}

/* The after-step phase; a failing stage is named in sim->err. */
static int after_step(sd_sim *sim) {
  int rc = SD_OK;
  for (int k = 0; k < sim->npipe[SD_PHASE_AFTER_STEP] && rc == SD_OK; k++) {
    sd_instance *in = &sim->pipe[SD_PHASE_AFTER_STEP][k];
    if ((rc = run_instance(sim, in)))
      sd_sim_fail(sim, rc, "%s failed at t = %g s", in->label, sim->t);
  }
  return rc;
}

double sd_sim_time_steps(sd_sim *sim, int n, double max_wall) {
  double t0 = 0, per = -1;
  for (int k = 0; k < n + 2; k++) {
    if (k == 2)
      t0 = wall_now();
    if (integrate(sim))
      return -1;
    sim->t += sim->dt;
    sim->step++;
    if (after_step(sim))
      return -1;
    if (k >= 2 && (per = (wall_now() - t0) / (k - 1)) * (k - 1) > max_wall)
      break;
  }
  return per;
}

int sd_sim_run(sd_sim *sim, const sd_run_opts *o, sd_run_result *res,
               sd_error *err) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  got_signal = 0;

  memset(res, 0, sizeof *res);
  res->status = "failed";
  res->dt_min_used = INFINITY;
  const double wall0 = wall_now(), t0 = sim->t;
  sim->wall_start = wall0;
  sim->t_start = t0;
  if (!sim->restarted)
    sim->wall_before = 0;
  double last_ckpt = wall0, last_progress = wall0;
  const int show = o->progress && isatty(2) && !sd_log_is_quiet();
  int shown = 0;
  size_t counts[3];
  sd_sim_count_kinds(sim, counts);
  const size_t n_fluid0 = counts[0] + sim->n_lost;
  char ck[1100];
  checkpoint_path(sim, ck, sizeof ck);

  /* Output schedule: on restart the outputs at the checkpoint's time were
   * written before it was taken. */
  for (int k = 0; k < sim->npipe[SD_PHASE_OUTPUT]; k++) {
    sd_instance *in = &sim->pipe[SD_PHASE_OUTPUT][k];
    in->next_k =
        sim->restarted ? (long)floor(sim->t / in->every + 1e-9) + 1 : 0;
  }
  int rc = sim->restarted ? SD_OK : sd_sim_run_outputs(sim, 0);
  keep_good(sim);

  const double t_tol = 1e-12 * (sim->t_end > 1 ? sim->t_end : 1);
  while (rc == SD_OK && sim->t < sim->t_end - t_tol) {
    if (got_signal) {
      rc = SD_ERR_FAIL;
      res->status = "interrupted";
      sd_error ck_err = {0};
      if (sd_checkpoint_write(sim, &sim->P, sim->t, sim->step, ck, &ck_err))
        sd_error_set(err, SD_ERR_FAIL,
                     "interrupted by signal %d at t = %.9g s (step %ld); "
                     "the state could not be saved: %s",
                     (int)got_signal, sim->t, sim->step, ck_err.msg);
      else
        sd_error_set(err, SD_ERR_FAIL,
                     "interrupted by signal %d at t = %.9g s (step %ld); state "
                     "saved: continue with --restart %s",
                     (int)got_signal, sim->t, sim->step, ck);
      break;
    }
    if (o->max_steps > 0 && res->steps >= o->max_steps) {
      rc = sd_checkpoint_write(sim, &sim->P, sim->t, sim->step, ck, err);
      res->status = rc ? "failed" : "stopped";
      if (!rc)
        sd_message("stopped after %ld steps at t = %.9g s; state saved in %s",
                   res->steps, sim->t, ck);
      break;
    }
    if ((rc = integrate(sim)))
      break;
    if (sim->dt < sim->dt_min) {
      rc = sd_sim_fail(sim, SD_ERR_UNPHYSICAL,
                       "time step %.3g s (limited by %s) fell below "
                       "time.dt_min = %.3g s at t = %.9g s, step %ld",
                       sim->dt, sim->dt_reason_used, sim->dt_min, sim->t,
                       sim->step);
      break;
    }
    /* Advance the clock; land exactly on the event dt was chosen for. */
    double t_next = sim->t + sim->dt, t_event = next_event(sim);
    if (fabs(t_next - t_event) < 1e-9 * sim->dt)
      t_next = t_event;
    sim->t = t_next;
    if (sim->dt < res->dt_min_used)
      res->dt_min_used = sim->dt;
    if (sim->dt > res->dt_max_used)
      res->dt_max_used = sim->dt;
    sim->step++;
    res->steps++;
    /* The log keeps the time step, what limited it and the wall time so
     * far, across restarts (every 100 steps): the cost of a stretch of a
     * long run can be read off it, pauses and all.  After a checkpoint
     * that did not record it, the wall time is this run's ("wall+"). */
    if (sim->step % 100 == 1) {
      const double wt = sd_sim_wall_total(sim);
      sd_log_detail("step %ld t = %.9g s dt = %.4g s (%s) wall%s %.1f s",
                    sim->step, sim->t, sim->dt, sim->dt_reason_used,
                    wt >= 0 ? "" : "+",
                    wt >= 0 ? wt : wall_now() - sim->wall_start);
    }
    rc = after_step(sim);
    if (rc == SD_OK && sim->step % sim->guard_check_every == 0)
      rc = guard_check(sim, n_fluid0);
    if (rc == SD_OK && sim->step % sim->guard_good_every == 0)
      keep_good(sim);
    if (rc == SD_OK)
      rc = sd_sim_run_outputs(sim, 0);
    double now = wall_now();
    if (rc == SD_OK && o->checkpoint_every > 0 &&
        now - last_ckpt >= o->checkpoint_every) {
      rc = sd_checkpoint_write(sim, &sim->P, sim->t, sim->step, ck, err);
      last_ckpt = now;
    }
    if (show && now - wall0 > 2.0 && now - last_progress > 0.5) {
      progress_line(sim, t0, wall0, res->steps);
      last_progress = now;
      shown = 1;
    }
  }
  if (shown)
    fputc('\n', stderr);
  res->wall_s = wall_now() - wall0;
  res->wall_s_total =
      sim->wall_before >= 0 ? sim->wall_before + res->wall_s : -1;
  if (rc == SD_OK && strcmp(res->status, "stopped") != 0) {
    res->status = "done";
    /* The last state is always written, even off the output schedule. */
    for (int k = 0; k < sim->npipe[SD_PHASE_OUTPUT]; k++) {
      sd_instance *in = &sim->pipe[SD_PHASE_OUTPUT][k];
      if (fabs(sim->t - (double)(in->next_k - 1) * in->every) >
          1e-9 * in->every) {
        int r = run_instance(sim, in);
        if (r)
          rc = sd_sim_fail(sim, r, "%s failed at t = %g s", in->label, sim->t);
      }
    }
  }
  if (rc && sim->err.code) {
    sd_error_set(err, sim->err.code, "%s", sim->err.msg);
  }
  if (rc == SD_ERR_UNPHYSICAL) {
    res->status = "unphysical";
    sd_error good_err = {0};
    if (sd_checkpoint_write(sim, &sim->good, sim->good_t, sim->good_step, ck,
                            &good_err) == SD_OK) {
      size_t l = strlen(err->msg);
      snprintf(err->msg + l, sizeof err->msg - l,
               "; last good state (t = %.9g s, step %ld) saved in %s",
               sim->good_t, sim->good_step, ck);
    }
  }
  return rc;
}

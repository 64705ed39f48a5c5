/**
 * @file main.c
 * @brief The command line: `sphdem run`, `sphdem check`, `sphdem plugins`.
 * Only this file turns error codes into exit statuses (DESIGN.md contract).
 */
#include <cJSON.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "case.h"
#include "checkpoint.h"
#include "h5util.h"
#include "run.h"
#include "summary.h"
#include "version.h"

static void usage(FILE *f) {
  fprintf(
      f,
      "sphdem %s: SPH fluid with DEM rigid bodies\n"
      "usage:\n"
      "  sphdem run CASE.json [options]    run a case\n"
      "  sphdem check CASE.json [--set KEY=VALUE]...\n"
      "                                    check it, print its cost, run "
      "nothing\n"
      "  sphdem plugins [--markdown]       the stages and their options\n"
      "options of run (defaults in brackets):\n"
      "  --out DIR               output folder [out/NAME, NAME the case "
      "file's\n"
      "                          name without .json]\n"
      "  --set KEY=VALUE         override a case value, repeatable "
      "(docs/case-format.md)\n"
      "                          [none]\n"
      "  --threads N             OpenMP threads [OMP_NUM_THREADS, else every "
      "core]\n"
      "  --restart FILE          continue from a checkpoint (DIR/"
      "checkpoint.h5) [start\n"
      "                          at t = 0]\n"
      "  --checkpoint-every S    a checkpoint every S wall seconds [0: none; "
      "one is\n"
      "                          written on SIGINT/SIGTERM and at "
      "--max-steps]\n"
      "  --max-steps N           stop after N steps, checkpointed [no limit]\n"
      "  --overwrite             replace an earlier run's output in the "
      "--out folder\n"
      "                          [off: such a folder is refused, exit 2]\n"
      "  --quiet                 no progress line or messages; warnings and "
      "errors\n"
      "                          still shown [off]\n"
      "exit status: 0 done, 1 other failure, 2 bad input, 3 unphysical\n",
      SD_VERSION);
}

typedef struct cli {
  const char *cmd, *case_path, *out, *restart;
  const char *sets[256];
  int nsets, threads, quiet, markdown, overwrite;
  double checkpoint_every;
  long max_steps;
} cli;

static int parse_number(const char *flag, const char *s, double lo, double hi,
                        double *out, sd_error *err) {
  char *end;
  errno = 0;
  double v = s ? strtod(s, &end) : 0;
  if (!s || *end || errno || !(v >= lo && v <= hi))
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s %s: expected a number in [%g, %g]", flag,
                        s ? s : "(missing)", lo, hi);
  *out = v;
  return SD_OK;
}

static int parse_cli(int argc, char **argv, cli *c, sd_error *err) {
  memset(c, 0, sizeof *c);
  if (argc < 2)
    return sd_error_set(err, SD_ERR_INPUT, "no command (run, check, plugins)");
  c->cmd = argv[1];
  for (int i = 2; i < argc; i++) {
    const char *a = argv[i];
    const char *val = i + 1 < argc ? argv[i + 1] : NULL;
    double v = 0;
    int rc;
    /* argv[0..argc-1] are never NULL (C11 5.1.2.2.1), as the analyser
     * cannot know once it has supposed argv[i + 1] was. */
    // NOLINTNEXTLINE(clang-analyzer-core.NonNullParamChecker)
    if (!strcmp(a, "--out") && val) {
      c->out = val;
      i++;
    } else if (!strcmp(a, "--set") && val) {
      if (c->nsets == 256)
        return sd_error_set(err, SD_ERR_INPUT, "more than 256 --set");
      c->sets[c->nsets++] = val;
      i++;
    } else if (!strcmp(a, "--threads")) {
      if ((rc = parse_number(a, val, 1, 1024, &v, err)))
        return rc;
      c->threads = (int)v;
      i++;
    } else if (!strcmp(a, "--restart") && val) {
      c->restart = val;
      i++;
    } else if (!strcmp(a, "--checkpoint-every")) {
      if ((rc = parse_number(a, val, 0, 1e9, &v, err)))
        return rc;
      c->checkpoint_every = v;
      i++;
    } else if (!strcmp(a, "--max-steps")) {
      if ((rc = parse_number(a, val, 1, 1e15, &v, err)))
        return rc;
      c->max_steps = (long)v;
      i++;
    } else if (!strcmp(a, "--quiet")) {
      c->quiet = 1;
    } else if (!strcmp(a, "--overwrite")) {
      c->overwrite = 1;
    } else if (!strcmp(a, "--markdown")) {
      c->markdown = 1;
    } else if (a[0] != '-' && !c->case_path) {
      c->case_path = a;
    } else {
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s: unknown option or missing value", a);
    }
  }
  return SD_OK;
}

/* ---- sphdem plugins ---- */

static void print_stage(const sd_stage *s, void *ctx) {
  int md = *(int *)ctx;
  static const char *const phase_key[SD_NPHASES] = {"rates", "after_step",
                                                    "output"};
  char phases[64] = "";
  for (int p = 0; p < SD_NPHASES; p++)
    if (s->phases & (1u << p))
      snprintf(phases + strlen(phases), sizeof phases - strlen(phases), "%s%s",
               *phases ? ", " : "", phase_key[p]);
  if (md) {
    printf("\n### `%s`\n\n%s\n\nPhases: %s.%s\n\n", s->name, s->description,
           phases,
           (s->flags & SD_STAGE_PROBE) ? " A probe: `name` (required) is its "
                                         "column in probes.csv."
                                       : "");
    if (sd_options_count(s->options))
      sd_options_print(s->options, 1, "");
    else
      printf("No options.\n");
  } else {
    printf("%s  [%s]\n    %s\n", s->name, phases, s->description);
    sd_options_print(s->options, 0, "      ");
  }
  const sd_stage_section *sec = s->version >= SD_STAGE_V2 ? s->sections : NULL;
  for (; sec && sec->key; sec++) {
    const char *shape = strcmp(sec->form, "map") == 0
                            ? "an object of named entries {\"NAME\": {...}}"
                            : "a list of entries [{...}, ...]";
    if (md) {
      printf("\nCase section `%s` (read by `%s`): %s; %s. Keys of an "
             "entry:\n\n",
             sec->key, s->name, sec->help, shape);
      sd_options_print(sec->options, 1, "");
    } else {
      printf("    case section \"%s\": %s; %s\n", sec->key, sec->help, shape);
      sd_options_print(sec->options, 0, "        ");
    }
  }
}

static void print_integrator(const sd_integrator *s, void *ctx) {
  int md = *(int *)ctx;
  if (md) {
    printf("\n### integrator `%s`\n\n%s\n\n", s->name, s->description);
    if (sd_options_count(s->options))
      sd_options_print(s->options, 1, "");
    else
      printf("No options.\n");
  } else {
    printf("%s  [integrator]\n    %s\n", s->name, s->description);
    sd_options_print(s->options, 0, "      ");
  }
}

static int cmd_plugins(const cli *c) {
  int md = c->markdown;
  if (md) {
    printf("# Options reference\n\nGenerated by `build/sphdem plugins "
           "--markdown` from the option tables in the code; do not edit.\n");
    printf("\n## Case sections\n");
    for (const sd_case_section *s = sd_case_sections; s->key; s++) {
      printf("\n### `%s`\n\n", s->key);
      sd_options_print(s->table, 1, "");
    }
    printf("\n### `particles[]` (each region)\n\n");
    sd_options_print(sd_geom_options(), 1, "");
    printf("\n## Integrators\n");
  } else {
    printf("Integrators (case key integrator.type):\n");
  }
  sd_integrator_foreach(print_integrator, &md);
  printf(md ? "\n## Stages\n" : "\nStages (case key pipeline.<phase>[]):\n");
  sd_stage_foreach(print_stage, &md);
  return 0;
}

/* ---- check and run ---- */

static int mkdir_p(const char *dir) {
  char buf[1024];
  snprintf(buf, sizeof buf, "%s", dir);
  for (char *p = buf + 1; *p; p++)
    if (*p == '/') {
      *p = '\0';
      mkdir(buf, 0777);
      *p = '/';
    }
  return (mkdir(buf, 0777) == 0 || errno == EEXIST) ? 0 : -1;
}

static int sim_threads(void) {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/* Read the case (or the one in the checkpoint), apply --set, set up. */
static int load(const cli *c, sd_sim *sim, sd_error *err) {
  cJSON *json = NULL;
  int rc;
  const char *path = c->case_path;
  /* Zeroed first: the caller frees sim whatever this returns. */
  memset(sim, 0, sizeof *sim);
  if (path)
    rc = sd_case_read(path, &json, err);
  else if (c->restart) {
    rc = sd_checkpoint_read_case(c->restart, &json, err);
    path = c->restart;
  } else
    return sd_error_set(err, SD_ERR_INPUT, "%s: no case file given", c->cmd);
  for (int k = 0; rc == SD_OK && k < c->nsets; k++)
    rc = sd_case_set(json, c->sets[k], err);
  if (rc) {
    cJSON_Delete(json);
    return rc;
  }
  return sd_sim_setup(sim, json, path, err);
}

static int cmd_check(const cli *c, sd_error *err) {
  sd_sim sim;
  int rc = load(c, &sim, err);
  if (rc == SD_OK) {
    double need = sd_sim_memory_estimate(&sim);
    double have = sd_machine_memory_available();
    rc = sd_sim_allocate(&sim, err);
    size_t counts[3] = {0, 0, 0};
    if (rc == SD_OK) {
      sd_sim_count_kinds(&sim, counts);
      sim.dt_limit = 1e300;
      rc = sd_sim_eval_rates(&sim);
      if (rc)
        sd_error_set(err, rc, "%s", sim.err.msg);
    }
    if (rc == SD_OK) {
      sd_sim_choose_dt(&sim);
      printf("case        %s (%s)\n", c->case_path ? c->case_path : c->restart,
             *sim.name ? sim.name : "unnamed");
      printf("dim         %d\ndp          %g m\nh           %g m\n", sim.dim,
             sim.dp, sim.h);
      printf("particles   %zu fluid, %zu wall, %zu body (%zu in all)\n",
             counts[0], counts[1], counts[2], sim.P.n);
      printf("bodies      %zu\n", sim.bodies.n);
      printf("memory      about %.1f MiB estimated (%.1f GiB free)\n",
             need / 1048576.0, have / 1073741824.0);
      /* What each particle holds, field by field: the store's share of the
       * memory, and the checkpointed part the guard copies again. */
      printf("fields      %zu B per particle:",
             sd_particles_bytes_per_particle(&sim.P, 0));
      for (int f = 0; f < sim.P.nfields; f++)
        printf("%s %s %zu", f ? "," : "", sim.P.field[f].name,
               sd_dtype_size(sim.P.field[f].type) *
                   (size_t)sim.P.field[f].ncomp);
      printf("; checkpointed (and kept again as the last good state) %zu B\n",
             sd_particles_bytes_per_particle(&sim.P, SD_FIELD_CHECKPOINT));
      printf("first dt    %.4g s (%s)\n", sim.dt, sim.dt_reason_used);
      printf("end time    %g s\nintegrator  %s\n", sim.t_end,
             sim.integrator->name);
      static const char *const phase_key[SD_NPHASES] = {"rates", "after_step",
                                                        "output"};
      for (int p = 0; p < SD_NPHASES; p++) {
        printf("%-11s", phase_key[p]);
        for (int k = 0; k < sim.npipe[p]; k++)
          printf(" %s", sim.pipe[p][k].label);
        printf("\n");
      }
      /* The cost: steps at the first dt, and the wall time of a step
       * (integrator and after-step stages, e.g. the DEM's sub-steps;
       * outputs not counted) timed here. */
      const double steps = (sim.t_end - sim.t) / sim.dt;
      const double per = sd_sim_time_steps(&sim, 20, 0.5);
      if (per < 0)
        rc = sd_error_set(err, sim.err.code ? sim.err.code : SD_ERR_FAIL,
                          "the steps check times for its estimate: %s",
                          *sim.err.msg ? sim.err.msg : "a stage failed");
      if (rc == SD_OK) {
        const double wall = steps * per;
        printf("estimate    %.3g steps to the end at the first dt, %.3g "
               "particle-steps; about %.3g %s on %d thread(s) here (a step "
               "timed at %.3g s, outputs not counted)\n",
               steps, steps * (double)sim.P.n,
               wall > 7200 ? wall / 3600 : (wall > 120 ? wall / 60 : wall),
               wall > 7200 ? "h" : (wall > 120 ? "min" : "s"), sim_threads(),
               per);
      }
    }
  }
  sd_sim_free(&sim);
  return rc;
}

/* The marks of an earlier run in a folder: the files every run leaves
 * whatever its stages, and the case's hash a tool keeps beside an
 * archived one. */
static const char *const run_marks[] = {"summary.json", "checkpoint.h5",
                                        "log.txt", "case.sha256"};

/* Whether checkpoint file `ck` lies in folder `dir` (the same folder by
 * its real path). */
static int ck_in_dir(const char *ck, const char *dir) {
  char d[4096], *slash, rd[PATH_MAX], rc[PATH_MAX];
  snprintf(d, sizeof d, "%s", ck);
  slash = strrchr(d, '/');
  if (slash)
    *slash = '\0';
  else
    snprintf(d, sizeof d, ".");
  return realpath(d, rc) && realpath(dir, rd) && !strcmp(rc, rd);
}

/* A run's output folder: refused while it holds an earlier run's output,
 * unless the run continues that run (--restart from its checkpoint) or is
 * told to replace it (--overwrite: the marks are removed first; each
 * output file is written anew). */
static int claim_out(const char *out, const cli *c, sd_error *err) {
  const size_t nm = sizeof run_marks / sizeof *run_marks;
  char found[256] = "", p[1200], ck[1200] = "";
  for (size_t k = 0; k < nm; k++) {
    snprintf(p, sizeof p, "%s/%s", out, run_marks[k]);
    if (access(p, F_OK) != 0)
      continue;
    snprintf(found + strlen(found), sizeof found - strlen(found), "%s%s",
             *found ? ", " : "", run_marks[k]);
    if (!strcmp(run_marks[k], "checkpoint.h5"))
      snprintf(ck, sizeof ck, "%s", p);
  }
  if (!*found || (c->restart && ck_in_dir(c->restart, out)))
    return SD_OK;
  if (!c->overwrite)
    return sd_error_set(
        err, SD_ERR_INPUT,
        "--out %s holds an earlier run's output (%s): add --overwrite to "
        "replace it%s%s, or choose another --out",
        out, found, *ck ? ", continue it with --restart " : "", ck);
  for (size_t k = 0; k < nm; k++) {
    snprintf(p, sizeof p, "%s/%s", out, run_marks[k]);
    remove(p);
  }
  return SD_OK;
}

static int cmd_run(const cli *c, sd_error *err) {
  sd_sim sim;
  int rc = load(c, &sim, err);
  if (rc) {
    sd_sim_free(&sim);
    return rc;
  }
  const char *base = sim.case_path; /* the case file, or the checkpoint */
  char out[1024];
  if (c->out) {
    snprintf(out, sizeof out, "%s", c->out);
  } else {
    const char *b = strrchr(base, '/');
    b = b ? b + 1 : base;
    snprintf(out, sizeof out, "out/%.*s", (int)strcspn(b, "."), b);
  }
  if (mkdir_p(out) != 0) {
    sd_sim_free(&sim);
    return sd_error_set(err, SD_ERR_FAIL, "--out %s: cannot create: %s", out,
                        strerror(errno));
  }
  if ((rc = claim_out(out, c, err))) {
    sd_sim_free(&sim);
    return rc;
  }
  snprintf(sim.out_dir, sizeof sim.out_dir, "%s", out);
  char sp[1100];
  snprintf(sp, sizeof sp, "%s/summary.json", out);
  char logp[1100];
  /* appended to on a restart; a fresh run finds none (claim_out) */
  snprintf(logp, sizeof logp, "%s/log.txt", out);
  sd_log_set_file(logp);
#ifdef _OPENMP
  if (c->threads)
    omp_set_num_threads(c->threads);
  sim.threads = omp_get_max_threads();
#else
  sim.threads = 1;
#endif
  /* A restart needs the stages' fields to exist before the state is read,
   * and the writers must know where the series they continue stops: read
   * the clock first, the state after the stages' init. */
  if (c->restart) {
    sim.restarted = 1;
    rc = sd_checkpoint_read_clock(c->restart, &sim.t, &sim.step, err);
  }
  if (rc == SD_OK)
    rc = sd_sim_allocate(&sim, err);
  if (rc == SD_OK && c->restart)
    rc = sd_checkpoint_read_state(&sim, c->restart, err);
  sd_run_result res = {.status = "failed"};
  if (rc == SD_OK) {
    size_t counts[3];
    sd_sim_count_kinds(&sim, counts);
    sd_message("%s: %zu fluid + %zu boundary particles, %zu bodies, %d "
               "thread(s), t = %g -> %g s, output in %s",
               base, counts[0], counts[1] + counts[2], sim.bodies.n,
               sim.threads, sim.t, sim.t_end, out);
    sd_run_opts ro = {.checkpoint_every = c->checkpoint_every,
                      .max_steps = c->max_steps,
                      .progress = !c->quiet};
    /* Written now so that a run that dies (or whose disk fills) leaves a
     * summary that is not "done", and the room for the last one. */
    const sd_run_result running = {.status = "running", .wall_s_total = -1};
    if (sd_summary_write(&sim, &running, NULL, sp) != SD_OK)
      rc = sd_error_set(err, SD_ERR_FAIL, "%s: cannot write: %s", sp,
                        strerror(errno));
    if (rc == SD_OK)
      rc = sd_sim_run(&sim, &ro, &res, err);
    sd_message("%s after %ld steps, t = %.6g s, %.2f s wall, %.3g particle "
               "steps/s",
               res.status, res.steps, sim.t, res.wall_s,
               res.wall_s > 0 ? (double)sim.P.n * res.steps / res.wall_s : 0);
    if (sim.restarted && res.wall_s_total >= 0)
      sd_message("whole run from t = 0: %ld steps, %.2f s wall across restarts",
                 sim.step, res.wall_s_total);
    char tl[1024];
    sd_summary_time_line(&sim, res.wall_s, tl, sizeof tl);
    sd_log_detail("%s", tl);
  }
  if (sim.integrator && sd_summary_write(&sim, &res, err, sp) != SD_OK &&
      rc == SD_OK)
    rc = sd_error_set(err, SD_ERR_FAIL, "%s: cannot write: %s", sp,
                      strerror(errno));
  sd_sim_free(&sim);
  sd_log_set_file(NULL);
  return rc;
}

int main(int argc, char **argv) {
  sd_h5_quiet(); /* before any other HDF5 call (h5util.h) */
  cli c;
  sd_error err = {0};
  int rc = parse_cli(argc, argv, &c, &err);
  if (rc == SD_OK) {
    sd_log_set_quiet(c.quiet);
    // NOLINTNEXTLINE(clang-analyzer-core.NonNullParamChecker): argv[1]
    if (!strcmp(c.cmd, "run"))
      rc = cmd_run(&c, &err);
    else if (!strcmp(c.cmd, "check"))
      rc = cmd_check(&c, &err);
    else if (!strcmp(c.cmd, "plugins"))
      rc = cmd_plugins(&c);
    else if (!strcmp(c.cmd, "--help") || !strcmp(c.cmd, "help")) {
      usage(stdout);
      return 0;
    } else if (!strcmp(c.cmd, "--version")) {
      printf("sphdem %s\n", SD_VERSION);
      return 0;
    } else
      rc = sd_error_set(&err, SD_ERR_INPUT, "%s: unknown command", c.cmd);
  }
  if (rc) {
    fprintf(stderr, "sphdem: error: %s\n", err.code ? err.msg : "failed");
    if (rc == SD_ERR_INPUT && !c.cmd)
      usage(stderr);
  }
  sd_plugins_unload();
  return rc;
}

/**
 * @file out_probes.c
 * @brief probes.csv: one row per output time, t then every probe column
 * in the order the probe stages were listed (header t,<name>,...).  Probe
 * stages must come before this one in pipeline.output.
 */
#include <stdio.h>
#include <string.h>

#include "../../core/sim.h"
#include "csv.h"

typedef struct out_probes {
  FILE *f;
} out_probes;

static int out_probes_init(sd_sim *sim, void *priv, sd_error *err) {
  out_probes *o = priv;
  if (!*sim->out_dir)
    return SD_OK;
  char header[SD_MAX_PROBES * 66 + 2] = "t";
  for (int k = 0; k < sim->nprobes; k++) {
    strcat(header, ",");
    strcat(header, sim->probe_name[k]);
  }
  char path[1100];
  snprintf(path, sizeof path, "%s/probes.csv", sim->out_dir);
  o->f = sd_csv_open(path, header, sim->restarted, sim->t);
  if (!o->f)
    return sd_error_set(err, SD_ERR_FAIL, "%s: cannot write", path);
  return SD_OK;
}

static int out_probes_run(sd_sim *sim, void *priv) {
  out_probes *o = priv;
  if (!o->f)
    return SD_OK;
  fprintf(o->f, "%.17g", sim->t);
  for (int k = 0; k < sim->nprobes; k++)
    fprintf(o->f, ",%.17g", sim->probe_value[k]);
  fputc('\n', o->f);
  /* Flushed each row: a crash loses nothing already computed. */
  return fflush(o->f) == 0
             ? SD_OK
             : sd_sim_fail(sim, SD_ERR_FAIL, "probes.csv: write failed");
}

static void out_probes_uninit(sd_sim *sim, void *priv) {
  (void)sim;
  out_probes *o = priv;
  if (o->f)
    fclose(o->f);
}

const sd_stage sd_stage_out_probes = {
    .version = SD_STAGE_V1,
    .name = "out.probes",
    .description = "probes.csv: t and the value of every probe listed before "
                   "it in pipeline.output",
    .priv_size = sizeof(out_probes),
    .phases = 1u << SD_PHASE_OUTPUT,
    .init = out_probes_init,
    .run = out_probes_run,
    .uninit = out_probes_uninit,
};

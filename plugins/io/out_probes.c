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
  /* "t" and ",name" per probe: names are below 64 characters */
  char header[SD_MAX_PROBES * 66 + 2] = "t";
  size_t len = 1;
  for (int k = 0; k < sim->nprobes; k++)
    len += (size_t)snprintf(header + len, sizeof header - len, ",%s",
                            sim->probe_name[k]);
  return sd_csv_stage_open(sim, "probes.csv", header, &o->f, err);
}

static int out_probes_run(sd_sim *sim, void *priv) {
  out_probes *o = priv;
  if (!o->f)
    return SD_OK;
  fprintf(o->f, "%.17g", sim->t);
  for (int k = 0; k < sim->nprobes; k++)
    fprintf(o->f, ",%.17g", sim->probe_value[k]);
  fputc('\n', o->f);
  return sd_csv_stage_flush(sim, o->f, "probes.csv");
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

/** @file csv.c  CSV time series that survive a restart. */
#include "csv.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../../core/sd_error.h"

FILE *sd_csv_open(const char *path, const char *header, int restart,
                  double t_keep) {
  if (!restart) {
    FILE *f = fopen(path, "w");
    if (f && fprintf(f, "%s\n", header) < 0) {
      fclose(f);
      return NULL;
    }
    return f;
  }
  /* Rewrite through a temporary file, keeping rows up to t_keep. */
  FILE *in = fopen(path, "r");
  char tmp[1100];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *out = fopen(tmp, "w");
  if (!out) {
    if (in)
      fclose(in);
    return NULL;
  }
  fprintf(out, "%s\n", header);
  if (in) {
    char *line = NULL;
    size_t cap = 0;
    int first = 1;
    const double tol = 1e-12 * (1 + fabs(t_keep));
    while (getline(&line, &cap, in) > 0) {
      if (first) { /* the old header */
        first = 0;
        continue;
      }
      char *end;
      double t = strtod(line, &end);
      if (end != line && t <= t_keep + tol)
        fputs(line, out);
    }
    free(line);
    fclose(in);
  }
  if (fclose(out) != 0 || rename(tmp, path) != 0)
    return NULL;
  return fopen(path, "a");
}

int sd_csv_stage_open(const sd_sim *sim, const char *name, const char *header,
                      FILE **f, sd_error *err) {
  *f = NULL;
  if (!*sim->out_dir)
    return SD_OK;
  char path[1100];
  snprintf(path, sizeof path, "%s/%s", sim->out_dir, name);
  *f = sd_csv_open(path, header, sim->restarted, sim->t);
  if (!*f)
    return sd_error_set(err, SD_ERR_FAIL, "%s: cannot write: %s", path,
                        strerror(errno));
  return SD_OK;
}

int sd_csv_stage_flush(sd_sim *sim, FILE *f, const char *name) {
  if (fflush(f) == 0 && !ferror(f))
    return SD_OK;
  return sd_sim_fail(sim, SD_ERR_FAIL, "%s/%s: write failed: %s", sim->out_dir,
                     name, strerror(errno));
}

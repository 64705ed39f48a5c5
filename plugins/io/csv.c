/** @file csv.c  CSV time series that survive a restart. */
#include "csv.h"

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

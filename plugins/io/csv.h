/**
 * @file csv.h
 * @brief Time-series CSV files (probes.csv, bodies.csv): opened fresh, or
 * on restart cut back to the rows at or before the checkpoint's time.
 */
#ifndef SD_CSV_H
#define SD_CSV_H

#include <stdio.h>

#include "../../core/sim.h"

/**
 * Open path for appending rows whose first column is the time.  Fresh
 * (restart = 0): truncate and write header.  Restart: keep the header and
 * the rows with t <= t_keep, drop the rest.  Returns NULL on failure.
 */
FILE *sd_csv_open(const char *path, const char *header, int restart,
                  double t_keep);

/**
 * For writer stages: open DIR/name in the run's output folder, fresh or
 * continued after a restart.  *f stays NULL for `sphdem check` (no output
 * folder).  Returns SD_OK or SD_ERR_FAIL with the path in err.
 */
int sd_csv_stage_open(const sd_sim *sim, const char *name, const char *header,
                      FILE **f, sd_error *err);

/** Flush after a row (a crash then loses nothing already computed). */
int sd_csv_stage_flush(sd_sim *sim, FILE *f, const char *name);

#endif

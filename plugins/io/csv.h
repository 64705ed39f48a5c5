/**
 * @file csv.h
 * @brief Time-series CSV files (probes.csv, bodies.csv): opened fresh, or
 * on restart cut back to the rows at or before the checkpoint's time.
 */
#ifndef SD_CSV_H
#define SD_CSV_H

#include <stdio.h>

/**
 * Open path for appending rows whose first column is the time.  Fresh
 * (restart = 0): truncate and write header.  Restart: keep the header and
 * the rows with t <= t_keep, drop the rest.  Returns NULL on failure.
 */
FILE *sd_csv_open(const char *path, const char *header, int restart,
                  double t_keep);

#endif

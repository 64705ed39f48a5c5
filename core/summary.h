/**
 * @file summary.h
 * @brief summary.json: what a run did (contract in DESIGN.md), written
 * atomically at the end of every run, whatever its outcome.
 */
#ifndef SD_SUMMARY_H
#define SD_SUMMARY_H

#include "run.h"

int sd_summary_write(const sd_sim *sim, const sd_run_result *res,
                     const sd_error *err, const char *path);

/** Peak resident memory of this process (MB). */
double sd_peak_rss_mb(void);

#endif

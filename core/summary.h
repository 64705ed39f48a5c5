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

/** One line for the log: the share of wall_s each stage took (largest
 *  first, those under 0.5 % left out), the cell sort and the rest. */
void sd_summary_time_line(const sd_sim *sim, double wall_s, char *buf,
                          size_t n);

/** Peak resident memory of this process (MB). */
double sd_peak_rss_mb(void);

#endif

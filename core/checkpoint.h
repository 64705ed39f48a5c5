/**
 * @file checkpoint.h
 * @brief Full-state checkpoints in HDF5, written atomically (temporary
 * file, then rename), and read back for --restart.
 *
 * A checkpoint holds the resolved case (so a restart needs nothing else),
 * the clock, every field flagged SD_FIELD_CHECKPOINT in storage order, the
 * bodies, the stages' own state and a checksum of all these, which a
 * restart compares before it continues.  The core writes them itself, on
 * --checkpoint-every, on SIGINT/SIGTERM and when a run turns unphysical (then
 * from the last good state), which is why they live in the core and not in a
 * stage.
 */
#ifndef SD_CHECKPOINT_H
#define SD_CHECKPOINT_H

#include "sim.h"

struct cJSON;

/** Write state (P at time t, step) of sim to path. */
int sd_checkpoint_write(const sd_sim *sim, const sd_particles *P, double t,
                        long step, const char *path, sd_error *err);

/** Read the case stored in a checkpoint. */
int sd_checkpoint_read_case(const char *path, struct cJSON **json,
                            sd_error *err);

/** Read only the clock of a checkpoint (before the stages init, so that
 *  writers know where the series they continue stops). */
int sd_checkpoint_read_clock(const char *path, double *t, long *step,
                             sd_error *err);

/** Replace sim's state by the checkpoint's (after sd_sim_allocate). */
int sd_checkpoint_read_state(sd_sim *sim, const char *path, sd_error *err);

#endif

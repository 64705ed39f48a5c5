/**
 * @file case.h
 * @brief Reading a case: JSON, --set overrides, validation, set-up.
 *
 * Set-up goes in phases, so that a bad case fails before anything large is
 * allocated: parse and override; read every section and the geometry;
 * resolve every stage name (all unknown names reported at once); read the
 * stage options; count particles and estimate memory; only then allocate,
 * generate and init the stages.  Errors name the JSON path and the value.
 */
#ifndef SD_CASE_H
#define SD_CASE_H

#include "sim.h"

struct cJSON;

/** A section of the case and the option table that reads it (docs). */
typedef struct sd_case_section {
  const char *key;
  const sd_option *table;
} sd_case_section;
/** The sections, NULL-key terminated. */
extern const sd_case_section sd_case_sections[];
/** The option table of a `particles[]` entry. */
const sd_option *sd_geom_options(void);

/** Parse a case file.  Returns SD_OK or SD_ERR_INPUT. */
int sd_case_read(const char *path, struct cJSON **out, sd_error *err);

/** Parse a case's text (NUL-terminated; `path` names it in messages).
 *  Returns SD_OK or SD_ERR_INPUT. */
int sd_case_parse(const char *text, const char *path, struct cJSON **out,
                  sd_error *err);

/** Apply one "KEY=VALUE" override by dotted path (a.b[2].c or a.b.2.c);
 *  VALUE is JSON, or a plain string when it is not valid JSON. */
int sd_case_set(struct cJSON *root, const char *assignment, sd_error *err);

/** Validate the case and fill sim (no particle allocated yet).  Takes
 *  ownership of json. */
int sd_sim_setup(sd_sim *sim, struct cJSON *json, const char *case_path,
                 sd_error *err);

/** Estimated peak memory of the run (bytes). */
double sd_sim_memory_estimate(const sd_sim *sim);

/** Memory the machine can give (bytes; MemAvailable), or 0 if unknown. */
double sd_machine_memory_available(void);

/** Refuse a run that does not fit, allocate, generate, init every stage. */
int sd_sim_allocate(sd_sim *sim, sd_error *err);

/** uninit every stage and free everything (safe after a partial set-up). */
void sd_sim_free(sd_sim *sim);

/** A file a case names, as a path: relative ones are relative to the case
 *  file's folder, so a case and its plugins and meshes travel together. */
void sd_case_relative(const char *case_path, const char *file, char *out,
                      size_t n);

#endif

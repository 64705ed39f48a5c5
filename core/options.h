/**
 * @file options.h
 * @brief Option tables: one table per stage (or case section) is the
 * parser, the validator and the documentation of its JSON keys.
 *
 * A table is an array of sd_option ending with an entry whose key is NULL.
 * sd_options_apply() writes defaults into a struct, then every key of a
 * JSON object into its slot, rejecting unknown keys, wrong types and
 * values out of range with a message that names the JSON path and value.
 */
#ifndef SD_OPTIONS_H
#define SD_OPTIONS_H

#include <stddef.h>

#include "sd_error.h"

struct cJSON;

#define SD_OPT_STR_MAX 256

typedef enum sd_opt_type {
  SD_OPT_DOUBLE, /**< double */
  SD_OPT_INT,    /**< int (min/max apply) */
  SD_OPT_BOOL,   /**< int 0/1 */
  SD_OPT_STRING, /**< char[SD_OPT_STR_MAX] */
  SD_OPT_VEC3,   /**< double[3]; in 2D the y component is ignored */
  SD_OPT_CHOICE, /**< int: index into the '|'-separated choices */
} sd_opt_type;

typedef struct sd_option {
  const char *key;
  const char *help;  /**< one line */
  const char *units; /**< SI units, "1" for dimensionless, "" if none */
  sd_opt_type type;
  size_t offset;       /**< where the value goes in the target struct */
  double def;          /**< default (number, bool, choice index) */
  double min, max;     /**< inclusive range (numbers and each vec3 part) */
  int required;        /**< 1: no default, the key must be given */
  const char *choices; /**< SD_OPT_CHOICE: "a|b|c"; SD_OPT_STRING: default */
  double def_vec[3];   /**< SD_OPT_VEC3 default */
} sd_option;

/** Number of entries before the NULL key. */
int sd_options_count(const sd_option *opts);

/** Write every default of the table into target. */
void sd_options_defaults(const sd_option *opts, void *target);

/**
 * Apply the keys of JSON object obj (may be NULL: defaults only) at JSON
 * path `path` to target.  Keys listed in `reserved` ("a|b", may be NULL)
 * are skipped: the caller reads them.  Returns SD_OK or SD_ERR_INPUT.
 */
int sd_options_apply(const sd_option *opts, const struct cJSON *obj,
                     const char *path, const char *reserved, void *target,
                     sd_error *err);

/** Choice name of index k in "a|b|c" into buf; returns buf. */
const char *sd_choice_name(const char *choices, int k, char *buf, size_t n);

/** A JSON value printed compactly for messages (truncated); static buffer
 *  per call site is not needed: the caller gives buf. */
const char *sd_json_brief(const struct cJSON *v, char *buf, size_t n);

/** Join a path and a key ("a.b" + "c" -> "a.b.c"; "" + "c" -> "c"). */
void sd_path_key(char *out, size_t n, const char *path, const char *key);
/** Join a path and an index ("a.b" + 2 -> "a.b[2]"). */
void sd_path_index(char *out, size_t n, const char *path, int index);

/** Print the table as text (for `sphdem plugins`) or as Markdown rows. */
void sd_options_print(const sd_option *opts, int markdown, const char *indent);

#endif

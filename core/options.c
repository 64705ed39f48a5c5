/** @file options.c  Option tables: defaults, JSON parsing, validation, docs. */
#include "options.h"

#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

int sd_options_count(const sd_option *opts) {
  int n = 0;
  while (opts && opts[n].key)
    n++;
  return n;
}

void sd_options_defaults(const sd_option *opts, void *target) {
  char *base = target;
  for (int k = 0; opts && opts[k].key; k++) {
    const sd_option *o = &opts[k];
    void *slot = base + o->offset;
    switch (o->type) {
    case SD_OPT_DOUBLE:
      *(double *)slot = o->def;
      break;
    case SD_OPT_INT:
    case SD_OPT_BOOL:
    case SD_OPT_CHOICE:
      *(int *)slot = (int)o->def;
      break;
    case SD_OPT_STRING:
      snprintf(slot, SD_OPT_STR_MAX, "%s", o->choices ? o->choices : "");
      break;
    case SD_OPT_VEC3:
      memcpy(slot, o->def_vec, sizeof o->def_vec);
      break;
    }
  }
}

const char *sd_json_brief(const cJSON *v, char *buf, size_t n) {
  char *s = v ? cJSON_PrintUnformatted(v) : NULL;
  if (!s) {
    snprintf(buf, n, "(missing)");
    return buf;
  }
  if (strlen(s) > 60)
    snprintf(buf, n, "%.57s...", s);
  else
    snprintf(buf, n, "%s", s);
  cJSON_free(s);
  return buf;
}

void sd_path_key(char *out, size_t n, const char *path, const char *key) {
  if (path && *path)
    snprintf(out, n, "%s.%s", path, key);
  else
    snprintf(out, n, "%s", key);
}

void sd_path_index(char *out, size_t n, const char *path, int index) {
  snprintf(out, n, "%s[%d]", path, index);
}

const char *sd_choice_name(const char *choices, int k, char *buf, size_t n) {
  const char *s = choices;
  for (int i = 0; i < k && s; i++) {
    s = strchr(s, '|');
    if (s)
      s++;
  }
  if (!s) {
    snprintf(buf, n, "?");
    return buf;
  }
  size_t len = strcspn(s, "|");
  snprintf(buf, n, "%.*s", (int)len, s);
  return buf;
}

/* Index of name among "a|b|c", or -1. */
static int choice_index(const char *choices, const char *name) {
  size_t len = strlen(name);
  int k = 0;
  for (const char *s = choices; s; k++) {
    size_t l = strcspn(s, "|");
    if (l == len && strncmp(s, name, len) == 0)
      return k;
    s = strchr(s, '|');
    if (s)
      s++;
  }
  return -1;
}

/* Is key one of the '|'-separated names in list? */
static int in_list(const char *list, const char *key) {
  return list && choice_index(list, key) >= 0;
}

static int range_error(sd_error *err, const char *path, const sd_option *o,
                       double v) {
  return sd_error_set(err, SD_ERR_INPUT, "%s = %.10g is outside [%g, %g] (%s)",
                      path, v, o->min, o->max, o->help);
}

static int apply_one(const sd_option *o, const cJSON *v, const char *path,
                     void *slot, sd_error *err) {
  char b[96];
  switch (o->type) {
  case SD_OPT_DOUBLE:
  case SD_OPT_INT: {
    if (!cJSON_IsNumber(v))
      return sd_error_set(err, SD_ERR_INPUT, "%s = %s must be a number (%s)",
                          path, sd_json_brief(v, b, sizeof b), o->help);
    double x = v->valuedouble;
    if (!isfinite(x) || x < o->min || x > o->max)
      return range_error(err, path, o, x);
    if (o->type == SD_OPT_INT) {
      if (x != floor(x))
        return sd_error_set(err, SD_ERR_INPUT,
                            "%s = %.10g must be an integer (%s)", path, x,
                            o->help);
      *(int *)slot = (int)x;
    } else {
      *(double *)slot = x;
    }
    return SD_OK;
  }
  case SD_OPT_BOOL:
    if (!cJSON_IsBool(v))
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s = %s must be true or false (%s)", path,
                          sd_json_brief(v, b, sizeof b), o->help);
    *(int *)slot = cJSON_IsTrue(v);
    return SD_OK;
  case SD_OPT_STRING:
    if (!cJSON_IsString(v) || strlen(v->valuestring) >= SD_OPT_STR_MAX)
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s = %s must be a string of under %d characters "
                          "(%s)",
                          path, sd_json_brief(v, b, sizeof b), SD_OPT_STR_MAX,
                          o->help);
    snprintf(slot, SD_OPT_STR_MAX, "%s", v->valuestring);
    return SD_OK;
  case SD_OPT_CHOICE: {
    int k = cJSON_IsString(v) ? choice_index(o->choices, v->valuestring) : -1;
    if (k < 0)
      return sd_error_set(err, SD_ERR_INPUT, "%s = %s must be one of: %s", path,
                          sd_json_brief(v, b, sizeof b), o->choices);
    *(int *)slot = k;
    return SD_OK;
  }
  case SD_OPT_VEC3: {
    if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 3)
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s = %s must be an array of 3 numbers [x, y, z] "
                          "(%s)",
                          path, sd_json_brief(v, b, sizeof b), o->help);
    double *out = slot;
    for (int d = 0; d < 3; d++) {
      const cJSON *e = cJSON_GetArrayItem(v, d);
      char p[512];
      sd_path_index(p, sizeof p, path, d);
      if (!cJSON_IsNumber(e))
        return sd_error_set(err, SD_ERR_INPUT, "%s = %s must be a number", p,
                            sd_json_brief(e, b, sizeof b));
      if (!isfinite(e->valuedouble) || e->valuedouble < o->min ||
          e->valuedouble > o->max)
        return range_error(err, p, o, e->valuedouble);
      out[d] = e->valuedouble;
    }
    return SD_OK;
  }
  }
  return SD_OK;
}

int sd_options_apply(const sd_option *opts, const cJSON *obj, const char *path,
                     const char *reserved, void *target, sd_error *err) {
  char p[512];
  sd_options_defaults(opts, target);
  if (obj && !cJSON_IsObject(obj)) {
    char b[96];
    return sd_error_set(err, SD_ERR_INPUT, "%s = %s must be an object",
                        path && *path ? path : "(top level)",
                        sd_json_brief(obj, b, sizeof b));
  }
  /* Unknown keys first: a misspelt key would otherwise hide behind a
   * default and the user would never know. */
  for (const cJSON *it = obj ? obj->child : NULL; it; it = it->next) {
    if (in_list(reserved, it->string))
      continue;
    int k = 0;
    while (opts && opts[k].key && strcmp(opts[k].key, it->string) != 0)
      k++;
    if (!opts || !opts[k].key) {
      char known[512] = "";
      size_t used = 0;
      for (int j = 0; opts && opts[j].key && used + 40 < sizeof known; j++)
        used += (size_t)snprintf(known + used, sizeof known - used, "%s%s",
                                 j ? ", " : "", opts[j].key);
      for (const char *r = reserved; r && *r && used + 40 < sizeof known;) {
        size_t l = strcspn(r, "|");
        used += (size_t)snprintf(known + used, sizeof known - used, "%s%.*s",
                                 used ? ", " : "", (int)l, r);
        r += l + (r[l] == '|');
      }
      sd_path_key(p, sizeof p, path, it->string);
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s: unknown key (allowed here: %s)", p,
                          used ? known : "none");
    }
  }
  for (int k = 0; opts && opts[k].key; k++) {
    const sd_option *o = &opts[k];
    const cJSON *v = obj ? cJSON_GetObjectItemCaseSensitive(obj, o->key) : NULL;
    sd_path_key(p, sizeof p, path, o->key);
    if (!v) {
      if (o->required)
        return sd_error_set(err, SD_ERR_INPUT, "%s is required (%s)", p,
                            o->help);
      continue;
    }
    int rc = apply_one(o, v, p, (char *)target + o->offset, err);
    if (rc)
      return rc;
  }
  return SD_OK;
}

static void format_default(const sd_option *o, char *buf, size_t n) {
  char c[64];
  if (o->required) {
    snprintf(buf, n, "required");
    return;
  }
  switch (o->type) {
  case SD_OPT_DOUBLE:
  case SD_OPT_INT:
    snprintf(buf, n, "%g", o->def);
    break;
  case SD_OPT_BOOL:
    snprintf(buf, n, "%s", o->def ? "true" : "false");
    break;
  case SD_OPT_STRING:
    snprintf(buf, n, "\"%s\"", o->choices ? o->choices : "");
    break;
  case SD_OPT_CHOICE:
    snprintf(buf, n, "\"%s\"",
             sd_choice_name(o->choices, (int)o->def, c, sizeof c));
    break;
  case SD_OPT_VEC3:
    snprintf(buf, n, "[%g, %g, %g]", o->def_vec[0], o->def_vec[1],
             o->def_vec[2]);
    break;
  }
}

static const char *type_name(const sd_option *o) {
  static const char *const names[] = {"number", "integer", "bool",
                                      "string", "[x,y,z]", "choice"};
  return names[o->type];
}

static void format_range(const sd_option *o, char *buf, size_t n) {
  if (o->type == SD_OPT_CHOICE)
    snprintf(buf, n, "%s", o->choices);
  else if (o->type == SD_OPT_DOUBLE || o->type == SD_OPT_INT ||
           o->type == SD_OPT_VEC3)
    snprintf(buf, n, "[%g, %g]", o->min, o->max);
  else
    buf[0] = '\0';
}

/* A markdown table cell: '|' (choice lists, |g|) would end the cell. */
static void md_cell(const char *s) {
  fputs(" ", stdout);
  for (; *s; s++) {
    if (*s == '|')
      putchar('\\');
    putchar(*s);
  }
  fputs(" |", stdout);
}

void sd_options_print(const sd_option *opts, int markdown, const char *indent) {
  char def[128], range[160];
  if (markdown && opts && opts[0].key) {
    printf("| key | type | units | default | range | meaning |\n");
    printf("|---|---|---|---|---|---|\n");
  }
  for (int k = 0; opts && opts[k].key; k++) {
    const sd_option *o = &opts[k];
    format_default(o, def, sizeof def);
    format_range(o, range, sizeof range);
    if (markdown) {
      printf("| `%s` | %s | %s |", o->key, type_name(o),
             *o->units ? o->units : "-");
      md_cell(def);
      md_cell(*range ? range : "-");
      md_cell(o->help);
      putchar('\n');
    } else
      printf("%s%-18s %-8s %-8s default %-14s %s%s%s\n", indent, o->key,
             type_name(o), *o->units ? o->units : "-", def, o->help,
             *range ? "  range " : "", range);
  }
}

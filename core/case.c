/** @file case.c  Case file reading, overrides, validation and set-up. */
#include "case.h"

#include <cJSON.h>
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "options.h"

#define BIG 1e12

/* ---- Sections of the case, each described by one option table. ---- */

typedef struct top_opts {
  char name[SD_OPT_STR_MAX];
  char description[SD_OPT_STR_MAX];
  int dim;
  double dp;
} top_opts;

/* clang-format off */
static const sd_option top_table[] = {
    {"name", "case name", "", SD_OPT_STRING, offsetof(top_opts, name), 0, 0, 0, 0, "", {0}},
    {"description", "one line on what the case is", "", SD_OPT_STRING,
      offsetof(top_opts, description), 0, 0, 0, 0, "", {0}},
    {"dim", "2 (x-z plane) or 3", "1", SD_OPT_INT, offsetof(top_opts, dim), 3, 2, 3, 1, NULL, {0}},
    {"dp", "particle spacing", "m", SD_OPT_DOUBLE, offsetof(top_opts, dp), 0, 1e-6, 100, 1, NULL,
      {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */
static const char top_sections[] =
    "time|physics|domain|particles|integrator|pipeline|output|guard|plugins|"
    "materials|bodies|walls";

typedef struct time_opts {
  double end, dt_max, dt_min;
} time_opts;
/* clang-format off */
static const sd_option time_table[] = {
    {"end", "end time of the run", "s", SD_OPT_DOUBLE, offsetof(time_opts, end), 0, 0, 1e9, 1, NULL,
      {0}},
    {"dt_max", "largest time step", "s", SD_OPT_DOUBLE, offsetof(time_opts, dt_max), 1e-3, 1e-12,
      1e6, 0, NULL, {0}},
    {"dt_min", "a step below this means the run has collapsed (exit 3)", "s", SD_OPT_DOUBLE,
      offsetof(time_opts, dt_min), 1e-12, 0, 1e6, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

typedef struct physics_opts {
  double gravity[3];
  double rho0, h_over_dp, c0, coef_sound, gamma;
  int kernel;
} physics_opts;
/* clang-format off */
static const sd_option physics_table[] = {
    {"gravity", "gravitational acceleration", "m/s^2", SD_OPT_VEC3, offsetof(physics_opts, gravity),
      0, -1e6, 1e6, 0, NULL, {0, 0, -9.81}},
    {"rho0", "reference density of the fluid", "kg/m^3", SD_OPT_DOUBLE,
      offsetof(physics_opts, rho0), 1000, 1e-6, 1e6, 0, NULL, {0}},
    {"h_over_dp", "smoothing length over dp (kernel support is 2h)", "1", SD_OPT_DOUBLE,
      offsetof(physics_opts, h_over_dp), 1.7320508075688772, 0.5, 4, 0, NULL, {0}},
    {"c0", "numerical speed of sound; 0: coef_sound sqrt(|g| H), H the height of the initial fluid",
      "m/s", SD_OPT_DOUBLE, offsetof(physics_opts, c0), 0, 0, 1e6, 0, NULL, {0}},
    {"coef_sound", "c0 over sqrt(|g| H) when c0 is 0 (DualSPHysics' coefsound)", "1",
      SD_OPT_DOUBLE, offsetof(physics_opts, coef_sound), 20, 1, 1000, 0, NULL, {0}},
    {"gamma", "exponent of the Tait equation of state", "1", SD_OPT_DOUBLE,
      offsetof(physics_opts, gamma), 7, 1, 10, 0, NULL, {0}},
    {"kernel", "smoothing kernel of every pair sum in the case (cubic spline, Wendland C2)", "",
      SD_OPT_CHOICE, offsetof(physics_opts, kernel), 0, 0, 0, 0, SD_KERNEL_CHOICES, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

typedef struct domain_opts {
  double min[3], max[3];
} domain_opts;
/* clang-format off */
static const sd_option domain_table[] = {
    {"min", "lower corner of the domain: particles beyond it are lost", "m", SD_OPT_VEC3,
      offsetof(domain_opts, min), 0, -BIG, BIG, 1, NULL, {0}},
    {"max", "upper corner of the domain", "m", SD_OPT_VEC3, offsetof(domain_opts, max), 0, -BIG,
      BIG, 1, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

typedef struct output_opts {
  double every;
} output_opts;
/* clang-format off */
static const sd_option output_table[] = {
    {"every", "default interval of the output pipeline", "s", SD_OPT_DOUBLE,
      offsetof(output_opts, every), 0.01, 1e-9, 1e9, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

typedef struct guard_opts {
  int check_every, good_every;
  double max_lost, max_mach, min_density;
} guard_opts;
/* clang-format off */
static const sd_option guard_table[] = {
    {"check_every", "steps between checks for NaN and lost particles", "1", SD_OPT_INT,
      offsetof(guard_opts, check_every), 1, 1, 1000000, 0, NULL, {0}},
    {"good_every", "steps between in-memory copies of the last good state", "1", SD_OPT_INT,
      offsetof(guard_opts, good_every), 100, 1, 100000000, 0, NULL, {0}},
    {"max_lost_fraction",
      "fraction of fluid particles that may leave the ""domain before the run is called unphysical",
      "1", SD_OPT_DOUBLE, offsetof(guard_opts, max_lost), 0.01, 0, 1, 0, NULL, {0}},
    {"max_mach",
      "fluid speed, in units of the sound speed c0, above which a fluid particle is removed and counted as lost (0: no bound)",
      "1", SD_OPT_DOUBLE, offsetof(guard_opts, max_mach), 1, 0, 1e6, 0, NULL, {0}},
    {"min_density_ratio",
      "fluid density, in units of rho0, at or below which a fluid particle is removed and counted as lost (0: only a density <= 0, which no state may have)",
      "1", SD_OPT_DOUBLE, offsetof(guard_opts, min_density), 0, 0, 0.999, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

/* The tables, for `sphdem plugins --markdown` (docs/options.md). */
const sd_case_section sd_case_sections[] = {{"(top level)", top_table},
                                            {"time", time_table},
                                            {"physics", physics_table},
                                            {"domain", domain_table},
                                            {"output", output_table},
                                            {"guard", guard_table},
                                            {NULL, NULL}};

/* ---- Reading and overriding ---- */

int sd_case_read(const char *path, cJSON **out, sd_error *err) {
  *out = NULL;
  FILE *f = fopen(path, "rb");
  if (!f)
    return sd_error_set(err, SD_ERR_INPUT, "%s: cannot open: %s", path,
                        strerror(errno));
  fseek(f, 0, SEEK_END);
  long len = ftell(f);
  fseek(f, 0, SEEK_SET);
  if (len < 0 || len > (64L << 20)) {
    fclose(f);
    return sd_error_set(err, SD_ERR_INPUT, "%s: not a case file (size %ld)",
                        path, len);
  }
  char *text = sd_malloc((size_t)len + 1);
  size_t got = fread(text, 1, (size_t)len, f);
  fclose(f);
  text[got] = '\0';
  const int rc = sd_case_parse(text, path, out, err);
  free(text);
  return rc;
}

int sd_case_parse(const char *text, const char *path, cJSON **out,
                  sd_error *err) {
  *out = NULL;
  const char *end = NULL;
  cJSON *root = cJSON_ParseWithOpts(text, &end, 1);
  if (!root) {
    /* Point at the line and column where parsing stopped. */
    int line = 1, col = 1;
    for (const char *c = text; end && c < end && *c; c++, col++)
      if (*c == '\n') {
        line++;
        col = 0;
      }
    char near[24] = "";
    for (int k = 0; end && end[k] && k < 20; k++)
      near[k] =
          (end[k] == '\n' || end[k] == '\t' || end[k] == '\r') ? ' ' : end[k];
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s:%d:%d: invalid JSON near \"%s\" (a missing comma "
                        "or quote?)",
                        path, line, col, near);
  }
  if (!cJSON_IsObject(root)) {
    cJSON_Delete(root);
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s: the top level must be a JSON object", path);
  }
  *out = root;
  return SD_OK;
}

/* The element of array `a` named `name`: a string equal to it (a stage
 * without options) or an object whose "stage" or "name" is it.  A string
 * that the path goes through becomes {"stage": name}.  Sets *count to
 * the number of matches (only a single one is used). */
static cJSON *element_named(cJSON *a, const char *name, int *count) {
  cJSON *found = NULL, *e;
  *count = 0;
  cJSON_ArrayForEach(e, a) {
    const cJSON *st = cJSON_GetObjectItemCaseSensitive(e, "stage"),
                *nm = cJSON_GetObjectItemCaseSensitive(e, "name");
    const int hit = (cJSON_IsString(e) && !strcmp(e->valuestring, name)) ||
                    (cJSON_IsString(st) && !strcmp(st->valuestring, name)) ||
                    (cJSON_IsString(nm) && !strcmp(nm->valuestring, name));
    if (hit && !(*count)++)
      found = e;
  }
  return *count == 1 ? found : NULL;
}

int sd_case_set(cJSON *root, const char *assignment, sd_error *err) {
  const char *eq = strchr(assignment, '=');
  if (!eq || eq == assignment)
    return sd_error_set(err, SD_ERR_INPUT,
                        "--set %s: expected KEY=VALUE (e.g. time.end=0.5)",
                        assignment);
  char key[512];
  snprintf(key, sizeof key, "%.*s", (int)(eq - assignment), assignment);
  /* The value is JSON, whole (a number with anything after it, "0.04x",
   * "1e", is refused rather than read as its start), else a bare string
   * ("cubic"); one that starts as a number must be quoted to be a string. */
  const char *vend = NULL;
  cJSON *value = cJSON_ParseWithOpts(eq + 1, &vend, 1);
  if (!value) {
    char *nend;
    (void)strtod(eq + 1, &nend);
    if (nend != eq + 1 || strchr("[{\"", eq[1]))
      return sd_error_set(
          err, SD_ERR_INPUT,
          "--set %s: \"%s\" is not a whole value (a number, true/false, null, "
          "[...], {...} or a string; quote a string that starts like a "
          "number: '%.*s=\"%s\"')",
          assignment, eq + 1, (int)(eq - assignment), assignment, eq + 1);
    value = cJSON_CreateString(eq + 1);
  }
  /* Split "a.b[2].c" into tokens a, b, [2], c. */
  cJSON *node = root;
  char *s = key;
  char done[512] = "";
  while (*s) {
    int is_index = 0;
    char tok[256];
    size_t l;
    if (*s == '[') {
      l = strcspn(s + 1, "]");
      snprintf(tok, sizeof tok, "%.*s", (int)l, s + 1);
      s += l + 1 + (s[l + 1] == ']');
      is_index = 1;
    } else {
      l = strcspn(s, ".[");
      snprintf(tok, sizeof tok, "%.*s", (int)l, s);
      s += l;
      is_index = cJSON_IsArray(node) && l > 0 && isdigit((unsigned char)tok[0]);
    }
    if (*s == '.')
      s++;
    int last = *s == '\0';
    if (!*tok) {
      cJSON_Delete(value);
      return sd_error_set(err, SD_ERR_INPUT, "--set %s: empty key in path",
                          assignment);
    }
    if (is_index && cJSON_IsArray(node) &&
        !isdigit((unsigned char)tok[0])) { /* [NAME]: the element named so */
      int count;
      cJSON *e = element_named(node, tok, &count);
      if (!e) {
        cJSON_Delete(value);
        return sd_error_set(
            err, SD_ERR_INPUT, "--set %s: %s[%s]: %s", assignment,
            *done ? done : "(top level)", tok,
            count > 1 ? "more than one element has that name: use its index"
                      : "no element has that stage or name");
      }
      if (last) { /* the element itself: null removes it, a value replaces it */
        if (cJSON_IsNull(value)) {
          cJSON_Delete(value);
          cJSON_Delete(cJSON_DetachItemViaPointer(node, e));
        } else {
          cJSON_ReplaceItemViaPointer(node, e, value);
        }
        return SD_OK;
      }
      if (cJSON_IsString(e)) { /* a stage named alone: give it its options */
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "stage", e->valuestring);
        int k = 0;
        for (cJSON *c = node->child; c != e; c = c->next)
          k++;
        cJSON_ReplaceItemInArray(node, k, o);
        e = o;
      }
      node = e;
      snprintf(done + strlen(done), sizeof done - strlen(done), "[%s]", tok);
      continue;
    }
    if (is_index) {
      char *endp;
      long k = strtol(tok, &endp, 10);
      int size = cJSON_IsArray(node) ? cJSON_GetArraySize(node) : -1;
      /* One past the end, as the last key, appends (a stage to a phase). */
      const int append = last && k == size && !cJSON_IsNull(value);
      if (*endp || k < 0 || (k >= size && !append)) {
        cJSON_Delete(value);
        return sd_error_set(err, SD_ERR_INPUT,
                            "--set %s: %s[%s] does not exist (%s)", assignment,
                            *done ? done : "(top level)", tok,
                            size < 0 ? "not an array" : "index out of range");
      }
      if (last) {
        if (cJSON_IsNull(value)) { /* null removes the element */
          cJSON_Delete(value);
          cJSON_DeleteItemFromArray(node, (int)k);
        } else if (append) {
          cJSON_AddItemToArray(node, value);
        } else {
          cJSON_ReplaceItemInArray(node, (int)k, value);
        }
        return SD_OK;
      }
      node = cJSON_GetArrayItem(node, (int)k);
      snprintf(done + strlen(done), sizeof done - strlen(done), "[%ld]", k);
      continue;
    }
    if (!cJSON_IsObject(node)) {
      cJSON_Delete(value);
      return sd_error_set(err, SD_ERR_INPUT,
                          "--set %s: %s is not an object, cannot hold key "
                          "\"%s\"",
                          assignment, *done ? done : "(top level)", tok);
    }
    cJSON *child = cJSON_GetObjectItemCaseSensitive(node, tok);
    if (last) {
      if (cJSON_IsNull(value)) { /* null removes the key (if there) */
        cJSON_Delete(value);
        cJSON_DeleteItemFromObjectCaseSensitive(node, tok);
      } else if (child)
        cJSON_ReplaceItemInObjectCaseSensitive(node, tok, value);
      else
        cJSON_AddItemToObject(node, tok, value);
      return SD_OK;
    }
    if (!child)
      child = cJSON_AddObjectToObject(node, tok);
    node = child;
    snprintf(done + strlen(done), sizeof done - strlen(done), "%s%s",
             *done ? "." : "", tok);
  }
  cJSON_Delete(value);
  return SD_OK;
}

/* ---- Set-up ---- */

static const char *const phase_key[SD_NPHASES] = {"rates", "after_step",
                                                  "output"};

/* Resolve the names of one pipeline list, appending unknown ones to `bad`. */
static int read_pipeline_list(sd_sim *sim, const cJSON *list, int phase,
                              double every_default, char *bad, size_t nbad,
                              sd_error *err) {
  char path[128], b[96];
  snprintf(path, sizeof path, "pipeline.%s", phase_key[phase]);
  if (!cJSON_IsArray(list))
    return sd_error_set(err, SD_ERR_INPUT, "%s = %s must be an array of stages",
                        path, sd_json_brief(list, b, sizeof b));
  int n = cJSON_GetArraySize(list);
  sim->pipe[phase] = sd_calloc((size_t)n, sizeof(sd_instance));
  sim->npipe[phase] = n;
  for (int k = 0; k < n; k++) {
    const cJSON *item = cJSON_GetArrayItem(list, k);
    sd_instance *in = &sim->pipe[phase][k];
    snprintf(in->path, sizeof in->path, "%s[%d]", path, k);
    in->every = every_default;
    const cJSON *name = cJSON_IsString(item)
                            ? item
                            : cJSON_GetObjectItemCaseSensitive(item, "stage");
    if (!cJSON_IsString(name))
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s = %s must be a stage name or an object with "
                          "\"stage\"",
                          in->path, sd_json_brief(item, b, sizeof b));
    in->stage = sd_stage_find(name->valuestring);
    if (!in->stage) {
      size_t used = strlen(bad);
      snprintf(bad + used, nbad - used, "%s%s = \"%s\"", used ? "; " : "",
               in->path, name->valuestring);
      continue;
    }
    if (!(in->stage->phases & (1u << phase))) {
      char allowed[64] = "";
      for (int p = 0; p < SD_NPHASES; p++)
        if (in->stage->phases & (1u << p))
          snprintf(allowed + strlen(allowed), sizeof allowed - strlen(allowed),
                   "%s%s", *allowed ? "|" : "", phase_key[p]);
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s = \"%s\": this stage runs in pipeline.%s, not "
                          "in %s",
                          in->path, in->stage->name, allowed, path);
    }
  }
  return SD_OK;
}

/* "bodies", "materials" and "walls" belong to the stage that owns the
 * bodies (SD_STAGE_BODIES): exactly one must be in the pipeline when the
 * case has any of them, so that nothing in the case is silently ignored. */
static int check_body_sections(const sd_sim *sim, const cJSON *json,
                               sd_error *err) {
  const sd_instance *owner = NULL;
  const int owners = sd_sim_count_flag(sim, SD_STAGE_BODIES, &owner);
  if (owners > 1)
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s: a second stage that owns the bodies; the "
                        "pipeline may hold only one",
                        owner->path);
  static const char *const sections[] = {"bodies", "materials", "walls"};
  for (int k = 0; k < 3; k++)
    if (!owners && cJSON_GetObjectItemCaseSensitive(json, sections[k]))
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s: given, but no stage in the pipeline reads it "
                          "(add \"dem.bodies\" to pipeline.after_step)",
                          sections[k]);
  return SD_OK;
}

/* Options of every resolved instance; run after all names are known. */
static int read_instance_options(sd_sim *sim, const cJSON *lists[SD_NPHASES],
                                 sd_error *err) {
  char b[96], p[256];
  for (int phase = 0; phase < SD_NPHASES; phase++)
    for (int k = 0; k < sim->npipe[phase]; k++) {
      sd_instance *in = &sim->pipe[phase][k];
      const cJSON *item = cJSON_GetArrayItem(lists[phase], k);
      const cJSON *obj = cJSON_IsObject(item) ? item : NULL;
      const sd_stage *st = in->stage;
      if (st->version < 1 || st->version > SD_STAGE_V2)
        return sd_error_set(err, SD_ERR_INPUT,
                            "%s: stage \"%s\" has interface version %d, this "
                            "core knows 1..%d",
                            in->path, st->name, st->version, SD_STAGE_V2);
      in->priv = sd_calloc(1, st->priv_size ? st->priv_size : 1);
      const char *reserved =
          phase == SD_PHASE_OUTPUT ? "stage|name|every" : "stage|name";
      if (obj && cJSON_GetObjectItemCaseSensitive(obj, "kernel")) {
        sd_path_key(p, sizeof p, in->path, "kernel");
        return sd_error_set(err, SD_ERR_INPUT,
                            "%s: the kernel is chosen once for the case: set "
                            "physics.kernel instead",
                            p);
      }
      int rc =
          sd_options_apply(st->options, obj, in->path, reserved, in->priv, err);
      if (rc)
        return rc;
      const cJSON *nm =
          obj ? cJSON_GetObjectItemCaseSensitive(obj, "name") : NULL;
      if (nm) {
        sd_path_key(p, sizeof p, in->path, "name");
        if (!cJSON_IsString(nm) || !*nm->valuestring ||
            strlen(nm->valuestring) >= sizeof in->name)
          return sd_error_set(err, SD_ERR_INPUT,
                              "%s = %s must be a non-empty string", p,
                              sd_json_brief(nm, b, sizeof b));
        snprintf(in->name, sizeof in->name, "%s", nm->valuestring);
      } else if (st->flags & SD_STAGE_PROBE) {
        return sd_error_set(err, SD_ERR_INPUT,
                            "%s.name is required: it names the probe's column "
                            "in probes.csv",
                            in->path);
      }
      const cJSON *ev =
          obj ? cJSON_GetObjectItemCaseSensitive(obj, "every") : NULL;
      if (ev) {
        sd_path_key(p, sizeof p, in->path, "every");
        if (!cJSON_IsNumber(ev) || !(ev->valuedouble > 0) ||
            !isfinite(ev->valuedouble))
          return sd_error_set(err, SD_ERR_INPUT,
                              "%s = %s must be a positive number of seconds", p,
                              sd_json_brief(ev, b, sizeof b));
        in->every = ev->valuedouble;
      }
      if (*in->name)
        snprintf(in->label, sizeof in->label, "%s@%s", st->name, in->name);
      else
        snprintf(in->label, sizeof in->label, "%s", st->name);
    }
  return SD_OK;
}

static int read_plugins(const cJSON *list, const char *case_path,
                        sd_error *err) {
  char b[96], p[64];
  if (!list)
    return SD_OK;
  if (!cJSON_IsArray(list))
    return sd_error_set(err, SD_ERR_INPUT,
                        "plugins = %s must be an array of file names",
                        sd_json_brief(list, b, sizeof b));
  for (int k = 0; k < cJSON_GetArraySize(list); k++) {
    const cJSON *it = cJSON_GetArrayItem(list, k);
    snprintf(p, sizeof p, "plugins[%d]", k);
    if (!cJSON_IsString(it))
      return sd_error_set(err, SD_ERR_INPUT, "%s = %s must be a file name", p,
                          sd_json_brief(it, b, sizeof b));
    char file[4096];
    sd_case_relative(case_path, it->valuestring, file, sizeof file);
    int rc = sd_plugin_load(file, p, err);
    if (rc)
      return rc;
  }
  return SD_OK;
}

int sd_sim_setup(sd_sim *sim, cJSON *json, const char *case_path,
                 sd_error *err) {
  memset(sim, 0, sizeof *sim);
  sd_particles_init(&sim->P);
  sd_grid_init(&sim->grid);
  sim->case_json = json;
  snprintf(sim->case_path, sizeof sim->case_path, "%s", case_path);
  sim->threads = 1;
  char b[96];

  top_opts top;
  int rc = sd_options_apply(top_table, json, "", top_sections, &top, err);
  if (rc)
    return rc;
  snprintf(sim->name, sizeof sim->name, "%s", top.name);
  sim->dim = top.dim;
  sim->dp = top.dp;

  time_opts tm;
  physics_opts ph;
  domain_opts dom;
  output_opts out;
  guard_opts gd;
  const cJSON *sec;
  sec = cJSON_GetObjectItemCaseSensitive(json, "time");
  if (!sec)
    return sd_error_set(err, SD_ERR_INPUT,
                        "time is required: an object with at least \"end\"");
  if ((rc = sd_options_apply(time_table, sec, "time", NULL, &tm, err)))
    return rc;
  if ((rc = sd_options_apply(physics_table,
                             cJSON_GetObjectItemCaseSensitive(json, "physics"),
                             "physics", NULL, &ph, err)))
    return rc;
  sec = cJSON_GetObjectItemCaseSensitive(json, "domain");
  if (!sec)
    return sd_error_set(err, SD_ERR_INPUT,
                        "domain is required: {\"min\": [x,y,z], \"max\": "
                        "[x,y,z]}");
  if ((rc = sd_options_apply(domain_table, sec, "domain", NULL, &dom, err)))
    return rc;
  if ((rc = sd_options_apply(output_table,
                             cJSON_GetObjectItemCaseSensitive(json, "output"),
                             "output", NULL, &out, err)))
    return rc;
  if ((rc = sd_options_apply(guard_table,
                             cJSON_GetObjectItemCaseSensitive(json, "guard"),
                             "guard", NULL, &gd, err)))
    return rc;
  if (tm.dt_min >= tm.dt_max)
    return sd_error_set(err, SD_ERR_INPUT,
                        "time.dt_min = %g must be below time.dt_max = %g",
                        tm.dt_min, tm.dt_max);
  sim->t_end = tm.end;
  sim->dt_max = tm.dt_max;
  sim->dt_min = tm.dt_min;
  memcpy(sim->gravity, ph.gravity, sizeof ph.gravity);
  sim->rho0 = ph.rho0;
  sim->h = ph.h_over_dp * sim->dp;
  sd_kernel_init(&sim->kernel, ph.kernel, sim->dim, sim->h);
  if (sim->dim == 2)
    dom.min[1] = dom.max[1] = sim->gravity[1] = 0;
  for (int d = 0; d < 3; d++) {
    if (sim->dim == 2 && d == 1)
      continue;
    if (!(dom.max[d] > dom.min[d]))
      return sd_error_set(err, SD_ERR_INPUT,
                          "domain: empty: max[%d] = %g is not above min[%d] = "
                          "%g",
                          d, dom.max[d], d, dom.min[d]);
  }
  memcpy(sim->domain_min, dom.min, sizeof dom.min);
  memcpy(sim->domain_max, dom.max, sizeof dom.max);
  sim->guard_check_every = gd.check_every;
  sim->guard_good_every = gd.good_every;
  sim->guard_max_lost = gd.max_lost;
  sim->guard_max_mach = gd.max_mach;
  sim->guard_min_density = gd.min_density;

  /* Geometry. */
  const cJSON *parts = cJSON_GetObjectItemCaseSensitive(json, "particles");
  if (parts && !cJSON_IsArray(parts))
    return sd_error_set(err, SD_ERR_INPUT,
                        "particles = %s must be an array of regions",
                        sd_json_brief(parts, b, sizeof b));
  sim->ngeom = parts ? cJSON_GetArraySize(parts) : 0;
  sim->geom = sd_calloc((size_t)sim->ngeom, sizeof(sd_geom));
  for (int k = 0; k < sim->ngeom; k++) {
    char p[64];
    sd_path_index(p, sizeof p, "particles", k);
    if ((rc = sd_geom_parse(cJSON_GetArrayItem(parts, k), p, sim, &sim->geom[k],
                            err)))
      return rc;
  }
  if ((rc = sd_geom_check(sim->geom, sim->ngeom, sim, err)))
    return rc;
  sd_geom_prepare(sim->geom, sim->ngeom, sim);
  sim->n_planned = 0;
  for (int k = 0; k < sim->ngeom; k++)
    sim->n_planned += sd_geom_generate(&sim->geom[k], sim, 0);

  /* Speed of sound: given, or from the still-water height (docs/method.md §2:
   * c0 = coefsound sqrt(g H_swl), ten times the dam-break front speed). */
  double zlo = INFINITY, zhi = -INFINITY;
  for (int k = 0; k < sim->ngeom; k++)
    if (sim->geom[k].type == SD_GEOM_FLUID_BOX) {
      zlo = fmin(zlo, sim->geom[k].min[2]);
      zhi = fmax(zhi, sim->geom[k].max[2]);
    }
  sim->h_swl = zhi > zlo ? zhi - zlo : 0;
  const double gnorm =
      sqrt(ph.gravity[0] * ph.gravity[0] + ph.gravity[1] * ph.gravity[1] +
           ph.gravity[2] * ph.gravity[2]);
  sim->gamma = ph.gamma;
  sim->c0 = ph.c0 > 0 ? ph.c0 : ph.coef_sound * sqrt(gnorm * sim->h_swl);
  sim->B = sim->rho0 * sim->c0 * sim->c0 / sim->gamma;

  /* Plugins before names: a case may name stages its plugin brings. */
  if ((rc = read_plugins(cJSON_GetObjectItemCaseSensitive(json, "plugins"),
                         case_path, err)))
    return rc;

  /* Integrator. */
  const cJSON *ig = cJSON_GetObjectItemCaseSensitive(json, "integrator");
  const cJSON *ty = ig ? cJSON_GetObjectItemCaseSensitive(ig, "type") : NULL;
  if (ig && !cJSON_IsObject(ig))
    return sd_error_set(err, SD_ERR_INPUT,
                        "integrator = %s must be an object {\"type\": ...}",
                        sd_json_brief(ig, b, sizeof b));
  if (ty && !cJSON_IsString(ty))
    return sd_error_set(err, SD_ERR_INPUT,
                        "integrator.type = %s must be a string",
                        sd_json_brief(ty, b, sizeof b));
  const char *iname = ty ? ty->valuestring : "symplectic";
  sim->integrator = sd_integrator_find(iname);
  if (!sim->integrator)
    return sd_error_set(err, SD_ERR_INPUT,
                        "integrator.type = \"%s\": unknown integrator (see "
                        "`sphdem plugins`)",
                        iname);
  sim->integrator_priv = sd_calloc(1, sim->integrator->priv_size + 1);
  if ((rc = sd_options_apply(sim->integrator->options, ig, "integrator", "type",
                             sim->integrator_priv, err)))
    return rc;

  /* Pipeline: every name first, all unknown ones in one message. */
  const cJSON *pl = cJSON_GetObjectItemCaseSensitive(json, "pipeline");
  if (pl && !cJSON_IsObject(pl))
    return sd_error_set(err, SD_ERR_INPUT,
                        "pipeline = %s must be an object with rates, "
                        "after_step, output",
                        sd_json_brief(pl, b, sizeof b));
  for (const cJSON *it = pl ? pl->child : NULL; it; it = it->next) {
    int known = 0;
    for (int p = 0; p < SD_NPHASES; p++)
      known |= strcmp(it->string, phase_key[p]) == 0;
    if (!known)
      return sd_error_set(err, SD_ERR_INPUT,
                          "pipeline.%s: unknown key (allowed here: rates, "
                          "after_step, output)",
                          it->string);
  }
  const cJSON *lists[SD_NPHASES];
  char bad[1024] = "";
  for (int p = 0; p < SD_NPHASES; p++) {
    lists[p] = pl ? cJSON_GetObjectItemCaseSensitive(pl, phase_key[p]) : NULL;
    if (lists[p] && (rc = read_pipeline_list(sim, lists[p], p, out.every, bad,
                                             sizeof bad, err)))
      return rc;
  }
  if (*bad)
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s: unknown stage%s (see `sphdem plugins`)", bad,
                        strchr(bad, ';') ? "s" : "");
  if ((rc = read_instance_options(sim, lists, err)))
    return rc;
  return check_body_sections(sim, json, err);
}

/* ---- Memory ---- */

double sd_machine_memory_available(void) {
  FILE *f = fopen("/proc/meminfo", "r");
  if (!f)
    return 0;
  char line[256];
  double kb = 0;
  while (fgets(line, sizeof line, f))
    if (sscanf(line, "MemAvailable: %lf kB", &kb) == 1)
      break;
  fclose(f);
  return kb * 1024.0;
}

double sd_sim_memory_estimate(const sd_sim *sim) {
  /* Per particle: the fields so far, their growth slack (x1.5), the sort
   * scratch (8 B) and grid keys and permutation (12 B), the guard's good
   * copy of what a checkpoint keeps, and 96 B for fields the stages
   * register at init (counted in both: they may be checkpointed). */
  double field = (double)sd_particles_bytes_per_particle(&sim->P, 0) + 96.0;
  double kept =
      (double)sd_particles_bytes_per_particle(&sim->P, SD_FIELD_CHECKPOINT) +
      96.0;
  double per = 1.5 * (field + 8.0 + 12.0) + kept;
  return 32e6 + per * (double)sim->n_planned;
}

int sd_sim_allocate(sd_sim *sim, sd_error *err) {
  double need = sd_sim_memory_estimate(sim);
  double have = sd_machine_memory_available();
  if (have > 0 && need > have)
    return sd_error_set(err, SD_ERR_INPUT,
                        "dp = %g: %zu particles need about %.1f GiB, more "
                        "than the %.1f GiB this machine has free",
                        sim->dp, sim->n_planned, need / 1073741824.0,
                        have / 1073741824.0);
  sd_particles_resize(&sim->P, 0);
  for (int k = 0; k < sim->ngeom; k++)
    sd_geom_generate(&sim->geom[k], sim, 1);
  int rc = SD_OK;
  if (sim->integrator->init &&
      (rc = sim->integrator->init(sim, sim->integrator_priv, err)))
    return rc;
  for (int phase = 0; phase < SD_NPHASES; phase++)
    for (int k = 0; k < sim->npipe[phase]; k++) {
      sd_instance *in = &sim->pipe[phase][k];
      in->inited = 1;
      if (in->stage->init && (rc = in->stage->init(sim, in->priv, err)))
        return rc;
    }
  return SD_OK;
}

void sd_bodies_free(sd_bodies *B) {
  free(B->b);
  free(B->pts);
  free(B->pts_world);
  free(B->pts_body);
  free(B->walls);
  memset(B, 0, sizeof *B);
}

void sd_sim_free(sd_sim *sim) {
  for (int phase = 0; phase < SD_NPHASES; phase++) {
    for (int k = 0; k < sim->npipe[phase]; k++) {
      sd_instance *in = &sim->pipe[phase][k];
      if (in->inited && in->stage->uninit)
        in->stage->uninit(sim, in->priv);
      free(in->priv);
    }
    free(sim->pipe[phase]);
  }
  if (sim->integrator && sim->integrator->uninit && sim->integrator_priv)
    sim->integrator->uninit(sim, sim->integrator_priv);
  free(sim->integrator_priv);
  for (int k = 0; k < sim->ngeom; k++)
    sd_geom_free(&sim->geom[k]);
  free(sim->geom);
  sd_bodies_free(&sim->bodies);
  free(sim->good_bodies);
  sd_particles_free(&sim->P);
  sd_particles_free(&sim->good);
  sd_grid_free(&sim->grid);
  cJSON_Delete(sim->case_json);
  memset(sim, 0, sizeof *sim);
}

void sd_case_relative(const char *case_path, const char *file, char *out,
                      size_t n) {
  const char *slash = strrchr(case_path, '/');
  if (file[0] != '/' && slash)
    snprintf(out, n, "%.*s/%s", (int)(slash - case_path), case_path, file);
  else
    snprintf(out, n, "%s", file);
}

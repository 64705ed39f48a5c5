/** @file registry.c  Finding stages by name: built-in list plus dlopen. */
#include "stage.h"

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define MAX_PLUGINS 16

/* Loaded once during set-up and never changed while a run steps. */
static struct {
  void *handle;
  const sd_plugin_table *table;
} plugins[MAX_PLUGINS];
static int nplugins;

/* A plugin runs as the user who runs the case, so one that someone else
 * could have written or replaced is refused: the file writable by anyone or
 * owned by another user (root aside), or a folder on its path writable by
 * anyone without the sticky bit (which would let them swap the file).
 * Returns 1 when safe, else 0 with the reason in why. */
static int safe_to_load(const char *file, char *why, size_t n) {
  char real[4096];
  struct stat st;
  if (!realpath(file, real) || stat(real, &st) != 0)
    return 1; /* missing: dlopen says so */
  if (st.st_mode & S_IWOTH) {
    snprintf(why, n, "%s is writable by anyone", real);
    return 0;
  }
  if (st.st_uid != getuid() && st.st_uid != 0) {
    snprintf(why, n, "%s belongs to another user (uid %u)", real,
             (unsigned)st.st_uid);
    return 0;
  }
  for (char *slash = strrchr(real, '/'); slash; slash = strrchr(real, '/')) {
    *slash = 0;
    const char *dir = *real ? real : "/";
    if (stat(dir, &st) == 0 && (st.st_mode & S_IWOTH) &&
        !(st.st_mode & S_ISVTX)) {
      snprintf(why, n, "its folder %s is writable by anyone", dir);
      return 0;
    }
    if (!*real)
      break;
  }
  return 1;
}

int sd_plugin_load(const char *file, const char *json_path, sd_error *err) {
  if (nplugins == MAX_PLUGINS)
    return sd_error_set(err, SD_ERR_INPUT, "%s = \"%s\": more than %d plugins",
                        json_path, file, MAX_PLUGINS);
  /* A bare name would be searched in the system paths; a path is what a
   * case means. */
  char buf[4096];
  if (!strchr(file, '/') && strlen(file) + 3 < sizeof buf) {
    snprintf(buf, sizeof buf, "./%s", file);
    file = buf;
  }
  char why[300];
  if (!safe_to_load(file, why, sizeof why))
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s = \"%s\": refused: %s (a plugin is code that "
                        "runs with your rights: keep it where only you can "
                        "change it)",
                        json_path, file, why);
  void *h = dlopen(file, RTLD_NOW | RTLD_LOCAL);
  if (!h)
    return sd_error_set(err, SD_ERR_INPUT, "%s = \"%s\": cannot load: %s",
                        json_path, file, dlerror());
  const sd_plugin_table *t = dlsym(h, "sd_plugin");
  if (!t || t->version < 1 || t->version > SD_STAGE_V2 || !t->stages) {
    dlclose(h);
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s = \"%s\": no valid 'sd_plugin' table (version "
                        "%d expected)",
                        json_path, file, SD_STAGE_V2);
  }
  plugins[nplugins].handle = h;
  plugins[nplugins].table = t;
  nplugins++;
  return SD_OK;
}

void sd_plugins_unload(void) {
  while (nplugins > 0) {
    nplugins--;
    dlclose(plugins[nplugins].handle);
  }
}

void sd_stage_foreach(void (*f)(const sd_stage *, void *), void *ctx) {
  for (int k = nplugins - 1; k >= 0; k--)
    for (const sd_stage *const *s = plugins[k].table->stages; *s; s++)
      f(*s, ctx);
  for (const sd_stage *const *s = sd_builtin_stages; *s; s++)
    f(*s, ctx);
}

void sd_integrator_foreach(void (*f)(const sd_integrator *, void *),
                           void *ctx) {
  for (int k = nplugins - 1; k >= 0; k--)
    for (const sd_integrator *const *s = plugins[k].table->integrators; s && *s;
         s++)
      f(*s, ctx);
  for (const sd_integrator *const *s = sd_builtin_integrators; *s; s++)
    f(*s, ctx);
}

/* First match in foreach order: plugins (newest first) shadow built-ins. */
typedef struct find_ctx {
  const char *name;
  const void *found;
} find_ctx;

static void match_stage(const sd_stage *s, void *ctx) {
  find_ctx *f = ctx;
  if (!f->found && strcmp(s->name, f->name) == 0)
    f->found = s;
}

static void match_integrator(const sd_integrator *s, void *ctx) {
  find_ctx *f = ctx;
  if (!f->found && strcmp(s->name, f->name) == 0)
    f->found = s;
}

const sd_stage *sd_stage_find(const char *name) {
  find_ctx f = {name, NULL};
  sd_stage_foreach(match_stage, &f);
  return f.found;
}

const sd_integrator *sd_integrator_find(const char *name) {
  find_ctx f = {name, NULL};
  sd_integrator_foreach(match_integrator, &f);
  return f.found;
}

/** @file summary.c  summary.json writer. */
#include "summary.h"

#include <cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <unistd.h>

#include "version.h"

double sd_peak_rss_mb(void) {
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return (double)ru.ru_maxrss / 1024.0; /* Linux: kilobytes */
}

static cJSON *vec(const double *v, int n) {
  return cJSON_CreateDoubleArray(v, n);
}

/* Wall time no stage and not the cell sort accounts for (s). */
static double other_wall(const sd_sim *sim, double wall_s) {
  return wall_s - sim->sort_wall_s - sd_sim_stage_wall(sim);
}

void sd_summary_time_line(const sd_sim *sim, double wall_s, char *buf,
                          size_t n) {
  enum { MAXI = 64 };
  const sd_instance *in[MAXI];
  int m = 0;
  for (int p = 0; p < SD_NPHASES; p++)
    for (int k = 0; k < sim->npipe[p] && m < MAXI; k++)
      in[m++] = &sim->pipe[p][k];
  for (int i = 1; i < m; i++) /* insertion sort, largest first */
    for (int j = i; j > 0 && in[j]->wall_s > in[j - 1]->wall_s; j--) {
      const sd_instance *t = in[j];
      in[j] = in[j - 1];
      in[j - 1] = t;
    }
  const double w = wall_s > 0 ? wall_s : 1;
  size_t l = (size_t)snprintf(buf, n, "time by stage:");
  for (int i = 0; i < m && l < n; i++)
    if (in[i]->wall_s >= 0.005 * w)
      l += (size_t)snprintf(buf + l, n - l, " %s %.1f%%,", in[i]->label,
                            100 * in[i]->wall_s / w);
  if (l < n)
    snprintf(buf + l, n - l, " cell sort %.1f%%, other %.1f%%",
             100 * sim->sort_wall_s / w, 100 * other_wall(sim, wall_s) / w);
}

/* Write text and a newline to path; 1 when all of it reached the file. */
static int put_text(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  int ok = f && fputs(text, f) >= 0 && fputc('\n', f) != EOF;
  if (f)
    ok &= fclose(f) == 0;
  return ok;
}

int sd_summary_write(const sd_sim *sim, const sd_run_result *res,
                     const sd_error *err, const char *path) {
  size_t counts[3];
  sd_sim_count_kinds(sim, counts);
  cJSON *s = cJSON_CreateObject();
  cJSON_AddStringToObject(s, "status", res->status);
  cJSON_AddStringToObject(s, "message", err && err->code ? err->msg : "");
  cJSON_AddStringToObject(s, "case", sim->case_path);
  cJSON_AddStringToObject(s, "name", sim->name);
  cJSON_AddStringToObject(s, "sphdem_version", SD_VERSION);
  cJSON_AddNumberToObject(s, "dim", sim->dim);
  cJSON_AddNumberToObject(s, "dp", sim->dp);
  cJSON_AddNumberToObject(s, "h", sim->h);
  cJSON_AddNumberToObject(s, "c0", sim->c0);
  cJSON_AddNumberToObject(s, "steps", (double)sim->step);
  cJSON_AddNumberToObject(s, "steps_this_run", (double)res->steps);
  cJSON_AddNumberToObject(s, "t_end", sim->t);
  cJSON_AddNumberToObject(s, "wall_s", res->wall_s);
  /* A restarted run: this run's share above, the whole run's here (null
   * when an older checkpoint on the way did not record it). */
  cJSON_AddNumberToObject(s, "t_start", sim->t_start);
  if (res->wall_s_total >= 0)
    cJSON_AddNumberToObject(s, "wall_s_total", res->wall_s_total);
  else
    cJSON_AddNullToObject(s, "wall_s_total");
  cJSON_AddNumberToObject(s, "threads", sim->threads);
  cJSON_AddNumberToObject(s, "n_fluid", (double)counts[0]);
  cJSON_AddNumberToObject(s, "n_boundary", (double)(counts[1] + counts[2]));
  cJSON_AddNumberToObject(s, "n_bodies", (double)sim->bodies.n);
  cJSON_AddNumberToObject(s, "n_lost", (double)sim->n_lost);
  cJSON *by = cJSON_AddObjectToObject(s, "n_lost_by");
  cJSON_AddNumberToObject(by, "domain", (double)sim->n_lost_by[0]);
  cJSON_AddNumberToObject(by, "speed", (double)sim->n_lost_by[1]);
  cJSON_AddNumberToObject(by, "density", (double)sim->n_lost_by[2]);
  double ps =
      res->wall_s > 0 ? (double)sim->P.n * (double)res->steps / res->wall_s : 0;
  cJSON_AddNumberToObject(s, "particle_steps_per_s", ps);
  cJSON_AddNumberToObject(s, "peak_rss_mb", sd_peak_rss_mb());
  if (res->steps > 0) {
    cJSON_AddNumberToObject(s, "dt_min", res->dt_min_used);
    cJSON_AddNumberToObject(s, "dt_max", res->dt_max_used);
  }
  cJSON *stages = cJSON_AddArrayToObject(s, "stages");
  static const char *const phase_key[SD_NPHASES] = {"rates", "after_step",
                                                    "output"};
  for (int p = 0; p < SD_NPHASES; p++)
    for (int k = 0; k < sim->npipe[p]; k++) {
      const sd_instance *in = &sim->pipe[p][k];
      cJSON *o = cJSON_CreateObject();
      cJSON_AddStringToObject(o, "phase", phase_key[p]);
      cJSON_AddStringToObject(o, "stage", in->label);
      cJSON_AddStringToObject(o, "description", in->stage->description);
      cJSON_AddNumberToObject(o, "wall_s", in->wall_s);
      cJSON_AddNumberToObject(o, "calls", (double)in->calls);
      cJSON_AddItemToArray(stages, o);
    }
  /* What no stage accounts for: the cell sort on its own line, the rest
   * (integrator updates, guard, checkpoints) as the remainder. */
  cJSON_AddNumberToObject(s, "sort_wall_s", sim->sort_wall_s);
  cJSON_AddNumberToObject(s, "other_wall_s", other_wall(sim, res->wall_s));
  cJSON_AddStringToObject(s, "integrator", sim->integrator->name);
  cJSON *bodies = cJSON_AddArrayToObject(s, "bodies");
  for (size_t i = 0; i < sim->bodies.n; i++) {
    const sd_body *b = &sim->bodies.b[i];
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "id", (double)i);
    cJSON_AddStringToObject(o, "name", b->name);
    cJSON_AddNumberToObject(o, "mass", b->mass);
    cJSON_AddNumberToObject(o, "volume", b->volume);
    cJSON_AddItemToObject(o, "inertia", vec(b->inertia, 3));
    cJSON *bb = cJSON_CreateArray();
    cJSON_AddItemToArray(bb, vec(b->bbox_body[0], 3));
    cJSON_AddItemToArray(bb, vec(b->bbox_body[1], 3));
    cJSON_AddItemToObject(o, "bbox_body", bb);
    cJSON_AddItemToArray(bodies, o);
  }
  char *text = cJSON_Print(s);
  cJSON_Delete(s);
  char tmp[1100];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  int ok = put_text(tmp, text) && rename(tmp, path) == 0;
  if (!ok) {
    /* A full disk: the copy beside it has no room, but the summary this
     * run wrote at its start has; rewritten in place it may be cut short
     * (then no reader takes it for "done"), never left saying "running". */
    unlink(tmp);
    ok = put_text(path, text);
  }
  cJSON_free(text);
  return ok ? SD_OK : SD_ERR_FAIL;
}

/** @file checkpoint.c  Atomic full-state checkpoints and restart. */
#include "checkpoint.h"

#include <cJSON.h>
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "h5util.h"

/* Numbers stored per body, in this order (names are stored apart); the
 * last six (the Verlet impulse) came later: checkpoints without them
 * (BODY_NUMS_OLD) load with zeros there. */
#define BODY_NUMS 30
#define BODY_NUMS_OLD 24
static void body_pack(const sd_body *b, double *o) {
  int k = 0;
  o[k++] = b->mass;
  o[k++] = b->volume;
  for (int d = 0; d < 3; d++)
    o[k++] = b->inertia[d];
  for (int s = 0; s < 2; s++)
    for (int d = 0; d < 3; d++)
      o[k++] = b->bbox_body[s][d];
  for (int d = 0; d < 3; d++)
    o[k++] = b->x[d];
  for (int d = 0; d < 4; d++)
    o[k++] = b->q[d];
  for (int d = 0; d < 3; d++)
    o[k++] = b->v[d];
  for (int d = 0; d < 3; d++)
    o[k++] = b->w[d];
  for (int d = 0; d < 3; d++)
    o[k++] = b->j_fluid[d];
  for (int d = 0; d < 3; d++)
    o[k++] = b->jt_fluid[d];
}
static void body_unpack(sd_body *b, const double *o, int nums) {
  int k = 0;
  b->mass = o[k++];
  b->volume = o[k++];
  for (int d = 0; d < 3; d++)
    b->inertia[d] = o[k++];
  for (int s = 0; s < 2; s++)
    for (int d = 0; d < 3; d++)
      b->bbox_body[s][d] = o[k++];
  for (int d = 0; d < 3; d++)
    b->x[d] = o[k++];
  for (int d = 0; d < 4; d++)
    b->q[d] = o[k++];
  for (int d = 0; d < 3; d++)
    b->v[d] = o[k++];
  for (int d = 0; d < 3; d++)
    b->w[d] = o[k++];
  for (int d = 0; d < 3; d++)
    b->j_fluid[d] = nums > BODY_NUMS_OLD ? o[k++] : 0.0;
  for (int d = 0; d < 3; d++)
    b->jt_fluid[d] = nums > BODY_NUMS_OLD ? o[k++] : 0.0;
}

/* A 64-bit FNV-1a hash over the bytes of every array the state is read
 * from, in the order written: a flipped or lost byte anywhere in the data
 * (which HDF5 itself does not check) is then caught on restart instead of
 * being continued from. */
static uint64_t hash_bytes(uint64_t h, const void *data, size_t n) {
  const unsigned char *b = data;
  for (size_t i = 0; i < n; i++)
    h = (h ^ b[i]) * 0x100000001b3ULL;
  return h;
}
#define HASH_START 0xcbf29ce484222325ULL

int sd_checkpoint_write(const sd_sim *sim, const sd_particles *P, double t,
                        long step, const char *path, sd_error *err) {
  char tmp[1100];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  sd_h5_quiet();
  hid_t f = H5Fcreate(tmp, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0)
    return sd_error_set(err, SD_ERR_FAIL, "%s: cannot create checkpoint", tmp);
  int bad = 0;
  bad |= sd_h5_attr_write_double(f, "format_version", 1);
  bad |= sd_h5_attr_write_double(f, "t", t);
  bad |= sd_h5_attr_write_double(f, "step", (double)step);
  bad |= sd_h5_attr_write_double(f, "n", (double)P->n);
  bad |= sd_h5_attr_write_double(f, "n_lost", (double)sim->n_lost);
  /* Not state: the cost so far, so a restarted run's summary gives the
   * whole run's wall time (wall_s_total). */
  bad |= sd_h5_attr_write_double(f, "wall_s", sd_sim_wall_total(sim));
  char *text = cJSON_PrintUnformatted(sim->case_json);
  bad |= sd_h5_write_string(f, "case", text);
  uint64_t hash = hash_bytes(HASH_START, text, strlen(text));
  cJSON_free(text);
  hid_t g = H5Gcreate2(f, "fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  bad |= g < 0;
  for (int k = 0; g >= 0 && k < P->nfields; k++) {
    const sd_field *fd = &P->field[k];
    if (!(fd->flags & SD_FIELD_CHECKPOINT))
      continue;
    hid_t gf = H5Gcreate2(g, fd->name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    for (int c = 0; c < fd->ncomp; c++) {
      char nm[8];
      snprintf(nm, sizeof nm, "c%d", c);
      bad |= sd_h5_write(gf, nm, fd->type, P->n, 1, fd->comp[c]);
      hash = hash_bytes(hash, fd->comp[c], P->n * sd_dtype_size(fd->type));
    }
    H5Gclose(gf);
  }
  if (g >= 0)
    H5Gclose(g);
  size_t nb = sim->bodies.n;
  double *buf = sd_malloc((nb ? nb : 1) * BODY_NUMS * sizeof *buf);
  const sd_body *bodies = P == &sim->P ? sim->bodies.b : sim->good_bodies;
  for (size_t i = 0; i < nb; i++)
    body_pack(&bodies[i], buf + i * BODY_NUMS);
  bad |= sd_h5_write(f, "bodies", SD_F64, nb, BODY_NUMS, buf);
  hash = hash_bytes(hash, buf, nb * BODY_NUMS * sizeof *buf);
  free(buf);
  /* Stage state (V2 hooks) belongs to the current state only: the guard's
   * last good copy has none, and a restart from it starts those stages
   * afresh (docs/ARCHITECTURE.md). */
  if (P == &sim->P) {
    hid_t gs = H5Gcreate2(f, "stages", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    bad |= gs < 0;
    for (int ph = 0; gs >= 0 && ph < SD_NPHASES; ph++)
      for (int k = 0; k < sim->npipe[ph]; k++) {
        const sd_instance *in = &sim->pipe[ph][k];
        if (!sd_stage_has_state(in->stage))
          continue;
        size_t m = in->stage->state_size(sim, in->priv);
        double *sb = sd_malloc((m ? m : 1) * sizeof *sb);
        in->stage->save(sim, in->priv, sb);
        char nm[32];
        snprintf(nm, sizeof nm, "p%d_%d", ph, k);
        bad |= sd_h5_write(gs, nm, SD_F64, m, 1, sb);
        hash = hash_bytes(hash, sb, m * sizeof *sb);
        free(sb);
      }
    if (gs >= 0)
      H5Gclose(gs);
  }
  char hex[20];
  snprintf(hex, sizeof hex, "%016" PRIx64, hash);
  bad |= sd_h5_write_string(f, "checksum", hex);
  bad |= H5Fclose(f) < 0;
  if (bad) {
    unlink(tmp);
    return sd_error_set(err, SD_ERR_FAIL, "%s: writing the checkpoint failed",
                        tmp);
  }
  /* rename() is atomic: a reader sees the old checkpoint or the new one. */
  if (rename(tmp, path) != 0)
    return sd_error_set(err, SD_ERR_FAIL, "%s: cannot rename to %s", tmp, path);
  return SD_OK;
}

static hid_t open_checkpoint(const char *path, sd_error *err) {
  sd_h5_quiet();
  if (access(path, R_OK) != 0) {
    sd_error_set(err, SD_ERR_INPUT, "--restart %s: no such file", path);
    return -1;
  }
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  double v;
  if (f < 0 || sd_h5_attr_read_double(f, "format_version", &v) || v != 1) {
    if (f >= 0)
      H5Fclose(f);
    sd_error_set(err, SD_ERR_INPUT,
                 "--restart %s: not a readable sphdem checkpoint (format "
                 "1): cut short, corrupted or another file",
                 path);
    return -1;
  }
  return f;
}

int sd_checkpoint_read_case(const char *path, cJSON **json, sd_error *err) {
  *json = NULL;
  hid_t f = open_checkpoint(path, err);
  if (f < 0)
    return err->code;
  char *text = sd_h5_read_string(f, "case");
  H5Fclose(f);
  *json = text ? cJSON_Parse(text) : NULL;
  free(text);
  if (!*json)
    return sd_error_set(err, SD_ERR_INPUT,
                        "--restart %s: stored case unreadable", path);
  return SD_OK;
}

int sd_checkpoint_read_clock(const char *path, double *t, long *step,
                             sd_error *err) {
  hid_t f = open_checkpoint(path, err);
  if (f < 0)
    return err->code;
  double s = 0;
  int bad =
      sd_h5_attr_read_double(f, "t", t) | sd_h5_attr_read_double(f, "step", &s);
  H5Fclose(f);
  *step = (long)s;
  return bad ? sd_error_set(err, SD_ERR_INPUT, "--restart %s: no clock", path)
             : SD_OK;
}

int sd_checkpoint_read_state(sd_sim *sim, const char *path, sd_error *err) {
  hid_t f = open_checkpoint(path, err);
  if (f < 0)
    return err->code;
  double t, step, n, lost;
  int bad = sd_h5_attr_read_double(f, "t", &t) |
            sd_h5_attr_read_double(f, "step", &step) |
            sd_h5_attr_read_double(f, "n", &n) |
            sd_h5_attr_read_double(f, "n_lost", &lost);
  sd_particles *P = &sim->P;
  if (!bad)
    sd_particles_resize(P, (size_t)n);
  /* The case was parsed from this file already; read again for the sum. */
  char *text = sd_h5_read_string(f, "case");
  uint64_t hash =
      hash_bytes(HASH_START, text ? text : "", text ? strlen(text) : 0);
  free(text);
  hid_t g = bad ? -1 : H5Gopen2(f, "fields", H5P_DEFAULT);
  for (int k = 0; g >= 0 && !bad && k < P->nfields; k++) {
    sd_field *fd = &P->field[k];
    if (!(fd->flags & SD_FIELD_CHECKPOINT))
      continue;
    if (H5Lexists(g, fd->name, H5P_DEFAULT) <= 0) {
      H5Gclose(g);
      H5Fclose(f);
      return sd_error_set(err, SD_ERR_INPUT,
                          "--restart %s: field \"%s\" is missing: was it "
                          "written by a different case or pipeline?",
                          path, fd->name);
    }
    hid_t gf = H5Gopen2(g, fd->name, H5P_DEFAULT);
    for (int c = 0; c < fd->ncomp; c++) {
      char nm[8];
      snprintf(nm, sizeof nm, "c%d", c);
      bad |= sd_h5_read(gf, nm, fd->type, fd->comp[c], P->n) != (long)P->n;
      hash = hash_bytes(hash, fd->comp[c], P->n * sd_dtype_size(fd->type));
    }
    H5Gclose(gf);
  }
  if (g >= 0)
    H5Gclose(g);
  long nb = sd_h5_size(f, "bodies");
  const size_t nbody = sim->bodies.n;
  const int nums = nb >= 0 && (size_t)nb == nbody * BODY_NUMS_OLD
                       ? BODY_NUMS_OLD
                       : BODY_NUMS;
  if (!bad && nb > 0 && (size_t)nb == nbody * (size_t)nums) {
    double *buf = sd_malloc((size_t)nb * sizeof *buf);
    bad |= sd_h5_read(f, "bodies", SD_F64, buf, (size_t)nb) != nb;
    hash = hash_bytes(hash, buf, (size_t)nb * sizeof *buf);
    for (size_t i = 0; !bad && i < nbody; i++)
      body_unpack(&sim->bodies.b[i], buf + i * (size_t)nums, nums);
    free(buf);
  } else if (nb != (long)(nbody * BODY_NUMS)) {
    bad = 1;
  }
  hid_t gs = -1;
  if (!bad && H5Lexists(f, "stages", H5P_DEFAULT) > 0)
    gs = H5Gopen2(f, "stages", H5P_DEFAULT);
  for (int ph = 0; gs >= 0 && !bad && ph < SD_NPHASES; ph++)
    for (int k = 0; !bad && k < sim->npipe[ph]; k++) {
      sd_instance *in = &sim->pipe[ph][k];
      char nm[32];
      snprintf(nm, sizeof nm, "p%d_%d", ph, k);
      if (!sd_stage_has_state(in->stage) || H5Lexists(gs, nm, H5P_DEFAULT) <= 0)
        continue;
      long m = sd_h5_size(gs, nm);
      double *sb = sd_malloc((size_t)(m > 0 ? m : 1) * sizeof *sb);
      bad |= m < 0 || sd_h5_read(gs, nm, SD_F64, sb, (size_t)m) != m;
      if (!bad)
        hash = hash_bytes(hash, sb, (size_t)m * sizeof *sb);
      if (!bad && in->stage->load(sim, in->priv, sb, (size_t)m) != SD_OK)
        bad = 1;
      free(sb);
    }
  if (gs >= 0)
    H5Gclose(gs);
  /* Checkpoints from before wall_s was recorded: unknown (-1). */
  double wall_before = -1;
  if (sd_h5_attr_read_double(f, "wall_s", &wall_before))
    wall_before = -1;
  /* Checkpoints from before the checksum have none to compare. */
  char *stored = H5Lexists(f, "checksum", H5P_DEFAULT) > 0
                     ? sd_h5_read_string(f, "checksum")
                     : NULL;
  H5Fclose(f);
  char hex[20];
  snprintf(hex, sizeof hex, "%016" PRIx64, hash);
  const int corrupt = !bad && stored && strcmp(stored, hex) != 0;
  free(stored);
  if (corrupt)
    return sd_error_set(err, SD_ERR_INPUT,
                        "--restart %s: its data do not match its checksum "
                        "(the file is corrupted): restart from an earlier "
                        "checkpoint or from t = 0",
                        path);
  if (bad)
    return sd_error_set(err, SD_ERR_INPUT,
                        "--restart %s: unreadable or does "
                        "not match the case",
                        path);
  sim->t = t;
  sim->step = (long)step;
  sim->n_lost = (size_t)lost;
  sim->restarted = 1;
  sim->wall_before = wall_before;
  return SD_OK;
}

/** @file checkpoint.c  Atomic full-state checkpoints and restart. */
#include "checkpoint.h"

#include <cJSON.h>
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "h5util.h"

/* Numbers stored per body, in this order (names are stored apart). */
#define BODY_NUMS 30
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
static void body_unpack(sd_body *b, const double *o) {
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
    b->j_fluid[d] = o[k++];
  for (int d = 0; d < 3; d++)
    b->jt_fluid[d] = o[k++];
}

/* The checkpoint's header, in HDF5's user block (bytes HDF5 leaves to the
 * application, before its own superblock): a magic line, the file's size
 * and a 64-bit FNV-1a hash of every byte after the block.  A restart checks
 * them before HDF5 reads a byte, because libhdf5 1.10 is not safe on a
 * damaged file (fuzzing it found a heap overflow in its object-header
 * parser, docs/errors.md): a file cut short or changed in any byte is
 * refused with a message instead of being parsed. */
#define USERBLOCK 512
static const char MAGIC[] = "sphdem checkpoint 1\n";

static uint64_t hash_bytes(uint64_t h, const unsigned char *b, size_t n) {
  for (size_t i = 0; i < n; i++)
    h = (h ^ b[i]) * 0x100000001b3ULL;
  return h;
}

/* Hash of f's bytes from USERBLOCK to its end, and their count. */
static int hash_file(FILE *f, uint64_t *h, long long *size) {
  unsigned char buf[1 << 16];
  *h = 0xcbf29ce484222325ULL;
  *size = USERBLOCK;
  if (fseek(f, USERBLOCK, SEEK_SET) != 0)
    return -1;
  size_t got;
  while ((got = fread(buf, 1, sizeof buf, f)) > 0) {
    *h = hash_bytes(*h, buf, got);
    *size += (long long)got;
  }
  return ferror(f) ? -1 : 0;
}

/* Write the header into the finished file's user block. */
static int seal(const char *path) {
  FILE *f = fopen(path, "r+b");
  if (!f)
    return -1;
  uint64_t h;
  long long size;
  char head[USERBLOCK];
  memset(head, 0, sizeof head);
  int bad = hash_file(f, &h, &size) != 0;
  snprintf(head, sizeof head, "%ssize %lld\nfnv1a64 %016" PRIx64 "\n", MAGIC,
           size, h);
  bad |= fseek(f, 0, SEEK_SET) != 0 ||
         fwrite(head, 1, sizeof head, f) != sizeof head;
  bad |= fclose(f) != 0;
  return bad ? -1 : 0;
}

/* Check the header against the file: 0, or an error set. */
static int verify(const char *path, sd_error *err) {
  FILE *f = fopen(path, "rb");
  if (!f)
    return sd_error_set(err, SD_ERR_INPUT, "--restart %s: no such file", path);
  char head[USERBLOCK + 1];
  const size_t got = fread(head, 1, USERBLOCK, f);
  head[got] = '\0';
  long long want_size = -1, size;
  unsigned long long want_h = 0;
  uint64_t h;
  const int ours = got == USERBLOCK && !strncmp(head, MAGIC, strlen(MAGIC)) &&
                   sscanf(head + strlen(MAGIC), "size %lld\nfnv1a64 %llx",
                          &want_size, &want_h) == 2;
  const int read = ours && hash_file(f, &h, &size) == 0;
  fclose(f);
  if (!ours && got >= 8 && !memcmp(head, "\211HDF\r\n\032\n", 8))
    return sd_error_set(err, SD_ERR_INPUT,
                        "--restart %s: written by an earlier sphdem, without "
                        "the checksum header this one checks: continue it "
                        "with that version, or start again",
                        path);
  if (!ours)
    return sd_error_set(err, SD_ERR_INPUT,
                        "--restart %s: not a sphdem checkpoint (no header)",
                        path);
  if (!read || size != want_size)
    return sd_error_set(err, SD_ERR_INPUT,
                        "--restart %s: cut short (%lld of its %lld bytes)",
                        path, read ? size : 0, want_size);
  if (h != (uint64_t)want_h)
    return sd_error_set(err, SD_ERR_INPUT,
                        "--restart %s: its bytes do not match its checksum "
                        "(the file is corrupted): restart from an earlier "
                        "checkpoint or from t = 0",
                        path);
  return SD_OK;
}

int sd_checkpoint_write(const sd_sim *sim, const sd_particles *P, double t,
                        long step, const char *path, sd_error *err) {
  char tmp[1100];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  sd_h5_quiet();
  hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
  H5Pset_userblock(fcpl, USERBLOCK);
  hid_t f = H5Fcreate(tmp, H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
  H5Pclose(fcpl);
  if (f < 0)
    return sd_error_set(err, SD_ERR_FAIL, "%s: cannot create checkpoint", tmp);
  int bad = 0;
  bad |= sd_h5_attr_write_double(f, "format_version", 1);
  bad |= sd_h5_attr_write_double(f, "t", t);
  bad |= sd_h5_attr_write_double(f, "step", (double)step);
  bad |= sd_h5_attr_write_double(f, "n", (double)P->n);
  bad |= sd_h5_attr_write_double(f, "n_lost", (double)sim->n_lost);
  bad |= sd_h5_attr_write_double(f, "n_lost_domain", (double)sim->n_lost_by[0]);
  bad |= sd_h5_attr_write_double(f, "n_lost_speed", (double)sim->n_lost_by[1]);
  bad |=
      sd_h5_attr_write_double(f, "n_lost_density", (double)sim->n_lost_by[2]);
  /* Not state: the cost so far, so a restarted run's summary gives the
   * whole run's wall time (wall_s_total). */
  bad |= sd_h5_attr_write_double(f, "wall_s", sd_sim_wall_total(sim));
  char *text = cJSON_PrintUnformatted(sim->case_json);
  bad |= sd_h5_write_string(f, "case", text);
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
        free(sb);
      }
    if (gs >= 0)
      H5Gclose(gs);
  }
  bad |= H5Fclose(f) < 0;
  bad |= !bad && seal(tmp) != 0;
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
  if (verify(path, err) != SD_OK)
    return -1;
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
  /* Every particle's checkpointed fields are in the file, uncompressed: a
   * count the file's size cannot hold is damage, refused before the store
   * is sized to it. */
  struct stat st;
  const long long fsize = stat(path, &st) == 0 ? (long long)st.st_size : 0;
  const double need =
      n * (double)sd_particles_bytes_per_particle(P, SD_FIELD_CHECKPOINT);
  if (!bad && (!(n >= 0) || need > (double)fsize)) {
    H5Fclose(f);
    return sd_error_set(err, SD_ERR_INPUT,
                        "--restart %s: holds %g particles, more than its %lld "
                        "bytes can (the file is damaged)",
                        path, n, fsize);
  }
  if (!bad)
    sd_particles_resize(P, (size_t)n);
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
    }
    H5Gclose(gf);
  }
  if (g >= 0)
    H5Gclose(g);
  long nb = sd_h5_size(f, "bodies");
  const size_t nbody = sim->bodies.n;
  if (nb != (long)(nbody * BODY_NUMS)) {
    bad = 1;
  } else if (!bad && nb > 0) {
    double *buf = sd_malloc((size_t)nb * sizeof *buf);
    bad |= sd_h5_read(f, "bodies", SD_F64, buf, (size_t)nb) != nb;
    for (size_t i = 0; !bad && i < nbody; i++)
      body_unpack(&sim->bodies.b[i], buf + i * BODY_NUMS);
    free(buf);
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
  static const char *const by_name[3] = {"n_lost_domain", "n_lost_speed",
                                         "n_lost_density"};
  double by[3] = {0, 0, 0};
  for (int k = 0; k < 3; k++)
    bad |= sd_h5_attr_read_double(f, by_name[k], &by[k]);
  H5Fclose(f);
  if (bad)
    return sd_error_set(err, SD_ERR_INPUT,
                        "--restart %s: unreadable or does "
                        "not match the case",
                        path);
  sim->t = t;
  sim->step = (long)step;
  sim->n_lost = (size_t)lost;
  for (int k = 0; k < 3; k++)
    sim->n_lost_by[k] = (size_t)by[k];
  sim->restarted = 1;
  sim->wall_before = wall_before;
  return SD_OK;
}

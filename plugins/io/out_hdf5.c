/**
 * @file out_hdf5.c
 * @brief Particle snapshots: one group per output time in
 * DIR/<file>.h5, indexed by DIR/<file>.xdmf for ParaView.
 *
 * Each group /step_NNNNNN holds position and velocity (n x 3, float64),
 * density and pressure (float64), kind (int8), body (int32) and id (int64),
 * with attribute "time".  A scene with bodies adds /step_NNNNNN/bodies:
 * the bodies' surface spheres (position, velocity, body, radius), indexed
 * by DIR/<file>_bodies.xdmf.  The file is closed after every snapshot, so it
 * can be opened while the run goes on, and the index is replaced
 * atomically.  On restart, snapshots later than the checkpoint are
 * dropped and the series continues.
 */
#include <errno.h>
#include <fcntl.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include "../../core/h5util.h"
#include "../../core/sim.h"
#include "xdmf.h"

typedef struct out_hdf5 {
  char file[SD_OPT_STR_MAX];
  char h5path[1100], xpath[1100], bxpath[1100], h5name[300];
  sd_xdmf_step *steps;
  int nsteps, cap;
  double *buf; /* n x 3 interleave buffer */
  size_t nbuf;
} out_hdf5;

/* clang-format off */
static const sd_option out_hdf5_options[] = {
    {"file", "base name of the .h5 and .xdmf files in the output folder", "", SD_OPT_STRING,
      offsetof(out_hdf5, file), 0, 0, 0, 0, "particles", {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static void add_step(out_hdf5 *o, double t, size_t n, int index) {
  if (o->nsteps == o->cap) {
    o->cap = o->cap ? 2 * o->cap : 64;
    o->steps = sd_realloc(o->steps, (size_t)o->cap * sizeof *o->steps);
  }
  o->steps[o->nsteps++] = (sd_xdmf_step){.t = t, .n = n, .index = index};
}

static int cmp_step(const void *a, const void *b) {
  const sd_xdmf_step *x = a, *y = b;
  return (x->index > y->index) - (x->index < y->index);
}

/* On restart: keep the snapshots up to the checkpoint's time. */
static int reopen(out_hdf5 *o, const sd_sim *sim, sd_error *err) {
  hid_t f = H5Fopen(o->h5path, H5F_ACC_RDWR, H5P_DEFAULT);
  if (f < 0)
    return sd_error_set(err, SD_ERR_FAIL,
                        "%s: cannot reopen the snapshots to continue them "
                        "(cut short or corrupted?): move it aside and the "
                        "run starts a new series at t = %g s",
                        o->h5path, sim->t);
  hsize_t ng = 0;
  H5Gget_num_objs(f, &ng);
  char drop[256][32];
  int ndrop = 0;
  for (hsize_t k = 0; k < ng; k++) {
    char name[64];
    H5Gget_objname_by_idx(f, k, name, sizeof name);
    int index;
    if (sscanf(name, "step_%d", &index) != 1)
      continue;
    hid_t g = H5Gopen2(f, name, H5P_DEFAULT);
    double t = NAN;
    sd_h5_attr_read_double(g, "time", &t);
    char pos[80];
    snprintf(pos, sizeof pos, "position");
    long n = sd_h5_size(g, pos);
    H5Gclose(g);
    if (t <= sim->t + 1e-12 * (1 + fabs(sim->t)) && n >= 0)
      add_step(o, t, (size_t)n / 3, index);
    else if (ndrop < 256)
      snprintf(drop[ndrop++], sizeof drop[0], "%s", name);
  }
  for (int k = 0; k < ndrop; k++)
    H5Ldelete(f, drop[k], H5P_DEFAULT);
  H5Fclose(f);
  qsort(o->steps, (size_t)o->nsteps, sizeof *o->steps, cmp_step);
  return SD_OK;
}

static int out_hdf5_init(sd_sim *sim, void *priv, sd_error *err) {
  out_hdf5 *o = priv;
  sd_h5_quiet();
  snprintf(o->h5name, sizeof o->h5name, "%s.h5", o->file);
  snprintf(o->h5path, sizeof o->h5path, "%s/%s.h5", sim->out_dir, o->file);
  snprintf(o->xpath, sizeof o->xpath, "%s/%s.xdmf", sim->out_dir, o->file);
  snprintf(o->bxpath, sizeof o->bxpath, "%s/%s_bodies.xdmf", sim->out_dir,
           o->file);
  if (!*sim->out_dir)
    return SD_OK; /* `sphdem check`: nothing is written */
  /* A restart into a folder without snapshots (another folder, or the
   * file moved aside) starts a new series at the checkpoint's time. */
  if (sim->restarted && access(o->h5path, F_OK) == 0)
    return reopen(o, sim, err);
  hid_t f = H5Fcreate(o->h5path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0)
    return sd_error_set(err, SD_ERR_FAIL, "%s: cannot create", o->h5path);
  H5Fclose(f);
  return SD_OK;
}

/* Write the shared connectivity 0..n-1 if the one there is shorter. */
static int ensure_connectivity(hid_t f, size_t n) {
  long have = sd_h5_size(f, "connectivity");
  if (have >= (long)n)
    return 0;
  if (have >= 0)
    H5Ldelete(f, "connectivity", H5P_DEFAULT);
  int32_t *c = sd_malloc((n ? n : 1) * sizeof *c);
  for (size_t i = 0; i < n; i++)
    c[i] = (int32_t)i;
  int rc = sd_h5_write(f, "connectivity", SD_I32, n, 1, c);
  free(c);
  return rc;
}

static int write_vec(out_hdf5 *o, hid_t g, const char *name,
                     const sd_particles *P, int field) {
  const size_t n = P->n;
  const double *x = sd_f64(P, field, 0), *y = sd_f64(P, field, 1),
               *z = sd_f64(P, field, 2);
  for (size_t i = 0; i < n; i++) {
    o->buf[3 * i] = x[i];
    o->buf[3 * i + 1] = y[i];
    o->buf[3 * i + 2] = z[i];
  }
  return sd_h5_write(g, name, SD_F64, n, 3, o->buf);
}

/* The bodies' surface spheres, placed, with their material velocity. */
static int write_bodies(out_hdf5 *o, hid_t f, const char *gname,
                        const sd_bodies *B) {
  char path[64];
  snprintf(path, sizeof path, "%s/bodies", gname);
  hid_t g = H5Gcreate2(f, path, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0)
    return 1;
  const size_t n = B->npts;
  int32_t *id = sd_malloc((n ? n : 1) * sizeof *id);
  double *rad = sd_malloc((n ? n : 1) * sizeof *rad);
  for (size_t k = 0; k < n; k++) {
    const sd_body *b = &B->b[B->pts_body[k]];
    sd_body_point_velocity(b, B->pts_world + 3 * k, o->buf + 3 * k);
    id[k] = (int32_t)B->pts_body[k];
    rad[k] = b->pt_radius;
  }
  int bad = sd_h5_write(g, "position", SD_F64, n, 3, B->pts_world);
  bad |= sd_h5_write(g, "velocity", SD_F64, n, 3, o->buf);
  bad |= sd_h5_write(g, "body", SD_I32, n, 1, id);
  bad |= sd_h5_write(g, "radius", SD_F64, n, 1, rad);
  free(id);
  free(rad);
  H5Gclose(g);
  return bad;
}

/* Reserve on disk the bytes one snapshot adds, before HDF5 writes it: 77
 * per particle (position and velocity 24 each, density and pressure 8 each,
 * kind 1, body 4, id 8), 60 per body sphere, the connectivity's growth and
 * room for HDF5's own records.  HDF5 does not survive a write that fails
 * part way: the file's records then point past its end and no reader opens
 * it again, the snapshots already there included.  Space allocated
 * beforehand cannot run out under it (another process filling the disk
 * included); HDF5 appends inside it and cuts the file back to its own end
 * when it closes.  Returns 0, or errno with the sizes in msg. */
static int reserve_step(const char *path, const sd_sim *sim, size_t nbuf,
                        char *msg, size_t nmsg) {
  const off_t need =
      (off_t)(77.0 * (double)sim->P.n + 60.0 * (double)sim->bodies.npts +
              4.0 * (double)nbuf + 64.0 * 1024.0);
  int fd = open(path, O_WRONLY);
  if (fd < 0)
    return 0; /* the open below reports it */
  struct stat st;
  int e = fstat(fd, &st) != 0 ? errno : posix_fallocate(fd, st.st_size, need);
  close(fd);
  if (e) {
    struct statvfs fs;
    const double have = statvfs(sim->out_dir, &fs) == 0
                            ? (double)fs.f_bavail * (double)fs.f_frsize
                            : NAN;
    snprintf(msg, nmsg, "%s: %.3g MB needed, %.3g MB free", strerror(e),
             (double)need / 1e6, have / 1e6);
  }
  return e;
}

static int out_hdf5_run(sd_sim *sim, void *priv) {
  out_hdf5 *o = priv;
  const sd_particles *P = &sim->P;
  if (!*sim->out_dir)
    return SD_OK;
  const size_t nbuf = P->n > sim->bodies.npts ? P->n : sim->bodies.npts;
  if (o->nbuf < 3 * nbuf) {
    o->nbuf = 3 * nbuf;
    o->buf = sd_realloc(o->buf, o->nbuf * sizeof *o->buf);
  }
  int index = o->nsteps ? o->steps[o->nsteps - 1].index + 1 : 0;
  /* A repeated time would make ParaView merge two steps into an empty one. */
  if (o->nsteps && !(sim->t > o->steps[o->nsteps - 1].t))
    return SD_OK;
  char gname[32], room[160];
  snprintf(gname, sizeof gname, "step_%06d", index);
  if (reserve_step(o->h5path, sim, nbuf, room, sizeof room))
    return sd_sim_fail(sim, SD_ERR_FAIL,
                       "%s: cannot write %s (%s); the snapshots before it "
                       "are complete",
                       o->h5path, gname, room);
  hid_t f = H5Fopen(o->h5path, H5F_ACC_RDWR, H5P_DEFAULT);
  if (f < 0)
    return sd_sim_fail(sim, SD_ERR_FAIL, "%s: cannot open for writing",
                       o->h5path);
  hid_t g = H5Gcreate2(f, gname, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  int bad = g < 0;
  if (!bad) {
    bad |= sd_h5_attr_write_double(g, "time", sim->t);
    bad |= write_vec(o, g, "position", P, SD_POS);
    bad |= write_vec(o, g, "velocity", P, SD_VEL);
    bad |= sd_h5_write(g, "density", SD_F64, P->n, 1, sd_f64(P, SD_RHO, 0));
    bad |= sd_h5_write(g, "pressure", SD_F64, P->n, 1, sd_f64(P, SD_PRESS, 0));
    bad |= sd_h5_write(g, "kind", SD_I8, P->n, 1, sd_i8(P, SD_KINDF));
    bad |= sd_h5_write(g, "body", SD_I32, P->n, 1, sd_i32(P, SD_BODY));
    bad |= sd_h5_write(g, "id", SD_I64, P->n, 1, sd_i64(P, SD_ID));
    H5Gclose(g);
    if (sim->bodies.npts)
      bad |= write_bodies(o, f, gname, &sim->bodies);
  }
  bad |= ensure_connectivity(f, nbuf);
  bad |= H5Fclose(f) < 0;
  if (bad)
    return sd_sim_fail(sim, SD_ERR_FAIL, "%s: writing %s failed", o->h5path,
                       gname);
  add_step(o, sim->t, P->n, index);
  if (sd_xdmf_write(o->xpath, o->h5name, o->steps, o->nsteps,
                    &sd_xdmf_particles) != 0)
    return sd_sim_fail(sim, SD_ERR_FAIL, "%s: cannot write the index",
                       o->xpath);
  if (sim->bodies.npts) {
    /* Same steps, the sphere count instead of the particle count. */
    sd_xdmf_step *bs = sd_malloc((size_t)o->nsteps * sizeof *bs);
    for (int k = 0; k < o->nsteps; k++)
      bs[k] =
          (sd_xdmf_step){o->steps[k].t, sim->bodies.npts, o->steps[k].index};
    int brc =
        sd_xdmf_write(o->bxpath, o->h5name, bs, o->nsteps, &sd_xdmf_bodies);
    free(bs);
    if (brc != 0)
      return sd_sim_fail(sim, SD_ERR_FAIL, "%s: cannot write the index",
                         o->bxpath);
  }
  return SD_OK;
}

static void out_hdf5_uninit(sd_sim *sim, void *priv) {
  (void)sim;
  out_hdf5 *o = priv;
  free(o->steps);
  free(o->buf);
}

const sd_stage sd_stage_out_hdf5 = {
    .version = SD_STAGE_V1,
    .name = "out.hdf5",
    .description = "particle snapshots in HDF5 with an XDMF index (ParaView "
                   "time series): position, velocity, density, pressure, "
                   "kind, body, id; bodies' surface spheres beside them",
    .options = out_hdf5_options,
    .priv_size = sizeof(out_hdf5),
    .phases = 1u << SD_PHASE_OUTPUT,
    .init = out_hdf5_init,
    .run = out_hdf5_run,
    .uninit = out_hdf5_uninit,
};

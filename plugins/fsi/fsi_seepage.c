/**
 * @file fsi_seepage.c
 * @brief Stage fsi.seepage: the water's pressure under a body that rests on
 * a wall.
 *
 * Why: a body resting on the floor has its bottom face against the
 * floor's boundary particles, with no room for a fluid particle between
 * them, so the coupling stages give that face no pressure at all: the
 * body is pressed down by its whole weight (and the water above it) as if
 * the contact were sealed.  A real contact is not sealed: water seeps
 * into it, and a block on the floor of a tank is lifted by the same
 * pressure that acts on its free faces (Qiu et al. 2017's block released
 * from the floor), a cube on a dry floor hit by a surge slides on a load
 * reduced by buoyancy (Canelas et al. 2016).  This stage models the gap as
 * a thin film of water whose pressure obeys the steady Reynolds equation
 * of a rigid gap of constant height, Laplace's equation in the plane of
 * the contact, with the pressure of the water at the contact's rim as its
 * boundary value:
 *   lap p = 0 inside the patch,   p = p_rim on its rim,
 *   F_body = sum_k w(g_k) p_k A_k n_k (force at the face point of sphere k,
 *   and its torque about the centre of mass), -F on the wall.
 * The fluid particles are not touched: the water in the film is not
 * resolved by them, so the pair acts between the body and the wall only.
 *
 * Discretely (for each body, at every force evaluation):
 *  - the patch: the body's surface spheres whose gap g = dist - r to the
 *    nearest wall (sd_wall_distance) is below `gap` dp, and that face the
 *    wall (no sphere of the body between them and it);
 *  - neighbours along the body's two axes that lie in the contact's plane
 *    (the clump's lattice; for a box the patch is a grid), and each
 *    sphere's area A_k, the product of the half distances to its
 *    neighbours (r, the sphere's reach to the face, where one is
 *    missing): the areas of a box's face sum to the face's area;
 *  - a sphere with a neighbour missing is on the rim: its pressure is the
 *    fluid's just outside the rim (`rim_offset`, h, off the wall and
 *    past the face's open edges), interpolated with the kernel (sph_interp.h),
 * each particle's pressure carried to the face point X = c - r n along the
 *    hydrostatic gradient rho0 g (`hydrostatic`), times a wetness
 *    min(1, S0 / cover) that fades it to the air's 0 where the fluid is
 *    absent; suction is clipped at 0 (the film opens to the air);
 *  - inside the rim, Gauss-Seidel sweeps of the five-point Laplacian
 *    (p_k = the mean of its four neighbours) from the rim's mean;
 *  - w(g) = clamp(2 (1 - g / (gap dp)), 0, 1): the film carries the whole
 *    pressure up to half the gap and fades out over the other half, as
 *    the body lifts off and the fluid's own particles start to fit under
 *    it (they sit dp/2 off an mDBC surface, more off a DBC one: one layer
 *    needs a gap of about dp).  In between the two act together: a
 *    floating body passes that band on its way up; a body that stays down
 *    stays at g <= 0.
 * Filling (`fill_gap` > 0): a body that starts on a dry wall has air, not
 * water, in the gap, and water must flow in through it before the film
 * carries anything.  The gap is then a Hele-Shaw cell of height
 * delta = fill_gap + max(g, 0): the water in it moves as plane Poiseuille
 * flow, flux per unit width q = -(delta^3 / (12 mu)) grad p (Reynolds'
 * lubrication equation), and the wetted region grows from the wet rim
 * with the air's 0 at its front.  Each patch sphere k keeps its filled
 * fraction f_k (state, checkpointed); only full spheres (f_k = 1) carry
 * pressure and take part in the Laplace sweeps, a sphere not yet full is
 * the front (p = 0), and over each step dt it fills by
 *   df_k = dt delta^2 / (12 mu A_k) sum_sides p_s L_s / d_s,
 * over its sides whose neighbour is full (p_s that neighbour's, d_s the
 * distance between them) or open to the fluid (p_s the rim's, d_s its
 * reach r to the face's edge), L_s the width of that side: a sphere's
 * flux out of a full neighbour, divided by its own volume A_k delta.  The
 * time to fill a face of side L under p goes as 12 mu L^2 / (delta^2 p):
 * seconds for delta ~ 0.1 mm under a surge's kPa, so a cube on a dry
 * floor is hardly lifted by its film during an impact, a block that has
 * lain in water since the start (fill_gap 0: full from t = 0) is.  A
 * sphere whose gap has opened past half of `gap` (the fluid's own
 * particles start to fit under it) counts as full.
 * With a "name" the stage writes the film's total force (N, along each
 * contact's normal, summed over the bodies) to that probes.csv column.
 * Exact for boxes (a lattice along the body's axes); for clumps of other
 * shapes the neighbour search along the body's axes misses neighbours and
 * treats more of the patch as rim.  Contacts between two bodies are not
 * included (only the walls of sim->bodies.walls).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cJSON.h>

#include "../../core/bins.h"
#include "../../core/kernel.h"
#include "../../core/sim.h"
#include "../sph/sph_interp.h"

typedef struct seep {
  int hydrostatic;
  double gap, cover, rim_offset;
  double fill_gap, mu; /* the filling model (0: full from the start) */
  sd_kernel k;
  /* filling state, per surface sphere of sim->bodies (fill_gap > 0) */
  double *fill;   /* filled fraction f_k in [0, 1] */
  size_t nfill;   /* its length: sim->bodies.npts once allocated */
  double t_last;  /* sim->t at the last call (the fill advanced to it) */
  int col;        /* probes.csv column of the film's force, or -1 */
  size_t cap;     /* per-body scratch, for the body with the most spheres */
  int *slot;      /* sphere (body-local) -> patch index, or -1 */
  size_t *member; /* patch index -> sphere (body-local) */
  double *gp;     /* gap (m) */
  double *nrm;    /* 3 per member: wall normal, towards the body */
  double *area, *p;
  double *pout;  /* the rim's outer pressure (the fluid's), per member */
  double *ext;   /* 4 per member: reach to each side's edge (m) */
  double *probe; /* 3 per member: where the rim's fluid is sampled */
  int *nb;       /* 4 per member: neighbours u+, u-, v+, v- (or -1) */
  unsigned char *rim;
} seep;

/* clang-format off */
static const sd_option seep_options[] = {
    {"gap", "gap at which the film's pressure has faded out (whole up to half of it)", "dp",
      SD_OPT_DOUBLE, offsetof(seep, gap), 2, 0.05, 10, 0, NULL, {0}},
    {"cover", "kernel sum sum V W of the fluid at a rim point above which it counts as wet", "1",
      SD_OPT_DOUBLE, offsetof(seep, cover), 0.05, 1e-6, 1, 0, NULL, {0}},
    {"rim_offset", "the rim's sample point: this far off the wall and past the face's open edges (0: h)", "dp",
      SD_OPT_DOUBLE, offsetof(seep, rim_offset), 0, 0, 4, 0, NULL, {0}},
    {"hydrostatic", "carry each fluid particle's pressure to the rim point along rho0 g", "",
      SD_OPT_BOOL, offsetof(seep, hydrostatic), 1, 0, 1, 0, NULL, {0}},
    {"fill_gap", "height of the dry gap the water must flow into under a body that starts on a wall (0: the film is full from the start)", "m",
      SD_OPT_DOUBLE, offsetof(seep, fill_gap), 0, 0, 0.01, 0, NULL, {0}},
    {"viscosity", "the water's dynamic viscosity, for the filling", "Pa s",
      SD_OPT_DOUBLE, offsetof(seep, mu), 1.0e-3, 1e-6, 10, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int seep_init(sd_sim *sim, void *priv, sd_error *err) {
  seep *s = priv;
  const char *path = sd_sim_instance_path(sim, priv);
  if (!cJSON_GetObjectItemCaseSensitive(sim->case_json, "bodies"))
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s: fsi.seepage: the case has no \"bodies\"", path);
  /* The rim's pressure is the fluid's of this evaluation: sph.eos first. */
  if (sd_sim_rates_order(sim, priv, "sph.eos", 0,
                         "it reads the fluid's pressure", err) != SD_OK)
    return SD_ERR_INPUT;
  s->k = sim->kernel; /* physics.kernel */
  sd_sim_need_radius(sim, s->k.support);
  if (s->rim_offset == 0)
    s->rim_offset = sim->h / sim->dp;
  s->col = -1;
  if (*sd_sim_instance_name(sim, priv) &&
      (s->col = sd_sim_probe_column(sim, priv, err)) < 0)
    return SD_ERR_INPUT;
  return SD_OK;
}

static void reserve(seep *s, size_t n) {
  if (n <= s->cap)
    return;
  s->cap = n;
  s->slot = sd_realloc(s->slot, n * sizeof *s->slot);
  s->member = sd_realloc(s->member, n * sizeof *s->member);
  s->gp = sd_realloc(s->gp, n * sizeof *s->gp);
  s->nrm = sd_realloc(s->nrm, 3 * n * sizeof *s->nrm);
  s->area = sd_realloc(s->area, n * sizeof *s->area);
  s->p = sd_realloc(s->p, n * sizeof *s->p);
  s->pout = sd_realloc(s->pout, n * sizeof *s->pout);
  s->ext = sd_realloc(s->ext, 4 * n * sizeof *s->ext);
  s->probe = sd_realloc(s->probe, 3 * n * sizeof *s->probe);
  s->nb = sd_realloc(s->nb, 4 * n * sizeof *s->nb);
  s->rim = sd_realloc(s->rim, n * sizeof *s->rim);
}

static double dot3(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The face point of a patch sphere (centre c, radius r, wall normal n):
 * where its share of the face meets the film. */
static void face_point(const double c[3], double r, const double n[3],
                       double X[3]) {
  for (int d = 0; d < 3; d++)
    X[d] = c[d] - r * n[d];
}

/* The body's spheres in the 27 bins around x (body-local indices) into
 * out, at most cap of them; returns how many. */
static size_t near_spheres(const sd_bins *bins, const double x[3], size_t *out,
                           size_t cap) {
  size_t n = 0;
  SD_FOR_BINS_NEAR(bins, x, k, {
    if (n < cap)
      out[n++] = k;
  });
  return n;
}

/* Bins of cell 1.6 lattice spacings hold at most a few dozen spheres
 * each (a clump's surface is a shell one sphere thick). */
#define SEEP_NEAR_MAX 512

/* The candidates of body b's patch: its spheres within gmax of a wall,
 * with their gap and the nearest wall's normal.  Returns their number. */
static size_t near_walls(seep *s, const sd_bodies *B, const sd_body *b,
                         double gmax) {
  const double *pw = B->pts_world + 3 * b->pt0, r = b->pt_radius;
  size_t m = 0;
  for (size_t k = 0; k < b->npts; k++) {
    double best = INFINITY, nb[3] = {0, 0, 0};
    for (int w = 0; w < B->nwalls; w++) {
      double n[3];
      const double g = sd_wall_distance(&B->walls[w], pw + 3 * k, n) - r;
      if (g < best)
        best = g, memcpy(nb, n, sizeof nb);
    }
    if (!(best < gmax))
      continue;
    s->member[m] = k;
    s->gp[m] = best;
    memcpy(s->nrm + 3 * m, nb, sizeof nb);
    m++;
  }
  return m;
}

/* The patch of body b from its m candidates: those that face their wall
 * (no sphere of the body between them and it), kept in order; slot[] set.
 * Returns the patch's size. */
static size_t find_patch(seep *s, const sd_sim *sim, const sd_body *b,
                         const sd_bins *bins, double spacing, size_t m) {
  const double *pw = sim->bodies.pts_world + 3 * b->pt0;
  for (size_t k = 0; k < b->npts; k++)
    s->slot[k] = -1;
  size_t kept = 0;
  for (size_t i = 0; i < m; i++) {
    const size_t k = s->member[i];
    const double *c = pw + 3 * k, *nb = s->nrm + 3 * i;
    int hidden = 0;
    size_t near[SEEP_NEAR_MAX];
    const size_t nn = near_spheres(bins, c, near, SEEP_NEAR_MAX);
    for (size_t q = 0; q < nn; q++) {
      const double *o = pw + 3 * near[q];
      const double d[3] = {c[0] - o[0], c[1] - o[1], c[2] - o[2]};
      const double t = dot3(d, nb);
      if (t > 0.3 * spacing && t < 1.6 * spacing) {
        const double e[3] = {d[0] - t * nb[0], d[1] - t * nb[1],
                             d[2] - t * nb[2]};
        hidden |= dot3(e, e) < 0.25 * spacing * spacing;
      }
    }
    if (hidden)
      continue;
    s->slot[k] = (int)kept;
    s->member[kept] = k;
    s->gp[kept] = s->gp[i];
    memmove(s->nrm + 3 * kept, nb, 3 * sizeof *nb);
    kept++;
  }
  return kept;
}

/* Neighbours in the contact's plane along the body's two axes most
 * nearly in it, each sphere's area, and the rim. */
static void patch_grid(seep *s, const sd_sim *sim, const sd_body *b,
                       const sd_bins *bins, double spacing, size_t m) {
  const double *pw = sim->bodies.pts_world + 3 * b->pt0, r = b->pt_radius;
  double R[3][3];
  sd_quat_matrix(b->q, R);
  for (size_t i = 0; i < m; i++) {
    const double *n = s->nrm + 3 * i, *c = pw + 3 * s->member[i];
    /* The body axis most nearly along n is the patch's normal; the other
     * two, projected on the plane, its grid directions. */
    int ax = 0;
    double best = -1;
    for (int a = 0; a < 3; a++) {
      const double e[3] = {R[0][a], R[1][a], R[2][a]};
      if (fabs(dot3(e, n)) > best)
        best = fabs(dot3(e, n)), ax = a;
    }
    double dir[2][3];
    for (int t = 0, a = 0; a < 3; a++) {
      if (a == ax)
        continue;
      const double e[3] = {R[0][a], R[1][a], R[2][a]}, en = dot3(e, n);
      double u[3] = {e[0] - en * n[0], e[1] - en * n[1], e[2] - en * n[2]};
      const double lu = sqrt(dot3(u, u));
      for (int d = 0; d < 3; d++)
        dir[t][d] = u[d] / lu;
      t++;
    }
    double reach[4] = {INFINITY, INFINITY, INFINITY, INFINITY};
    int *nb = s->nb + 4 * i;
    nb[0] = nb[1] = nb[2] = nb[3] = -1;
    size_t near[SEEP_NEAR_MAX];
    const size_t nn = near_spheres(bins, c, near, SEEP_NEAR_MAX);
    for (size_t q = 0; q < nn; q++) {
      const int j = s->slot[near[q]];
      if (j >= 0 && (size_t)j != i) {
        const double *o = pw + 3 * near[q];
        const double d[3] = {o[0] - c[0], o[1] - c[1], o[2] - c[2]};
        for (int t = 0; t < 2; t++) {
          const double along = dot3(d, dir[t]), across = dot3(d, dir[1 - t]);
          const int side = 2 * t + (along < 0);
          if (fabs(across) < 0.5 * spacing && fabs(along) > 0.3 * spacing &&
              fabs(along) < 1.6 * spacing && fabs(along) < reach[side])
            reach[side] = fabs(along), nb[side] = j;
        }
      }
    }
    double *ext = s->ext + 4 * i;
    for (int q = 0; q < 4; q++)
      ext[q] = nb[q] >= 0 ? 0.5 * reach[q] : r;
    s->area[i] = (ext[0] + ext[1]) * (ext[2] + ext[3]);
    s->rim[i] = nb[0] < 0 || nb[1] < 0 || nb[2] < 0 || nb[3] < 0;
    /* A rim sphere samples the water where the fluid's first particles
     * sit: rim_offset off the wall and past the face's edge on each open
     * side (at the face point itself most of the kernel's support is
     * wall and body, and the sum would read wet water as half dry).  The
     * default h is where DBC walls and bodies hold them (a thin flow
     * beside the body rides that high on a DBC floor; mDBC ones let the
     * fluid come to dp/2). */
    const double off = s->rim_offset * sim->dp;
    double *X = s->probe + 3 * i;
    for (int d = 0; d < 3; d++)
      X[d] = c[d] + (off - r) * n[d];
    for (int q = 0; q < 4; q++)
      if (nb[q] < 0)
        for (int d = 0; d < 3; d++)
          X[d] += (q % 2 ? -1 : 1) * (r + off) * dir[q / 2][d];
  }
}

/* Whether patch member i of body b carries the film's pressure: always
 * without the filling model, else once its sphere is full. */
static int is_full(const seep *s, const sd_body *b, size_t i) {
  return !s->fill || s->fill[b->pt0 + s->member[i]] >= 1.0;
}

/* The rim's pressure from the fluid (pout), then the film's (p): the
 * rim's on a full rim sphere, the inside's by Gauss-Seidel over the full
 * spheres, the air's 0 on a sphere not yet full (the filling's front). */
static void patch_pressure(seep *s, const sd_sim *sim, const sd_body *b,
                           size_t m) {
  const double *pw = sim->bodies.pts_world + 3 * b->pt0, r = b->pt_radius;
  double sum = 0, pmax = 0;
  size_t nrim = 0;
  for (size_t i = 0; i < m; i++) {
    s->pout[i] = 0;
    if (!s->rim[i])
      continue;
    const double *c = pw + 3 * s->member[i], *n = s->nrm + 3 * i;
    double X[3];
    face_point(c, r, n, X);
    double S0, Sp, Sx[3];
    sph_point_sums(sim, &s->k, s->probe + 3 * i, &S0, &Sp, Sx);
    double p = 0;
    if (S0 > 0) {
      /* sum V W (p_f + rho0 g . (X - x_f)) / S0 */
      double hyd = 0;
      if (s->hydrostatic)
        for (int d = 0; d < 3; d++)
          hyd += sim->gravity[d] * (X[d] * S0 - Sx[d]);
      p = (Sp + sim->rho0 * hyd) / S0;
      p = fmax(p, 0.0) * fmin(1.0, S0 / s->cover);
    }
    s->pout[i] = p;
    if (is_full(s, b, i)) {
      sum += p;
      pmax = fmax(pmax, p);
      nrim++;
    }
  }
  const double p0 = nrim ? sum / (double)nrim : 0;
  for (size_t i = 0; i < m; i++)
    s->p[i] = !is_full(s, b, i) ? 0 : s->rim[i] ? s->pout[i] : p0;
  if (!(pmax > 0))
    return;
  const double tol = 1e-9 * pmax;
  for (size_t it = 0; it < 20 * m + 100; it++) {
    double change = 0;
    for (size_t i = 0; i < m; i++) {
      if (s->rim[i] || !is_full(s, b, i))
        continue;
      const int *nb = s->nb + 4 * i;
      const double v =
          0.25 * (s->p[nb[0]] + s->p[nb[1]] + s->p[nb[2]] + s->p[nb[3]]);
      change = fmax(change, fabs(v - s->p[i]));
      s->p[i] = v;
    }
    if (change <= tol)
      break;
  }
}

/* The filling over dt (see the file comment): each patch sphere not yet
 * full takes the Poiseuille flux from its full neighbours and, across its
 * open sides, from the rim's water.  Side q (u+, u-, v+, v-) has width
 * ext[v+] + ext[v-] (or ext[u+] + ext[u-]) and its source lies
 * ext[q] + ext of the neighbour's facing side away (2 ext[q] on a lattice;
 * the face's edge, r, on an open side). */
static void patch_fill(seep *s, const sd_body *b, size_t m, double dt) {
  for (size_t i = 0; i < m; i++) {
    double *f = s->fill + b->pt0 + s->member[i];
    if (*f >= 1.0)
      continue;
    const int *nb = s->nb + 4 * i;
    const double *ext = s->ext + 4 * i;
    double in = 0; /* sum p_s L_s / d_s */
    for (int q = 0; q < 4; q++) {
      const double width = q < 2 ? ext[2] + ext[3] : ext[0] + ext[1];
      if (nb[q] < 0)
        in += s->pout[i] * width / ext[q];
      else if (is_full(s, b, (size_t)nb[q]))
        in += s->p[nb[q]] * width / (2.0 * ext[q]);
    }
    const double delta = s->fill_gap + fmax(s->gp[i], 0.0);
    *f = fmin(1.0, *f + dt * delta * delta * in / (12.0 * s->mu * s->area[i]));
  }
}

/* The filling state, made at the first call (the bodies' spheres exist
 * by then): every sphere dry, the clock at sim->t. */
static void fill_start(seep *s, const sd_sim *sim) {
  if (s->fill || !(s->fill_gap > 0) || !sim->bodies.npts)
    return;
  s->nfill = sim->bodies.npts;
  s->fill = sd_calloc(s->nfill, sizeof *s->fill);
  s->t_last = sim->t;
}

/* Spheres away from the wall, or lifted past half the gap, are under
 * water that reaches them directly: full.  The m candidates of near_walls
 * are those within gmax (slot[] marks the ones still closer than half). */
static void fill_lifted(seep *s, const sd_body *b, size_t m, double gmax) {
  for (size_t k = 0; k < b->npts; k++)
    s->slot[k] = -1;
  for (size_t i = 0; i < m; i++)
    if (s->gp[i] < 0.5 * gmax)
      s->slot[s->member[i]] = 1;
  for (size_t k = 0; k < b->npts; k++)
    if (s->slot[k] < 0)
      s->fill[b->pt0 + k] = 1.0;
}

static int seep_run(sd_sim *sim, void *priv) {
  seep *s = priv;
  sd_bodies *B = &sim->bodies;
  if (!B->nwalls)
    return SD_OK;
  fill_start(s, sim);
  /* The filling advances by the time since the last call: the step just
   * taken, at the first evaluation of each step (later evaluations of
   * the same step see the same sim->t). */
  const double dt = s->fill ? fmax(0.0, sim->t - s->t_last) : 0.0;
  s->t_last = sim->t;
  const double gmax = s->gap * sim->dp;
  double total = 0; /* the film's force over all bodies (N) */
  for (size_t ib = 0; ib < B->n; ib++) {
    sd_body *b = &B->b[ib];
    if (!b->npts)
      continue;
    const double *pw = B->pts_world + 3 * b->pt0;
    const double spacing = cbrt(b->pt_volume), cell = 1.6 * spacing;
    reserve(s, b->npts);
    size_t m = near_walls(s, B, b, gmax);
    if (s->fill)
      fill_lifted(s, b, m, gmax);
    /* Away from every wall (a floating or falling body): no bins. */
    if (!m)
      continue;
    double lo[3] = {INFINITY, INFINITY, INFINITY},
           hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t k = 0; k < b->npts; k++)
      for (int d = 0; d < 3; d++) {
        lo[d] = fmin(lo[d], pw[3 * k + d] - cell);
        hi[d] = fmax(hi[d], pw[3 * k + d] + cell);
      }
    sd_bins bins;
    sd_bins_build(&bins, pw, b->npts, lo, hi, cell);
    m = find_patch(s, sim, b, &bins, spacing, m);
    if (m) {
      patch_grid(s, sim, b, &bins, spacing, m);
      patch_pressure(s, sim, b, m);
      if (s->fill && dt > 0)
        patch_fill(s, b, m, dt);
    }
    sd_bins_free(&bins);
    for (size_t i = 0; i < m; i++) {
      const double g = s->gp[i];
      const double w = fmin(1.0, fmax(0.0, 2.0 * (1.0 - g / gmax)));
      const double *n = s->nrm + 3 * i, *c = pw + 3 * s->member[i];
      const double f = w * s->p[i] * s->area[i];
      double X[3];
      face_point(c, b->pt_radius, n, X);
      const double F[3] = {f * n[0], f * n[1], f * n[2]};
      sd_body_add_fluid_load(b, X, F);
      total += f;
    }
  }
  if (s->col >= 0)
    sim->probe_value[s->col] = total;
  return SD_OK;
}

/* State for a restart (filling only): the clock, then each sphere's
 * filled fraction. */
static size_t seep_state_size(const sd_sim *sim, const void *priv) {
  (void)sim;
  const seep *s = priv;
  return s->fill ? 2 + s->nfill : 0;
}

static void seep_save(const sd_sim *sim, const void *priv, double *out) {
  (void)sim;
  const seep *s = priv;
  if (!s->fill)
    return;
  out[0] = s->t_last;
  out[1] = (double)s->nfill;
  memcpy(out + 2, s->fill, s->nfill * sizeof *s->fill);
}

static int seep_load(sd_sim *sim, void *priv, const double *in, size_t n) {
  seep *s = priv;
  if (n == 0) /* no filling state yet (fill_gap 0, or saved before the
                  first call): it starts at the next call */
    return SD_OK;
  fill_start(s, sim);
  if (!s->fill || n != 2 + s->nfill || (size_t)in[1] != s->nfill)
    return SD_ERR_INPUT;
  s->t_last = in[0];
  memcpy(s->fill, in + 2, s->nfill * sizeof *s->fill);
  return SD_OK;
}

static void seep_uninit(sd_sim *sim, void *priv) {
  (void)sim;
  seep *s = priv;
  free(s->slot);
  free(s->member);
  free(s->gp);
  free(s->nrm);
  free(s->area);
  free(s->p);
  free(s->pout);
  free(s->ext);
  free(s->fill);
  free(s->probe);
  free(s->nb);
  free(s->rim);
}

const sd_stage sd_stage_fsi_seepage = {
    .version = SD_STAGE_V2,
    .name = "fsi.seepage",
    .description = "the water's pressure in the film under a body resting "
                   "on a wall: Laplace's equation over the contact patch "
                   "with the fluid's pressure at its rim",
    .options = seep_options,
    .priv_size = sizeof(seep),
    .phases = 1u << SD_PHASE_RATES,
    .init = seep_init,
    .run = seep_run,
    .uninit = seep_uninit,
    .state_size = seep_state_size,
    .save = seep_save,
    .load = seep_load,
};

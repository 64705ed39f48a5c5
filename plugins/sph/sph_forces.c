/**
 * @file sph_forces.c
 * @brief Stage sph.forces: the weakly compressible SPH pair loop, with
 * dynamic boundary particles (DBC, Crespo et al. 2007).
 *
 * One pass over the neighbours of each particle computes, for fluid i
 * (paper sec. 2; NOTES.md secs. 1-4):
 *   continuity (2.3)   D_i  = sum_j m_j v_ij . grad_i W_ij
 *   momentum (2.4)     a_i -= sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij)
 *                             grad_i W_ij   (symmetric form: the paper's
 *                             p_i/rho_j^2 misprint corrected)
 *   viscosity          Pi_ij = (-alpha c0 mu + beta mu^2) / rho_ij,
 *                      mu = h v.r/(r^2 + 0.01 h^2) for v.r < 0 (Monaghan
 *                      1992); alpha x visc_boundary for wall neighbours
 *   diffusion          Molteni & Colagrossi 2009, or Fourtakas et al. 2019
 *                      (hydrostatic part removed), over fluid pairs only
 *   XSPH (2.5)         dx_i/dt += eps sum_j m_j/rho_ij (v_j - v_i) W_ij
 *                      (stored in field xsph.dv for the integrator)
 * and for boundary particle b: D_b = sum_fluid m_f v_bf . grad_b W_bf; the
 * integrator keeps rho_b >= rho0 and sph.eos gives p_b (DBC).
 * Time step (DualSPHysics' variable dt): CFL min(sqrt(h/|a|max),
 * h/(max(c0, 10 v_max) + h max|v.r/(r^2+eta^2)|)).
 *
 * The loop is written once (forces_loop) and instantiated per kernel.
 * Each pair is evaluated once (Newton's third law): fluid i takes its
 * fluid neighbours after it in the store, boundary particle b its fluid
 * neighbours, and each adds the neighbour's share to it; blocks of cells
 * in colours (core/blocks.h) keep two threads off the same particle, so
 * no atomics are needed and every sum is in an order fixed by the grid
 * (the same bits for any thread count).  Where the grid has too few
 * blocks for the threads to share (option pairs, auto), each particle
 * evaluates its pairs itself, its own side only.
 */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "../../core/blocks.h"
#include "../../core/kernel.h"
#include "../../core/neighbours.h"
#include "../../core/sim.h"

enum { DIFF_NONE, DIFF_MOLTENI, DIFF_FOURTAKAS };
enum { PAIRS_AUTO, PAIRS_ONCE, PAIRS_BOTH };

typedef struct sph_forces {
  double alpha, beta, visc_boundary;
  int diffusion;
  double delta;
  double xsph;
  double cfl;
  int pairs;
  sd_kernel k;
  int f_prho2, f_vol, f_xsph;
  double *sums;    /* per fluid particle: its pair acceleration and D, */
  size_t sums_cap; /* side by side (one cache line for a neighbour's share) */
  uint8_t *wet, *wet_tmp; /* per cell: fluid within reach (sd_grid_wet) */
  size_t wet_cap;
  sd_blocks blocks_fluid, blocks_walls; /* each pass's blocks in colours */
} sph_forces;

/* clang-format off */
static const sd_option sph_forces_options[] = {
    {"alpha", "artificial viscosity alpha (Monaghan 1992)", "1", SD_OPT_DOUBLE,
      offsetof(sph_forces, alpha), 0.1, 0, 10, 0, NULL, {0}},
    {"beta", "artificial viscosity beta", "1", SD_OPT_DOUBLE, offsetof(sph_forces, beta), 0, 0, 10,
      0, NULL, {0}},
    {"visc_boundary", "factor on alpha for fluid-wall pairs", "1", SD_OPT_DOUBLE,
      offsetof(sph_forces, visc_boundary), 1, 0, 100, 0, NULL, {0}},
    {"diffusion", "density diffusion term", "", SD_OPT_CHOICE, offsetof(sph_forces, diffusion), 0,
      0, 0, 0, "none|molteni|fourtakas", {0}},
    {"delta", "density diffusion coefficient delta", "1", SD_OPT_DOUBLE,
      offsetof(sph_forces, delta), 0.1, 0, 1, 0, NULL, {0}},
    {"xsph", "XSPH epsilon (eq. 2.5); 0: off", "1", SD_OPT_DOUBLE, offsetof(sph_forces, xsph), 0, 0,
      1, 0, NULL, {0}},
    {"cfl", "Courant number of the variable time step", "1", SD_OPT_DOUBLE,
      offsetof(sph_forces, cfl), 0.2, 1e-3, 1, 0, NULL, {0}},
    {"pairs", "each pair evaluated once (Newton's third law, threads kept apart by blocks of cells "
      "in colours) or from both sides; auto: once where every colour has 4 blocks with particles. "
      "The same physics, sums in another order (round-off)", "", SD_OPT_CHOICE,
      offsetof(sph_forces, pairs), 0, 0, 0, 0, "auto|once|both", {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int sph_forces_init(sd_sim *sim, void *priv, sd_error *err) {
  sph_forces *f = priv;
  f->k = sim->kernel; /* physics.kernel */
  sd_sim_need_radius(sim, f->k.support);
  /* filled at the start of every call, after the sort */
  f->f_prho2 = sd_particles_add_field(&sim->P, "sph.p_over_rho2", SD_F64, 1,
                                      SD_FIELD_SCRATCH);
  f->f_vol = sd_particles_add_field(&sim->P, "sph.volume", SD_F64, 1,
                                    SD_FIELD_SCRATCH);
  f->f_xsph = f->xsph > 0
                  ? sd_particles_add_field(&sim->P, "xsph.dv", SD_F64, 3, 0)
                  : -1;
  if (f->f_prho2 < 0 || f->f_vol < 0 || (f->xsph > 0 && f->f_xsph < 0))
    return sd_error_set(err, SD_ERR_FAIL, "sph.forces: cannot add fields");
  if (!(sim->c0 > 0))
    return sd_error_set(err, SD_ERR_INPUT,
                        "sph.forces: physics.c0 is 0: set it or add fluid");
  return SD_OK;
}

/* Monaghan (1992) artificial viscosity Pi_ij for an approaching pair
 * (v.r < 0), mu = h v.r/(r^2 + 0.01 h^2); rho_sum = rho_i + rho_j.  One
 * definition for fluid pairs and for the body particles' mirror terms, so
 * both sides of a fluid-body pair use the same term. */
static inline double monaghan_pi(double mu, double alpha, double beta,
                                 double c0, double rho_sum) {
  return (-alpha * c0 * mu + beta * mu * mu) * 2.0 / rho_sum;
}

typedef struct loop_out {
  double amax2, vmax2, visc_max;
} loop_out;

/* The neighbours of one fluid particle, copied side by side so that the
 * pair terms run as one vector loop with contiguous loads: a chunk of hits
 * at a time (sd_near_take_fields: with AVX-512 compressed from contiguous
 * loads; gathers of eight doubles cost more on the processors measured,
 * docs/benchmarks.md).  For fluid neighbours the loop also leaves each
 * neighbour's share of the pair (o*), which a scalar pass then adds to it.
 * Room for 8 past TILE: the copies store whole vectors. */
#define TILE 256
enum { T_X, T_Y, T_Z, T_VX, T_VY, T_VZ, T_RHO, T_PRHO2, T_M, T_VOL, T_IN };
typedef struct tile {
  double in[T_IN][TILE + 8]; /* the neighbours' fields (forces_io.in) */
  double r2[TILE + 8];
  double ofx[TILE + 8], ofy[TILE + 8], ofz[TILE + 8], oD[TILE + 8];
  double osx[TILE + 8], osy[TILE + 8], osz[TILE + 8];
  size_t j[TILE + 8];
} tile;

/* Constants of a call's pair terms. */
typedef struct pair_k {
  double h, alpha_k, inv_h, inv_h2, r2max, eta2, c0, dcoef, hyd, h1, h2, h3;
  double alpha, alpha_b, beta, xs;
  int diffusion;
} pair_k;

/* Fluid particle i as the pair terms see it, and its sums. */
typedef struct pair_i {
  double x[3], v[3], rho, prho2, m, vol;
} pair_i;
typedef struct pair_sums {
  double D, fx, fy, fz, sx, sy, sz, visc_max;
} pair_sums;

/* Fourtakas' hydrostatic density difference for x = rho0 |g| dz / B, as
 * its series to third order (see forces_loop). */
static inline double hydro_drho(const pair_k *k, double x) {
  return x * (k->h1 + x * (k->h2 + x * k->h3));
}

/* Eqs. (2.3)-(2.5) for particle i and the n neighbours in t, each pair
 * once (Newton's third law): i's terms are added to o, each neighbour's to
 * t->o*[u].  With dx = x_i - x_j and the common factor c = (p_i/rho_i^2 +
 * p_j/rho_j^2 + Pi_ij) F, grad_j W_ji = -grad_i W_ij gives a_i = -m_j c dx
 * and a_j = +m_i c dx; D_i = m_j v_ij.dx F and D_j = m_i v_ij.dx F; XSPH
 * and the diffusion flip sign with v_ij and rho_i - rho_j, Fourtakas'
 * hydrostatic part with dz.  Fluid-boundary pairs (DBC) are the same terms
 * with alpha x visc_boundary, no diffusion and no XSPH (DIFF_NONE, XS 0):
 * for a body's particle on i's side, a_i is the mirror force (NOTES.md
 * sec. 6b). */
static inline __attribute__((always_inline)) void
pair_terms(tile *restrict t, int n, const pair_k *restrict k, const int KT,
           const int DIFF, const int XS, const double alpha,
           const pair_i *restrict pi, pair_sums *restrict o) {
  double D = 0, fx = 0, fy = 0, fz = 0, sx = 0, sy = 0, sz = 0, vmax = 0;
  const double h = k->h, alpha_k = k->alpha_k, inv_h = k->inv_h,
               inv_h2 = k->inv_h2, eta2 = k->eta2, c0 = k->c0, dcoef = k->dcoef,
               hyd = k->hyd, beta = k->beta;
  const double xi = pi->x[0], yi = pi->x[1], zi = pi->x[2], vxi = pi->v[0],
               vyi = pi->v[1], vzi = pi->v[2], rhoi = pi->rho, pi2 = pi->prho2,
               mi = pi->m, voli = pi->vol;
#pragma omp simd reduction(+ : D, fx, fy, fz, sx, sy, sz) reduction(max : vmax)
  for (int u = 0; u < n; u++) {
    const double r2 = t->r2[u], dx = xi - t->in[T_X][u],
                 dy = yi - t->in[T_Y][u], dz = zi - t->in[T_Z][u];
    /* Divisions are the dear part: one for 1/r, one for 1/(r^2 + eta^2),
     * volumes m/rho precomputed. */
    const double r = sqrt(r2), rinv = 1.0 / r, q = r * inv_h;
    const double F = sd_kernel_f_q_t(KT, alpha_k, inv_h2, q, h * rinv);
    const double dvx = vxi - t->in[T_VX][u], dvy = vyi - t->in[T_VY][u],
                 dvz = vzi - t->in[T_VZ][u];
    const double vr = dvx * dx + dvy * dy + dvz * dz;
    const double mj = t->in[T_M][u], rhoj = t->in[T_RHO][u],
                 ieta = 1.0 / (r2 + eta2);
    /* Monaghan's viscosity for approaching pairs only (v.r < 0) */
    const double vn = vr < 0.0 ? vr : 0.0;
    const double Pi = monaghan_pi(h * vn * ieta, alpha, beta, c0, rhoi + rhoj);
    vmax = -vn * ieta > vmax ? -vn * ieta : vmax;
    const double c = (pi2 + t->in[T_PRHO2][u] + Pi) * F; /* eq. (2.4) */
    fx -= mj * c * dx;
    fy -= mj * c * dy;
    fz -= mj * c * dz;
    t->ofx[u] = mi * c * dx;
    t->ofy[u] = mi * c * dy;
    t->ofz[u] = mi * c * dz;
    const double vrF = vr * F; /* eq. (2.3) */
    double Di = mj * vrF, Dj = mi * vrF;
    if (DIFF != DIFF_NONE) {
      const double g = dcoef * F * r2 * ieta, drh = rhoi - rhoj;
      double di = drh, dj = -drh;
      if (DIFF == DIFF_FOURTAKAS) { /* + rho^H_ij, rho^H_ji */
        di += hydro_drho(k, hyd * dz);
        dj += hydro_drho(k, -hyd * dz);
      }
      Di += di * t->in[T_VOL][u] * g;
      Dj += dj * voli * g;
    }
    D += Di;
    t->oD[u] = Dj;
    if (XS) { /* eq. (2.5) */
      const double w = sd_kernel_w_t(KT, alpha_k, q) / (0.5 * (rhoi + rhoj));
      sx -= mj * w * dvx;
      sy -= mj * w * dvy;
      sz -= mj * w * dvz;
      t->osx[u] = mi * w * dvx;
      t->osy[u] = mi * w * dvy;
      t->osz[u] = mi * w * dvz;
    }
  }
  o->D += D;
  o->fx += fx;
  o->fy += fy;
  o->fz += fz;
  o->sx += sx;
  o->sy += sy;
  o->sz += sz;
  o->visc_max = vmax > o->visc_max ? vmax : o->visc_max;
}

/* The core's fields the loop reads and writes. */
typedef struct forces_io {
  const double *in[T_IN]; /* the fields the tile copies, in its order */
  double *sums; /* 4 per fluid particle: a_x, a_y, a_z, D (sph_forces) */
  double *drho, *xsx, *xsy, *xsz;
} forces_io;

/* Particle i as the pair terms see it. */
static inline pair_i pair_i_of(const forces_io *restrict io, size_t i) {
  const double *const *in = io->in;
  return (pair_i){{in[T_X][i], in[T_Y][i], in[T_Z][i]},
                  {in[T_VX][i], in[T_VY][i], in[T_VZ][i]},
                  in[T_RHO][i],
                  in[T_PRHO2][i],
                  in[T_M][i],
                  in[T_VOL][i]};
}

/* Pad the tile's n pairs of particle p to whole vectors of eight with
 * neighbours that add nothing (no mass, no volume, at rest relative to p,
 * at the kernel's edge, F = 0): the vector loop then has no scalar
 * remainder, which cost as much as the vector part for the few dozen
 * pairs of a tile.  Returns the padded count. */
static inline int pad_tile(tile *restrict t, int n, const pair_k *restrict k,
                           const pair_i *restrict p) {
  const int npad = (n + 7) & ~7;
  for (int u = n; u < npad; u++) {
    t->in[T_X][u] = p->x[0];
    t->in[T_Y][u] = p->x[1];
    t->in[T_Z][u] = p->x[2];
    t->r2[u] = k->r2max;
    t->in[T_VX][u] = p->v[0];
    t->in[T_VY][u] = p->v[1];
    t->in[T_VZ][u] = p->v[2];
    t->in[T_RHO][u] = p->rho;
    t->in[T_PRHO2][u] = t->in[T_M][u] = t->in[T_VOL][u] = 0;
  }
  return npad;
}

/* Add the shares the pair terms left in t->o* to the tile's n fluid
 * neighbours (distinct particles: no two lanes collide). */
static inline void scatter_tile(const tile *restrict t, int n, int with_xsph,
                                const forces_io *restrict io) {
  double *restrict sums = io->sums;
  for (int u = 0; u < n; u++) {
    double *restrict sj = sums + 4 * t->j[u];
    sj[0] += t->ofx[u];
    sj[1] += t->ofy[u];
    sj[2] += t->ofz[u];
    sj[3] += t->oD[u];
  }
  if (with_xsph && io->xsx && io->xsy && io->xsz) {
    double *restrict xsx = io->xsx, *restrict xsy = io->xsy,
                     *restrict xsz = io->xsz;
    for (int u = 0; u < n; u++) {
      const size_t j = t->j[u];
      xsx[j] += t->osx[u];
      xsy[j] += t->osy[u];
      xsz[j] += t->osz[u];
    }
  }
}

/* Evaluate the tile's n pairs of fluid particle i (fluid neighbours, or
 * boundary ones) and, with `once`, add each fluid neighbour's share to
 * it. */
static inline __attribute__((always_inline)) void
flush_tile(tile *restrict t, int n, int walls, int once,
           const pair_k *restrict k, const int KT, const pair_i *restrict pi,
           pair_sums *restrict o, const forces_io *restrict io) {
  const int npad = pad_tile(t, n, k, pi);
  if (walls) { /* i's side only: each boundary particle takes its own */
    pair_terms(t, npad, k, KT, DIFF_NONE, 0, k->alpha_b, pi, o);
    return;
  }
  /* each variant its own vector loop: the compiler leaves a loop with
   * branches on these unvectorised (seen with GCC 12) */
#define FLUID_PAIRS(D, X)                                                      \
  case (D)*2 + (X):                                                            \
    pair_terms(t, npad, k, KT, (D), (X), k->alpha, pi, o);                     \
    break
  switch (k->diffusion * 2 + (k->xs > 0)) {
    FLUID_PAIRS(DIFF_NONE, 0);
    FLUID_PAIRS(DIFF_NONE, 1);
    FLUID_PAIRS(DIFF_MOLTENI, 0);
    FLUID_PAIRS(DIFF_MOLTENI, 1);
    FLUID_PAIRS(DIFF_FOURTAKAS, 0);
    FLUID_PAIRS(DIFF_FOURTAKAS, 1);
  default:
    break;
  }
#undef FLUID_PAIRS
  if (once) /* else each neighbour takes its own side in its own turn */
    scatter_tile(t, n, 1, io);
}

/* Copy a chunk of hits into the tile at nt: the fields the pair terms
 * read (vol for fluid neighbours only) and the neighbours' indices. */
static inline __attribute__((always_inline)) void
take_chunk(tile *restrict tb, int nt, const sd_near_hits *restrict H, int fluid,
           const forces_io *restrict io) {
  /* a boundary neighbour's volume is not read */
  sd_near_take_fields(io->in, fluid ? T_IN : T_VOL, H, &tb->in[0][nt],
                      TILE + 8);
  /* off[0..n) are set by the filter (the analyser cannot follow its
   * branch-free compaction) */
  for (int u = 0; u < H->n; u++)
    // NOLINTNEXTLINE(clang-analyzer-core.UndefinedBinaryOperatorResult)
    tb->j[nt + u] = H->j0 + (size_t)H->off[u];
  memcpy(tb->r2 + nt, H->r2, (size_t)H->n * sizeof *H->r2);
}

/* The pairs of fluid particle i.  With `once`, with its fluid neighbours
 * after it in the store, each pair evaluated once (the others took their
 * pair with i when their turn came); without, with all its fluid
 * neighbours, its own side only.  With `walls`, also with its boundary
 * neighbours, its own side only (else the boundary particles evaluate
 * those pairs, both sides: boundary_particle). */
static inline __attribute__((always_inline)) void
fluid_particle(size_t i, int once, int walls_too, const sd_grid *g,
               const double *const pos[3], double r2max, tile *restrict tb,
               const pair_k *restrict pk, const int KT,
               const forces_io *restrict io, double *restrict visc_max) {
  const pair_i pi = pair_i_of(io, i);
  pair_sums o = {0, 0, 0, 0, 0, 0, 0, *visc_max};
  int nt = 0, walls = 0;
  const size_t nfluid = g->nfluid;
  /* chunks come fluid first: the tile holds one part at a time */
  SD_FOR_NEAR_HITS(g, pos, pi.x, r2max, SD_NEAR_NOT_SELF,
                   walls_too ? SD_NEAR_ALL : SD_NEAR_FLUID, once ? i + 1 : 0, H,
                   {
                     const int w = H->j0 >= nfluid;
                     if (nt + H->n > TILE || w != walls) {
                       flush_tile(tb, nt, walls, once, pk, KT, &pi, &o, io);
                       nt = 0;
                       walls = w;
                     }
                     take_chunk(tb, nt, H, !w, io);
                     nt += H->n;
                   });
  flush_tile(tb, nt, walls, once, pk, KT, &pi, &o, io);
  *visc_max = o.visc_max;
  double *restrict si = io->sums + 4 * i;
  si[0] += o.fx;
  si[1] += o.fy;
  si[2] += o.fz;
  si[3] += o.D;
  if (io->xsx && io->xsy && io->xsz) {
    io->xsx[i] += o.sx;
    io->xsy[i] += o.sy;
    io->xsz[i] += o.sz;
  }
}

/* Evaluate the tile's n pairs of boundary particle b with its fluid
 * neighbours and, with `both`, add each neighbour's share to it. */
static inline __attribute__((always_inline)) void
flush_boundary(tile *restrict t, int n, int both, const pair_k *restrict k,
               const int KT, const pair_i *restrict pb, pair_sums *restrict o,
               const forces_io *restrict io) {
  pair_terms(t, pad_tile(t, n, k, pb), k, KT, DIFF_NONE, 0, k->alpha_b, pb, o);
  if (both)
    scatter_tile(t, n, 0, io);
}

/* Boundary particle b and its fluid neighbours: both sides of each pair
 * with `both` (the fluid's passes then leave their boundary neighbours
 * out), else b's side only.  Its own continuity sum only where `own` (not
 * walls whose density a stage sets), the mirror force only for a body's
 * particle. */
static inline __attribute__((always_inline)) void
boundary_particle(size_t b, int both, int own, int body, const sd_grid *g,
                  const double *const pos[3], double r2max, tile *restrict tb,
                  const pair_k *restrict pk, const int KT,
                  const forces_io *restrict io, double *restrict acc[3],
                  double *restrict visc_max) {
  const pair_i pb = pair_i_of(io, b);
  pair_sums o = {0, 0, 0, 0, 0, 0, 0, *visc_max};
  int nt = 0;
  SD_FOR_NEAR_HITS(g, pos, pb.x, r2max, SD_NEAR_NOT_SELF, SD_NEAR_FLUID, 0, H, {
    if (nt + H->n > TILE) {
      flush_boundary(tb, nt, both, pk, KT, &pb, &o, io);
      nt = 0;
    }
    take_chunk(tb, nt, H, 0, io);
    nt += H->n;
  });
  flush_boundary(tb, nt, both, pk, KT, &pb, &o, io);
  *visc_max = o.visc_max;
  if (own)
    io->drho[b] += o.D; /* eq. (2.3) */
  if (body) {
    acc[0][b] += o.fx;
    acc[1][b] += o.fy;
    acc[2][b] += o.fz;
  }
}

/* Least number of blocks holding particles in a colour that has any for
 * a pass to evaluate each pair once: with fewer the threads would wait on
 * one another colour by colour, and each pair is better evaluated from
 * both sides, in parallel over the particles (measured on
 * bench_dambreak3d and floating_box, docs/benchmarks.md).  A fact of the
 * grid, so the choice (and every bit of the run) is the same for any
 * thread count. */
#define ONCE_MIN_BLOCKS 4

static int once_pays(const sd_blocks *B, int pairs) {
  if (pairs != PAIRS_AUTO)
    return pairs == PAIRS_ONCE;
  return B->least == 0 || B->least >= ONCE_MIN_BLOCKS;
}

static inline __attribute__((always_inline)) void
forces_loop(sd_sim *sim, sph_forces *f, const int KT, loop_out *out) {
  sd_particles *P = &sim->P;
  const sd_grid *g = &sim->grid;
  const double h = f->k.h, alpha_k = f->k.alpha, inv_h = f->k.inv_h;
  const double inv_h2 = inv_h * inv_h, r2max = 4.0 * h * h;
  const double eta2 = 0.01 * h * h, c0 = sim->c0;
  const double dcoef = 2.0 * f->delta * h * c0;
  const double hyd = sim->rho0 * fabs(sim->gravity[2]) / sim->B;
  /* Fourtakas' hydrostatic density difference rho0 ((1 + x)^(1/gamma) - 1)
   * with x = rho0 |g| dz / B, as its series to third order: x < 1e-2
   * within a kernel support, so the error (~x^4) is far below round-off
   * of rho.  Coefficients h1..h3 of x, x^2, x^3, fixed for the call. */
  const double ig = 1.0 / sim->gamma, rho0 = sim->rho0;
  const double h1 = rho0 * ig, h2 = h1 * (ig - 1.0) / 2.0,
               h3 = h2 * (ig - 2.0) / 3.0;
  const int diffusion = f->diffusion;
  const double xs = f->xsph, alpha = f->alpha, beta = f->beta,
               alpha_b = f->alpha * f->visc_boundary;
  /* walls whose density a stage sets itself (mDBC): no continuity sum */
  const int walls_set = (sim->density_by_stage >> SD_KIND_WALL) & 1u;
  const forces_io io = {{sd_f64(P, SD_POS, 0), sd_f64(P, SD_POS, 1),
                         sd_f64(P, SD_POS, 2), sd_f64(P, SD_VEL, 0),
                         sd_f64(P, SD_VEL, 1), sd_f64(P, SD_VEL, 2),
                         sd_f64(P, SD_RHO, 0), sd_f64(P, f->f_prho2, 0),
                         sd_f64(P, SD_MASS, 0), sd_f64(P, f->f_vol, 0)},
                        f->sums,
                        sd_f64(P, SD_DRHO, 0),
                        xs > 0 ? sd_f64(P, f->f_xsph, 0) : NULL,
                        xs > 0 ? sd_f64(P, f->f_xsph, 1) : NULL,
                        xs > 0 ? sd_f64(P, f->f_xsph, 2) : NULL};
  const double *restrict x = io.in[T_X], *restrict y = io.in[T_Y],
                         *restrict z = io.in[T_Z];
  const double *restrict vx = io.in[T_VX], *restrict vy = io.in[T_VY],
                         *restrict vz = io.in[T_VZ];
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  double *restrict ax = sd_f64(P, SD_ACC, 0),
                   *restrict ay = sd_f64(P, SD_ACC, 1),
                   *restrict az = sd_f64(P, SD_ACC, 2);
  double *acc[3] = {ax, ay, az};
  const double *const pos[3] = {x, y, z};
  const uint8_t *restrict wet = f->wet;
  const pair_k pk = {h,     alpha_k, inv_h, inv_h2, r2max,    eta2,
                     c0,    dcoef,   hyd,   h1,     h2,       h3,
                     alpha, alpha_b, beta,  xs,     diffusion};
  const size_t n = P->n, nfluid = g->nfluid;
  /* Fluid-fluid pairs: each once where the blocks allow it (the particle
   * earlier in the store takes the pair, so the fluid writes upwards only);
   * fluid-boundary pairs: each once from the boundary side where its
   * blocks allow it, else from both. */
  sd_blocks *BF = &f->blocks_fluid, *BW = &f->blocks_walls;
  sd_blocks_plan(BF, g, SD_GRID_FLUID, 1);
  sd_blocks_plan(BW, g, SD_GRID_OTHER, 0);
  const int once = once_pays(BF, f->pairs),
            walls_once = once_pays(BW, f->pairs);
  double amax2 = 0, vmax2 = 0, visc_max = 0;

#pragma omp parallel reduction(max : amax2, vmax2, visc_max)
  {
#pragma omp for schedule(static)
    for (size_t i = 0; i < nfluid; i++) {
      io.sums[4 * i] = io.sums[4 * i + 1] = io.sums[4 * i + 2] =
          io.sums[4 * i + 3] = 0;
      if (io.xsx && io.xsy && io.xsz)
        io.xsx[i] = io.xsy[i] = io.xsz[i] = 0;
    }
    tile *tb = sd_malloc(sizeof *tb); /* one per thread */
    if (once)
      for (int c = 0; c < SD_BLOCK_COLOURS; c++) {
#pragma omp for schedule(dynamic, 1)
        for (size_t q = BF->start[c]; q < BF->start[c + 1]; q++)
          SD_FOR_BLOCK(g, BF, c, q, SD_GRID_FLUID, i, {
            fluid_particle(i, 1, !walls_once, g, pos, r2max, tb, &pk, KT, &io,
                           &visc_max);
          });
      }
    else {
#pragma omp for schedule(dynamic, 64)
      for (size_t i = 0; i < nfluid; i++)
        fluid_particle(i, 0, !walls_once, g, pos, r2max, tb, &pk, KT, &io,
                       &visc_max);
    }
    /* DBC: a boundary particle's density follows continuity over its
     * fluid neighbours only.  A body's particle also takes the mirror of
     * each fluid neighbour's momentum term (NOTES.md sec. 6b): m_b a_b =
     * -m_f a_f pair by pair, so the fluid's force on the body is sum m_b
     * a_b (fsi.boundary_particles) and Newton's third law holds.  A dry
     * cell's boundary particles have no fluid neighbour. */
    if (walls_once)
      for (int c = 0; c < SD_BLOCK_COLOURS; c++) {
#pragma omp for schedule(dynamic, 1)
        for (size_t q = BW->start[c]; q < BW->start[c + 1]; q++)
          SD_FOR_BLOCK(g, BW, c, q, SD_GRID_OTHER, b, {
            if (wet[g->cell_of[b]])
              boundary_particle(b, 1, kind[b] == SD_KIND_BODY || !walls_set,
                                kind[b] == SD_KIND_BODY, g, pos, r2max, tb, &pk,
                                KT, &io, acc, &visc_max);
          });
      }
#pragma omp for schedule(dynamic, 64)
    for (size_t i = nfluid; i < n; i++) {
      if (io.xsx && io.xsy && io.xsz)
        io.xsx[i] = io.xsy[i] = io.xsz[i] = 0;
      const int body = kind[i] == SD_KIND_BODY, own = body || !walls_set;
      if (!walls_once && own && wet[g->cell_of[i]]) /* else done above */
        boundary_particle(i, 0, own, body, g, pos, r2max, tb, &pk, KT, &io, acc,
                          &visc_max);
    }
    free(tb);
    /* the fluid's pair accelerations, complete after the passes above */
#pragma omp for schedule(static)
    for (size_t i = 0; i < nfluid; i++) {
      const double fx = io.sums[4 * i], fy = io.sums[4 * i + 1],
                   fz = io.sums[4 * i + 2];
      ax[i] += fx;
      ay[i] += fy;
      az[i] += fz;
      io.drho[i] += io.sums[4 * i + 3];
      const double a2 = fx * fx + fy * fy + fz * fz;
      const double v2 = vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i];
      amax2 = a2 > amax2 ? a2 : amax2; /* fmax() would be a libm call */
      vmax2 = v2 > vmax2 ? v2 : vmax2;
      if (io.xsx && io.xsy && io.xsz) {
        io.xsx[i] *= xs;
        io.xsy[i] *= xs;
        io.xsz[i] *= xs;
      }
    }
  }
  out->amax2 = amax2;
  out->vmax2 = vmax2;
  out->visc_max = visc_max;
}

static int sph_forces_run(sd_sim *sim, void *priv) {
  sph_forces *f = priv;
  sd_particles *P = &sim->P;
  const double *restrict rho = sd_f64(P, SD_RHO, 0), *restrict p =
                                                         sd_f64(P, SD_PRESS, 0);
  const double *restrict m = sd_f64(P, SD_MASS, 0);
  double *restrict prho2 = sd_f64(P, f->f_prho2, 0);
  double *restrict vol = sd_f64(P, f->f_vol, 0);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < P->n; i++) {
    const double ir = 1.0 / rho[i];
    prho2[i] = p[i] * ir * ir;
    vol[i] = m[i] * ir;
  }
  const size_t nc = sim->grid.ncells;
  if (nc > f->wet_cap) {
    f->wet_cap = nc + nc / 4;
    f->wet = sd_realloc(f->wet, f->wet_cap);
    f->wet_tmp = sd_realloc(f->wet_tmp, f->wet_cap);
  }
  sd_grid_wet(&sim->grid, f->wet, f->wet_tmp);
  const size_t nf4 = 4 * (sim->grid.nfluid ? sim->grid.nfluid : 1);
  if (nf4 > f->sums_cap) {
    f->sums_cap = nf4 + nf4 / 4;
    free(f->sums);
    f->sums = sd_malloc(f->sums_cap * sizeof *f->sums);
  }
  loop_out o;
  if (f->k.type == SD_KERNEL_CUBIC)
    forces_loop(sim, f, SD_KERNEL_CUBIC, &o);
  else
    forces_loop(sim, f, SD_KERNEL_WENDLAND, &o);
  const double h = sim->h;
  const double dt_f = o.amax2 > 0 ? sqrt(h / sqrt(o.amax2)) : INFINITY;
  const double cs = fmax(sim->c0, 10.0 * sqrt(o.vmax2)), vis = h * o.visc_max;
  const double dt_cv = h / (cs + vis);
  if (dt_f < dt_cv)
    sd_sim_limit_dt(sim, f->cfl * dt_f, "cfl.force");
  else
    sd_sim_limit_dt(sim, f->cfl * dt_cv,
                    vis > cs ? "cfl.viscous" : "cfl.acoustic");
  return SD_OK;
}

static void sph_forces_uninit(sd_sim *sim, void *priv) {
  (void)sim;
  sph_forces *f = priv;
  free(f->wet);
  free(f->wet_tmp);
  free(f->sums);
  sd_blocks_free(&f->blocks_fluid);
  sd_blocks_free(&f->blocks_walls);
}

const sd_stage sd_stage_sph_forces = {
    .version = SD_STAGE_V1,
    .name = "sph.forces",
    .description = "WCSPH pair loop: continuity (2.3), symmetric momentum "
                   "(2.4) with Monaghan viscosity, density diffusion "
                   "(Molteni/Fourtakas), XSPH (2.5), DBC walls; CFL time step",
    .options = sph_forces_options,
    .priv_size = sizeof(sph_forces),
    .phases = 1u << SD_PHASE_RATES,
    .init = sph_forces_init,
    .run = sph_forces_run,
    .uninit = sph_forces_uninit,
};

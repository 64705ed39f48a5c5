/**
 * @file sph_forces.c
 * @brief Stage sph.forces: the weakly compressible SPH pair loop, with
 * dynamic boundary particles (DBC, Crespo et al. 2007).
 *
 * One pass over the neighbours of each particle computes, for fluid i
 * (paper sec. 2; docs/method.md §§1-4):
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
enum { PRECISION_DOUBLE, PRECISION_SINGLE };

typedef struct sph_forces {
  double alpha, beta, visc_boundary;
  int diffusion;
  double delta;
  double xsph;
  double cfl;
  int pairs, precision;
  sd_kernel k;
  int f_prho2, f_vol, f_xsph;
  double *sums;      /* per fluid particle: its pair acceleration and D, */
  size_t sums_cap;   /* four arrays of nfluid (a_x, a_y, a_z, D) */
  float *mirror;     /* precision single: forces_io.in's fields from v on, */
  size_t mirror_cap; /* in float, T_IN - T_VX arrays of n */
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
    {"precision", "the pair arithmetic's type: double, or single (float: positions subtracted in "
      "double first, densities as rho - rho0, sums over particles in double; docs/method.md sec. 7): "
      "twice the vector's lanes; the figures it moves: docs/studies/precision.md", "", SD_OPT_CHOICE,
      offsetof(sph_forces, precision), 0, 0, 0, 0, "double|single", {0}},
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

typedef struct loop_out {
  double amax2, vmax2, mu_max;
} loop_out;

/* The fields the pair terms read, as forces_io.in holds them. */
enum { T_X, T_Y, T_Z, T_VX, T_VY, T_VZ, T_RHO, T_PRHO2, T_M, T_VOL, T_IN };

/* Constants of a call's pair terms. */
typedef struct pair_k {
  double h, alpha_k, inv_h, inv_h2, r2max, eta2, c0, dcoef, hyd, h1, h2, h3;
  double alpha, alpha_b, beta, xs, rho0;
  int diffusion;
} pair_k;

/* A particle as the pair terms see it, and its sums. */
typedef struct pair_i {
  double x[3], v[3], rho, prho2, m, vol;
} pair_i;
typedef struct pair_sums {
  double D, fx, fy, fz, sx, sy, sz, mu_max;
} pair_sums;

/* The core's fields the loop reads and writes. */
typedef struct forces_io {
  const double *in[T_IN];
  const float *fin[T_IN]; /* precision single: v, rho - rho0, ... in float */
  double *sfx, *sfy, *sfz, *sD; /* per fluid particle: a and D (sph_forces) */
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

/* The pair terms and passes in double (the reference) and in float
 * (option precision: the arithmetic twice as wide a vector). */
#define PAIRS_SINGLE 0
#include "sph_forces_pairs.h"
#undef PAIRS_SINGLE
#define PAIRS_SINGLE 1
#include "sph_forces_pairs.h"
#undef PAIRS_SINGLE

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
forces_loop(sd_sim *sim, sph_forces *f, const int KT, const int SINGLE,
            loop_out *out) {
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
  forces_io io = {{sd_f64(P, SD_POS, 0), sd_f64(P, SD_POS, 1),
                   sd_f64(P, SD_POS, 2), sd_f64(P, SD_VEL, 0),
                   sd_f64(P, SD_VEL, 1), sd_f64(P, SD_VEL, 2),
                   sd_f64(P, SD_RHO, 0), sd_f64(P, f->f_prho2, 0),
                   sd_f64(P, SD_MASS, 0), sd_f64(P, f->f_vol, 0)},
                  {NULL},
                  f->sums,
                  f->sums + g->nfluid,
                  f->sums + 2 * g->nfluid,
                  f->sums + 3 * g->nfluid,
                  sd_f64(P, SD_DRHO, 0),
                  xs > 0 ? sd_f64(P, f->f_xsph, 0) : NULL,
                  xs > 0 ? sd_f64(P, f->f_xsph, 1) : NULL,
                  xs > 0 ? sd_f64(P, f->f_xsph, 2) : NULL};
  if (SINGLE)
    for (int q = T_VX; q < T_IN; q++)
      io.fin[q] = f->mirror + (size_t)(q - T_VX) * P->n;
  const double *restrict vx = io.in[T_VX], *restrict vy = io.in[T_VY],
                         *restrict vz = io.in[T_VZ];
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  double *restrict ax = sd_f64(P, SD_ACC, 0),
                   *restrict ay = sd_f64(P, SD_ACC, 1),
                   *restrict az = sd_f64(P, SD_ACC, 2);
  double *acc[3] = {ax, ay, az};
  const uint8_t *restrict wet = f->wet;
  const pair_k pk = {h,     alpha_k, inv_h, inv_h2, r2max, eta2,
                     c0,    dcoef,   hyd,   h1,     h2,    h3,
                     alpha, alpha_b, beta,  xs,     rho0,  diffusion};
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
  double amax2 = 0, vmax2 = 0, mu_max = 0;
  /* the passes in the precision's type (SINGLE is a constant: one branch
   * is compiled per instantiation) */
#define FLUID_PARTICLE(I, ONCE)                                                \
  (SINGLE                                                                      \
       ? fluid_particle_f((I), (ONCE), !walls_once, g, &pk, KT, &io, &mu_max)  \
       : fluid_particle_d((I), (ONCE), !walls_once, g, &pk, KT, &io, &mu_max))
#define BOUNDARY_PARTICLE(B, BOTH, OWN, BODY)                                  \
  (SINGLE ? boundary_particle_f((B), (BOTH), (OWN), (BODY), g, &pk, KT, &io,   \
                                acc, &mu_max)                                  \
          : boundary_particle_d((B), (BOTH), (OWN), (BODY), g, &pk, KT, &io,   \
                                acc, &mu_max))

#pragma omp parallel reduction(max : amax2, vmax2, mu_max)
  {
#pragma omp for schedule(static)
    for (size_t i = 0; i < nfluid; i++) {
      io.sfx[i] = io.sfy[i] = io.sfz[i] = io.sD[i] = 0;
      if (io.xsx && io.xsy && io.xsz)
        io.xsx[i] = io.xsy[i] = io.xsz[i] = 0;
    }
    if (once)
      for (int c = 0; c < SD_BLOCK_COLOURS; c++) {
#pragma omp for schedule(dynamic, 1)
        for (size_t q = BF->start[c]; q < BF->start[c + 1]; q++)
          SD_FOR_BLOCK(g, BF, c, q, SD_GRID_FLUID, i,
                       { FLUID_PARTICLE(i, 1); });
      }
    else {
#pragma omp for schedule(dynamic, 64)
      for (size_t i = 0; i < nfluid; i++)
        FLUID_PARTICLE(i, 0);
    }
    /* DBC: a boundary particle's density follows continuity over its
     * fluid neighbours only.  A body's particle also takes the mirror of
     * each fluid neighbour's momentum term (docs/method.md §6b, eq. (22)): m_b
     * a_b = -m_f a_f pair by pair, so the fluid's force on the body is sum m_b
     * a_b (fsi.boundary_particles) and Newton's third law holds.  A dry
     * cell's boundary particles have no fluid neighbour. */
    if (walls_once)
      for (int c = 0; c < SD_BLOCK_COLOURS; c++) {
#pragma omp for schedule(dynamic, 1)
        for (size_t q = BW->start[c]; q < BW->start[c + 1]; q++)
          SD_FOR_BLOCK(g, BW, c, q, SD_GRID_OTHER, b, {
            if (wet[g->cell_of[b]])
              BOUNDARY_PARTICLE(b, 1, kind[b] == SD_KIND_BODY || !walls_set,
                                kind[b] == SD_KIND_BODY);
          });
      }
#pragma omp for schedule(dynamic, 64)
    for (size_t i = nfluid; i < n; i++) {
      if (io.xsx && io.xsy && io.xsz)
        io.xsx[i] = io.xsy[i] = io.xsz[i] = 0;
      const int body = kind[i] == SD_KIND_BODY, own = body || !walls_set;
      if (!walls_once && own && wet[g->cell_of[i]]) /* else done above */
        BOUNDARY_PARTICLE(i, 0, own, body);
    }
    /* the fluid's pair accelerations, complete after the passes above */
#pragma omp for schedule(static)
    for (size_t i = 0; i < nfluid; i++) {
      const double fx = io.sfx[i], fy = io.sfy[i], fz = io.sfz[i];
      ax[i] += fx;
      ay[i] += fy;
      az[i] += fz;
      io.drho[i] += io.sD[i];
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
#undef FLUID_PARTICLE
#undef BOUNDARY_PARTICLE
  out->amax2 = amax2;
  out->vmax2 = vmax2;
  out->mu_max = mu_max;
}

static int sph_forces_run(sd_sim *sim, void *priv) {
  sph_forces *f = priv;
  sd_particles *P = &sim->P;
  const double *restrict rho = sd_f64(P, SD_RHO, 0), *restrict p =
                                                         sd_f64(P, SD_PRESS, 0);
  const double *restrict m = sd_f64(P, SD_MASS, 0);
  double *restrict prho2 = sd_f64(P, f->f_prho2, 0);
  double *restrict vol = sd_f64(P, f->f_vol, 0);
  const int single = f->precision == PRECISION_SINGLE;
  const size_t n = P->n;
  if (single && (T_IN - T_VX) * n > f->mirror_cap) {
    f->mirror_cap = (T_IN - T_VX) * (n + n / 4);
    free(f->mirror);
    f->mirror = sd_malloc(f->mirror_cap * sizeof *f->mirror);
  }
  float *restrict mir = f->mirror;
  const double *restrict vx = sd_f64(P, SD_VEL, 0),
                         *restrict vy = sd_f64(P, SD_VEL, 1),
                         *restrict vz = sd_f64(P, SD_VEL, 2);
  const double rho0 = sim->rho0;
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; i++) {
    const double ir = 1.0 / rho[i];
    prho2[i] = p[i] * ir * ir;
    vol[i] = m[i] * ir;
    if (single) { /* forces_io.in's fields in its order (T_VX on) */
      mir[i] = (float)vx[i];
      mir[n + i] = (float)vy[i];
      mir[2 * n + i] = (float)vz[i];
      mir[3 * n + i] = (float)(rho[i] - rho0);
      mir[4 * n + i] = (float)prho2[i];
      mir[5 * n + i] = (float)m[i];
      mir[6 * n + i] = (float)vol[i];
    }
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
  const int cubic = f->k.type == SD_KERNEL_CUBIC;
  if (cubic && single)
    forces_loop(sim, f, SD_KERNEL_CUBIC, 1, &o);
  else if (cubic)
    forces_loop(sim, f, SD_KERNEL_CUBIC, 0, &o);
  else if (single)
    forces_loop(sim, f, SD_KERNEL_WENDLAND, 1, &o);
  else
    forces_loop(sim, f, SD_KERNEL_WENDLAND, 0, &o);
  const double h = sim->h;
  const double dt_f = o.amax2 > 0 ? sqrt(h / sqrt(o.amax2)) : INFINITY;
  const double cs = fmax(sim->c0, 10.0 * sqrt(o.vmax2)), vis = o.mu_max;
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
  free(f->mirror);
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

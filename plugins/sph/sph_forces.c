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
 * The loop is written once (forces_loop) and instantiated per kernel;
 * each particle is updated by the one thread that owns its cell, so no
 * atomics are needed and the sums are in a fixed order.
 */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>

#include "../../core/kernel.h"
#include "../../core/neighbours.h"
#include "../../core/sim.h"

enum { DIFF_NONE, DIFF_MOLTENI, DIFF_FOURTAKAS };

typedef struct sph_forces {
  double alpha, beta, visc_boundary;
  int diffusion;
  double delta;
  double xsph;
  double cfl;
  sd_kernel k;
  int f_prho2, f_vol, f_xsph;
  uint8_t *wet, *wet_tmp; /* per cell: fluid within reach (sd_grid_wet) */
  size_t wet_cap;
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

/* The fluid neighbours of one fluid particle, copied side by side so that
 * the pair terms run as one vector loop with contiguous loads (gathers of
 * eight doubles cost more than the scalar loads and stores of this copy on
 * the processors measured: docs/benchmarks.md). */
#define TILE 256
typedef struct tile {
  double dx[TILE], dy[TILE], dz[TILE], r2[TILE];
  double vx[TILE], vy[TILE], vz[TILE];
  double rho[TILE], prho2[TILE], m[TILE], vol[TILE];
  double fluid[TILE]; /* 1 for a fluid neighbour, 0 for a boundary one */
} tile;

/* Constants of a call's pair terms. */
typedef struct pair_k {
  double h, alpha_k, inv_h, inv_h2, eta2, c0, dcoef, hyd, h1, h2, h3;
  double alpha, alpha_b, beta, xs;
  int diffusion;
} pair_k;

/* Sums of fluid particle i over its neighbours. */
typedef struct pair_sums {
  double D, fx, fy, fz, sx, sy, sz, visc_max;
} pair_sums;

/* Eqs. (2.3)-(2.5) for the n neighbours in t of fluid particle i (velocity
 * vi, density rhoi, p_i/rho_i^2 pi2), added to o.  Branch-free: a boundary
 * neighbour's diffusion and XSPH terms are multiplied by 0, the viscosity
 * of a receding pair by v.r clamped to 0. */
static inline __attribute__((always_inline)) void
fluid_tile(const tile *restrict t, int n, const pair_k *restrict k,
           const int KT, const double vi[3], double rhoi, double pi2,
           pair_sums *restrict o) {
  double D = 0, fx = 0, fy = 0, fz = 0, sx = 0, sy = 0, sz = 0, vmax = 0;
  const double h = k->h, alpha_k = k->alpha_k, inv_h = k->inv_h,
               inv_h2 = k->inv_h2, eta2 = k->eta2, c0 = k->c0, dcoef = k->dcoef,
               hyd = k->hyd, h1 = k->h1, h2 = k->h2, h3 = k->h3,
               alpha = k->alpha, alpha_b = k->alpha_b, beta = k->beta,
               xs = k->xs;
  const int diffusion = k->diffusion;
#pragma omp simd reduction(+ : D, fx, fy, fz, sx, sy, sz) reduction(max : vmax)
  for (int u = 0; u < n; u++) {
    const double r2 = t->r2[u], dx = t->dx[u], dy = t->dy[u], dz = t->dz[u];
    const double fl = t->fluid[u];
    /* Divisions are the dear part: one for 1/r, one for 1/(r^2 + eta^2),
     * volumes m/rho precomputed. */
    const double r = sqrt(r2), rinv = 1.0 / r, q = r * inv_h;
    const double F = sd_kernel_f_q_t(KT, alpha_k, inv_h2, q, h * rinv);
    const double dvx = vi[0] - t->vx[u], dvy = vi[1] - t->vy[u],
                 dvz = vi[2] - t->vz[u];
    const double vr = dvx * dx + dvy * dy + dvz * dz;
    const double mj = t->m[u], rhoj = t->rho[u], ieta = 1.0 / (r2 + eta2);
    /* Monaghan's viscosity for approaching pairs only (v.r < 0) */
    const double vn = vr < 0.0 ? vr : 0.0;
    const double Pi = monaghan_pi(h * vn * ieta, fl > 0.0 ? alpha : alpha_b,
                                  beta, c0, rhoi + rhoj);
    vmax = -vn * ieta > vmax ? -vn * ieta : vmax;
    const double s = -mj * (pi2 + t->prho2[u] + Pi) * F; /* eq. (2.4) */
    fx += s * dx;
    fy += s * dy;
    fz += s * dz;
    double Dj = mj * vr * F;      /* eq. (2.3) */
    if (diffusion != DIFF_NONE) { /* over fluid pairs only */
      double drh = rhoi - rhoj;
      if (diffusion == DIFF_FOURTAKAS) { /* + rho^H_ji */
        const double xh = hyd * dz;
        drh += xh * (h1 + xh * (h2 + xh * h3));
      }
      Dj += fl * dcoef * drh * t->vol[u] * F * r2 * ieta;
    }
    D += Dj;
    if (xs > 0) { /* eq. (2.5), fluid neighbours only */
      const double w =
          fl * sd_kernel_w_t(KT, alpha_k, q) * mj / (0.5 * (rhoi + rhoj));
      sx -= w * dvx;
      sy -= w * dvy;
      sz -= w * dvz;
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

static inline __attribute__((always_inline)) void
forces_loop(sd_sim *sim, const sph_forces *f, const int KT, loop_out *out) {
  const sd_particles *P = &sim->P;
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
  const double *restrict x = sd_f64(P, SD_POS, 0),
                         *restrict y = sd_f64(P, SD_POS, 1),
                         *restrict z = sd_f64(P, SD_POS, 2);
  const double *restrict vx = sd_f64(P, SD_VEL, 0),
                         *restrict vy = sd_f64(P, SD_VEL, 1),
                         *restrict vz = sd_f64(P, SD_VEL, 2);
  const double *restrict rho = sd_f64(P, SD_RHO, 0), *restrict m =
                                                         sd_f64(P, SD_MASS, 0);
  const double *restrict prho2 = sd_f64(P, f->f_prho2, 0);
  const double *restrict vol = sd_f64(P, f->f_vol, 0);
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  double *restrict ax = sd_f64(P, SD_ACC, 0),
                   *restrict ay = sd_f64(P, SD_ACC, 1),
                   *restrict az = sd_f64(P, SD_ACC, 2),
                   *restrict drho = sd_f64(P, SD_DRHO, 0);
  double *restrict xsx = xs > 0 ? sd_f64(P, f->f_xsph, 0) : NULL;
  double *restrict xsy = xs > 0 ? sd_f64(P, f->f_xsph, 1) : NULL;
  double *restrict xsz = xs > 0 ? sd_f64(P, f->f_xsph, 2) : NULL;
  const double *const pos[3] = {x, y, z};
  const uint8_t *restrict wet = f->wet;
  const pair_k pk = {h,  alpha_k, inv_h, inv_h2,  eta2, c0, dcoef,    hyd, h1,
                     h2, h3,      alpha, alpha_b, beta, xs, diffusion};
  double amax2 = 0, vmax2 = 0, visc_max = 0;

#pragma omp parallel reduction(max : amax2, vmax2, visc_max)
  {
    tile *tb = sd_malloc(sizeof *tb); /* one per thread */
#pragma omp for schedule(dynamic, 16)
    for (size_t c = 0; c < g->ncells; c++) {
      if (sd_grid_begin(g, c) == sd_grid_end(g, c))
        continue;
      for (size_t i = sd_grid_begin(g, c); i < sd_grid_end(g, c); i++) {
        const double xi = x[i], yi = y[i], zi = z[i];
        const double vxi = vx[i], vyi = vy[i], vzi = vz[i], rhoi = rho[i];
        if (kind[i] != SD_KIND_FLUID) {
          /* DBC: a boundary particle's density follows continuity over its
           * fluid neighbours only (the first part of each cell).  A body's
           * particle also takes the mirror of each fluid neighbour's
           * momentum term (NOTES.md sec. 6b): m_b a_b = -m_f a_f pair by
           * pair, so the fluid's force on the body is sum m_b a_b
           * (fsi.boundary_particles) and Newton's third law holds. */
          const int body_i = kind[i] == SD_KIND_BODY;
          const double pi2 = prho2[i];
          double D = 0, fx = 0, fy = 0, fz = 0;
          const double X[3] = {xi, yi, zi};
          /* a dry cell's boundary particles have no fluid neighbour */
          if ((body_i || !walls_set) && wet[c])
            SD_FOR_NEAR(
                g, pos, X, r2max, SD_NEAR_NOT_SELF, SD_NEAR_FLUID, j, r2, {
                  const double dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
                  const double F =
                      sd_kernel_f_t(KT, alpha_k, inv_h2, sqrt(r2) * inv_h);
                  const double vr = (vxi - vx[j]) * dx + (vyi - vy[j]) * dy +
                                    (vzi - vz[j]) * dz;
                  D += m[j] * F * vr;
                  if (!body_i)
                    continue;
                  /* the fluid side's viscosity: alpha_b, the same term */
                  const double Pi =
                      vr < 0.0 ? monaghan_pi(h * vr / (r2 + eta2), alpha_b,
                                             beta, c0, rhoi + rho[j])
                               : 0.0;
                  const double s = -m[j] * (pi2 + prho2[j] + Pi) * F;
                  fx += s * dx;
                  fy += s * dy;
                  fz += s * dz;
                });
          drho[i] += D; /* eq. (2.3) */
          ax[i] += fx;
          ay[i] += fy;
          az[i] += fz;
          if (xsx && xsy && xsz) /* one field's three components */
            xsx[i] = xsy[i] = xsz[i] = 0;
          continue;
        }
        const double X[3] = {xi, yi, zi}, vi[3] = {vxi, vyi, vzi};
        const double pi2 = prho2[i];
        pair_sums o = {0, 0, 0, 0, 0, 0, 0, visc_max};
        int nt = 0;
        SD_FOR_NEAR(g, pos, X, r2max, SD_NEAR_NOT_SELF, SD_NEAR_ALL, j, r2, {
          tb->dx[nt] = xi - x[j];
          tb->dy[nt] = yi - y[j];
          tb->dz[nt] = zi - z[j];
          tb->r2[nt] = r2;
          tb->vx[nt] = vx[j];
          tb->vy[nt] = vy[j];
          tb->vz[nt] = vz[j];
          tb->rho[nt] = rho[j];
          tb->prho2[nt] = prho2[j];
          tb->m[nt] = m[j];
          tb->vol[nt] = vol[j];
          tb->fluid[nt] = kind[j] == SD_KIND_FLUID;
          if (++nt == TILE) {
            fluid_tile(tb, nt, &pk, KT, vi, rhoi, pi2, &o);
            nt = 0;
          }
        });
        fluid_tile(tb, nt, &pk, KT, vi, rhoi, pi2, &o);
        visc_max = o.visc_max;
        const double D = o.D, fx = o.fx, fy = o.fy, fz = o.fz, sx = o.sx,
                     sy = o.sy, sz = o.sz;
        drho[i] += D;
        ax[i] += fx;
        ay[i] += fy;
        az[i] += fz;
        const double a2 = fx * fx + fy * fy + fz * fz;
        const double v2 = vxi * vxi + vyi * vyi + vzi * vzi;
        amax2 = a2 > amax2 ? a2 : amax2; /* fmax() would be a libm call */
        vmax2 = v2 > vmax2 ? v2 : vmax2;
        if (xsx && xsy && xsz) { /* one field's three components */
          xsx[i] = xs * sx;
          xsy[i] = xs * sy;
          xsz[i] = xs * sz;
        }
      }
    }
    free(tb);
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

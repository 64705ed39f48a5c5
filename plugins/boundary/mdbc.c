/**
 * @file mdbc.c
 * @brief Stage boundary.mdbc: modified dynamic boundary particles (mDBC;
 * English et al. 2021, Comp. Part. Mech. 9:911; docs/method.md §3.2) for
 * the boundary particles of bodies.
 *
 * A DBC particle's density is integrated from continuity and rises only
 * when the fluid presses on it, so the fluid settles about h away from it
 * and a floating body rides on that cushion.  mDBC instead sets the
 * density of boundary particle b before every force evaluation from the
 * fluid at its ghost node x_g = x_b + n_b, b mirrored through the body's
 * surface (n_b rotates with the body):
 *   A [rho_g, grad rho_g]^T = [sum_j m_j W_gj, sum_j m_j grad_g W_gj]^T,
 *   A = sum_j V_j [[W_gj, d_j^T W_gj], [grad_g W_gj, grad_g W_gj d_j^T]],
 *   d_j = x_j - x_g,
 * the first-order corrected interpolation (a Taylor expansion of rho_j
 * about x_g), and then rho_b = rho_g + (x_b - x_g) . grad rho_g (English
 * et al. eqs. 12-16; in 2D the 3 x 3 system of the x-z plane).  A ghost node at
 * the edge of the fluid, where |det A| < det_min, takes the Shepard value sum m
 * W / sum V W; one with no fluid within 2h takes rho0.  sph.eos, which must
 * come after this stage, turns the density into the pressure the fluid feels,
 * so the fluid meets the body at about dp/2 from its particles, which is at its
 * surface.  Velocities stay the rigid ones (English et al.'s original
 * mode).
 *
 * Option `extrapolate` "hydrostatic" replaces the last step (as
 * DualSPHysics 5.4's mDBC does, docs/method.md §3.2): the ghost node's
 * value itself, shifted by the hydrostatic difference between the two
 * points in the EOS linearised about rho0,
 *   rho_b = rho_g - (rho0 / c0^2) g . n,
 * so that a boundary particle's pressure never falls below the fluid's at
 * its ghost node on a floor, however the fluid's density varies over the
 * kernel (the gradient, extrapolated over up to 2h/dp layers, carries that
 * variation into the wall, and where the fluid's density is not linear
 * in depth, as in a shallow clamped flow, it can put the wall's pressure
 * below the water's beside it; measured in the "Stage choices" page).
 * Both are exact for hydrostatic water; the gradient also for any linear
 * field.  The body's or a moving wall's own acceleration, which would
 * add to g there, is left out.
 * Option `on` picks the particles: the bodies' (ghost vectors in the DEM's
 * field body.ghost, body frame), the walls' (tanks and box obstacles:
 * their mirror through the entry's faces, sd_geom_ghost(), kept in the
 * checkpointed field wall.ghost; walls only translate, see
 * boundary.motion, so the vector stays), or both.
 */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "../../core/kernel.h"
#include "../../core/neighbours.h"
#include "../../core/sd_error.h"
#include "../../core/sim.h"

enum { ON_BODIES, ON_WALLS, ON_BOTH };
enum { EXTRAP_GRADIENT, EXTRAP_HYDROSTATIC };

typedef struct mdbc {
  double det_min;
  int clamp;
  int on;
  int extrapolate; /**< EXTRAP_GRADIENT or EXTRAP_HYDROSTATIC */
  sd_kernel k;
  int f_ghost;      /**< the DEM's "body.ghost" (found at the first run) */
  int f_wall_ghost; /**< "wall.ghost", made at init; -1 if walls are off */
  /* per-call scratch, kept between calls (grown, never shrunk) */
  double *vol;       /**< the fluid's volumes m/rho, one per particle */
  size_t vol_cap;    /**< entries vol holds */
  double (*R)[3][3]; /**< each body's rotation matrix */
  size_t R_cap;      /**< entries R holds */
} mdbc;

/* clang-format off */
static const sd_option mdbc_options[] = {
    {"det_min", "smallest |det A| for the first-order extrapolation; below it: Shepard", "1",
      SD_OPT_DOUBLE, offsetof(mdbc, det_min), 1e-3, 0, 1, 0, NULL, {0}},
    {"clamp", "keep rho_b >= rho0 (a body only pushes, as with DBC); false: suction allowed", "",
      SD_OPT_BOOL, offsetof(mdbc, clamp), 1, 0, 1, 0, NULL, {0}},
    {"on", "which boundary particles: the bodies', the walls' (tanks, box obstacles) or both", "",
      SD_OPT_CHOICE, offsetof(mdbc, on), 0, 0, 0, 0, "bodies|walls|both", {0}},
    {"extrapolate", "from the ghost node to the particle: along the fluid's density gradient, or its value plus the hydrostatic difference", "",
      SD_OPT_CHOICE, offsetof(mdbc, extrapolate), 0, 0, 0, 0, "gradient|hydrostatic", {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

/* wall.ghost: each wall particle's vector to its mirror through the faces
 * of the entry that made it (found by id, sd_geom_first_id(); the store
 * carries ids through every sort). */
static int make_wall_ghosts(sd_sim *sim, mdbc *s, sd_error *err) {
  sd_particles *P = &sim->P;
  /* The fluid's first layer sits dp/2 from a face and the walls' layer k
   * at k dp from it: layers up to 2h/dp must be there, or the fluid
   * beside the wall has a kernel with a hole, nothing pushes back, and it
   * runs through (as a run with one layer did within 0.2 s). */
  const int need = (int)ceil(2.0 * sim->h / sim->dp - 1e-9) - 1;
  for (int e = 0; e < sim->ngeom; e++) {
    const sd_geom *g = &sim->geom[e];
    if (g->type != SD_GEOM_FLUID_BOX && g->layers > 0 && g->layers < need)
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s.layers = %d: %s (mDBC walls) needs at least "
                          "%d layers to fill the kernel support 2h = %.3g "
                          "dp (or 0: enough)",
                          g->path, g->layers, sd_sim_instance_path(sim, s),
                          need, 2.0 * sim->h / sim->dp);
  }
  if ((s->f_wall_ghost = sd_particles_add_field(P, "wall.ghost", SD_F64, 3,
                                                SD_FIELD_CHECKPOINT)) < 0)
    return sd_error_set(err, SD_ERR_FAIL, "boundary.mdbc: cannot add a field");
  int64_t *first = malloc((size_t)(sim->ngeom + 1) * sizeof *first);
  if (!first)
    return sd_error_set(err, SD_ERR_FAIL, "boundary.mdbc: out of memory");
  for (int e = 0; e <= sim->ngeom; e++)
    first[e] = sd_geom_first_id(sim, e);
  const int64_t *id = sd_i64(P, SD_ID);
  const int8_t *kind = sd_i8(P, SD_KINDF);
  for (size_t i = 0; i < P->n; i++) {
    double p[3], off[3] = {0, 0, 0};
    for (int a = 0; a < 3; a++)
      p[a] = sd_f64(P, SD_POS, a)[i];
    if (kind[i] == SD_KIND_WALL) {
      int e = 0;
      while (e < sim->ngeom && id[i] >= first[e + 1])
        e++;
      if (e < sim->ngeom)
        sd_geom_ghost(&sim->geom[e], sim->dim, p, off);
    }
    for (int a = 0; a < 3; a++)
      sd_f64(P, s->f_wall_ghost, a)[i] = off[a];
  }
  free(first);
  return SD_OK;
}

static int mdbc_init(sd_sim *sim, void *priv, sd_error *err) {
  mdbc *s = priv;
  if (s->on != ON_WALLS &&
      !sd_sim_count_flag(sim, SD_STAGE_BODY_PARTICLES, NULL))
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s: boundary.mdbc: no stage in the pipeline gives "
                        "the bodies boundary particles (add "
                        "fsi.boundary_particles, or set \"on\": \"walls\")",
                        sd_sim_instance_path(sim, priv));
  if (sd_sim_rates_order(sim, priv, "sph.eos", 1,
                         "it sets the densities sph.eos turns into pressures",
                         err) != SD_OK)
    return SD_ERR_INPUT;
  s->k = sim->kernel; /* physics.kernel */
  sd_sim_need_radius(sim, s->k.support);
  s->f_ghost = -1;
  s->f_wall_ghost = -1;
  if (s->on == ON_BODIES)
    return SD_OK;
  /* every wall particle's density is set here before each use: sph.forces
   * need not sum its continuity (eq. 2.3), which this would overwrite */
  if (sd_sim_claim_density(sim, priv, SD_KIND_WALL, err) != SD_OK)
    return SD_ERR_INPUT;
  return make_wall_ghosts(sim, s, err);
}

/* Solve the n x n system M u = b (n <= 4) by Gaussian elimination with
 * partial pivoting; returns det M (0 when singular, u then unset). */
static double solve_small(int n, double M[4][4], double b[4], double u[4]) {
  double det = 1.0;
  for (int c = 0; c < n; c++) {
    int piv = c;
    for (int r = c + 1; r < n; r++)
      if (fabs(M[r][c]) > fabs(M[piv][c]))
        piv = r;
    if (M[piv][c] == 0.0)
      return 0.0;
    if (piv != c) {
      for (int k = 0; k < n; k++) {
        const double t = M[c][k];
        M[c][k] = M[piv][k];
        M[piv][k] = t;
      }
      const double t = b[c];
      b[c] = b[piv];
      b[piv] = t;
      det = -det;
    }
    det *= M[c][c];
    for (int r = c + 1; r < n; r++) {
      const double f = M[r][c] / M[c][c];
      for (int k = c; k < n; k++)
        M[r][k] -= f * M[c][k];
      b[r] -= f * b[c];
    }
  }
  for (int r = n - 1; r >= 0; r--) {
    double v = b[r];
    for (int k = r + 1; k < n; k++)
      v -= M[r][k] * u[k];
    u[r] = v / M[r][r];
  }
  return det;
}

/* The density of a boundary particle at x_b whose ghost node is x_b + n:
 * the corrected interpolation of the fluid at the ghost node, extrapolated
 * back (see the file comment). */
static inline __attribute__((always_inline)) double
ghost_density(const sd_sim *sim, const mdbc *s, const int KT,
              const double *const x[3], const double *restrict vol,
              const double xb[3], const double n[3]) {
  const sd_particles *P = &sim->P;
  const sd_grid *g = &sim->grid;
  const sd_kernel *k = &s->k;
  const double r2max = k->support * k->support;
  const double *restrict m = sd_f64(P, SD_MASS, 0);
  const double X[3] = {xb[0] + n[0], xb[1] + n[1], xb[2] + n[2]};
  double A[4][4] = {{0}}, rhs[4] = {0};
  const double ih = 1.0 / k->h, ih2 = ih * ih;
  /* the fluid round the ghost node (core/neighbours.h) */
  SD_FOR_NEAR(g, x, X, r2max, SD_NEAR_NOT_SELF, SD_NEAR_FLUID, j, r2, {
    const double d[3] = {x[0][j] - X[0], x[1][j] - X[1], x[2][j] - X[2]};
    const double q_ = sqrt(r2) * ih;
    const double W = sd_kernel_w_t(KT, k->alpha, q_);
    /* grad_g W = F (x_g - x_j) */
    const double F = sd_kernel_f_t(KT, k->alpha, ih2, q_);
    const double V = vol[j];
    const double gw[3] = {-F * d[0], -F * d[1], -F * d[2]};
    A[0][0] += V * W;
    rhs[0] += m[j] * W;
    for (int a = 0; a < 3; a++) {
      A[0][1 + a] += V * d[a] * W;
      A[1 + a][0] += V * gw[a];
      rhs[1 + a] += m[j] * gw[a];
      for (int b = 0; b < 3; b++)
        A[1 + a][1 + b] += V * gw[a] * d[b];
    }
  });
  const double shepard_w = A[0][0], shepard = rhs[0];
  /* the unknowns rho_g and its gradient's components along the axes the
   * case has: x, z in 2D (the y row and column are all zero there) */
  const int ax[4] = {0, 1, 2, 3}, ax2[3] = {0, 1, 3};
  const int *use = sim->dim == 2 ? ax2 : ax, nu = sim->dim == 2 ? 3 : 4;
  double M[4][4], b[4], u[4];
  for (int r = 0; r < nu; r++) {
    b[r] = rhs[use[r]];
    for (int c = 0; c < nu; c++)
      M[r][c] = A[use[r]][use[c]];
  }
  const double det = solve_small(nu, M, b, u);
  const int first_order = fabs(det) >= s->det_min;
  if (!first_order && !(shepard_w > 0))
    return sim->rho0; /* no fluid near the ghost node */
  const double rg = first_order ? u[0] : shepard / shepard_w;
  if (s->extrapolate == EXTRAP_HYDROSTATIC) /* rho_g - rho0/c0^2 g . n */
    return rg - sim->rho0 / (sim->c0 * sim->c0) *
                    (sim->gravity[0] * n[0] + sim->gravity[1] * n[1] +
                     sim->gravity[2] * n[2]);
  if (!first_order)
    return rg;
  double rb = rg; /* rho_g + (x_b - x_g) . grad, = -n */
  for (int r = 1; r < nu; r++)
    rb -= n[use[r] - 1] * u[r];
  return rb;
}

static int mdbc_run(sd_sim *sim, void *priv) {
  mdbc *s = priv;
  sd_particles *P = &sim->P;
  const int bodies = s->on != ON_WALLS, walls = s->on != ON_BODIES;
  if (bodies && s->f_ghost < 0 &&
      (s->f_ghost = sd_particles_find(P, "body.ghost")) < 0)
    return sd_sim_fail(sim, SD_ERR_INPUT,
                       "boundary.mdbc: the bodies' particles carry no ghost "
                       "nodes (field body.ghost)");
  const size_t nb = bodies ? sim->bodies.n : 0;
  if (nb > s->R_cap)
    s->R = sd_realloc(s->R, (s->R_cap = nb) * sizeof *s->R);
  double(*R)[3][3] = s->R;
  for (size_t b = 0; b < nb; b++)
    sd_quat_matrix(sim->bodies.b[b].q, R[b]);
  const double rho0 = sim->rho0;
  const int clamp = s->clamp;
  const double *const x[3] = {sd_f64(P, SD_POS, 0), sd_f64(P, SD_POS, 1),
                              sd_f64(P, SD_POS, 2)};
  /* the fluid's volumes m/rho, once per call: a division per pair was a
   * good part of the stage's cost */
  if (P->n > s->vol_cap)
    s->vol = sd_realloc(s->vol, (s->vol_cap = P->n) * sizeof *s->vol);
  double *restrict vol = s->vol;
  {
    const double *restrict m = sd_f64(P, SD_MASS, 0), *restrict r =
                                                          sd_f64(P, SD_RHO, 0);
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < P->n; i++)
      vol[i] = m[i] / r[i];
  }
  const int fg = bodies ? s->f_ghost : -1, fw = walls ? s->f_wall_ghost : -1;
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  const int32_t *restrict body = sd_i32(P, SD_BODY);
  double *restrict rho = sd_f64(P, SD_RHO, 0);

  /* Densities are written only at boundary particles and read only at
   * fluid ones, so the loop's order does not matter. */
#pragma omp parallel for schedule(dynamic, 64)
  for (size_t i = 0; i < P->n; i++) {
    double n[3];
    if (bodies && kind[i] == SD_KIND_BODY) {
      const double nl[3] = {sd_f64(P, fg, 0)[i], sd_f64(P, fg, 1)[i],
                            sd_f64(P, fg, 2)[i]}; /* body frame */
      for (int a = 0; a < 3; a++) {
        const double *Ra = R[body[i]][a];
        n[a] = Ra[0] * nl[0] + Ra[1] * nl[1] + Ra[2] * nl[2];
      }
    } else if (walls && kind[i] == SD_KIND_WALL) {
      for (int a = 0; a < 3; a++)
        n[a] = sd_f64(P, fw, a)[i];
    } else {
      continue;
    }
    const double xb[3] = {x[0][i], x[1][i], x[2][i]};
    /* the kernel resolved here, once per particle, not per pair */
    const double rb =
        s->k.type == SD_KERNEL_CUBIC
            ? ghost_density(sim, s, SD_KERNEL_CUBIC, x, vol, xb, n)
            : ghost_density(sim, s, SD_KERNEL_WENDLAND, x, vol, xb, n);
    rho[i] = clamp && rb < rho0 ? rho0 : rb;
  }
  return SD_OK;
}

static void mdbc_uninit(sd_sim *sim, void *priv) {
  (void)sim;
  mdbc *s = priv;
  free(s->R);
  free(s->vol);
}

const sd_stage sd_stage_boundary_mdbc = {
    .version = SD_STAGE_V1,
    .name = "boundary.mdbc",
    .description = "modified dynamic boundary (English et al. 2021) for "
                   "bodies' and/or walls' particles: density extrapolated "
                   "from the fluid at ghost nodes mirrored through the "
                   "surface",
    .options = mdbc_options,
    .priv_size = sizeof(mdbc),
    .phases = 1u << SD_PHASE_RATES,
    .init = mdbc_init,
    .run = mdbc_run,
    .uninit = mdbc_uninit,
};

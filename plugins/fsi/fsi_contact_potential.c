/**
 * @file fsi_contact_potential.c
 * @brief Stage fsi.contact_potential: the paper's fluid-solid force (sec.
 * 4, after Vignjevic, De Vuyst and Campbell; docs/method.md §6a) between each
 * fluid particle i and each surface sphere j of a body within the kernel
 * support:
 *   F_i = -K V_i V_j (W_ij / W0)^(n-1) grad_i W_ij / W0,   W0 = W(h),
 * repulsive, derived from the potential (K/n) V_i V_j (W_ij/W0)^n, with
 * -F_i on the body at x_j (force and torque).  V_i = m_i/rho_i; V_j the
 * lattice cell of the body's clump.  Default K (docs/method.md §6a): the SPH
 * pressure pair force at the nominal spacing, K = 2 p_ref W0 (W0/W(dp))^(n-1)
 * with p_ref = 0.01 rho0 c0^2.
 *
 * The solid particles are the clump's surface spheres, whose centres lie
 * a sphere radius r_s inside the body's faces, not dp/2 as a particle of
 * the fluid's lattice would: at the fluid's natural place, dp/2 outside
 * a face, the pair is r_s + dp/2 apart instead of dp, where the default K
 * is matched.  With "from_surface" (default) the kernel is evaluated at
 * r - (r_s - dp/2), the distance the pair would have if the sphere were a
 * particle of the fluid's size touching the same surface; false keeps the
 * paper's centre-to-centre distance (the two agree when r_s = dp/2).
 *
 * The fluid sees the body only through this force: to the fluid's own
 * sums the layer next to a face is a free surface, and it carries the body
 * on an excess density of its own (the floating box's: about twice the
 * pressure of its weight per area).  A density diffusion in sph.forces,
 * or sph.shepard, evens that excess out, so a body at rest rides deeper
 * and sinks on slowly; without either it settles (docs/validation.md,
 * floating box).
 *
 * Only fluid particles in cells within that reach (2h plus the shift) of a
 * body's box are visited.
 * Each fluid particle's sum is its own (no atomics); its reaction on the
 * body is stored per particle and summed in store order afterwards, so
 * the result does not depend on the thread count.  The fluid does not see
 * the bodies otherwise (no DBC particles): this stage is the coupling.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cJSON.h>

#include "../../core/bins.h"
#include "../../core/kernel.h"
#include "../../core/neighbours.h"
#include "../../core/sim.h"

typedef struct fsi_cp {
  int from_surface;
  double K, n, cfl;
  sd_kernel k;
  double K_used, W0;
  size_t cap;
  size_t *list;  /* fluid particles near the body being done */
  double *react; /* per listed particle: force (3) and torque (3) on the body */
} fsi_cp;

/* clang-format off */
static const sd_option fsi_cp_options[] = {
    {"K", "stiffness of the potential (0: 2 p_ref W0 (W0/W(dp))^(n-1), p_ref = 0.01 rho0 c0^2)", "Pa/m^3",
      SD_OPT_DOUBLE, offsetof(fsi_cp, K), 0, 0, 1e30, 0, NULL, {0}},
    {"n", "exponent of the potential", "1", SD_OPT_DOUBLE, offsetof(fsi_cp, n), 4, 1, 16, 0, NULL, {0}},
    {"from_surface", "pair distance from the sphere's surface plus dp/2 (false: from its centre, as in the paper)", "",
      SD_OPT_BOOL, offsetof(fsi_cp, from_surface), 1, 0, 1, 0, NULL, {0}},
    {"cfl", "time-step factor on sqrt(h / max |a|) of the potential's accelerations", "1", SD_OPT_DOUBLE,
      offsetof(fsi_cp, cfl), 0.2, 1e-3, 1, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int fsi_cp_init(sd_sim *sim, void *priv, sd_error *err) {
  fsi_cp *c = priv;
  if (!cJSON_GetObjectItemCaseSensitive(sim->case_json, "bodies"))
    return sd_error_set(err, SD_ERR_INPUT,
                        "fsi.contact_potential: the case has no \"bodies\"");
  c->k = sim->kernel; /* physics.kernel */
  sd_sim_need_radius(sim, c->k.support);
  c->W0 = sd_kernel_w(&c->k, sim->h);
  const double Wdp = sd_kernel_w(&c->k, sim->dp);
  const double pref = 0.01 * sim->rho0 * sim->c0 * sim->c0;
  c->K_used = c->K > 0 ? c->K : 2.0 * pref * c->W0 * pow(c->W0 / Wdp, c->n - 1);
  sd_log_detail("fsi.contact_potential: K = %.6g Pa/m^3, n = %g, W0 = %.6g",
                c->K_used, c->n, c->W0);
  return SD_OK;
}

static int fsi_cp_run(sd_sim *sim, void *priv) {
  fsi_cp *c = priv;
  sd_particles *P = &sim->P;
  const sd_grid *g = &sim->grid;
  const sd_bodies *B = &sim->bodies;
  const double sup = c->k.support, K = c->K_used;
  const double iW0 = 1.0 / c->W0, nm1 = c->n - 1;
  const double *x[3];
  double *a[3];
  for (int d = 0; d < 3; d++) {
    x[d] = sd_f64(P, SD_POS, d);
    a[d] = sd_f64(P, SD_ACC, d);
  }
  const double *restrict m = sd_f64(P, SD_MASS, 0), *restrict rho =
                                                        sd_f64(P, SD_RHO, 0);
  double amax2 = 0;
  for (size_t b = 0; b < B->n; b++) {
    sd_body *body = &B->b[b];
    const double *pw = B->pts_world + 3 * body->pt0;
    const size_t np = body->npts;
    if (!np)
      continue;
    /* Shift of the pair distance (see the top of the file), and the reach
     * of the body's spheres: the support plus the shift. */
    const double shift = c->from_surface ? body->pt_radius - 0.5 * sim->dp : 0;
    const double reach = sup + (shift > 0 ? shift : 0), reach2 = reach * reach;
    double lo[3] = {INFINITY, INFINITY, INFINITY},
           hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t k = 0; k < np; k++)
      for (int d = 0; d < 3; d++) {
        lo[d] = fmin(lo[d], pw[3 * k + d] - reach);
        hi[d] = fmax(hi[d], pw[3 * k + d] + reach);
      }
    /* Fluid particles in the cells that overlap the box. */
    size_t nl = 0;
    SD_FOR_FLUID_IN_BOX(g, lo, hi, i, {
      if (nl == c->cap) {
        c->cap = c->cap ? 2 * c->cap : 1024;
        c->list = sd_realloc(c->list, c->cap * sizeof *c->list);
        c->react = sd_realloc(c->react, 6 * c->cap * sizeof *c->react);
      }
      c->list[nl++] = i;
    });
    /* The body's spheres binned in cells of the support over its box. */
    sd_bins bins;
    sd_bins_build(&bins, pw, np, lo, hi, reach);
    const double Vj = body->pt_volume;
    const double *X = body->x;
#pragma omp parallel for schedule(dynamic, 64) reduction(max : amax2)
    for (size_t l = 0; l < nl; l++) {
      const size_t i = c->list[l];
      const double xi[3] = {x[0][i], x[1][i], x[2][i]};
      double *r6 = c->react + 6 * l;
      memset(r6, 0, 6 * sizeof *r6);
      const double Vi = m[i] / rho[i];
      double f[3] = {0, 0, 0};
      SD_FOR_BINS_NEAR(&bins, xi, k, {
        const double *xj = pw + 3 * k;
        const double dx[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
        const double r2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
        if (r2 >= reach2 || r2 == 0)
          continue;
        const double r = sqrt(r2), re = r - shift;
        if (re <= 0 || re >= sup)
          continue;
        const double W = sd_kernel_w(&c->k, re), F = sd_kernel_f(&c->k, re);
        /* -K Vi Vj (W/W0)^(n-1) grad_i W / W0 at the distance re along
         * dx: grad_i W = F re dx / r */
        const double s0 = -K * Vi * Vj * pow(W * iW0, nm1) * iW0 * F * (re / r);
        const double fij[3] = {s0 * dx[0], s0 * dx[1], s0 * dx[2]};
        const double rj[3] = {xj[0] - X[0], xj[1] - X[1], xj[2] - X[2]};
        for (int d = 0; d < 3; d++) {
          f[d] += fij[d];
          r6[d] -= fij[d];
        }
        r6[3] -= rj[1] * fij[2] - rj[2] * fij[1];
        r6[4] -= rj[2] * fij[0] - rj[0] * fij[2];
        r6[5] -= rj[0] * fij[1] - rj[1] * fij[0];
      });
      const double ai[3] = {f[0] / m[i], f[1] / m[i], f[2] / m[i]};
      for (int d = 0; d < 3; d++)
        a[d][i] += ai[d];
      const double a2 = ai[0] * ai[0] + ai[1] * ai[1] + ai[2] * ai[2];
      amax2 = a2 > amax2 ? a2 : amax2;
    }
    sd_bins_free(&bins);
    for (size_t l = 0; l < nl; l++) /* in store order: thread-independent */
      for (int d = 0; d < 3; d++) {
        body->f_fluid[d] += c->react[6 * l + d];
        body->t_fluid[d] += c->react[6 * l + 3 + d];
      }
  }
  if (amax2 > 0)
    sd_sim_limit_dt(sim, c->cfl * sqrt(sim->h / sqrt(amax2)), "fsi.potential");
  return SD_OK;
}

static void fsi_cp_uninit(sd_sim *sim, void *priv) {
  (void)sim;
  fsi_cp *c = priv;
  free(c->list);
  free(c->react);
}

const sd_stage sd_stage_fsi_contact_potential = {
    .version = SD_STAGE_V2,
    .name = "fsi.contact_potential",
    .description = "the paper's fluid-solid contact potential between fluid "
                   "particles and body surface spheres (sec. 4; Vignjevic et "
                   "al.; docs/method.md §6a)",
    .options = fsi_cp_options,
    .priv_size = sizeof(fsi_cp),
    .phases = 1u << SD_PHASE_RATES,
    .flags = SD_STAGE_COUPLING,
    .init = fsi_cp_init,
    .run = fsi_cp_run,
    .uninit = fsi_cp_uninit,
};

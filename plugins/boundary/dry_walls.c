/**
 * @file dry_walls.c
 * @brief Stage boundary.dry_walls: DBC walls whose density is the fluid's
 * kernel sum measured against the sum of a fluid covering them at rest,
 * so that a flow meets a wall that started dry as it meets one that
 * started under water.
 *
 * Why: a DBC wall particle's density follows continuity (eq. 2.3), which
 * for a wall at rest is the time derivative of the fluid's kernel sum
 * S_b = sum_j m_j W_bj, so rho_b - S_b keeps its start value (and DBC
 * keeps rho_b >= rho0).  A wall under water at the start has its support
 * full and rho_b at the water's density: covered at rest it stays there.
 * A dry one (S_b = 0, rho_b = rho0) reaches rho0 + S_b when a flow covers
 * it, some rho0 / 2 above the water's density, a pressure tens of times a
 * shallow flow's, and the flow rides where S_b is small: about 2 dp off a
 * dry floor, a stand-off as deep as the flow itself at the resolutions of
 * a dam break (docs/validation/fine.md, the stream that meets the cube).
 *
 * Here, before each force evaluation, every wall particle's density is
 *   rho_b = rho0 + S_near + max(0, S_far - R_b),
 *   S_near = sum_j m_j phi(r_bj) W_bj,  S_far = sum_j m_j (1 - phi) W_bj
 * over the fluid j, with the reference
 *   R_b = F_b - (rho_b(0) - rho0),
 * F_b the kernel sum of a fluid filling the particle's support at rest:
 * the fluid there at the start, and where fluid could be but none is
 * (sd_geom_unfilled) the fluid's lattice continued, x_b + n dp (n
 * integer; the walls' layers continue the fluid's lattice, both dp/2 from
 * the surface) with the fluid's particle mass rho0 dp^dim; rho_b(0) the
 * particle's start density (sph.eos' hydrostatic start, or rho0).  So a
 * wall covered at rest has rho_b = rho_b(0), as under DBC if it started
 * under water, whether it did or not; drained, rho0 (DBC's floor);
 * pressed, more.  phi(r) = 1 for r <= dp/2, 0 for r >= dp, a cubic between:
 * fluid nearer a wall particle than the lattice's spacing counts in full,
 * as DBC counts it, and pushes it off (the unit test: exactly its weight).
 * A wall by summation does not push on fluid further off than that, so a
 * fast lone splash particle, whose own density has not risen, can still
 * pass between its particles: measured, 70 of canelas1 at dp 0.04 m lost
 * through the floor by t = 1.19 s.  Run boundary.no_penetration beside it.
 *
 * The densities are set, not integrated: sph.forces skips the walls'
 * continuity sum, as with boundary.mdbc on the walls (one of the two per
 * case).  In rates before sph.eos, which turns them into pressures.
 * R_b is computed at the first evaluation and kept (field
 * dry_walls.reference, checkpointed).
 */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>

#include "../../core/geometry.h"
#include "../../core/kernel.h"
#include "../../core/neighbours.h"
#include "../../core/sd_error.h"
#include "../../core/sim.h"

typedef struct dry_walls {
  sd_kernel k;
  int f_ref;  /* field dry_walls.reference: the deficit, then R_b */
  int folded; /* R_b complete (the first evaluation has been) */
} dry_walls;

/* clang-format off */
static const sd_option dry_walls_options[] = {
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

#define NEAR_IN 0.5  /* dp: phi = 1 nearer than this */
#define NEAR_OUT 1.0 /* dp: phi = 0 from here, the lattice's spacing on */

static inline double near_weight(double r, double dp) {
  const double s = (r / dp - NEAR_IN) / (NEAR_OUT - NEAR_IN);
  return s <= 0 ? 1.0 : s >= 1 ? 0.0 : 1.0 - s * s * (3.0 - 2.0 * s);
}

/* The kernel sum at wall particle i of the fluid its support lacks at the
 * start: the lattice points x_i + n dp where fluid could be but none is. */
static double deficit(const sd_sim *sim, const sd_kernel *k,
                      const double xi[3]) {
  const double dp = sim->dp;
  const double m = sim->rho0 * (sim->dim == 3 ? dp * dp * dp : dp * dp);
  const int reach = (int)floor(k->support / dp), ry = sim->dim == 3 ? reach : 0;
  double s = 0;
  for (int c = -reach; c <= reach; c++)
    for (int b = -ry; b <= ry; b++)
      for (int a = -reach; a <= reach; a++) {
        const double r = dp * sqrt((double)(a * a + b * b + c * c));
        const double q[3] = {xi[0] + a * dp, xi[1] + b * dp, xi[2] + c * dp};
        if (r > 0 && r < k->support &&
            sd_geom_unfilled(sim->geom, sim->ngeom, sim->dim, q))
          s += m * sd_kernel_w(k, r);
      }
  return s;
}

static int dry_walls_init(sd_sim *sim, void *priv, sd_error *err) {
  dry_walls *s = priv;
  const char *path = sd_sim_instance_path(sim, priv);
  if (sd_sim_rates_order(sim, priv, "sph.eos", 1,
                         "sph.eos turns its densities into pressures",
                         err) != SD_OK ||
      sd_sim_claim_density(sim, priv, SD_KIND_WALL, err) != SD_OK)
    return SD_ERR_INPUT;
  s->k = sim->kernel; /* physics.kernel */
  sd_sim_need_radius(sim, s->k.support);
  sd_particles *P = &sim->P;
  if ((s->f_ref = sd_particles_add_field(P, "dry_walls.reference", SD_F64, 1,
                                         SD_FIELD_CHECKPOINT)) < 0)
    return sd_error_set(err, SD_ERR_FAIL,
                        "boundary.dry_walls: cannot add a field");
  const int8_t *kind = sd_i8(P, SD_KINDF);
  double *ref = sd_f64(P, s->f_ref, 0);
  const double *x[3] = {sd_f64(P, SD_POS, 0), sd_f64(P, SD_POS, 1),
                        sd_f64(P, SD_POS, 2)};
  size_t dry = 0, walls = 0;
#pragma omp parallel for schedule(dynamic, 256) reduction(+ : dry, walls)
  for (size_t i = 0; i < P->n; i++) {
    if (kind[i] != SD_KIND_WALL)
      continue;
    const double xi[3] = {x[0][i], x[1][i], x[2][i]};
    ref[i] = deficit(sim, &s->k, xi);
    walls++;
    dry += ref[i] > 0;
  }
  sd_log_detail("%s: %zu of %zu wall particles start (partly) dry", path, dry,
                walls);
  return SD_OK;
}

/* Wall particle i's fluid sums: near and far (see the file comment). */
static inline __attribute__((always_inline)) void
fluid_sums(const sd_sim *sim, const dry_walls *s, const int KT,
           const double *const x[3], const double *restrict m, size_t i,
           double *near, double *far) {
  const sd_grid *g = &sim->grid;
  const double r2max = s->k.support * s->k.support, ih = s->k.inv_h;
  const double X[3] = {x[0][i], x[1][i], x[2][i]};
  double sn = 0, sf = 0;
  /* sd_near_filter writes the offsets it returns; the analyzer does not
   * follow its compaction */
  // NOLINTNEXTLINE(clang-analyzer-core.UndefinedBinaryOperatorResult)
  SD_FOR_NEAR(g, x, X, r2max, SD_NEAR_NOT_SELF, SD_NEAR_FLUID, j, r2, {
    const double r = sqrt(r2);
    const double mw = m[j] * sd_kernel_w_t(KT, s->k.alpha, r * ih);
    const double ph = near_weight(r, sim->dp);
    sn += ph * mw;
    sf += (1.0 - ph) * mw;
  });
  *near = sn;
  *far = sf;
}

static int dry_walls_run(sd_sim *sim, void *priv) {
  dry_walls *s = priv;
  sd_particles *P = &sim->P;
  const double *const x[3] = {sd_f64(P, SD_POS, 0), sd_f64(P, SD_POS, 1),
                              sd_f64(P, SD_POS, 2)};
  const double *restrict m = sd_f64(P, SD_MASS, 0);
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  double *restrict rho = sd_f64(P, SD_RHO, 0);
  double *restrict ref = sd_f64(P, s->f_ref, 0);
  const double rho0 = sim->rho0;
  /* The first evaluation of a run from t = 0 completes the reference with
   * the fluid there and the start density; a restart reads it back. */
  const int fold = !s->folded && !sim->restarted;
  s->folded = 1;
  /* Densities are written only at wall particles and read only at fluid
   * ones, so the loop's order does not matter. */
#pragma omp parallel for schedule(dynamic, 64)
  for (size_t i = 0; i < P->n; i++) {
    if (kind[i] != SD_KIND_WALL)
      continue;
    double near, far;
    if (s->k.type == SD_KERNEL_CUBIC)
      fluid_sums(sim, s, SD_KERNEL_CUBIC, x, m, i, &near, &far);
    else
      fluid_sums(sim, s, SD_KERNEL_WENDLAND, x, m, i, &near, &far);
    if (fold)
      ref[i] += near + far - (rho[i] - rho0);
    rho[i] = rho0 + near + fmax(0.0, far - ref[i]);
  }
  return SD_OK;
}

const sd_stage sd_stage_boundary_dry_walls = {
    .version = SD_STAGE_V1,
    .name = "boundary.dry_walls",
    .description = "DBC walls by summation against a covered wall's kernel "
                   "sum: a flow meets a wall that started dry as one that "
                   "started under water (no stand-off); fluid nearer than dp "
                   "pushed off as by DBC",
    .options = dry_walls_options,
    .priv_size = sizeof(dry_walls),
    .phases = 1u << SD_PHASE_RATES,
    .init = dry_walls_init,
    .run = dry_walls_run,
};

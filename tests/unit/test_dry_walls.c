/**
 * @file test_dry_walls.c
 * @brief boundary.dry_walls (plugins/boundary/dry_walls.c) on a 2D tank
 * half full: at the start every wall particle is at rho0, wet or dry;
 * water laid at rest over the dry floor leaves the floor there at rho0
 * (where a DBC wall's continuity sum would add the water's whole kernel
 * sum); a particle pushed within dp/2 of a wall particle raises it by
 * exactly its kernel weight there; drained, every wall is at rho0; and
 * the pipeline-order errors.
 */
#include <cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geometry.h"
#include "kernel.h"
#include "sim.h"
#include "stage.h"
#include "test_util.h"

#define DP 0.02
#define NX 10 /* the columns of water laid over the dry floor */
#define NZ 5  /* its rows */

typedef struct scene {
  sd_sim sim;
  sd_geom geom[2];
  sd_instance rates[3]; /* dry_walls and sph.eos; a third to be set */
  const sd_stage *st;
  void *priv;
  size_t n_start; /* particles the geometry made; the laid water after */
} scene;

static void add_entry(scene *S, int k, const char *json) {
  cJSON *o = cJSON_Parse(json);
  sd_error e = {0};
  assert_int_equal(sd_geom_parse(o, "particles[0]", &S->sim, &S->geom[k], &e),
                   0);
  cJSON_Delete(o);
  sd_geom_generate(&S->geom[k], &S->sim, 1);
}

/* Tank [0,0.8] x [0,0.8] (open top) with water [0,0.3] x [0,0.1]; NX x NZ
 * more water particles held 0.3 m up (out of every wall's reach), to be
 * laid on the dry floor at x in [0.3, 0.5] later. */
static void build(scene *S, int eos_after) {
  memset(S, 0, sizeof *S);
  sd_sim *sim = &S->sim;
  sim->dim = 2;
  sim->dp = DP;
  sim->h = 1.7320508075688772 * DP;
  sim->rho0 = 1000;
  for (int d = 0; d < 3; d++) {
    sim->domain_min[d] = -1;
    sim->domain_max[d] = 2;
  }
  sd_particles_init(&sim->P);
  sd_grid_init(&sim->grid);
  add_entry(S, 0,
            "{\"type\":\"tank\",\"min\":[0,0,0],\"max\":[0.8,0,0.8],"
            "\"open_top\":true,\"layers\":3}");
  add_entry(S, 1,
            "{\"type\":\"fluid_box\",\"min\":[0,0,0],\"max\":[0.3,0,0.1]}");
  sim->geom = S->geom;
  sim->ngeom = 2;
  S->n_start = sim->P.n;
  sd_particles_resize(&sim->P, S->n_start + NX * NZ);
  for (size_t i = S->n_start; i < sim->P.n; i++) {
    const size_t c = (i - S->n_start) % NX, r = (i - S->n_start) / NX;
    sd_f64(&sim->P, SD_POS, 0)[i] = 0.3 + (c + 0.5) * DP;
    sd_f64(&sim->P, SD_POS, 1)[i] = 0;
    sd_f64(&sim->P, SD_POS, 2)[i] = 0.3 + (r + 0.5) * DP;
    sd_f64(&sim->P, SD_MASS, 0)[i] = sim->rho0 * DP * DP;
    sd_f64(&sim->P, SD_RHO, 0)[i] = sim->rho0;
    sd_i8(&sim->P, SD_KINDF)[i] = SD_KIND_FLUID;
    sd_i32(&sim->P, SD_BODY)[i] = -1;
  }
  for (size_t i = 0; i < sim->P.n; i++)
    sd_i64(&sim->P, SD_ID)[i] = (int64_t)i;
  S->st = sd_stage_find("boundary.dry_walls");
  const sd_stage *eos = sd_stage_find("sph.eos");
  assert_non_null(S->st);
  assert_non_null(eos);
  S->priv = calloc(1, S->st->priv_size);
  cJSON *o = cJSON_Parse("{\"kernel\":\"cubic\"}");
  sd_error e = {0};
  sd_test_take_kernel(&S->sim, o);
  assert_int_equal(sd_options_apply(S->st->options, o, "t", NULL, S->priv, &e),
                   0);
  cJSON_Delete(o);
  S->rates[eos_after ? 0 : 1] = (sd_instance){.stage = S->st, .priv = S->priv};
  S->rates[eos_after ? 1 : 0] = (sd_instance){.stage = eos};
  sim->pipe[SD_PHASE_RATES] = S->rates;
  sim->npipe[SD_PHASE_RATES] = 2;
}

static void evaluate(scene *S) {
  assert_int_equal(
      sd_grid_build(&S->sim.grid, &S->sim.P, S->sim.radius, SD_GRID_REACH), 0);
  assert_int_equal(S->st->run(&S->sim, S->priv), SD_OK);
}

/* Move the laid water (ids from n_start on) by (dx, dz); with `all`, every
 * fluid particle. */
static void move(scene *S, double dx, double dz, int all) {
  sd_particles *P = &S->sim.P;
  for (size_t i = 0; i < P->n; i++)
    if (sd_i8(P, SD_KINDF)[i] == SD_KIND_FLUID &&
        (all || (size_t)sd_i64(P, SD_ID)[i] >= S->n_start)) {
      sd_f64(P, SD_POS, 0)[i] += dx;
      sd_f64(P, SD_POS, 2)[i] += dz;
    }
}

/* Largest |rho - rho0| over the wall particles. */
static double worst_wall(const scene *S) {
  const sd_particles *P = &S->sim.P;
  double worst = 0;
  for (size_t i = 0; i < P->n; i++)
    if (sd_i8(P, SD_KINDF)[i] == SD_KIND_WALL)
      worst = fmax(worst, fabs(sd_f64(P, SD_RHO, 0)[i] - S->sim.rho0));
  return worst;
}

/* The store index of the particle at (x, z) of the given kind. */
static size_t at(const scene *S, double x, double z, int kind) {
  const sd_particles *P = &S->sim.P;
  for (size_t i = 0; i < P->n; i++)
    if (sd_i8(P, SD_KINDF)[i] == kind &&
        fabs(sd_f64(P, SD_POS, 0)[i] - x) < 1e-9 &&
        fabs(sd_f64(P, SD_POS, 2)[i] - z) < 1e-9)
      return i;
  fail_msg("no particle at (%g, %g)", x, z);
  return 0;
}

static void covered_pressed_drained(void **state) {
  (void)state;
  scene S;
  build(&S, 1);
  sd_error e = {0};
  assert_int_equal(S.st->init(&S.sim, S.priv, &e), SD_OK);
  const double tol = 1e-9 * S.sim.rho0;
  evaluate(&S); /* the start: wet and dry walls at rho0 */
  assert_true(worst_wall(&S) < tol);

  /* The reference of a floor particle under the water to be laid is a
   * covered wall's kernel sum: what DBC would add once it is covered. */
  const int f_ref = sd_particles_find(&S.sim.P, "dry_walls.reference");
  assert_true(f_ref >= 0);
  const double x_mid = 0.3 + (NX / 2 + 0.5) * DP;
  assert_true(sd_f64(&S.sim.P, f_ref, 0)[at(&S, x_mid, -DP / 2, SD_KIND_WALL)] >
              0.3 * S.sim.rho0);

  move(&S, 0, -0.3, 0); /* laid at rest on the lattice the water continues */
  evaluate(&S);
  assert_true(worst_wall(&S) < tol);

  /* One particle of the first row pushed to dp/2 above its floor particle
   * (distance dp/2: all of its weight near): the floor there rises by it. */
  size_t j = at(&S, x_mid, DP / 2, SD_KIND_FLUID);
  sd_f64(&S.sim.P, SD_POS, 2)[j] = 0;
  evaluate(&S);
  sd_kernel k;
  sd_kernel_init(&k, SD_KERNEL_CUBIC, 2, S.sim.h);
  const double rise = S.sim.rho0 * DP * DP * sd_kernel_w(&k, DP / 2);
  const size_t b = at(&S, x_mid, -DP / 2, SD_KIND_WALL);
  assert_true(fabs(sd_f64(&S.sim.P, SD_RHO, 0)[b] - S.sim.rho0 - rise) <
              1e-9 * rise);
  assert_true(rise > 100); /* a push, not round-off */

  move(&S, 0.15, 0.5, 1); /* drained: the water held out of every reach */
  evaluate(&S);
  assert_true(worst_wall(&S) < tol);
  sd_grid_free(&S.sim.grid);
  sd_particles_free(&S.sim.P);
  free(S.priv);
}

static void order_refused(void **state) {
  (void)state;
  scene S;
  build(&S, 0); /* sph.eos before it */
  sd_error e = {0};
  assert_int_equal(S.st->init(&S.sim, S.priv, &e), SD_ERR_INPUT);
  assert_non_null(strstr(e.msg, "before sph.eos"));
  /* the failed init claimed nothing */
  assert_int_equal(S.sim.density_by_stage, 0);
  /* in its place before sph.eos, but boundary.mdbc on the walls holds
   * their density: refused, naming it */
  const sd_instance first = S.rates[0];
  S.rates[0] = S.rates[1];
  S.rates[1] = first;
  int mdbc_priv = 0;
  S.rates[2] = (sd_instance){.stage = sd_stage_find("boundary.mdbc"),
                             .priv = &mdbc_priv,
                             .path = "pipeline.rates[0]"};
  S.sim.npipe[SD_PHASE_RATES] = 3;
  assert_int_equal(sd_sim_claim_density(&S.sim, &mdbc_priv, SD_KIND_WALL, &e),
                   SD_OK);
  e = (sd_error){0};
  assert_int_equal(S.st->init(&S.sim, S.priv, &e), SD_ERR_INPUT);
  assert_non_null(strstr(e.msg, "pipeline.rates[0] (boundary.mdbc)"));
  sd_grid_free(&S.sim.grid);
  sd_particles_free(&S.sim.P);
  free(S.priv);
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(covered_pressed_drained),
      cmocka_unit_test(order_refused),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

/**
 * @file test_mdbc.c
 * @brief boundary.mdbc (plugins/boundary/mdbc.c): the first-order
 * corrected extrapolation reproduces a linear density field exactly at
 * the boundary particles, for a disordered fluid and a rotated body, and
 * at a tank's wall particles in 3D and 2D; the hydrostatic variant gives
 * the ghost node's value plus the hydrostatic difference; the clamp and
 * the no-fluid fallback; the pipeline-order errors.
 */
#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geometry.h"
#include "sim.h"
#include "stage.h"
#include "test_util.h"

#define DP 0.02

/* rho of the test field: linear in x and z (its gradient is what the
 * corrected interpolation must recover). */
static double field(const double x[3], double base) {
  return base + 60.0 * x[2] + 25.0 * x[0] - 10.0 * x[1];
}

typedef struct scene {
  sd_sim sim;
  sd_instance rates[2], after[1];
  void *priv, *eos_priv;
  const sd_stage *st;
  int f_ghost;
} scene;

/* An empty scene: water (rho0 1000, c0 20, gamma 7) at spacing DP. */
static sd_sim *start(scene *S, int dim) {
  memset(S, 0, sizeof *S);
  sd_sim *sim = &S->sim;
  sim->dim = dim;
  sim->dp = DP;
  sim->h = 1.7320508 * DP;
  sim->rho0 = 1000;
  sim->c0 = 20;
  sim->gamma = 7;
  sim->B = sim->rho0 * sim->c0 * sim->c0 / sim->gamma;
  sd_particles_init(&sim->P);
  sd_grid_init(&sim->grid);
  return sim;
}

/*
 * Fluid fills z > 0 on a jittered lattice with rho = field(x); a body
 * (one, rotated by q) carries boundary particles in z < 0 whose ghost
 * nodes lie in the fluid (any node with a full kernel support must give
 * the exact linear value), given in the body frame.
 */
static void build(scene *S, const double q[4], double base,
                  const char *options) {
  sd_sim *sim = start(S, 3);
  S->f_ghost = sd_particles_add_field(&sim->P, "body.ghost", SD_F64, 3, 0);
  assert_true(S->f_ghost >= 0);
  const int nx = 16, nzf = 8, nzb = 4;
  sd_particles_resize(&sim->P, (size_t)nx * nx * (nzf + nzb));
  sim->bodies.n = 1;
  sim->bodies.b = calloc(1, sizeof(sd_body));
  memcpy(sim->bodies.b[0].q, q, 4 * sizeof *q);
  double R[3][3];
  sd_quat_matrix(q, R);
  uint64_t seed = 11;
  size_t i = 0;
  for (int k = -nzb; k < nzf; k++)
    for (int j = 0; j < nx; j++)
      for (int l = 0; l < nx; l++, i++) {
        double x[3] = {(l + 0.5 - nx / 2) * DP, (j + 0.5 - nx / 2) * DP,
                       (k + 0.5) * DP};
        const int fluid = k >= 0;
        if (fluid) /* disorder: the result must not rest on the lattice */
          for (int d = 0; d < 3; d++)
            x[d] += 0.15 * DP * (sd_test_rand(&seed) - 0.5);
        for (int d = 0; d < 3; d++)
          sd_f64(&sim->P, SD_POS, d)[i] = x[d];
        const double rho = fluid ? field(x, base) : sim->rho0;
        sd_f64(&sim->P, SD_RHO, 0)[i] = rho;
        sd_f64(&sim->P, SD_MASS, 0)[i] =
            sim->rho0 * DP * DP * DP * (0.95 + 0.1 * sd_test_rand(&seed));
        sd_i8(&sim->P, SD_KINDF)[i] = fluid ? SD_KIND_FLUID : SD_KIND_BODY;
        sd_i32(&sim->P, SD_BODY)[i] = fluid ? -1 : 0;
        if (!fluid) { /* the mirror through z = 0, sheared sideways so
                       * that every component of n counts; body frame R^T n */
          const double n[3] = {0.5 * x[2], -0.3 * x[2], -2.0 * x[2]};
          for (int d = 0; d < 3; d++)
            sd_f64(&sim->P, S->f_ghost, d)[i] =
                R[0][d] * n[0] + R[1][d] * n[1] + R[2][d] * n[2];
        }
      }
  S->st = sd_stage_find("boundary.mdbc");
  const sd_stage *eos = sd_stage_find("sph.eos");
  const sd_stage *bp = sd_stage_find("fsi.boundary_particles");
  assert_non_null(S->st);
  assert_non_null(eos);
  assert_non_null(bp);
  S->priv = calloc(1, S->st->priv_size);
  S->eos_priv = calloc(1, eos->priv_size);
  cJSON *o = cJSON_Parse(options);
  sd_error e = {0};
  sd_test_take_kernel(&S->sim, o);
  assert_int_equal(sd_options_apply(S->st->options, o, "t", NULL, S->priv, &e),
                   0);
  cJSON_Delete(o);
  S->rates[0] = (sd_instance){.stage = S->st, .priv = S->priv};
  S->rates[1] = (sd_instance){.stage = eos, .priv = S->eos_priv};
  S->after[0] = (sd_instance){.stage = bp};
  sim->pipe[SD_PHASE_RATES] = S->rates;
  sim->npipe[SD_PHASE_RATES] = 2;
  sim->pipe[SD_PHASE_AFTER_STEP] = S->after;
  sim->npipe[SD_PHASE_AFTER_STEP] = 1;
}

static void run(scene *S) {
  sd_error e = {0};
  assert_int_equal(S->st->init(&S->sim, S->priv, &e), SD_OK);
  assert_int_equal(
      sd_grid_build(&S->sim.grid, &S->sim.P, S->sim.radius, SD_GRID_REACH), 0);
  assert_int_equal(S->st->run(&S->sim, S->priv), SD_OK);
}

static void done(scene *S) {
  sd_grid_free(&S->sim.grid);
  sd_particles_free(&S->sim.P);
  free(S->sim.bodies.b);
  S->st->uninit(&S->sim, S->priv); /* the stage's scratch */
  free(S->priv);
  free(S->eos_priv);
}

/* Largest |rho_b - field(x_b)| over boundary particles whose ghost node
 * has the whole kernel support in the fluid (away from its sides). */
static double worst_interior_error(const scene *S, double base) {
  const sd_particles *P = &S->sim.P;
  double worst = 0;
  int counted = 0;
  for (size_t i = 0; i < P->n; i++) {
    if (sd_i8(P, SD_KINDF)[i] != SD_KIND_BODY)
      continue;
    const double x[3] = {sd_f64(P, SD_POS, 0)[i], sd_f64(P, SD_POS, 1)[i],
                         sd_f64(P, SD_POS, 2)[i]};
    if (fabs(x[0]) > 0.08 || fabs(x[1]) > 0.08 || -x[2] > 0.05)
      continue;
    worst = fmax(worst, fabs(sd_f64(P, SD_RHO, 0)[i] - field(x, base)));
    counted++;
  }
  assert_true(counted >= 16);
  return worst;
}

/* The two poses the body is tested in: unrotated, and turned 0.7 rad
 * about (1, 1, 1) (every component of a ghost vector then counts). */
static void poses(double qs[2][4]) {
  const double c = cos(0.35), s = sin(0.35) / sqrt(3.0);
  const double q[2][4] = {{1, 0, 0, 0}, {c, s, s, s}};
  memcpy(qs, q, sizeof q);
}

static void linear_field_is_exact(void **state) {
  (void)state;
  double qs[2][4];
  poses(qs);
  for (int k = 0; k < 2; k++) {
    scene S;
    /* base 1020: above rho0 everywhere, so the default clamp is idle */
    build(&S, qs[k], 1020.0, "{\"kernel\":\"wendland\"}");
    run(&S);
    const double err = worst_interior_error(&S, 1020.0);
    /* Exact in exact arithmetic: round-off of sums of ~100 terms of 1e3. */
    if (err > 1e-9)
      fail_msg("rotation %d: |rho_b - linear| = %g", k, err);
    done(&S);
  }
}

/* extrapolate "hydrostatic": rho_b = rho(x_g) - rho0/c0^2 g . n, the
 * ghost node's value (exact for the linear field: the same corrected
 * interpolation) shifted by the hydrostatic difference, for a body at
 * rest and rotated, under gravity along -z (n has every component). */
static void hydrostatic_variant_clones_the_ghost(void **state) {
  (void)state;
  double qs[2][4];
  poses(qs);
  for (int k = 0; k < 2; k++) {
    scene S;
    build(&S, qs[k], 1020.0,
          "{\"kernel\":\"wendland\",\"extrapolate\":\"hydrostatic\"}");
    S.sim.gravity[2] = -9.81;
    run(&S);
    const sd_particles *P = &S.sim.P;
    const double shift = S.sim.rho0 * 9.81 / (S.sim.c0 * S.sim.c0);
    double worst = 0, moved = 0;
    int counted = 0;
    for (size_t i = 0; i < P->n; i++) {
      const double x[3] = {sd_f64(P, SD_POS, 0)[i], sd_f64(P, SD_POS, 1)[i],
                           sd_f64(P, SD_POS, 2)[i]};
      if (sd_i8(P, SD_KINDF)[i] != SD_KIND_BODY || fabs(x[0]) > 0.08 ||
          fabs(x[1]) > 0.08 || -x[2] > 0.05)
        continue;
      /* the world ghost vector build() stored (in the body frame) */
      const double n[3] = {0.5 * x[2], -0.3 * x[2], -2.0 * x[2]};
      const double g[3] = {x[0] + n[0], x[1] + n[1], x[2] + n[2]};
      const double want = field(g, 1020.0) + shift * n[2];
      worst = fmax(worst, fabs(sd_f64(P, SD_RHO, 0)[i] - want));
      moved = fmax(moved, fabs(want - field(x, 1020.0)));
      counted++;
    }
    assert_true(counted >= 16);
    /* the two variants differ here by far more than round-off */
    assert_true(moved > 1.0);
    if (worst > 1e-9)
      fail_msg("rotation %d: |rho_b - (rho_g + shift)| = %g", k, worst);
    done(&S);
  }
}

/*
 * Walls ("on": "walls"): a tank of the generator (full layers) filled with
 * a disordered fluid carrying the linear field.  Every wall particle whose
 * ghost node (its mirror through the tank's faces, edges and corners) lies
 * below the fluid's top by more than the support must get the field's
 * value at its own position, in 3D and in 2D (the x-z system).
 */
static void tank_walls_reproduce_linear_field(void **state) {
  (void)state;
  for (int dim = 3; dim >= 2; dim--) {
    scene S;
    sd_sim *sim = start(&S, dim);
    const double L = 12 * DP, H = 10 * DP;
    sim->geom = calloc(1, sizeof *sim->geom);
    sim->ngeom = 1;
    *sim->geom = (sd_geom){.type = SD_GEOM_TANK,
                           .min = {0, 0, 0},
                           .max = {L, dim == 3 ? L : 0, H},
                           .open_top = 1};
    snprintf(sim->geom->name, sizeof sim->geom->name, "tank");
    const size_t nw = sd_geom_generate(sim->geom, sim, 1);
    const int ny = dim == 3 ? 12 : 1;
    sd_particles_resize(&sim->P, nw + (size_t)12 * ny * 10);
    uint64_t seed = 5;
    size_t i = nw;
    for (int k = 0; k < 10; k++)
      for (int j = 0; j < ny; j++)
        for (int l = 0; l < 12; l++, i++) {
          double x[3] = {(l + 0.5) * DP, dim == 3 ? (j + 0.5) * DP : 0,
                         (k + 0.5) * DP};
          for (int d = 0; d < 3; d++)
            if (dim == 3 || d != 1)
              x[d] += 0.15 * DP * (sd_test_rand(&seed) - 0.5);
          for (int d = 0; d < 3; d++)
            sd_f64(&sim->P, SD_POS, d)[i] = x[d];
          sd_f64(&sim->P, SD_RHO, 0)[i] = field(x, 1020.0);
          sd_f64(&sim->P, SD_MASS, 0)[i] =
              sim->rho0 * DP * DP * (dim == 3 ? DP : 1.0);
          sd_i8(&sim->P, SD_KINDF)[i] = SD_KIND_FLUID;
          sd_i32(&sim->P, SD_BODY)[i] = -1;
          sd_i64(&sim->P, SD_ID)[i] = (int64_t)i;
        }
    S.st = sd_stage_find("boundary.mdbc");
    const sd_stage *eos = sd_stage_find("sph.eos");
    S.priv = calloc(1, S.st->priv_size);
    S.eos_priv = calloc(1, eos->priv_size);
    cJSON *o = cJSON_Parse("{\"kernel\":\"wendland\",\"on\":\"walls\"}");
    sd_error e = {0};
    sd_test_take_kernel(&S.sim, o);
    assert_int_equal(sd_options_apply(S.st->options, o, "t", NULL, S.priv, &e),
                     0);
    cJSON_Delete(o);
    S.rates[0] = (sd_instance){.stage = S.st, .priv = S.priv};
    S.rates[1] = (sd_instance){.stage = eos, .priv = S.eos_priv};
    sim->pipe[SD_PHASE_RATES] = S.rates;
    sim->npipe[SD_PHASE_RATES] = 2;
    run(&S); /* no body-particle stage: fine for walls only */
    const sd_particles *P = &sim->P;
    const int fw = sd_particles_find(P, "wall.ghost");
    assert_true(fw >= 0);
    double worst = 0;
    int counted = 0, corners = 0;
    for (size_t b = 0; b < P->n; b++) {
      if (sd_i8(P, SD_KINDF)[b] != SD_KIND_WALL)
        continue;
      double x[3], g[3];
      int out = 0;
      for (int d = 0; d < 3; d++) {
        x[d] = sd_f64(P, SD_POS, d)[b];
        g[d] = x[d] + sd_f64(P, fw, d)[b];
        out += (dim == 3 || d != 1) && (x[d] < 0 || x[d] > sim->geom->max[d]);
      }
      /* the ghost is the mirror through the tank's inner box */
      for (int d = 0; d < 3; d++)
        if (dim == 3 || d != 1)
          assert_true(g[d] >= 0 && g[d] <= sim->geom->max[d]);
      if (g[2] > H - 2.0 * sim->h)
        continue;
      worst = fmax(worst, fabs(sd_f64(P, SD_RHO, 0)[b] - field(x, 1020.0)));
      counted++;
      corners += out >= 2;
    }
    assert_true(counted > 100 && corners > 10);
    if (worst > 1e-9)
      fail_msg("dim %d: |rho_b - linear| = %g at the walls", dim, worst);
    free(sim->geom);
    done(&S);
  }
}

/* A field below rho0 (suction): kept with clamp false, raised to rho0 by
 * the default clamp. */
static void clamp_keeps_rho0(void **state) {
  (void)state;
  const double q[4] = {1, 0, 0, 0};
  scene S;
  build(&S, q, 990.0, "{\"kernel\":\"cubic\",\"clamp\":false}");
  run(&S);
  assert_true(worst_interior_error(&S, 990.0) < 1e-9);
  done(&S);
  build(&S, q, 990.0, "{\"kernel\":\"cubic\"}");
  run(&S);
  const sd_particles *P = &S.sim.P;
  for (size_t i = 0; i < P->n; i++)
    if (sd_i8(P, SD_KINDF)[i] == SD_KIND_BODY)
      assert_true(sd_f64(P, SD_RHO, 0)[i] >= S.sim.rho0);
  done(&S);
}

/* Ghost nodes far from any fluid take rho0. */
static void dry_ghost_takes_rho0(void **state) {
  (void)state;
  const double q[4] = {1, 0, 0, 0};
  scene S;
  build(&S, q, 1000.0, "{\"kernel\":\"wendland\",\"clamp\":false}");
  const sd_particles *P = &S.sim.P;
  for (size_t i = 0; i < P->n; i++)
    if (sd_i8(P, SD_KINDF)[i] == SD_KIND_BODY) {
      sd_f64(P, S.f_ghost, 2)[i] = -1.0; /* ghost 1 m below, in the dry */
      sd_f64(P, SD_RHO, 0)[i] = 1234.0;
    }
  run(&S);
  for (size_t i = 0; i < P->n; i++)
    if (sd_i8(P, SD_KINDF)[i] == SD_KIND_BODY)
      assert_true(sd_f64(P, SD_RHO, 0)[i] == S.sim.rho0);
  done(&S);
}

/* sph.eos before boundary.mdbc would read stale densities: an input error. */
static void order_is_checked(void **state) {
  (void)state;
  const double q[4] = {1, 0, 0, 0};
  scene S;
  build(&S, q, 1000.0, "{}");
  const sd_instance t = S.rates[0];
  S.rates[0] = S.rates[1];
  S.rates[1] = t;
  sd_error e = {0};
  assert_int_equal(S.st->init(&S.sim, S.priv, &e), SD_ERR_INPUT);
  assert_non_null(strstr(e.msg, "before sph.eos"));
  S.sim.npipe[SD_PHASE_AFTER_STEP] = 0; /* nothing makes body particles */
  memset(&e, 0, sizeof e);
  assert_int_equal(S.st->init(&S.sim, S.priv, &e), SD_ERR_INPUT);
  assert_non_null(strstr(e.msg, "fsi.boundary_particles"));
  done(&S);
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(linear_field_is_exact),
      cmocka_unit_test(hydrostatic_variant_clones_the_ghost),
      cmocka_unit_test(tank_walls_reproduce_linear_field),
      cmocka_unit_test(clamp_keeps_rho0),
      cmocka_unit_test(dry_ghost_takes_rho0),
      cmocka_unit_test(order_is_checked),
  };
  return cmocka_run_group_tests_name("mdbc", tests, NULL, NULL);
}

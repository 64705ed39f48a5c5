/**
 * @file test_seepage.c
 * @brief fsi.seepage (plugins/fsi/fsi_seepage.c) on a box-shaped clump
 * resting on a floor plane in water at rest: the film under it carries
 * rho0 g H over the box's bottom face (Archimedes' bottom pressure, to
 * round-off: every particle's pressure carried hydrostatically to the
 * floor is rho0 g H), with no torque; water on one side only lifts that
 * side (torque towards the dry side, force between 0 and the full one);
 * the film fades out as the box lifts off.
 */
#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bodies.h"
#include "sim.h"
#include "stage.h"
#include "test_util.h"

#define DP 0.02
#define NB 6      /* spheres along each edge of the box */
#define DEPTH 0.3 /* water depth H (m) */

typedef struct scene {
  sd_sim sim;
  void *priv;
  const sd_stage *st;
  double L; /* the box's edge */
} scene;

/* Water at rest, depth DEPTH, on a lattice of DP over [-0.4, 0.4]^2
 * outside the box's footprint [-L/2, L/2]^2 (plus dp/2), or only at
 * x < -L/2 when one_side; hydrostatic pressure; the box's clump: NB^3
 * lattice of spacing a = DP, radius a (the clump's P(dim, R = 1)), only
 * the surface spheres, its bottom spheres `lift` above touching. */
static void build(scene *S, int one_side, double lift, const char *options) {
  memset(S, 0, sizeof *S);
  sd_sim *sim = &S->sim;
  sim->dim = 3;
  sim->dp = DP;
  sim->h = 1.7320508 * DP;
  sim->rho0 = 1000;
  sim->c0 = 20;
  sim->gravity[2] = -9.81;
  sim->case_json = cJSON_Parse("{\"bodies\": []}");
  sd_particles_init(&sim->P);
  sd_grid_init(&sim->grid);
  const double a = DP, r = DP;
  S->L = (NB - 1) * a + 2 * r;
  const double half = 0.5 * S->L + 0.5 * DP;
  size_t n = 0;
  for (int pass = 0; pass < 2; pass++) {
    n = 0;
    for (double x = -0.4 + 0.5 * DP; x < 0.4; x += DP)
      for (double y = -0.4 + 0.5 * DP; y < 0.4; y += DP)
        for (double z = 0.5 * DP; z < DEPTH; z += DP) {
          const int under = fabs(x) < half && fabs(y) < half;
          if (under || (one_side && x > -half))
            continue;
          if (pass) {
            const double xp[3] = {x, y, z};
            for (int d = 0; d < 3; d++)
              sd_f64(&sim->P, SD_POS, d)[n] = xp[d];
            sd_f64(&sim->P, SD_MASS, 0)[n] = sim->rho0 * DP * DP * DP;
            sd_f64(&sim->P, SD_RHO, 0)[n] = sim->rho0;
            sd_f64(&sim->P, SD_PRESS, 0)[n] = sim->rho0 * 9.81 * (DEPTH - z);
            sd_i8(&sim->P, SD_KINDF)[n] = SD_KIND_FLUID;
            sd_i32(&sim->P, SD_BODY)[n] = -1;
          }
          n++;
        }
    if (!pass)
      sd_particles_resize(&sim->P, n);
  }
  sd_bodies *B = &sim->bodies;
  B->n = 1;
  B->b = calloc(1, sizeof(sd_body));
  sd_body *b = &B->b[0];
  b->q[0] = 1;
  b->x[2] = 0.5 * S->L + lift;
  b->pt_radius = r;
  b->pt_volume = a * a * a;
  B->pts_world = calloc(3 * NB * NB * NB, sizeof(double));
  size_t k = 0;
  for (int i = 0; i < NB; i++)
    for (int j = 0; j < NB; j++)
      for (int l = 0; l < NB; l++) {
        if (i && j && l && i < NB - 1 && j < NB - 1 && l < NB - 1)
          continue;
        const double c[3] = {(i - 0.5 * (NB - 1)) * a, (j - 0.5 * (NB - 1)) * a,
                             (l - 0.5 * (NB - 1)) * a};
        for (int d = 0; d < 3; d++)
          B->pts_world[3 * k + d] = b->x[d] + c[d];
        k++;
      }
  b->npts = B->npts = k;
  B->nwalls = 1;
  B->walls = calloc(1, sizeof(sd_wall));
  B->walls[0].type = SD_WALL_PLANE;
  B->walls[0].n[2] = 1;
  S->st = sd_stage_find("fsi.seepage");
  assert_non_null(S->st);
  S->priv = calloc(1, S->st->priv_size);
  cJSON *o = cJSON_Parse(options);
  sd_error e = {0};
  assert_int_equal(sd_options_apply(S->st->options, o, "t", NULL, S->priv, &e),
                   0);
  cJSON_Delete(o);
  /* init wants sph.eos before it in pipeline.rates. */
  static const sd_stage eos = {.name = "sph.eos"};
  sd_instance pipe[2];
  memset(pipe, 0, sizeof pipe);
  pipe[0].stage = &eos;
  pipe[1].stage = S->st;
  pipe[1].priv = S->priv;
  sim->pipe[SD_PHASE_RATES] = pipe;
  sim->npipe[SD_PHASE_RATES] = 2;
  assert_int_equal(S->st->init(sim, S->priv, &e), SD_OK);
  sim->pipe[SD_PHASE_RATES] = NULL;
  sim->npipe[SD_PHASE_RATES] = 0;
  assert_int_equal(
      sd_grid_build(&sim->grid, &sim->P, sim->radius, SD_GRID_REACH), 0);
  assert_int_equal(S->st->run(sim, S->priv), SD_OK);
}

static void teardown(scene *S) {
  sd_sim *sim = &S->sim;
  if (S->st->uninit)
    S->st->uninit(sim, S->priv);
  free(S->priv);
  sd_grid_free(&sim->grid);
  sd_particles_free(&sim->P);
  sd_bodies_free(&sim->bodies);
  cJSON_Delete(sim->case_json);
}

/* Water all round: F = rho0 g H L^2 upwards, nothing else, wherever the
 * rim is sampled (every particle's pressure carried to the wall is
 * rho0 g H). */
static void film_carries_the_bottom_pressure(void **state) {
  (void)state;
  for (int v = 0; v < 2; v++) {
    scene S;
    build(&S, 0, 0, v ? "{\"rim_offset\": 0.5}" : "{}");
    const sd_body *b = &S.sim.bodies.b[0];
    const double full = 1000 * 9.81 * DEPTH * S.L * S.L;
    if (fabs(b->f_fluid[2] - full) > 1e-9 * full)
      fail_msg("film force %.12g N, rho0 g H L^2 = %.12g N", b->f_fluid[2],
               full);
    for (int d = 0; d < 3; d++) {
      assert_true(fabs(b->t_fluid[d]) < 1e-9 * full * S.L);
      if (d < 2)
        assert_true(fabs(b->f_fluid[d]) < 1e-9 * full);
    }
    teardown(&S);
  }
}

/* Water upstream (x < 0) only: the film is wet at that edge and open to
 * the air at the others, so the force lies between 0 and the full one,
 * its centre upstream of the box's: a torque about +y (lifting x < 0). */
static void one_wet_side_tilts(void **state) {
  (void)state;
  scene S;
  build(&S, 1, 0, "{}");
  const sd_body *b = &S.sim.bodies.b[0];
  const double full = 1000 * 9.81 * DEPTH * S.L * S.L;
  const double F = b->f_fluid[2], Ty = b->t_fluid[1];
  if (!(F > 0.1 * full && F < 0.6 * full))
    fail_msg("one wet side: %.6g N of %.6g", F, full);
  /* Centre of pressure x_c = -Ty / F: upstream, within the face. */
  const double xc = -Ty / F;
  if (!(xc < -0.05 * S.L && xc > -0.5 * S.L))
    fail_msg("centre of pressure at x = %.6g m (L = %g)", xc, S.L);
  teardown(&S);
}

/* Lifting off by g: the film's pressure is the water's at the face,
 * rho0 g (H - g), whole up to half the gap (2 dp by default), half at
 * 3/4 of it, nothing past it. */
static void film_fades_as_the_box_lifts(void **state) {
  (void)state;
  const double lifts[] = {0.5 * DP, 1.5 * DP, 2.01 * DP}, share[] = {1, 0.5, 0};
  for (int i = 0; i < 3; i++) {
    scene S;
    build(&S, 0, lifts[i], "{}");
    const double F = S.sim.bodies.b[0].f_fluid[2];
    const double full = 1000 * 9.81 * (DEPTH - lifts[i]) * S.L * S.L;
    if (fabs(F - share[i] * full) > 1e-9 * full)
      fail_msg("lifted %g dp: %.12g N, expected %.12g", lifts[i] / DP, F,
               share[i] * full);
    teardown(&S);
  }
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(film_carries_the_bottom_pressure),
      cmocka_unit_test(one_wet_side_tilts),
      cmocka_unit_test(film_fades_as_the_box_lifts),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

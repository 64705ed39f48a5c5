/**
 * @file test_seepage.c
 * @brief fsi.seepage (plugins/fsi/fsi_seepage.c) on a box-shaped clump
 * resting on a floor plane in water at rest: the film under it carries
 * rho0 g H over the box's bottom face (Archimedes' bottom pressure, to
 * round-off: every particle's pressure carried hydrostatically to the
 * floor is rho0 g H), with no torque; water on one side only lifts that
 * side (torque towards the dry side, force between 0 and the full one);
 * the film fades out as the box lifts off.  With the filling model
 * (fill_gap) a box that starts on a dry floor has no film at first; the
 * film fills from the wet rim to the steady one above, in a time that
 * goes as mu / delta^2 (Hele-Shaw flow), from the wet side first; and a
 * restart from the saved state continues where it stopped.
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
static void build_named(scene *S, int one_side, double lift,
                        const char *options, const char *name) {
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
  sd_test_take_kernel(&S->sim, o);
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
  snprintf(pipe[1].name, sizeof pipe[1].name, "%s", name);
  sim->pipe[SD_PHASE_RATES] = pipe;
  sim->npipe[SD_PHASE_RATES] = 2;
  assert_int_equal(S->st->init(sim, S->priv, &e), SD_OK);
  sim->pipe[SD_PHASE_RATES] = NULL;
  sim->npipe[SD_PHASE_RATES] = 0;
  assert_int_equal(
      sd_grid_build(&sim->grid, &sim->P, sim->radius, SD_GRID_REACH), 0);
  assert_int_equal(S->st->run(sim, S->priv), SD_OK);
}

/* The stage's evaluation at sim time t (the fluid load zeroed first, as
 * the core does before each evaluation); returns the film's force. */
static double run_at(scene *S, double t) {
  sd_body *b = &S->sim.bodies.b[0];
  memset(b->f_fluid, 0, sizeof b->f_fluid);
  memset(b->t_fluid, 0, sizeof b->t_fluid);
  S->sim.t = t;
  assert_int_equal(S->st->run(&S->sim, S->priv), SD_OK);
  return b->f_fluid[2];
}

static void build(scene *S, int one_side, double lift, const char *options) {
  build_named(S, one_side, lift, options, "");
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

/* The filling's time scale for a lattice of spacing a under the film's
 * pressure rho0 g H: 12 mu a^2 / (delta^2 p). */
static double fill_scale(double mu, double delta) {
  return 12.0 * mu * DP * DP / (delta * delta * 1000 * 9.81 * DEPTH);
}

/* Steps of tau / 200 from t = 0 until the film carries half the steady
 * force, then until all of it; returns the two times in units of tau and
 * checks the force never exceeds the steady one. */
static void fill_times(const char *options, double tau, double out[2]) {
  scene S;
  build(&S, 0, 0, options);
  const double full = 1000 * 9.81 * DEPTH * S.L * S.L;
  if (fabs(S.sim.bodies.b[0].f_fluid[2]) > 0)
    fail_msg("a dry film carries %.6g N at t = 0",
             S.sim.bodies.b[0].f_fluid[2]);
  out[0] = out[1] = -1;
  for (int k = 1; k <= 200000 && out[1] < 0; k++) {
    const double F = run_at(&S, k * tau / 200);
    assert_true(F <= full * (1 + 1e-9));
    if (out[0] < 0 && F >= 0.5 * full)
      out[0] = k / 200.0;
    if (fabs(F - full) <= 1e-9 * full)
      out[1] = k / 200.0;
  }
  teardown(&S);
  if (out[0] < 0 || out[1] < 0)
    fail_msg("%s: the film did not fill in 1000 tau", options);
}

/* A box on a dry floor: no film at t = 0; it fills to the steady film's
 * force exactly (every sphere full: the Laplace problem of the first
 * test), and the times to half and to full scale as mu / delta^2, the
 * only time scale of lubrication flow in a gap of height delta (a coding
 * error in either power, or a time step taken twice, changes them). */
static void dry_film_fills_on_the_lubrication_time(void **state) {
  (void)state;
  const double d1 = 2e-4, d2 = 4e-4;
  double a[2], b[2], c[2];
  fill_times("{\"fill_gap\": 2e-4}", fill_scale(1e-3, d1), a);
  fill_times("{\"fill_gap\": 4e-4}", fill_scale(1e-3, d2), b);
  fill_times("{\"fill_gap\": 2e-4, \"viscosity\": 2e-3}", fill_scale(2e-3, d1),
             c);
  for (int i = 0; i < 2; i++)
    if (a[i] != b[i] || a[i] != c[i])
      fail_msg("in units of 12 mu a^2 / (delta^2 p) the %s times differ: %g, "
               "%g, %g",
               i ? "full" : "half", a[i], b[i], c[i]);
  /* From the edges a front covers L/2 = 3.5 a when 12 mu (3.5 a)^2 /
   * (2 delta^2 p) has passed in one dimension (x_f^2 = delta^2 p t / (6
   * mu)): the square, filled from four sides, is full sooner. */
  if (!(a[1] > 0.5 && a[1] < 0.5 * 3.5 * 3.5))
    fail_msg("full after %g tau (1D from one edge: %g)", a[1], 0.5 * 3.5 * 3.5);
}

/* Water upstream only, on a dry floor: the film fills from that side, so
 * while it fills its force acts upstream of the one of the steady film
 * with the same rim (one_wet_side_tilts). */
static void film_fills_from_the_wet_side(void **state) {
  (void)state;
  scene S, T;
  build(&S, 1, 0, "{\"fill_gap\": 2e-4}");
  build(&T, 1, 0, "{}");
  const double xs =
      -T.sim.bodies.b[0].t_fluid[1] / T.sim.bodies.b[0].f_fluid[2];
  const double tau = fill_scale(1e-3, 2e-4);
  int seen = 0;
  for (int k = 1; k <= 400; k++) {
    const double F = run_at(&S, k * tau / 20);
    if (F > 0 && F < 0.99 * T.sim.bodies.b[0].f_fluid[2]) {
      const double xc = -S.sim.bodies.b[0].t_fluid[1] / F;
      if (!(xc < xs))
        fail_msg("filling: centre of pressure at %g m, steady film's %g m", xc,
                 xs);
      seen++;
    }
  }
  assert_true(seen > 0);
  teardown(&S);
  teardown(&T);
}

/* A restart: the state saved half way and loaded into a fresh stage
 * continues with the same forces as the run that was not interrupted. */
static void filling_survives_a_restart(void **state) {
  (void)state;
  scene S, T;
  const char *o = "{\"fill_gap\": 2e-4}";
  build(&S, 0, 0, o);
  build(&T, 0, 0, o);
  const double tau = fill_scale(1e-3, 2e-4);
  for (int k = 1; k <= 40; k++)
    run_at(&S, k * tau / 20);
  const size_t n = S.st->state_size(&S.sim, S.priv);
  assert_true(n > 2);
  double *buf = malloc(n * sizeof *buf);
  S.st->save(&S.sim, S.priv, buf);
  assert_int_equal(T.st->load(&T.sim, T.priv, buf, n), SD_OK);
  assert_int_equal(T.st->load(&T.sim, T.priv, buf, n - 1), SD_ERR_INPUT);
  assert_int_equal(T.st->load(&T.sim, T.priv, buf, n), SD_OK);
  free(buf);
  for (int k = 41; k <= 80; k++) {
    const double F = run_at(&S, k * tau / 20), G = run_at(&T, k * tau / 20);
    if (F != G)
      fail_msg("t = %g tau: %.17g N after the restart, %.17g without", k / 20.0,
               G, F);
  }
  teardown(&S);
  teardown(&T);
}

/* With a "name" the film's force is that probes.csv column: the one on
 * the body (all of it along the floor's normal here). */
static void named_film_writes_its_force(void **state) {
  (void)state;
  scene S;
  build_named(&S, 1, 0, "{}", "film");
  assert_int_equal(S.sim.nprobes, 1);
  assert_string_equal(S.sim.probe_name[0], "film");
  const double F = S.sim.bodies.b[0].f_fluid[2];
  assert_true(F > 0);
  if (fabs(S.sim.probe_value[0] - F) > 1e-12 * F)
    fail_msg("probe %.17g N, body %.17g N", S.sim.probe_value[0], F);
  teardown(&S);
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(film_carries_the_bottom_pressure),
      cmocka_unit_test(one_wet_side_tilts),
      cmocka_unit_test(film_fades_as_the_box_lifts),
      cmocka_unit_test(dry_film_fills_on_the_lubrication_time),
      cmocka_unit_test(film_fills_from_the_wet_side),
      cmocka_unit_test(filling_survives_a_restart),
      cmocka_unit_test(named_film_writes_its_force),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

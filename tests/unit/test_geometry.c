/**
 * @file test_geometry.c
 * @brief Lattice fills: particle counts of fluid boxes, tanks and
 * obstacles in 2D and 3D, wall thickness for the kernel support, spacing
 * between fluid and wall, and the overlap and domain checks.
 */
#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "case.h"
#include "geometry.h"
#include "sim.h"
#include "test_util.h"

static void make_sim(sd_sim *s, int dim, double dp) {
  memset(s, 0, sizeof *s);
  s->dim = dim;
  s->dp = dp;
  s->h = 1.7320508075688772 * dp;
  s->rho0 = 1000;
  for (int d = 0; d < 3; d++) {
    s->domain_min[d] = -5;
    s->domain_max[d] = 5;
  }
  sd_particles_init(&s->P);
}

static size_t gen(sd_sim *s, const char *json, int write, sd_geom *g) {
  cJSON *o = cJSON_Parse(json);
  sd_error e = {0};
  int rc = sd_geom_parse(o, "particles[0]", s, g, &e);
  cJSON_Delete(o);
  if (rc)
    fail_msg("%s", e.msg);
  /* The closed-form count must match what the generator makes. */
  size_t before = s->P.n, counted = sd_geom_generate(g, s, 0);
  sd_geom_generate(g, s, 1);
  size_t made = s->P.n - before;
  assert_int_equal(counted, made);
  if (!write)
    sd_particles_resize(&s->P, before);
  return made;
}

static void counts_3d(void **state) {
  (void)state;
  sd_sim s;
  sd_geom g;
  make_sim(&s, 3, 0.05);
  assert_int_equal(
      gen(&s, "{\"type\":\"fluid_box\",\"min\":[0,0,0],\"max\":[0.5,0.5,0.5]}",
          1, &g),
      1000);
  /* Fluid mass is rho0 dp^3; positions dp/2 inside the box. */
  assert_true(fabs(sd_f64(&s.P, SD_MASS, 0)[0] - 1000 * 0.05 * 0.05 * 0.05) <
              1e-15);
  assert_true(fabs(sd_f64(&s.P, SD_POS, 0)[0] - 0.025) < 1e-15);
  s.dp = 0.1;
  s.h = 1.7320508075688772 * 0.1;
  /* Tank 1 x 0.5 x 0.6, two layers, open top: (10+4)(5+4)(6+2) - 10*5*6. */
  assert_int_equal(gen(&s,
                       "{\"type\":\"tank\",\"min\":[0,0,0],\"max\":[1,0.5,0.6],"
                       "\"layers\":2}",
                       0, &g),
                   708);
  /* Closed: (10+4)(5+4)(6+4) - 300. */
  assert_int_equal(gen(&s,
                       "{\"type\":\"tank\",\"min\":[0,0,0],\"max\":[1,0.5,0.6],"
                       "\"layers\":2,\"open_top\":false}",
                       0, &g),
                   960);
  /* Default layers cover the support 2h = 3.46 dp: 4 layers. */
  assert_int_equal(
      gen(&s, "{\"type\":\"tank\",\"min\":[0,0,0],\"max\":[1,0.5,0.6]}", 0, &g),
      18 * 13 * 10 - 300);
  /* Obstacle 0.4^3, one layer: a shell of 4^3 - 2^3. */
  assert_int_equal(gen(&s,
                       "{\"type\":\"box_obstacle\",\"min\":[0,0,0],\"max\":[0."
                       "4,0.4,0.4],\"layers\":1}",
                       0, &g),
                   56);
  sd_particles_free(&s.P);
}

static void counts_2d_and_wall_spacing(void **state) {
  (void)state;
  sd_sim s;
  sd_geom g;
  make_sim(&s, 2, 0.1);
  size_t nf =
      gen(&s, "{\"type\":\"fluid_box\",\"min\":[0,0,0],\"max\":[0.5,0,0.3]}", 1,
          &g);
  assert_int_equal(nf, 15);
  /* 2D: per unit depth, y = 0. */
  assert_true(fabs(sd_f64(&s.P, SD_MASS, 0)[0] - 1000 * 0.01) < 1e-12);
  assert_true(sd_f64(&s.P, SD_POS, 1)[3] == 0.0);
  size_t nw = gen(
      &s, "{\"type\":\"tank\",\"min\":[0,0,0],\"max\":[1,0,0.6],\"layers\":2}",
      1, &g);
  assert_int_equal(nw, 14 * 8 - 60);
  /* The nearest wall particle to any fluid particle is dp away. */
  double dmin = 1e9;
  for (size_t i = 0; i < nf; i++)
    for (size_t j = nf; j < s.P.n; j++) {
      double dx = sd_f64(&s.P, SD_POS, 0)[i] - sd_f64(&s.P, SD_POS, 0)[j];
      double dz = sd_f64(&s.P, SD_POS, 2)[i] - sd_f64(&s.P, SD_POS, 2)[j];
      dmin = fmin(dmin, sqrt(dx * dx + dz * dz));
    }
  assert_true(fabs(dmin - 0.1) < 1e-12);
  sd_particles_free(&s.P);
}

static void overlaps_and_domain_are_refused(void **state) {
  (void)state;
  sd_sim s;
  make_sim(&s, 3, 0.1);
  sd_geom g[2];
  gen(&s, "{\"type\":\"fluid_box\",\"min\":[0,0,0],\"max\":[1,1,1]}", 0, &g[0]);
  gen(&s, "{\"type\":\"box_obstacle\",\"min\":[0.5,0.5,0.5],\"max\":[2,2,2]}",
      0, &g[1]);
  snprintf(g[1].path, sizeof g[1].path, "particles[1]");
  sd_error e = {0};
  assert_int_equal(sd_geom_check(g, 2, &s, &e), SD_ERR_INPUT);
  assert_non_null(strstr(e.msg, "particles[1] overlaps particles[0]"));
  gen(&s, "{\"type\":\"fluid_box\",\"min\":[0,0,0],\"max\":[6,1,1]}", 0, &g[0]);
  memset(&e, 0, sizeof e);
  assert_int_equal(sd_geom_check(g, 1, &s, &e), SD_ERR_INPUT);
  assert_non_null(strstr(e.msg, "outside domain"));
  sd_particles_free(&s.P);
}

/* Ghost vectors of wall particles: a box obstacle's inner particle is
 * mirrored through its nearest face, or through the edge or corner when
 * two or three faces are as near; a tank's outer particle through the
 * nearest point of the inner box.  2D leaves y alone. */
static void ghosts_mirror_through_faces_edges_corners(void **state) {
  (void)state;
  sd_geom box = {
      .type = SD_GEOM_BOX_OBSTACLE, .min = {0, 0, 0}, .max = {1, 2, 1}};
  const double cases[][6] = {
      /* p, expected ghost */
      {0.05, 1.0, 0.3, -0.05, 1.0, 0.3},    /* face x = 0 */
      {0.05, 1.0, 0.05, -0.05, 1.0, -0.05}, /* edge x = z = 0 */
      {0.95, 1.95, 0.95, 1.05, 2.05, 1.05}, /* corner */
  };
  for (int k = 0; k < 3; k++) {
    double off[3];
    sd_geom_ghost(&box, 3, cases[k], off);
    for (int d = 0; d < 3; d++)
      assert_true(fabs(cases[k][d] + off[d] - cases[k][3 + d]) < 1e-12);
  }
  sd_geom tank = {.type = SD_GEOM_TANK, .min = {0, 0, 0}, .max = {1, 0, 1}};
  const double p[3] = {-0.03, 0.0, -0.01}, want[3] = {0.03, 0.0, 0.01};
  double off[3];
  sd_geom_ghost(&tank, 2, p, off);
  for (int d = 0; d < 3; d++)
    assert_true(fabs(p[d] + off[d] - want[d]) < 1e-12);
  sd_geom fluid = {.type = SD_GEOM_FLUID_BOX, .max = {1, 1, 1}};
  sd_geom_ghost(&fluid, 3, p, off);
  assert_true(off[0] == 0 && off[1] == 0 && off[2] == 0);
}

/* Where fluid could be but none was placed: inside the tank (above it when
 * open), outside the fluid box and the obstacle; 2D ignores y. */
static void unfilled_regions(void **state) {
  (void)state;
  sd_geom g[3] = {
      {.type = SD_GEOM_TANK, .min = {0, 0, 0}, .max = {1, 1, 1}, .open_top = 1},
      {.type = SD_GEOM_FLUID_BOX, .min = {0, 0, 0}, .max = {0.5, 1, 0.4}},
      {.type = SD_GEOM_BOX_OBSTACLE,
       .min = {0.7, 0.2, 0},
       .max = {0.8, 0.4, 0.1}},
  };
  const double empty[3] = {0.6, 0.5, 0.5}, water[3] = {0.2, 0.5, 0.2},
               solid[3] = {0.75, 0.3, 0.05}, beside[3] = {0.75, 0.6, 0.05},
               wall[3] = {0.5, 0.5, -0.01}, above[3] = {0.5, 0.5, 1.3},
               off_y[3] = {0.6, 7.0, 0.5};
  assert_int_equal(sd_geom_unfilled(g, 3, 3, empty), 1);
  assert_int_equal(sd_geom_unfilled(g, 3, 3, water), 0);
  assert_int_equal(sd_geom_unfilled(g, 3, 3, solid), 0);
  assert_int_equal(sd_geom_unfilled(g, 3, 3, beside), 1);
  assert_int_equal(sd_geom_unfilled(g, 3, 3, wall), 0);
  assert_int_equal(sd_geom_unfilled(g, 3, 3, above), 1);
  assert_int_equal(sd_geom_unfilled(g, 3, 3, off_y), 0);
  assert_int_equal(sd_geom_unfilled(g, 3, 2, off_y), 1);
  g[0].open_top = 0;
  assert_int_equal(sd_geom_unfilled(g, 3, 3, above), 0);
  /* a second tank beside the first: inside either is room for fluid */
  sd_geom two[4] = {g[0], g[1], g[2], g[0]};
  two[3].min[0] = 2;
  two[3].max[0] = 3;
  const double second[3] = {2.5, 0.5, 0.5}, between[3] = {1.5, 0.5, 0.5};
  assert_int_equal(sd_geom_unfilled(two, 4, 3, empty), 1);
  assert_int_equal(sd_geom_unfilled(two, 4, 3, second), 1);
  assert_int_equal(sd_geom_unfilled(two, 4, 3, between), 0);
  assert_int_equal(sd_geom_unfilled(two, 4, 3, water), 0);
  /* no tank: anywhere outside the obstacle and the fluid box */
  assert_int_equal(sd_geom_unfilled(g + 1, 2, 3, between), 1);
  assert_int_equal(sd_geom_unfilled(g + 1, 2, 3, solid), 0);
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(counts_3d),
      cmocka_unit_test(counts_2d_and_wall_spacing),
      cmocka_unit_test(overlaps_and_domain_are_refused),
      cmocka_unit_test(ghosts_mirror_through_faces_edges_corners),
      cmocka_unit_test(unfilled_regions),
  };
  return cmocka_run_group_tests_name("geometry", tests, NULL, NULL);
}

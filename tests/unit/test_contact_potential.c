/**
 * @file test_contact_potential.c
 * @brief fsi.contact_potential (plugins/fsi/fsi_contact_potential.c) on one
 * fluid particle and one body sphere: the pair force is the potential's
 * gradient, equal and opposite on the body; with "from_surface" a sphere of
 * radius r_s acts on a particle whose gap to its surface is g as a sphere
 * of the fluid's size (dp/2) does on one with the same gap; without it the
 * force depends on the centre distance alone, as in the paper.
 */
#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kernel.h"
#include "sim.h"
#include "stage.h"
#include "test_util.h"

#define DP 0.02

typedef struct scene {
  sd_sim sim;
  void *priv;
  const sd_stage *st;
} scene;

/* One fluid particle at (0, 0, z) of mass rho0 dp^3 and one body whose
 * single surface sphere (radius rs, lattice cell DP^3) sits at the origin;
 * runs the stage once.  Returns the force on the particle (z part). */
static double pair_force(double z, double rs, const char *options,
                         double *body_fz) {
  scene S;
  memset(&S, 0, sizeof S);
  sd_sim *sim = &S.sim;
  sim->dim = 3;
  sim->dp = DP;
  sim->h = 1.7320508 * DP;
  sim->rho0 = 1000;
  sim->c0 = 20;
  sim->case_json = cJSON_Parse("{\"bodies\": []}");
  sd_particles_init(&sim->P);
  sd_grid_init(&sim->grid);
  sd_particles_resize(&sim->P, 1);
  const double x[3] = {0, 0, z};
  for (int d = 0; d < 3; d++) {
    sd_f64(&sim->P, SD_POS, d)[0] = x[d];
    sd_f64(&sim->P, SD_ACC, d)[0] = 0;
  }
  const double m = sim->rho0 * DP * DP * DP;
  sd_f64(&sim->P, SD_MASS, 0)[0] = m;
  sd_f64(&sim->P, SD_RHO, 0)[0] = sim->rho0;
  sd_i8(&sim->P, SD_KINDF)[0] = SD_KIND_FLUID;
  sd_i32(&sim->P, SD_BODY)[0] = -1;
  sd_bodies *B = &sim->bodies;
  B->n = 1;
  B->b = calloc(1, sizeof(sd_body));
  B->b[0].npts = 1;
  B->b[0].pt_radius = rs;
  B->b[0].pt_volume = DP * DP * DP;
  B->npts = 1;
  B->pts_world = calloc(3, sizeof(double));
  S.st = sd_stage_find("fsi.contact_potential");
  assert_non_null(S.st);
  S.priv = calloc(1, S.st->priv_size);
  cJSON *o = cJSON_Parse(options);
  sd_error e = {0};
  sd_test_take_kernel(sim, o);
  assert_int_equal(sd_options_apply(S.st->options, o, "t", NULL, S.priv, &e),
                   0);
  cJSON_Delete(o);
  assert_int_equal(S.st->init(sim, S.priv, &e), SD_OK);
  assert_int_equal(
      sd_grid_build(&sim->grid, &sim->P, sim->radius, SD_GRID_REACH), 0);
  assert_int_equal(S.st->run(sim, S.priv), SD_OK);
  /* Nothing sideways: the pair lies on the z axis. */
  assert_true(fabs(sd_f64(&sim->P, SD_ACC, 0)[0]) < 1e-12);
  assert_true(fabs(sd_f64(&sim->P, SD_ACC, 1)[0]) < 1e-12);
  const double f = m * sd_f64(&sim->P, SD_ACC, 2)[0];
  *body_fz = B->b[0].f_fluid[2];
  if (S.st->uninit)
    S.st->uninit(sim, S.priv);
  free(S.priv);
  sd_grid_free(&sim->grid);
  sd_particles_free(&sim->P);
  free(B->b);
  free(B->pts_world);
  cJSON_Delete(sim->case_json);
  return f;
}

#define OPT "{\"kernel\": \"wendland\", \"K\": 1e6, \"n\": 4%s}"

/* The force is -d/dr of (K/n) Vi Vj (W/W0)^n at the centre distance
 * (paper's form), checked against a central difference of the potential;
 * repulsive, and the body takes the opposite. */
static void force_is_the_potential_gradient(void **state) {
  (void)state;
  char opt[128];
  snprintf(opt, sizeof opt, OPT, ", \"from_surface\": false");
  sd_kernel k;
  sd_kernel_init(&k, SD_KERNEL_WENDLAND, 3, 1.7320508 * DP);
  const double W0 = sd_kernel_w(&k, 1.7320508 * DP), V = DP * DP * DP;
  for (double z = 0.3 * DP; z < 3.4 * DP; z += 0.35 * DP) {
    double fb;
    const double f = pair_force(z, 0.5 * DP, opt, &fb);
    const double e = 1e-7,
                 phi_p = 1e6 / 4 * V * V * pow(sd_kernel_w(&k, z + e) / W0, 4),
                 phi_m = 1e6 / 4 * V * V * pow(sd_kernel_w(&k, z - e) / W0, 4);
    const double expect = -(phi_p - phi_m) / (2 * e);
    assert_true(f > 0);
    if (fabs(f - expect) > 1e-6 * fabs(expect))
      fail_msg("z = %g dp: force %.9g, -dPhi/dr %.9g", z / DP, f, expect);
    assert_true(fabs(fb + f) <= 1e-15 * fabs(f));
  }
  /* Beyond the support: nothing. */
  double fb;
  assert_true(pair_force(3.47 * DP, 0.5 * DP, opt, &fb) == 0 && fb == 0);
}

/* from_surface: a sphere of radius rs acts at gap g (surface to particle)
 * as a sphere of radius dp/2 does at the same gap; in the paper's form a
 * bigger sphere at the same gap acts as if the particle were further. */
static void from_surface_matches_fluid_sized_sphere(void **state) {
  (void)state;
  char on[128], off[128];
  snprintf(on, sizeof on, OPT, "");
  snprintf(off, sizeof off, OPT, ", \"from_surface\": false");
  const double radii[] = {0.25 * DP, 0.9375 * DP, DP};
  for (int r = 0; r < 3; r++)
    for (double g = 0.1 * DP; g < 2.5 * DP; g += 0.3 * DP) {
      double fb, fb0;
      const double f = pair_force(radii[r] + g, radii[r], on, &fb);
      const double f0 = pair_force(0.5 * DP + g, 0.5 * DP, on, &fb0);
      if (fabs(f - f0) > 1e-12 * fabs(f0))
        fail_msg("rs %g dp, gap %g dp: %.12g against %.12g", radii[r] / DP,
                 g / DP, f, f0);
      assert_true(fabs(fb + f) <= 1e-15 * fabs(f));
      /* A sphere of the fluid's size: both forms agree. */
      const double fc = pair_force(0.5 * DP + g, 0.5 * DP, off, &fb0);
      if (fabs(f0 - fc) > 1e-12 * fabs(fc))
        fail_msg("rs dp/2, gap %g dp: %.12g against the paper's %.12g", g / DP,
                 f0, fc);
      /* Paper's form: the centre distance alone counts. */
      const double fp = pair_force(radii[r] + g, radii[r], off, &fb);
      const double fq = pair_force(radii[r] + g, 0.5 * DP, off, &fb0);
      assert_true(fp == fq);
    }
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(force_is_the_potential_gradient),
      cmocka_unit_test(from_surface_matches_fluid_sized_sphere),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}

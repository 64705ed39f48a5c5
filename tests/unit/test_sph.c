/**
 * @file test_sph.c
 * @brief The SPH building blocks against docs/method.md §§1-2:
 * kernel normalisation (quadrature and lattice sums), first moment,
 * gradient against a finite difference, EOS round trip and clamp,
 * exact momentum conservation of the sph.forces pair terms, and the
 * density floor of sph.density_floor.
 */
#include <cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../../plugins/sph/sph_eos.h"
#include "kernel.h"
#include "sim.h"
#include "test_util.h"

/* Simpson's rule on [a, b] with n (even) intervals of f(r) r^(dim-1). */
static double radial(const sd_kernel *k, double a, double b, int n) {
  double s = 0, dr = (b - a) / n;
  for (int i = 0; i <= n; i++) {
    double r = a + i * dr, w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    double jac = k->dim == 3 ? 4 * M_PI * r * r : 2 * M_PI * r;
    s += w * sd_kernel_w(k, r) * jac;
  }
  return s * dr / 3;
}

static void kernels_integrate_to_one(void **state) {
  (void)state;
  for (int type = 0; type < 2; type++)
    for (int dim = 2; dim <= 3; dim++) {
      sd_kernel k;
      sd_kernel_init(&k, type, dim, 0.37);
      /* Split at q = 1 where the cubic spline's third derivative jumps. */
      double I = radial(&k, 0, k.h, 2000) + radial(&k, k.h, 2 * k.h, 2000);
      if (fabs(I - 1) > 1e-10)
        fail_msg("type %d dim %d: integral %.15f", type, dim, I);
    }
}

/* Lattice sums on a simple cubic lattice (kernels: docs/method.md §1; the
 * expected sums computed for the project). */
static void lattice_sums_match_notes(void **state) {
  (void)state;
  static const double hr[4] = {1.2, 1.3, 1.5, 1.732};
  static const double want[2][4] = {{1.0008, 0.9973, 1.0018, 1.0012},
                                    {1.0175, 1.0095, 1.0031, 1.0018}};
  for (int type = 0; type < 2; type++)
    for (int c = 0; c < 4; c++) {
      const double dp = 1.0;
      sd_kernel k;
      sd_kernel_init(&k, type, 3, hr[c] * dp);
      double S = 0, M = 0;
      for (int i = -4; i <= 4; i++)
        for (int j = -4; j <= 4; j++)
          for (int l = -4; l <= 4; l++) {
            double dx = i * dp, r = sqrt((double)(i * i + j * j + l * l)) * dp;
            S += dp * dp * dp * sd_kernel_w(&k, r);
            /* sum_j V_j (x_j - x_i)_x dW/dx_i, dW/dx_i = F (x_i - x_j) */
            M += -dp * dp * dp * sd_kernel_f(&k, r) * dx * dx;
          }
      /* The table has 4 decimals. */
      if (fabs(S - want[type][c]) > 1e-4)
        fail_msg("type %d h/dp %g: sum %.5f, notes %.4f", type, hr[c], S,
                 want[type][c]);
      if (hr[c] >= 1.5)
        assert_true(fabs(S - 1) < 4e-3);
      /* NOTES gives 0.979-1.010 to three decimals: +-5e-4. */
      if (!(M > 0.979 - 5e-4 && M < 1.010 + 5e-4))
        fail_msg("type %d h/dp %g: first moment %.5f", type, hr[c], M);
    }
}

static void gradient_is_derivative_of_w(void **state) {
  (void)state;
  for (int type = 0; type < 2; type++)
    for (int dim = 2; dim <= 3; dim++) {
      sd_kernel k;
      sd_kernel_init(&k, type, dim, 0.5);
      for (double q = 0.05; q < 1.999; q += 0.0731) {
        double r = q * k.h, e = 1e-6 * k.h;
        double fd = (sd_kernel_w(&k, r + e) - sd_kernel_w(&k, r - e)) / (2 * e);
        double an = sd_kernel_f(&k, r) * r;
        if (fabs(fd - an) > 1e-6 * fabs(sd_kernel_f(&k, 0.5 * k.h) * k.h))
          fail_msg("type %d dim %d q %.3f: dW/dr %.9g vs fd %.9g", type, dim, q,
                   an, fd);
      }
      assert_true(sd_kernel_w(&k, 2.0 * k.h) == 0.0);
      assert_true(sd_kernel_f(&k, 2.0 * k.h) == 0.0);
    }
}

static void eos_round_trip_and_clamp(void **state) {
  (void)state;
  const double rho0 = 1000, c0 = 34.3, gamma = 7, B = rho0 * c0 * c0 / gamma;
  for (double p = 0; p < 2e5; p += 1234.5) {
    double rho = sph_tait_density(p, rho0, B, gamma);
    double back = sph_tait_pressure(rho, rho0, B, gamma, 1);
    assert_true(fabs(back - p) <= 1e-9 * (B + p));
  }
  assert_true(sph_tait_pressure(999.0, rho0, B, gamma, 1) == 0.0);
  assert_true(sph_tait_pressure(999.0, rho0, B, gamma, 0) < 0.0);
  /* Linear regime: dp/drho = c0^2. */
  double d = sph_tait_pressure(rho0 * (1 + 1e-7), rho0, B, gamma, 0);
  assert_true(fabs(d / (1e-7 * rho0) - c0 * c0) < 1e-4 * c0 * c0);
}

/* A random cloud of fluid: the sum of m_i a_i over all pairs must vanish
 * (antisymmetric pair forces), to round-off of the largest term. */
static void momentum_is_conserved(void **state) {
  (void)state;
  sd_sim sim;
  memset(&sim, 0, sizeof sim);
  sim.dim = 3;
  sim.dp = 0.02;
  sim.h = 1.7320508 * sim.dp;
  sim.rho0 = 1000;
  sim.c0 = 30;
  sim.gamma = 7;
  sim.B = sim.rho0 * sim.c0 * sim.c0 / sim.gamma;
  sim.gravity[2] = -9.81;
  sd_particles_init(&sim.P);
  sd_grid_init(&sim.grid);
  const size_t n = 4000;
  sd_particles_resize(&sim.P, n);
  uint64_t s = 7;
  for (size_t i = 0; i < n; i++) {
    for (int d = 0; d < 3; d++) {
      sd_f64(&sim.P, SD_POS, d)[i] = 0.3 * sd_test_rand(&s);
      sd_f64(&sim.P, SD_VEL, d)[i] = sd_test_rand(&s) - 0.5;
    }
    sd_f64(&sim.P, SD_RHO, 0)[i] = 1000 + 20 * sd_test_rand(&s);
    sd_f64(&sim.P, SD_PRESS, 0)[i] = 1000 * sd_test_rand(&s);
    sd_f64(&sim.P, SD_MASS, 0)[i] = 8e-3 * (0.9 + 0.2 * sd_test_rand(&s));
  }
  const sd_stage *st = sd_stage_find("sph.forces");
  assert_non_null(st);
  for (int type = 0; type < 2; type++) {
    void *priv = calloc(1, st->priv_size);
    cJSON *o = cJSON_Parse(type ? "{\"kernel\":\"wendland\",\"alpha\":0.5,"
                                  "\"beta\":0.3,\"diffusion\":\"fourtakas\"}"
                                : "{\"kernel\":\"cubic\",\"alpha\":0.1,"
                                  "\"xsph\":0.5}");
    sd_error e = {0};
    sd_test_take_kernel(&sim, o);
    assert_int_equal(sd_options_apply(st->options, o, "t", NULL, priv, &e), 0);
    cJSON_Delete(o);
    assert_int_equal(st->init(&sim, priv, &e), SD_OK);
    assert_int_equal(sd_grid_build(&sim.grid, &sim.P, sim.radius, 2), 0);
    for (int d = 0; d < 3; d++)
      memset(sd_f64(&sim.P, SD_ACC, d), 0, n * sizeof(double));
    sim.dt_limit = INFINITY;
    assert_int_equal(st->run(&sim, priv), SD_OK);
    assert_true(isfinite(sim.dt_limit) && sim.dt_limit > 0);
    for (int d = 0; d < 3; d++) {
      double sum = 0, mag = 0;
      for (size_t i = 0; i < n; i++) {
        double f = sd_f64(&sim.P, SD_MASS, 0)[i] * sd_f64(&sim.P, SD_ACC, d)[i];
        sum += f;
        mag += fabs(f);
      }
      assert_true(mag > 0);
      if (fabs(sum) > 1e-12 * mag)
        fail_msg("type %d axis %d: sum m a = %g of %g", type, d, sum, mag);
    }
    if (st->uninit)
      st->uninit(&sim, priv);
    free(priv);
  }
  sd_grid_free(&sim.grid);
  sd_particles_free(&sim.P);
}

/* sph.density_floor: fluid densities below ratio rho0 are raised to it;
 * denser fluid and every wall and body particle keep theirs. */
static void density_floor_raises_only_stretched_fluid(void **state) {
  (void)state;
  sd_sim sim;
  memset(&sim, 0, sizeof sim);
  sim.rho0 = 1000;
  sd_particles_init(&sim.P);
  const double rho_in[6] = {400, 999.9, 1000, 1003, 400, 600};
  const int8_t kind_in[6] = {SD_KIND_FLUID, SD_KIND_FLUID, SD_KIND_FLUID,
                             SD_KIND_FLUID, SD_KIND_WALL,  SD_KIND_BODY};
  sd_particles_resize(&sim.P, 6);
  for (size_t i = 0; i < 6; i++) {
    sd_f64(&sim.P, SD_RHO, 0)[i] = rho_in[i];
    sd_i8(&sim.P, SD_KINDF)[i] = kind_in[i];
  }
  const sd_stage *st = sd_stage_find("sph.density_floor");
  assert_non_null(st);
  for (int pass = 0; pass < 2; pass++) {
    void *priv = calloc(1, st->priv_size);
    cJSON *o = cJSON_Parse(pass ? "{\"ratio\":0.99}" : "{}");
    sd_error e = {0};
    assert_int_equal(sd_options_apply(st->options, o, "t", NULL, priv, &e), 0);
    cJSON_Delete(o);
    assert_int_equal(st->run(&sim, priv), SD_OK);
    free(priv);
  }
  /* Pass 0 (ratio 1) raised the stretched fluid to rho0; pass 1 (0.99)
   * finds nothing below 990 and leaves all as it is. */
  const double want[6] = {1000, 1000, 1000, 1003, 400, 600};
  for (size_t i = 0; i < 6; i++)
    assert_true(sd_f64(&sim.P, SD_RHO, 0)[i] == want[i]);
  sd_particles_free(&sim.P);
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(kernels_integrate_to_one),
      cmocka_unit_test(lattice_sums_match_notes),
      cmocka_unit_test(gradient_is_derivative_of_w),
      cmocka_unit_test(eos_round_trip_and_clamp),
      cmocka_unit_test(momentum_is_conserved),
      cmocka_unit_test(density_floor_raises_only_stretched_fluid),
  };
  return cmocka_run_group_tests_name("sph", tests, NULL, NULL);
}

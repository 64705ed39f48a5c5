/**
 * @file test_hertz.c
 * @brief The Hertz-Mindlin contact model (plugins/dem/hertz_mindlin.h)
 * against Chung & Ooi (2011) tests 1-3 (values in tests/data/README.md):
 * a normal impact integrated with RK4 at t_H/4000 must give the Hertz
 * maximum overlap, maximum force and contact time within 1%, and return
 * the restitution put in within 1% at any impact speed; the Coulomb cap
 * holds and friction opposes slip.  (Test 4, the oblique impact, needs
 * the rigid-body rotation of the DEM stage and comes with it.)
 */
#include <math.h>
#include <string.h>

#include "../../plugins/dem/hertz_mindlin.h"
#include "test_util.h"

typedef struct impact {
  double delta_max, f_max, t_contact, e_out;
} impact;

static double accel(const hm_pair *p, double delta, double vn) {
  /* m* dvn/dt = F_n (repulsive force pushes the pair apart: vn grows). */
  return hm_normal_force(p, delta, vn) / p->mstar;
}

/* Head-on impact at closing speed v: delta' = -vn, vn' = F_n/m*. */
static impact collide(const hm_pair *p, double v) {
  const double dt = hm_contact_time(p, v) / 4000.0;
  double delta = 0, vn = -v, t = 0;
  impact r = {0, 0, 0, 0};
  for (int k = 0; k < 100000; k++) {
    double k1d = -vn, k1v = accel(p, delta, vn);
    double d2 = fmax(delta + 0.5 * dt * k1d, 0), v2 = vn + 0.5 * dt * k1v;
    double k2d = -v2, k2v = accel(p, d2, v2);
    double d3 = fmax(delta + 0.5 * dt * k2d, 0), v3 = vn + 0.5 * dt * k2v;
    double k3d = -v3, k3v = accel(p, d3, v3);
    double d4 = fmax(delta + dt * k3d, 0), v4 = vn + dt * k3v;
    double k4d = -v4, k4v = accel(p, d4, v4);
    double dn = delta + dt / 6 * (k1d + 2 * k2d + 2 * k3d + k4d);
    double vnn = vn + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (dn <= 0) { /* separation: interpolate the time of delta = 0 */
      r.t_contact = t + dt * delta / (delta - dn);
      r.e_out = vnn / v;
      return r;
    }
    delta = dn;
    vn = vnn;
    t += dt;
    r.delta_max = fmax(r.delta_max, delta);
    r.f_max = fmax(r.f_max, hm_normal_force(p, delta, vn));
  }
  fail_msg("contact did not end");
  return r;
}

static double sphere_mass(double rho, double R) {
  return rho * 4.0 / 3.0 * M_PI * R * R * R;
}

static void check_within(const char *what, double got, double want,
                         double rel) {
  if (!(fabs(got - want) <= rel * fabs(want)))
    fail_msg("%s: %.5g, expected %.5g (+-%g%%)", what, got, want, 100 * rel);
}

/* Test 1: two identical spheres, R = 10 mm, +-10 m/s (closing 20 m/s). */
static void chung_ooi_t1_two_spheres(void **state) {
  (void)state;
  static const struct {
    hm_material mat;
    double rho, delta, force, time;
  } c[] = {{{48e9, 0.20, 1.0, 0}, 2800, 274e-6, 10.7e3, 40.3e-6},
           {{20e9, 0.25, 1.0, 0}, 2500, 368e-6, 7.11e3, 54.2e-6}};
  for (int k = 0; k < 2; k++) {
    const double R = 0.010, m = sphere_mass(c[k].rho, R);
    hm_pair p = hm_pair_make(&c[k].mat, &c[k].mat, R, R, m, m);
    impact r = collide(&p, 20.0);
    check_within("T1 max overlap", r.delta_max, c[k].delta, 0.01);
    check_within("T1 max force", r.f_max, c[k].force, 0.01);
    check_within("T1 contact time", r.t_contact, c[k].time, 0.01);
    check_within("T1 elastic rebound", r.e_out, 1.0, 1e-4);
  }
}

/* Test 2: a sphere on a rigid plane, R = 0.1 m, 0.2 m/s. */
static void chung_ooi_t2_sphere_plane(void **state) {
  (void)state;
  static const struct {
    hm_material mat;
    double rho, delta, force, time;
  } c[] = {{{70e9, 0.30, 1.0, 0}, 2699, 49.7e-6, 11.4e3, 732e-6},
           {{40e9, 0.35, 1.0, 0}, 1800, 52.1e-6, 7.23e3, 767e-6}};
  const hm_material rigid = {INFINITY, 0.3, 1.0, 0};
  for (int k = 0; k < 2; k++) {
    const double R = 0.10, m = sphere_mass(c[k].rho, R);
    hm_pair p = hm_pair_make(&c[k].mat, &rigid, R, 0, m, 0);
    impact r = collide(&p, 0.2);
    check_within("T2 max overlap", r.delta_max, c[k].delta, 0.01);
    check_within("T2 max force", r.f_max, c[k].force, 0.01);
    check_within("T2 contact time", r.t_contact, c[k].time, 0.01);
  }
}

/* Test 3: restitution in = restitution out, at any speed. */
static void chung_ooi_t3_restitution(void **state) {
  (void)state;
  const double es[] = {0.2, 0.45, 0.6, 0.85}, vs[] = {0.1, 1.0, 10.0};
  const double R = 2.5e-3;
  const hm_material base[] = {{380e9, 0.23, 0, 0}, {100e9, 0.25, 0, 0}};
  const double rho[] = {4000, 7000};
  for (int mat = 0; mat < 2; mat++)
    for (int a = 0; a < 4; a++)
      for (int b = 0; b < 3; b++) {
        hm_material s = base[mat];
        s.e = es[a];
        hm_pair p = hm_pair_make(&s, &s, R, 0, sphere_mass(rho[mat], R), 0);
        impact r = collide(&p, vs[b]);
        check_within("T3 restitution", r.e_out, es[a], 0.01);
      }
}

/* DualSPHysics' damping (sqrt(pi + ln^2 e)) gives e = 0.34 for e = 0.5;
 * ours must not: a regression guard on the beta formula itself. */
static void beta_has_pi_squared(void **state) {
  (void)state;
  hm_material s = {70e9, 0.3, 0.5, 0};
  hm_pair p = hm_pair_make(&s, &s, 0.01, 0.01, 0.01, 0.01);
  assert_true(fabs(p.beta -
                   log(0.5) / sqrt(log(0.5) * log(0.5) + M_PI * M_PI)) < 1e-15);
}

/* The tangential spring: sticks below mu F_n, slides at the cap, and the
 * force always opposes the accumulated slip. */
static void friction_is_capped_and_opposes_slip(void **state) {
  (void)state;
  hm_material s = {3e9, 0.3, 0.6, 0.45};
  hm_pair p = hm_pair_make(&s, &s, 0.01, 0, 0.8, 0);
  const double n[3] = {0, 0, 1}, delta = 1e-5;
  const double Fn = hm_normal_force(&p, delta, 0);
  double xi[3] = {0, 0, 0}, Ft[3];
  const double vt[3] = {1e-3, 0, 0};
  int sliding = 0, steps = 0;
  for (; steps < 100000 && !sliding; steps++) {
    sliding = hm_tangential_force(&p, delta, Fn, n, vt, 1e-6, xi, Ft);
    assert_true(Ft[0] < 0); /* against the slip */
    /* The spring force never exceeds the cap (LIGGGHTS' rule: damping is
     * added while sticking, dropped while sliding). */
    const double kt = 8.0 * p.Gstar * sqrt(p.Rstar * delta);
    assert_true(kt * fabs(xi[0]) <= p.mu * Fn * (1 + 1e-12));
  }
  assert_true(sliding && steps > 1);
  assert_true(fabs(sqrt(Ft[0] * Ft[0] + Ft[1] * Ft[1]) - p.mu * Fn) <
              1e-9 * Fn);
  /* The spring stays in the tangent plane. */
  assert_true(xi[2] == 0.0);
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(chung_ooi_t1_two_spheres),
      cmocka_unit_test(chung_ooi_t2_sphere_plane),
      cmocka_unit_test(chung_ooi_t3_restitution),
      cmocka_unit_test(beta_has_pi_squared),
      cmocka_unit_test(friction_is_capped_and_opposes_slip),
  };
  return cmocka_run_group_tests_name("hertz_mindlin", tests, NULL, NULL);
}

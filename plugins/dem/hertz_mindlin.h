/**
 * @file hertz_mindlin.h
 * @brief Hertz-Mindlin visco-elastic contact between two spheres or a
 * sphere and a plane (paper sec. 3; docs/method.md §5), as static
 * inline functions for the DEM pair loops and the contact tests.
 *
 * Effective properties (LIGGGHTS global_properties; E = INFINITY is a
 * rigid material, which adds no compliance):
 *   1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2
 *   1/G* = 2(2 - nu1)(1 + nu1)/E1 + 2(2 - nu2)(1 + nu2)/E2
 *   R* = R1 R2/(R1 + R2), m* = m1 m2/(m1 + m2)  (a wall: R* = R1, m* = m1)
 * Normal force on body 1, n from 2 to 1, overlap delta, v_n = (v1 - v2).n:
 *   F_n = K delta^(3/2) - gamma_n delta^(1/4) v_n,  K = 4/3 E* sqrt(R*)
 *   gamma_n delta^(1/4) = 2 sqrt(5/6) |beta| sqrt(S_n m*),  S_n = 2 E* sqrt(R*
 * delta) beta = ln e / sqrt(ln^2 e + pi^2) (the LIGGGHTS-type damping that
 * returns the restitution e put in; NOT DualSPHysics' form, whose sqrt(pi +
 * ln^2 e) misses the square on pi). F_n may turn slightly tensile just before
 * separation: clamping it at 0 would raise the restitution (docs/method.md
 * (19), option A). Tangential (Mindlin with history): k_t = 8 G* sqrt(R*
 * delta); the spring xi grows by v_t dt in the tangent plane; F_t = -k_t xi -
 * gamma_t v_t with gamma_t = 2 sqrt(5/6) |beta| sqrt(k_t m*); when the spring
 * force k_t xi exceeds mu |F_n| the contact slides: F_t = mu |F_n| against xi,
 * xi is reset to that force, no damping (LIGGGHTS tangential_model_history).
 */
#ifndef SD_HERTZ_MINDLIN_H
#define SD_HERTZ_MINDLIN_H

#include <math.h>

typedef struct hm_material {
  double E, nu, e,
      mu; /* Young's modulus (Pa), Poisson, restitution, friction */
} hm_material;

/** Constants of one pair of materials and radii/masses. */
typedef struct hm_pair {
  double Estar, Gstar, Rstar, mstar;
  double beta; /* damping ratio from e */
  double mu;   /* friction */
} hm_pair;

/** Mixing rule for restitution and friction: the mean of the two
 *  materials' values; a material that gives none (< 0, e.g. a rigid wall
 *  standing for "no material of its own") takes its partner's. */
static inline double hm_mix_mean(double a, double b) {
  return a < 0 ? b : b < 0 ? a : 0.5 * (a + b);
}

/** Pair constants; R2 <= 0 or m2 <= 0 means a wall (infinite). */
static inline hm_pair hm_pair_make(const hm_material *a, const hm_material *b,
                                   double R1, double R2, double m1, double m2) {
  hm_pair p;
  p.Estar = 1.0 / ((1 - a->nu * a->nu) / a->E + (1 - b->nu * b->nu) / b->E);
  p.Gstar = 1.0 / (2 * (2 - a->nu) * (1 + a->nu) / a->E +
                   2 * (2 - b->nu) * (1 + b->nu) / b->E);
  p.Rstar = R2 > 0 ? R1 * R2 / (R1 + R2) : R1;
  p.mstar = m2 > 0 ? m1 * m2 / (m1 + m2) : m1;
  const double e = hm_mix_mean(a->e, b->e);
  const double le = log(e);
  p.beta = e >= 1.0 ? 0.0 : le / sqrt(le * le + M_PI * M_PI);
  p.mu = hm_mix_mean(a->mu, b->mu);
  return p;
}

/** Normal force magnitude (positive: repulsive) for overlap delta > 0 and
 *  normal relative velocity vn (negative while approaching). */
static inline double hm_normal_force_sd(const hm_pair *p, double delta,
                                        double sd, double vn) {
  const double K_el = (4.0 / 3.0) * p->Estar * sd; /* K delta^(1/2) */
  const double Sn = 2.0 * p->Estar * sd;
  const double damp =
      2.0 * sqrt(5.0 / 6.0) * fabs(p->beta) * sqrt(Sn * p->mstar);
  return K_el * delta - damp * vn;
}

/** As hm_normal_force_sd with sd = sqrt(R* delta), the square root every
 *  term of a contact shares (a contact loop computes it once). */
static inline double hm_normal_force(const hm_pair *p, double delta,
                                     double vn) {
  return hm_normal_force_sd(p, delta, sqrt(p->Rstar * delta), vn);
}

/** Hertz contact time of a pair closing at speed v (docs/method.md (20)):
 *  t_H = 3.2181 (m* / K)^(2/5) v^(-1/5), K = 4/3 E* sqrt(R*). */
static inline double hm_contact_time(const hm_pair *p, double v) {
  const double K = (4.0 / 3.0) * p->Estar * sqrt(p->Rstar);
  return 3.2181 * pow(p->mstar / K, 0.4) * pow(v, -0.2);
}

/**
 * Tangential force (3-vectors) for one step: xi (in/out) the spring, n the
 * unit normal, vt the tangential relative velocity, Fn the normal force.
 * Writes Ft; returns 1 when sliding (Coulomb cap reached).
 */
static inline int hm_tangential_force_sd(const hm_pair *p, double sd, double Fn,
                                         const double n[3], const double vt[3],
                                         double dt, double xi[3],
                                         double Ft[3]) {
  const double kt = 8.0 * p->Gstar * sd;
  const double gt = 2.0 * sqrt(5.0 / 6.0) * fabs(p->beta) * sqrt(kt * p->mstar);
  /* Grow the spring, then keep it in the (rotating) tangent plane. */
  double xn = 0;
  for (int d = 0; d < 3; d++) {
    xi[d] += vt[d] * dt;
    xn += xi[d] * n[d];
  }
  for (int d = 0; d < 3; d++) {
    xi[d] -= xn * n[d];
    Ft[d] = -kt * xi[d] - gt * vt[d];
  }
  const double cap = p->mu * fabs(Fn);
  double s2 = 0;
  for (int d = 0; d < 3; d++)
    s2 += kt * kt * xi[d] * xi[d];
  if (s2 <= cap * cap)
    return 0;
  /* Sliding: friction opposes the spring's stretch, the spring is reset
   * to the cap, and there is no damping while sliding. */
  const double s = sqrt(s2);
  for (int d = 0; d < 3; d++) {
    Ft[d] = -cap * kt * xi[d] / s;
    xi[d] = -Ft[d] / kt;
  }
  return 1;
}

/** As hm_tangential_force_sd with sd = sqrt(R* delta). */
static inline int hm_tangential_force(const hm_pair *p, double delta, double Fn,
                                      const double n[3], const double vt[3],
                                      double dt, double xi[3], double Ft[3]) {
  return hm_tangential_force_sd(p, sqrt(p->Rstar * delta), Fn, n, vt, dt, xi,
                                Ft);
}

#endif

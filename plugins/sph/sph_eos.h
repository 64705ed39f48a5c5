/**
 * @file sph_eos.h
 * @brief Tait equation of state (paper sec. 2; docs/method.md §2):
 *   p = B [(rho/rho0)^gamma - 1],  B = rho0 c0^2 / gamma,
 * with the paper's clamp p = 0 for rho <= rho0 when `clamp` is set, and its
 * inverse rho = rho0 (1 + p/B)^(1/gamma).
 */
#ifndef SD_SPH_EOS_H
#define SD_SPH_EOS_H

#include <math.h>

static inline double sph_tait_pressure(double rho, double rho0, double B,
                                       double gamma, int clamp) {
  const double x = rho / rho0;
  double xg;
  if (gamma == 7.0) { /* the usual exponent, without pow() */
    const double x2 = x * x, x3 = x2 * x;
    xg = x3 * x3 * x;
  } else {
    xg = pow(x, gamma);
  }
  const double p = B * (xg - 1.0);
  return (clamp && p < 0.0) ? 0.0 : p;
}

static inline double sph_tait_density(double p, double rho0, double B,
                                      double gamma) {
  return rho0 * pow(1.0 + p / B, 1.0 / gamma);
}

#endif

/**
 * @file kernel.h
 * @brief SPH smoothing kernels (support 2h), in one header.
 *
 * Cubic spline (Monaghan & Lattanzio 1985) and Wendland C2 (Wendland 1995),
 * 2D and 3D, with the constants of method NOTES.md sec. 1:
 *   cubic    W = a (1 - 1.5 q^2 + 0.75 q^3)  q < 1;  a/4 (2 - q)^3  q < 2
 *            a = 1/(pi h^3) in 3D, 10/(7 pi h^2) in 2D
 *   Wendland W = a (1 - q/2)^4 (2q + 1)  q < 2
 *            a = 21/(16 pi h^3) in 3D, 7/(4 pi h^2) in 2D
 * F(r) = (1/r) dW/dr, so grad_i W_ij = F r_ij; F is finite at r = 0.
 *
 * The *_t functions take the kernel type as an argument meant to be a
 * compile-time constant: a pair loop written once as an always_inline
 * function and called with each constant is specialised per kernel, so the
 * choice costs nothing per pair (SWIFT's and FFmpeg's way, in C11).
 */
#ifndef SD_KERNEL_H
#define SD_KERNEL_H

#include <math.h>

typedef enum sd_kernel_type {
  SD_KERNEL_CUBIC = 0,
  SD_KERNEL_WENDLAND = 1
} sd_kernel_type;

#define SD_KERNEL_CHOICES "cubic|wendland"

typedef struct sd_kernel {
  int type; /**< sd_kernel_type */
  int dim;  /**< 2 or 3 */
  double h; /**< smoothing length (m) */
  double inv_h;
  double alpha;   /**< normalisation a */
  double support; /**< 2h */
} sd_kernel;

static inline void sd_kernel_init(sd_kernel *k, int type, int dim, double h) {
  k->type = type;
  k->dim = dim;
  k->h = h;
  k->inv_h = 1.0 / h;
  k->support = 2.0 * h;
  const double hd = dim == 3 ? h * h * h : h * h;
  if (type == SD_KERNEL_CUBIC)
    k->alpha = (dim == 3 ? 1.0 / M_PI : 10.0 / (7.0 * M_PI)) / hd;
  else
    k->alpha = (dim == 3 ? 21.0 / (16.0 * M_PI) : 7.0 / (4.0 * M_PI)) / hd;
}

/** W(q) for q = r/h (0 beyond 2). */
static inline __attribute__((always_inline)) double
sd_kernel_w_t(const int type, const double alpha, const double q) {
  if (q >= 2.0)
    return 0.0;
  if (type == SD_KERNEL_CUBIC) {
    if (q < 1.0)
      return alpha * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    const double u = 2.0 - q;
    return 0.25 * alpha * u * u * u;
  }
  const double u = 1.0 - 0.5 * q, u2 = u * u;
  return alpha * u2 * u2 * (2.0 * q + 1.0);
}

/** F = (1/r) dW/dr for q = r/h (0 beyond 2); inv_h2 = 1/h^2. */
static inline __attribute__((always_inline)) double
sd_kernel_f_t(const int type, const double alpha, const double inv_h2,
              const double q) {
  if (q >= 2.0)
    return 0.0;
  if (type == SD_KERNEL_CUBIC) {
    if (q < 1.0) /* (a/h)(-3q + 2.25 q^2) / r */
      return alpha * inv_h2 * (-3.0 + 2.25 * q);
    const double u = 2.0 - q; /* -(3a/4h)(2 - q)^2 / r */
    return -0.75 * alpha * inv_h2 * u * u / q;
  }
  const double u = 1.0 - 0.5 * q; /* -(5a/h) q (1 - q/2)^3 / r */
  return -5.0 * alpha * inv_h2 * u * u * u;
}

/** F as above, given also inv_q = 1/q (hot loops that have 1/r anyway:
 *  the cubic spline's outer branch then needs no division). */
static inline __attribute__((always_inline)) double
sd_kernel_f_q_t(const int type, const double alpha, const double inv_h2,
                const double q, const double inv_q) {
  if (q >= 2.0)
    return 0.0;
  if (type == SD_KERNEL_CUBIC) {
    if (q < 1.0)
      return alpha * inv_h2 * (-3.0 + 2.25 * q);
    const double u = 2.0 - q;
    return -0.75 * alpha * inv_h2 * u * u * inv_q;
  }
  const double u = 1.0 - 0.5 * q;
  return -5.0 * alpha * inv_h2 * u * u * u;
}

/** Run-time dispatch, for code outside hot loops (probes, tests). */
static inline double sd_kernel_w(const sd_kernel *k, double r) {
  return k->type == SD_KERNEL_CUBIC
             ? sd_kernel_w_t(SD_KERNEL_CUBIC, k->alpha, r * k->inv_h)
             : sd_kernel_w_t(SD_KERNEL_WENDLAND, k->alpha, r * k->inv_h);
}

static inline double sd_kernel_f(const sd_kernel *k, double r) {
  const double ih2 = k->inv_h * k->inv_h;
  return k->type == SD_KERNEL_CUBIC
             ? sd_kernel_f_t(SD_KERNEL_CUBIC, k->alpha, ih2, r * k->inv_h)
             : sd_kernel_f_t(SD_KERNEL_WENDLAND, k->alpha, ih2, r * k->inv_h);
}

#endif

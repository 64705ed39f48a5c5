/**
 * @file kernel.h
 * @brief SPH smoothing kernels (support 2h), in one header.
 *
 * Cubic spline (Monaghan & Lattanzio 1985) and Wendland C2 (Wendland 1995),
 * 2D and 3D, with the constants of docs/method.md §1:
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

#include "simd.h"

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

/* The pair functions below are written once for a real type T and
 * defined in double (sd_kernel_w_t, ...) and in float (sd_kernel_w_tf,
 * ...: the single-precision pair loop of sph.forces).  Literals are cast
 * to T so that the float copy stays in float. */
#define SD_KERNEL_PAIR_FUNCS(T, S)                                             \
  /** W(q) for q = r/h (0 beyond 2). */                                        \
  static inline __attribute__((always_inline))                                 \
  T sd_kernel_w_t##S(const int type, const T alpha, const T q) {               \
    if (q >= (T)2)                                                             \
      return 0;                                                                \
    if (type == SD_KERNEL_CUBIC) {                                             \
      if (q < (T)1)                                                            \
        return alpha * ((T)1 - (T)1.5 * q * q + (T)0.75 * q * q * q);          \
      const T u = (T)2 - q;                                                    \
      return (T)0.25 * alpha * u * u * u;                                      \
    }                                                                          \
    const T u = (T)1 - (T)0.5 * q, u2 = u * u;                                 \
    return alpha * u2 * u2 * ((T)2 * q + (T)1);                                \
  }                                                                            \
  /** F = (1/r) dW/dr for q = r/h (0 beyond 2); inv_h2 = 1/h^2: cubic          \
   *  (a/h)(-3q + 2.25 q^2)/r and -(3a/4h)(2 - q)^2/r, Wendland                \
   *  -(5a/h) q (1 - q/2)^3/r. */                                              \
  static inline __attribute__((always_inline)) T sd_kernel_f_t##S(             \
      const int type, const T alpha, const T inv_h2, const T q) {              \
    if (q >= (T)2)                                                             \
      return 0;                                                                \
    if (type == SD_KERNEL_CUBIC) {                                             \
      if (q < (T)1)                                                            \
        return alpha * inv_h2 * ((T)-3 + (T)2.25 * q);                         \
      const T u = (T)2 - q;                                                    \
      return (T)-0.75 * alpha * inv_h2 * u * u / q;                            \
    }                                                                          \
    const T u = (T)1 - (T)0.5 * q;                                             \
    return (T)-5 * alpha * inv_h2 * u * u * u;                                 \
  }                                                                            \
  /** F as above, given also inv_q = 1/q (hot loops that have 1/r anyway:      \
   *  the cubic spline's outer branch then needs no division). */              \
  static inline __attribute__((always_inline))                                 \
  T sd_kernel_f_q_t##S(const int type, const T alpha, const T inv_h2,          \
                       const T q, const T inv_q) {                             \
    if (q >= (T)2)                                                             \
      return 0;                                                                \
    if (type == SD_KERNEL_CUBIC) {                                             \
      if (q < (T)1)                                                            \
        return alpha * inv_h2 * ((T)-3 + (T)2.25 * q);                         \
      const T u = (T)2 - q;                                                    \
      return (T)-0.75 * alpha * inv_h2 * u * u * inv_q;                        \
    }                                                                          \
    const T u = (T)1 - (T)0.5 * q;                                             \
    return (T)-5 * alpha * inv_h2 * u * u * u;                                 \
  }

SD_KERNEL_PAIR_FUNCS(double, )
SD_KERNEL_PAIR_FUNCS(float, f)

/* The same on vectors (core/simd.h), for pair loops that evaluate a
 * whole vector of candidates, those beyond the support included: the
 * branches become selects, and 2 - q (cubic) or 1 - q/2 (Wendland) is
 * clamped at 0, so F = W = 0 from q = 2 on as in the scalar forms. */
#define SD_KERNEL_VEC_FUNCS(S, V)                                              \
  /** F = (1/r) dW/dr with a_h2 = alpha / h^2 and inv_q = 1/q. */              \
  SD_SIMD_FN V sd_kernel_fv##S(const int type, const V a_h2, const V q,        \
                               const V inv_q) {                                \
    if (type == SD_KERNEL_CUBIC) {                                             \
      const V u = sd_max##S(sd_sub##S(sd_set##S(2), q), sd_set##S(0));         \
      const V in =                                                             \
          sd_mul##S(a_h2, sd_fma##S(sd_set##S(2.25), q, sd_set##S(-3)));       \
      const V out = sd_mul##S(                                                 \
          sd_mul##S(sd_mul##S(sd_set##S(-0.75), a_h2), sd_mul##S(u, u)),       \
          inv_q);                                                              \
      return sd_sel##S(sd_lt##S(q, sd_set##S(1)), in, out);                    \
    }                                                                          \
    const V u =                                                                \
        sd_max##S(sd_fma##S(sd_set##S(-0.5), q, sd_set##S(1)), sd_set##S(0));  \
    return sd_mul##S(sd_mul##S(sd_set##S(-5), a_h2),                           \
                     sd_mul##S(u, sd_mul##S(u, u)));                           \
  }                                                                            \
  /** W(q). */                                                                 \
  SD_SIMD_FN V sd_kernel_wv##S(const int type, const V alpha, const V q) {     \
    if (type == SD_KERNEL_CUBIC) {                                             \
      const V u = sd_max##S(sd_sub##S(sd_set##S(2), q), sd_set##S(0));         \
      const V in = sd_mul##S(                                                  \
          alpha, sd_fma##S(sd_mul##S(q, q),                                    \
                           sd_fma##S(sd_set##S(0.75), q, sd_set##S(-1.5)),     \
                           sd_set##S(1)));                                     \
      const V out = sd_mul##S(sd_mul##S(sd_set##S(0.25), alpha),               \
                              sd_mul##S(u, sd_mul##S(u, u)));                  \
      return sd_sel##S(sd_lt##S(q, sd_set##S(1)), in, out);                    \
    }                                                                          \
    const V u =                                                                \
        sd_max##S(sd_fma##S(sd_set##S(-0.5), q, sd_set##S(1)), sd_set##S(0));  \
    const V u2 = sd_mul##S(u, u);                                              \
    return sd_mul##S(sd_mul##S(alpha, sd_mul##S(u2, u2)),                      \
                     sd_fma##S(sd_set##S(2), q, sd_set##S(1)));                \
  }

SD_KERNEL_VEC_FUNCS(_f, sd_vf)
SD_KERNEL_VEC_FUNCS(_d, sd_vd)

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

/**
 * @file test_simd.c
 * @brief The vector layer (core/simd.h) of whichever backend this build
 * took, against plain C: masked loads read only the lanes of the mask,
 * masked adds write only them (the lanes beyond, a sentinel, untouched:
 * another thread's particles), rsub rounds the double difference, the
 * reductions and selects; and the vector kernels (core/kernel.h) against
 * the scalar ones for q over [0, 2.5], both kernels, both precisions.
 */
#include <math.h>
#include <string.h>

#include "kernel.h"
#include "simd.h"
#include "test_util.h"

enum { PAD = 8 };

/* For each tail length n of the family with suffix S (_f, _d), letter L
 * (f, d), lane type T and width W, loading from src: loads, rsub, accum
 * and accum_mul touch the first n lanes only (a sentinel past them stays),
 * rsub rounds the double difference to T. */
#define CHECK_FAMILY(S, L, T, W, src)                                          \
  for (int n = 0; n <= (W); n++) {                                             \
    const sd_m##L m = sd_tail##S(n);                                           \
    const sd_v##L l = sd_load##S(src, m), r = sd_rsub##S(2.5, xd, m);          \
    T la[W], ra[W];                                                            \
    memcpy(la, &l, sizeof la);                                                 \
    memcpy(ra, &r, sizeof ra);                                                 \
    for (int u = 0; u < (W); u++) {                                            \
      assert_true(la[u] == (u < n ? (src)[u] : (T)0));                         \
      if (u < n)                                                               \
        assert_true(ra[u] == (T)(2.5 - xd[u]));                                \
    }                                                                          \
    for (int u = 0; u < (W) + PAD; u++)                                        \
      acc[u] = want[u] = -7.0 * u; /* sentinel past n */                       \
    sd_accum##S(acc, l, m);                                                    \
    for (int u = 0; u < n; u++)                                                \
      want[u] += (double)(src)[u];                                             \
    assert_memory_equal(acc, want, sizeof acc);                                \
    sd_accum_mul##S(acc, l, sd_set##S((T)2), m);                               \
    for (int u = 0; u < n; u++)                                                \
      want[u] += (double)((T)2 * (src)[u]);                                    \
    assert_memory_equal(acc, want, sizeof acc);                                \
    assert_int_equal(sd_any_m##L(m), n > 0);                                   \
  }

static void masked_lanes_only(void **state) {
  (void)state;
  double xd[SD_WF + PAD], acc[SD_WF + PAD], want[SD_WF + PAD];
  float xf[SD_WF + PAD];
  for (int u = 0; u < SD_WF + PAD; u++) {
    xd[u] = 0.1 * u + 1.0 / 3.0;
    xf[u] = (float)(0.5 * u - 1.0);
  }
  CHECK_FAMILY(_f, f, float, SD_WF, xf)
  CHECK_FAMILY(_d, d, double, SD_WD, xd)
}
#undef CHECK_FAMILY

/* Reductions, selects and comparisons lane by lane. */
static void reduce_select_compare(void **state) {
  (void)state;
  float a[SD_WF], b[SD_WF];
  double sum = 0, mx = -INFINITY;
  for (int u = 0; u < SD_WF; u++) {
    a[u] = (float)(u % 3) - 0.75f * (float)u;
    b[u] = (float)(u % 2);
    sum += a[u];
    mx = a[u] > mx ? a[u] : mx;
  }
  const sd_vf va = sd_load_f(a, sd_tail_f(SD_WF)),
              vb = sd_load_f(b, sd_tail_f(SD_WF));
  assert_true(fabs(sd_hsum_f(va) - sum) <= 1e-6 * (1 + fabs(sum)));
  assert_true(sd_hmax_f(va) == mx);
  const sd_vf s = sd_sel_f(sd_lt_f(va, vb), va, vb);
  float sa[SD_WF];
  memcpy(sa, &s, sizeof sa);
  for (int u = 0; u < SD_WF; u++)
    assert_true(sa[u] == (a[u] < b[u] ? a[u] : b[u]));
  assert_int_equal(sd_any_mf(sd_lt_f(va, sd_set_f(-1e9f))), 0);
  assert_int_equal(sd_any_mf(sd_lt_f(va, sd_set_f(1e9f))), 1);
}

/* The vector kernels against the scalar ones: F and W for q in [0, 2.5]
 * (0 from q = 2 on), to a few roundings of the larger. */
static void vector_kernels_match_scalar(void **state) {
  (void)state;
  for (int type = SD_KERNEL_CUBIC; type <= SD_KERNEL_WENDLAND; type++)
    for (int k = 0; k <= 250; k++) {
      const double q = 0.01 * k + 1e-3, alpha = 0.7, inv_h2 = 3.0;
      const double fs = sd_kernel_f_t(type, alpha, inv_h2, q),
                   ws = sd_kernel_w_t(type, alpha, q);
      double fd[SD_WD], wd[SD_WD];
      const sd_vd F = sd_kernel_fv_d(type, sd_set_d(alpha * inv_h2),
                                     sd_set_d(q), sd_set_d(1.0 / q));
      const sd_vd W = sd_kernel_wv_d(type, sd_set_d(alpha), sd_set_d(q));
      memcpy(fd, &F, sizeof fd);
      memcpy(wd, &W, sizeof wd);
      assert_true(fabs(fd[0] - fs) <= 1e-14 * (fabs(fs) + alpha * inv_h2));
      assert_true(fabs(wd[0] - ws) <= 1e-14 * (fabs(ws) + alpha));
      float ff[SD_WF], wf[SD_WF];
      const sd_vf Ff =
          sd_kernel_fv_f(type, sd_set_f((float)(alpha * inv_h2)),
                         sd_set_f((float)q), sd_set_f((float)(1.0 / q)));
      const sd_vf Wf =
          sd_kernel_wv_f(type, sd_set_f((float)alpha), sd_set_f((float)q));
      memcpy(ff, &Ff, sizeof ff);
      memcpy(wf, &Wf, sizeof wf);
      assert_true(fabs(ff[0] - fs) <= 1e-5 * (fabs(fs) + alpha * inv_h2));
      assert_true(fabs(wf[0] - ws) <= 1e-5 * (fabs(ws) + alpha));
      if (q >= 2) {
        assert_true(fd[0] == 0 && wd[0] == 0 && ff[0] == 0 && wf[0] == 0);
      }
    }
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(masked_lanes_only),
      cmocka_unit_test(reduce_select_compare),
      cmocka_unit_test(vector_kernels_match_scalar),
  };
  return cmocka_run_group_tests_name("simd (" SD_SIMD_NAME ")", tests, NULL,
                                     NULL);
}

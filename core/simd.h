/**
 * @file simd.h
 * @brief Vectors of floats and doubles for pair loops written once (SWIFT's
 * vector.h, in small): the operations a pair's arithmetic needs, with an
 * AVX-512, an AVX2 and a one-lane portable backend chosen at compile time.
 *
 * sd_vf holds SD_WF floats and sd_vd SD_WD doubles; sd_mf and sd_md are
 * their lane masks.  Each operation is named for its family: sd_add_f on
 * floats, sd_add_d on doubles, so a template instantiated per precision
 * (plugins/sph/sph_forces_pairs.h) pastes the suffix.  Loads and stores
 * take a mask: lanes outside it are neither read nor written (the
 * hardware suppresses their faults), so a loop over a range of any length
 * runs in whole vectors with the last one masked, and never writes to a
 * particle another thread owns.
 *
 * Two operations bridge the precisions, for arithmetic in float on data in
 * double: sd_rsub_f(a, p, m) is a - p[u] taken in double and rounded to
 * float (a neighbour's position relative to the particle's), and
 * sd_accum_f(p, v, m) adds the float lanes v to the doubles p[u] (a
 * neighbour's share added to its sums in double).  Where a loop adds
 * zeros in the lanes it does not mean, it passes the range's mask, not a
 * sparser one: whole vectors then take the plain store.
 */
#ifndef SD_SIMD_H
#define SD_SIMD_H

#include <stddef.h>

#if defined(__AVX512F__) && defined(__AVX512VL__)
#define SD_SIMD_AVX512 1
#elif defined(__AVX2__) && defined(__FMA__)
#define SD_SIMD_AVX2 1
#endif

#define SD_SIMD_FN static inline __attribute__((always_inline))

/* The arithmetic the two x86 backends share, from the intrinsics' names
 * _mm<W>_<op>_<P>: family suffix S, vector V, scalar T, width W (512 or
 * 256), ps or pd. */
#define SD_SIMD_X86_ARITH(S, V, T, W, P)                                       \
  SD_SIMD_FN V sd_add##S(V a, V b) { return _mm##W##_add_##P(a, b); }          \
  SD_SIMD_FN V sd_sub##S(V a, V b) { return _mm##W##_sub_##P(a, b); }          \
  SD_SIMD_FN V sd_mul##S(V a, V b) { return _mm##W##_mul_##P(a, b); }          \
  SD_SIMD_FN V sd_div##S(V a, V b) { return _mm##W##_div_##P(a, b); }          \
  SD_SIMD_FN V sd_max##S(V a, V b) { return _mm##W##_max_##P(a, b); }          \
  SD_SIMD_FN V sd_min##S(V a, V b) { return _mm##W##_min_##P(a, b); }          \
  SD_SIMD_FN V sd_sqrt##S(V a) { return _mm##W##_sqrt_##P(a); }                \
  SD_SIMD_FN V sd_fma##S(V a, V b, V c) {                                      \
    return _mm##W##_fmadd_##P(a, b, c);                                        \
  }                                                                            \
  SD_SIMD_FN V sd_fnma##S(V a, V b, V c) {                                     \
    return _mm##W##_fnmadd_##P(a, b, c);                                       \
  }                                                                            \
  SD_SIMD_FN V sd_set##S(T a) { return _mm##W##_set1_##P(a); }

#if SD_SIMD_AVX512
#include <immintrin.h>
#define SD_SIMD_NAME "AVX-512"
#define SD_WF 16
#define SD_WD 8
typedef __m512 sd_vf;
typedef __m512d sd_vd;
typedef __mmask16 sd_mf;
typedef __mmask8 sd_md;

SD_SIMD_X86_ARITH(_f, sd_vf, float, 512, ps)
SD_SIMD_X86_ARITH(_d, sd_vd, double, 512, pd)

SD_SIMD_FN sd_mf sd_lt_f(sd_vf a, sd_vf b) {
  return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ);
}
SD_SIMD_FN sd_md sd_lt_d(sd_vd a, sd_vd b) {
  return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ);
}
SD_SIMD_FN sd_mf sd_and_mf(sd_mf a, sd_mf b) { return a & b; }
SD_SIMD_FN sd_md sd_and_md(sd_md a, sd_md b) { return a & b; }
SD_SIMD_FN int sd_any_mf(sd_mf a) { return a != 0; }
SD_SIMD_FN int sd_any_md(sd_md a) { return a != 0; }
/** m ? a : b, lane by lane. */
SD_SIMD_FN sd_vf sd_sel_f(sd_mf m, sd_vf a, sd_vf b) {
  return _mm512_mask_blend_ps(m, b, a);
}
SD_SIMD_FN sd_vd sd_sel_d(sd_md m, sd_vd a, sd_vd b) {
  return _mm512_mask_blend_pd(m, b, a);
}
/** The first n lanes (0 <= n <= the width). */
SD_SIMD_FN sd_mf sd_tail_f(int n) {
  return n >= 16 ? (sd_mf)0xFFFF : (sd_mf)((1u << n) - 1u);
}
SD_SIMD_FN sd_md sd_tail_d(int n) {
  return n >= 8 ? (sd_md)0xFF : (sd_md)((1u << n) - 1u);
}
SD_SIMD_FN sd_vf sd_load_f(const float *p, sd_mf m) {
  return _mm512_maskz_loadu_ps(m, p);
}
SD_SIMD_FN sd_vd sd_load_d(const double *p, sd_md m) {
  return _mm512_maskz_loadu_pd(m, p);
}
SD_SIMD_FN sd_vd sd_rsub_d(double a, const double *p, sd_md m) {
  return _mm512_sub_pd(_mm512_set1_pd(a), _mm512_maskz_loadu_pd(m, p));
}
SD_SIMD_FN sd_vf sd_rsub_f(double a, const double *p, sd_mf m) {
  const __m512d A = _mm512_set1_pd(a);
  const __m256 lo =
      _mm512_cvtpd_ps(_mm512_sub_pd(A, _mm512_maskz_loadu_pd((__mmask8)m, p)));
  const __m256 hi = _mm512_cvtpd_ps(
      _mm512_sub_pd(A, _mm512_maskz_loadu_pd((__mmask8)(m >> 8), p + 8)));
  return _mm512_castpd_ps(_mm512_insertf64x4(
      _mm512_castps_pd(_mm512_castps256_ps512(lo)), _mm256_castps_pd(hi), 1));
}
SD_SIMD_FN void sd_accum_d(double *p, sd_vd v, sd_md m) {
  _mm512_mask_storeu_pd(p, m, _mm512_add_pd(_mm512_maskz_loadu_pd(m, p), v));
}
SD_SIMD_FN void sd_accum_mul_d(double *p, sd_vd a, sd_vd b, sd_md m) {
  _mm512_mask_storeu_pd(p, m,
                        _mm512_fmadd_pd(a, b, _mm512_maskz_loadu_pd(m, p)));
}
SD_SIMD_FN void sd_accum_f(double *p, sd_vf v, sd_mf m) {
  const __m512d lo = _mm512_cvtps_pd(_mm512_castps512_ps256(v));
  const __m512d hi = _mm512_cvtps_pd(
      _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1)));
  sd_accum_d(p, lo, (sd_md)m);
  sd_accum_d(p + 8, hi, (sd_md)(m >> 8));
}
SD_SIMD_FN double sd_hsum_f(sd_vf v) { return _mm512_reduce_add_ps(v); }
SD_SIMD_FN double sd_hsum_d(sd_vd v) { return _mm512_reduce_add_pd(v); }
SD_SIMD_FN double sd_hmax_f(sd_vf v) { return _mm512_reduce_max_ps(v); }
SD_SIMD_FN double sd_hmax_d(sd_vd v) { return _mm512_reduce_max_pd(v); }

#elif SD_SIMD_AVX2
#include <immintrin.h>
#define SD_SIMD_NAME "AVX2"
#define SD_WF 8
#define SD_WD 4
typedef __m256 sd_vf;
typedef __m256d sd_vd;
typedef __m256 sd_mf; /* all ones or all zeros per lane */
typedef __m256d sd_md;

/* masks are vectors here: compares, and, blend */
#define SD_SIMD_AVX2_MASKS(S, V, P)                                            \
  SD_SIMD_FN V sd_lt##S(V a, V b) { return _mm256_cmp_##P(a, b, _CMP_LT_OQ); } \
  SD_SIMD_FN V sd_and_m##S(V a, V b) { return _mm256_and_##P(a, b); }          \
  SD_SIMD_FN V sd_sel##S(V m, V a, V b) { return _mm256_blendv_##P(b, a, m); }
SD_SIMD_X86_ARITH(_f, sd_vf, float, 256, ps)
SD_SIMD_X86_ARITH(_d, sd_vd, double, 256, pd)
SD_SIMD_AVX2_MASKS(_f, sd_vf, ps)
SD_SIMD_AVX2_MASKS(_d, sd_vd, pd)
#undef SD_SIMD_AVX2_MASKS
#define sd_and_mf sd_and_m_f
#define sd_and_md sd_and_m_d
SD_SIMD_FN int sd_any_mf(sd_mf a) { return _mm256_movemask_ps(a) != 0; }
SD_SIMD_FN int sd_any_md(sd_md a) { return _mm256_movemask_pd(a) != 0; }

SD_SIMD_FN sd_mf sd_tail_f(int n) {
  return _mm256_castsi256_ps(_mm256_cmpgt_epi32(
      _mm256_set1_epi32(n), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)));
}
SD_SIMD_FN sd_md sd_tail_d(int n) {
  return _mm256_castsi256_pd(_mm256_cmpgt_epi64(
      _mm256_set1_epi64x(n), _mm256_setr_epi64x(0, 1, 2, 3)));
}
SD_SIMD_FN sd_vf sd_load_f(const float *p, sd_mf m) {
  return _mm256_maskload_ps(p, _mm256_castps_si256(m));
}
SD_SIMD_FN sd_vd sd_load_d(const double *p, sd_md m) {
  return _mm256_maskload_pd(p, _mm256_castpd_si256(m));
}
/* a float lane mask as the two double masks of its halves */
SD_SIMD_FN void sd_split_m(sd_mf m, sd_md *lo, sd_md *hi) {
  const __m256i w = _mm256_castps_si256(m);
  *lo = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_castsi256_si128(w)));
  *hi = _mm256_castsi256_pd(
      _mm256_cvtepi32_epi64(_mm256_extracti128_si256(w, 1)));
}
SD_SIMD_FN sd_vd sd_rsub_d(double a, const double *p, sd_md m) {
  return _mm256_sub_pd(_mm256_set1_pd(a), sd_load_d(p, m));
}
SD_SIMD_FN sd_vf sd_rsub_f(double a, const double *p, sd_mf m) {
  sd_md lo, hi;
  sd_split_m(m, &lo, &hi);
  return _mm256_set_m128(_mm256_cvtpd_ps(sd_rsub_d(a, p + 4, hi)),
                         _mm256_cvtpd_ps(sd_rsub_d(a, p, lo)));
}
/* Masked stores are slow on AMD's cores (tens of cycles): a whole vector
 * is stored plainly. */
SD_SIMD_FN void sd_accum_mul_d(double *p, sd_vd a, sd_vd b, sd_md m) {
  if (_mm256_movemask_pd(m) == 0xF) {
    _mm256_storeu_pd(p, _mm256_fmadd_pd(a, b, _mm256_loadu_pd(p)));
    return;
  }
  const __m256i mi = _mm256_castpd_si256(m);
  _mm256_maskstore_pd(p, mi, _mm256_fmadd_pd(a, b, _mm256_maskload_pd(p, mi)));
}
/* v x 1 is exact, so the fused add rounds once, as an add does */
SD_SIMD_FN void sd_accum_d(double *p, sd_vd v, sd_md m) {
  sd_accum_mul_d(p, v, _mm256_set1_pd(1.0), m);
}
SD_SIMD_FN void sd_accum_f(double *p, sd_vf v, sd_mf m) {
  sd_md lo, hi;
  sd_split_m(m, &lo, &hi);
  sd_accum_d(p, _mm256_cvtps_pd(_mm256_castps256_ps128(v)), lo);
  sd_accum_d(p + 4, _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1)), hi);
}
SD_SIMD_FN double sd_hsum_f(sd_vf v) {
  __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  s = _mm_add_ps(s, _mm_movehl_ps(s, s));
  return _mm_cvtss_f32(_mm_add_ss(s, _mm_movehdup_ps(s)));
}
SD_SIMD_FN double sd_hsum_d(sd_vd v) {
  __m128d s =
      _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}
SD_SIMD_FN double sd_hmax_f(sd_vf v) {
  __m128 s = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  s = _mm_max_ps(s, _mm_movehl_ps(s, s));
  return _mm_cvtss_f32(_mm_max_ss(s, _mm_movehdup_ps(s)));
}
SD_SIMD_FN double sd_hmax_d(sd_vd v) {
  __m128d s =
      _mm_max_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  return _mm_cvtsd_f64(_mm_max_sd(s, _mm_unpackhi_pd(s, s)));
}

#else /* portable: one lane, a mask is 0 or 1 */
#include <math.h>
#define SD_SIMD_NAME "portable"
#define SD_WF 1
#define SD_WD 1
typedef float sd_vf;
typedef double sd_vd;
typedef int sd_mf;
typedef int sd_md;

#define SD_SIMD_ARITH(S, V, SQ)                                                \
  SD_SIMD_FN V sd_add##S(V a, V b) { return a + b; }                           \
  SD_SIMD_FN V sd_sub##S(V a, V b) { return a - b; }                           \
  SD_SIMD_FN V sd_mul##S(V a, V b) { return a * b; }                           \
  SD_SIMD_FN V sd_div##S(V a, V b) { return a / b; }                           \
  SD_SIMD_FN V sd_max##S(V a, V b) { return a > b ? a : b; }                   \
  SD_SIMD_FN V sd_min##S(V a, V b) { return a < b ? a : b; }                   \
  SD_SIMD_FN V sd_sqrt##S(V a) { return SQ(a); }                               \
  SD_SIMD_FN V sd_fma##S(V a, V b, V c) { return a * b + c; }                  \
  SD_SIMD_FN V sd_fnma##S(V a, V b, V c) { return c - a * b; }                 \
  SD_SIMD_FN V sd_set##S(V a) { return a; }                                    \
  SD_SIMD_FN int sd_lt##S(V a, V b) { return a < b; }                          \
  SD_SIMD_FN V sd_sel##S(int m, V a, V b) { return m ? a : b; }                \
  SD_SIMD_FN int sd_tail##S(int n) { return n > 0; }                           \
  SD_SIMD_FN V sd_load##S(const V *p, int m) { return m ? *p : 0; }            \
  SD_SIMD_FN double sd_hsum##S(V v) { return v; }                              \
  SD_SIMD_FN double sd_hmax##S(V v) { return v; }
SD_SIMD_ARITH(_f, float, sqrtf)
SD_SIMD_ARITH(_d, double, sqrt)
#undef SD_SIMD_ARITH
SD_SIMD_FN int sd_and_mf(int a, int b) { return a & b; }
SD_SIMD_FN int sd_and_md(int a, int b) { return a & b; }
SD_SIMD_FN int sd_any_mf(int a) { return a; }
SD_SIMD_FN int sd_any_md(int a) { return a; }
SD_SIMD_FN double sd_rsub_d(double a, const double *p, int m) {
  return m ? a - *p : a;
}
SD_SIMD_FN float sd_rsub_f(double a, const double *p, int m) {
  return (float)(m ? a - *p : a);
}
SD_SIMD_FN void sd_accum_d(double *p, double v, int m) {
  if (m)
    *p += v;
}
SD_SIMD_FN void sd_accum_f(double *p, float v, int m) {
  if (m)
    *p += v;
}
SD_SIMD_FN void sd_accum_mul_d(double *p, double a, double b, int m) {
  if (m)
    *p += a * b;
}
#endif

/** p[u] += a[u] b[u] in the lanes of m: fused in double, the product
 *  rounded to float first in float. */
SD_SIMD_FN void sd_accum_mul_f(double *p, sd_vf a, sd_vf b, sd_mf m) {
  sd_accum_f(p, sd_mul_f(a, b), m);
}

#undef SD_SIMD_X86_ARITH

#endif

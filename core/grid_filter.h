/**
 * @file grid_filter.h
 * @brief The candidates of a contiguous range that lie within a radius of
 * a point, compacted: the first half of every pair loop.
 *
 * A pair loop over the rows of sd_grid_rows() tests about four candidates
 * for each neighbour (125 h^3 of cells against a sphere of 33.5 h^3).  A
 * branch per candidate mispredicts about as often as it rejects, so the
 * loops filter first: sd_near_filter() writes the offsets and r^2 of the
 * candidates with 0 < r^2 < r2max, in increasing order, and the pair loop
 * then runs over those without rejections.  With AVX-512 (F and VL) eight
 * candidates are tested and compressed per instruction; otherwise a
 * vectorisable distance loop and a branch-free compaction do the same.
 * Both give the same offsets, in the same order, and the same r^2 up to
 * the contraction of its sum into fused multiply-adds.
 */
#ifndef SD_GRID_FILTER_H
#define SD_GRID_FILTER_H

#include <stddef.h>
#include <stdint.h>

#include "grid.h"

#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#define SD_NEAR_AVX512 1
#endif

/** Most candidates one call takes. */
#define SD_NEAR_CHUNK 128
/** Size of the output arrays: the vector path stores whole vectors. */
#define SD_NEAR_CAP (SD_NEAR_CHUNK + 8)

/**
 * Candidates j0 .. j0 + nc - 1 (nc <= SD_NEAR_CHUNK) of the coordinate
 * arrays with r2min < r^2 < r2max from (xi, yi, zi): r2min = 1e-24 r2max
 * leaves out the point itself (or a particle on top of it), r2min < 0
 * keeps it.  Writes their offsets
 * from j0 to off[] and their r^2 to r2[] (arrays of SD_NEAR_CAP) and
 * returns how many.  The portable version; sd_near_filter() below is the
 * one to call.
 */
static inline __attribute__((always_inline)) int
sd_near_filter_scalar(const double *restrict x, const double *restrict y,
                      const double *restrict z, double xi, double yi, double zi,
                      double r2max, double r2min, size_t j0, int nc,
                      int32_t *restrict off, double *restrict r2) {
  double d2[SD_NEAR_CHUNK];
  for (int t = 0; t < nc; t++) {
    const double dx = xi - x[j0 + t], dy = yi - y[j0 + t], dz = zi - z[j0 + t];
    d2[t] = dx * dx + dy * dy + dz * dz;
  }
  int nh = 0;
  for (int t = 0; t < nc; t++) {
    off[nh] = t;
    r2[nh] = d2[t];
    nh += (d2[t] < r2max) & (d2[t] > r2min);
  }
  return nh;
}

/** As sd_near_filter_scalar(), eight candidates per step with AVX-512. */
static inline __attribute__((always_inline)) int
sd_near_filter(const double *restrict x, const double *restrict y,
               const double *restrict z, double xi, double yi, double zi,
               double r2max, double r2min, size_t j0, int nc,
               int32_t *restrict off, double *restrict r2) {
#ifdef SD_NEAR_AVX512
  int nh = 0;
  const __m512d X = _mm512_set1_pd(xi), Y = _mm512_set1_pd(yi),
                Z = _mm512_set1_pd(zi), HI = _mm512_set1_pd(r2max),
                LO = _mm512_set1_pd(r2min);
  __m256i idx = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i step = _mm256_set1_epi32(8);
  for (int t = 0; t < nc; t += 8) {
    /* masked loads: the lanes past the range are neither read nor kept */
    const __mmask8 live =
        nc - t >= 8 ? (__mmask8)0xFF : (__mmask8)((1u << (nc - t)) - 1u);
    const __m512d dx =
        _mm512_sub_pd(X, _mm512_maskz_loadu_pd(live, x + j0 + t));
    const __m512d dy =
        _mm512_sub_pd(Y, _mm512_maskz_loadu_pd(live, y + j0 + t));
    const __m512d dz =
        _mm512_sub_pd(Z, _mm512_maskz_loadu_pd(live, z + j0 + t));
    const __m512d d2 =
        _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
    const __mmask8 in = _mm512_mask_cmp_pd_mask(
        _mm512_mask_cmp_pd_mask(live, d2, HI, _CMP_LT_OQ), d2, LO, _CMP_GT_OQ);
    /* compress in registers and store whole vectors (the arrays have
     * room for 8 past the last hit): faster than compress-to-memory */
    _mm256_storeu_si256((__m256i *)(off + nh),
                        _mm256_maskz_compress_epi32(in, idx));
    _mm512_storeu_pd(r2 + nh, _mm512_maskz_compress_pd(in, d2));
    nh += __builtin_popcount((unsigned)in);
    idx = _mm256_add_epi32(idx, step);
  }
  return nh;
#else
  return sd_near_filter_scalar(x, y, z, xi, yi, zi, r2max, r2min, j0, nc, off,
                               r2);
#endif
}

#endif

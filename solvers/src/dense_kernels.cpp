#include "dense_kernels.h"

#include <algorithm>
#include <cmath>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace stoft::solvers::detail {
namespace {

constexpr double kLargestFinite = 1.7976931348623157e308;

// The bodies are always inlined, so that each wrapper below compiles them for its own target
// (a call would run the baseline build of the body from the AVX2 wrapper).

// Column j (rows j..n) loses L(j,k) L(j:n,k) for k in [from, j), then takes its pivot.
[[gnu::always_inline]] inline bool finish_column(double* a, int ld, int n, int j, int from) {
  double* __restrict cj = a + static_cast<long>(j) * ld;
  for (int k = from; k < j; ++k) {
    const double* __restrict ck = a + static_cast<long>(k) * ld;
    const double l = ck[j];
#pragma omp simd
    for (int i = j; i < n; ++i) cj[i] -= l * ck[i];
  }
  const double pivot = cj[j];
  if (!(pivot > 0.0) || !std::isfinite(pivot)) return false;
  const double d = std::sqrt(pivot);
  cj[j] = d;
  const double inverse = 1.0 / d;
#pragma omp simd
  for (int i = j + 1; i < n; ++i) cj[i] *= inverse;
  return true;
}

// Left-looking in blocks of four columns: the block [j0, j0 + 4) first loses the contributions
// of all columns k < j0, four at a time, so that one pass over the rows loads each of the four
// source entries once for sixteen multiply-adds (the block's rows above its own diagonal take
// values too; nothing reads the strict upper triangle); then the block's own columns are
// finished one by one.
[[gnu::always_inline]] inline bool cholesky_body(double* a, int ld, int n) {
  int j0 = 0;
  for (; j0 + 4 <= n; j0 += 4) {
    double* __restrict t0 = a + static_cast<long>(j0) * ld;
    double* __restrict t1 = t0 + ld;
    double* __restrict t2 = t1 + ld;
    double* __restrict t3 = t2 + ld;
    for (int k = 0; k < j0; k += 4) {
      const double* __restrict c0 = a + static_cast<long>(k) * ld;
      const double* __restrict c1 = c0 + ld;
      const double* __restrict c2 = c1 + ld;
      const double* __restrict c3 = c2 + ld;
      // l<t><c> = L(j0 + t, k + c)
      const double l00 = c0[j0], l01 = c1[j0], l02 = c2[j0], l03 = c3[j0];
      const double l10 = c0[j0 + 1], l11 = c1[j0 + 1], l12 = c2[j0 + 1], l13 = c3[j0 + 1];
      const double l20 = c0[j0 + 2], l21 = c1[j0 + 2], l22 = c2[j0 + 2], l23 = c3[j0 + 2];
      const double l30 = c0[j0 + 3], l31 = c1[j0 + 3], l32 = c2[j0 + 3], l33 = c3[j0 + 3];
#pragma omp simd
      for (int i = j0; i < n; ++i) {
        const double x0 = c0[i], x1 = c1[i], x2 = c2[i], x3 = c3[i];
        t0[i] -= l00 * x0 + l01 * x1 + l02 * x2 + l03 * x3;
        t1[i] -= l10 * x0 + l11 * x1 + l12 * x2 + l13 * x3;
        t2[i] -= l20 * x0 + l21 * x1 + l22 * x2 + l23 * x3;
        t3[i] -= l30 * x0 + l31 * x1 + l32 * x2 + l33 * x3;
      }
    }
    for (int t = 0; t < 4; ++t) {
      if (!finish_column(a, ld, n, j0 + t, j0)) return false;
    }
  }
  for (int j = j0; j < n; ++j) {
    if (!finish_column(a, ld, n, j, 0)) return false;
  }
  return true;
}

// Forward substitution in blocks of four columns: the block's 4 x 4 triangle is solved, then
// the rows below lose all four columns in one pass (v is loaded and stored once per block,
// not once per column).
[[gnu::always_inline]] inline void forward_body(const double* l, int ld, int n, int first, double* v) {
  int j = first;
  for (; j + 4 <= n; j += 4) {
    const double* __restrict c0 = l + static_cast<long>(j) * ld;
    const double* __restrict c1 = c0 + ld;
    const double* __restrict c2 = c1 + ld;
    const double* __restrict c3 = c2 + ld;
    const double v0 = v[j] / c0[j];
    const double v1 = (v[j + 1] - c0[j + 1] * v0) / c1[j + 1];
    const double v2 = (v[j + 2] - c0[j + 2] * v0 - c1[j + 2] * v1) / c2[j + 2];
    const double v3 = (v[j + 3] - c0[j + 3] * v0 - c1[j + 3] * v1 - c2[j + 3] * v2) / c3[j + 3];
    v[j] = v0;
    v[j + 1] = v1;
    v[j + 2] = v2;
    v[j + 3] = v3;
    if (v0 == 0.0 && v1 == 0.0 && v2 == 0.0 && v3 == 0.0) continue;
    double* __restrict below = v;
#pragma omp simd
    for (int i = j + 4; i < n; ++i) below[i] -= v0 * c0[i] + v1 * c1[i] + v2 * c2[i] + v3 * c3[i];
  }
  for (; j < n; ++j) {
    const double* __restrict cj = l + static_cast<long>(j) * ld;
    const double vj = v[j] / cj[j];
    v[j] = vj;
    double* __restrict below = v;
#pragma omp simd
    for (int i = j + 1; i < n; ++i) below[i] -= vj * cj[i];
  }
}

// Back substitution with L' = U: v_j = (v_j - L(j+1:n, j) . v(j+1:n)) / L(j,j), a dot product
// down column j. From the bottom in blocks of four columns: the four dot products over the rows
// below the block run as independent accumulators (one would wait on its own adds), then the
// block's 4 x 4 triangle is solved.
[[gnu::always_inline]] inline void backward_body(const double* l, int ld, int n, double* v) {
  int j0 = n;
  for (int j = n - 1; j >= n - n % 4; --j) {
    const double* __restrict cj = l + static_cast<long>(j) * ld;
    double sum = 0.0;
    for (int i = j + 1; i < n; ++i) sum += cj[i] * v[i];
    v[j] = (v[j] - sum) / cj[j];
    j0 = j;
  }
  for (j0 -= 4; j0 >= 0; j0 -= 4) {
    const double* __restrict c0 = l + static_cast<long>(j0) * ld;
    const double* __restrict c1 = c0 + ld;
    const double* __restrict c2 = c1 + ld;
    const double* __restrict c3 = c2 + ld;
    const double* __restrict after = v;
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
#pragma omp simd reduction(+ : s0, s1, s2, s3)
    for (int i = j0 + 4; i < n; ++i) {
      const double x = after[i];
      s0 += c0[i] * x;
      s1 += c1[i] * x;
      s2 += c2[i] * x;
      s3 += c3[i] * x;
    }
    const double v3 = (v[j0 + 3] - s3) / c3[j0 + 3];
    const double v2 = (v[j0 + 2] - s2 - c2[j0 + 3] * v3) / c2[j0 + 2];
    const double v1 = (v[j0 + 1] - s1 - c1[j0 + 2] * v2 - c1[j0 + 3] * v3) / c1[j0 + 1];
    const double v0 = (v[j0] - s0 - c0[j0 + 1] * v1 - c0[j0 + 2] * v2 - c0[j0 + 3] * v3) / c0[j0];
    v[j0] = v0;
    v[j0 + 1] = v1;
    v[j0 + 2] = v2;
    v[j0 + 3] = v3;
  }
}

// An infinite a or b makes the difference infinite or NaN, which the finite cap refuses.
[[gnu::always_inline]] inline bool symmetric_pair(double a, double b, double tolerance) {
  return std::abs(a - b) <=
         std::min(tolerance * std::max({1.0, std::abs(a), std::abs(b)}), kLargestFinite);
}

// 0 * v is 0 for a finite v and NaN otherwise: the sum is 0 exactly when all are finite.
[[gnu::always_inline]] inline bool all_finite_body(const double* a, int ld, int rows, int cols) {
  double sum = 0.0;
  for (int j = 0; j < cols; ++j) {
    const double* __restrict c = a + static_cast<long>(j) * ld;
#pragma omp simd reduction(+ : sum)
    for (int i = 0; i < rows; ++i) sum += 0.0 * c[i];
  }
  return sum == 0.0;
}
bool all_finite_portable(const double* a, int ld, int rows, int cols) {
  return all_finite_body(a, ld, rows, cols);
}

bool symmetric_portable(const double* h, int ld, int n, double tolerance) {
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i <= j; ++i) {
      if (!symmetric_pair(h[i + static_cast<long>(j) * ld], h[j + static_cast<long>(i) * ld],
                          tolerance)) {
        return false;
      }
    }
  }
  return true;
}

bool cholesky_portable(double* a, int ld, int n) { return cholesky_body(a, ld, n); }
void forward_portable(const double* l, int ld, int n, int first, double* v) {
  forward_body(l, ld, n, first, v);
}
void backward_portable(const double* l, int ld, int n, double* v) { backward_body(l, ld, n, v); }

#if defined(__x86_64__) && defined(__GNUC__)
#define STOFT_HAVE_AVX2_QP_KERNELS 1
// t[i..i+4) -= v
[[gnu::target("avx2,fma"), gnu::always_inline]] inline void subtract(double* t, int i, __m256d v) {
  _mm256_storeu_pd(t + i, _mm256_sub_pd(_mm256_loadu_pd(t + i), v));
}

// cholesky_body's order, with the block's update held in registers: for eight rows at a time the
// four target columns accumulate L(i, k) L(j0 + t, k) over every k < j0 (eight accumulators,
// enough independent chains to keep both FMA units busy; two row loads and four broadcasts per
// eight FMAs), and the block is read and written once instead of once per four k.
[[gnu::target("avx2,fma")]] bool cholesky_avx2(double* a, int ld, int n) {
  int j0 = 0;
  for (; j0 + 4 <= n; j0 += 4) {
    double* t0 = a + static_cast<long>(j0) * ld;
    double* t1 = t0 + ld;
    double* t2 = t1 + ld;
    double* t3 = t2 + ld;
    int i = j0;
    for (; i + 8 <= n; i += 8) {
      __m256d s00 = _mm256_setzero_pd(), s01 = s00, s10 = s00, s11 = s00;
      __m256d s20 = s00, s21 = s00, s30 = s00, s31 = s00;
      for (int k = 0; k < j0; ++k) {
        const double* ck = a + static_cast<long>(k) * ld;
        const __m256d x0 = _mm256_loadu_pd(ck + i);
        const __m256d x1 = _mm256_loadu_pd(ck + i + 4);
        __m256d l = _mm256_broadcast_sd(ck + j0);
        s00 = _mm256_fmadd_pd(l, x0, s00);
        s01 = _mm256_fmadd_pd(l, x1, s01);
        l = _mm256_broadcast_sd(ck + j0 + 1);
        s10 = _mm256_fmadd_pd(l, x0, s10);
        s11 = _mm256_fmadd_pd(l, x1, s11);
        l = _mm256_broadcast_sd(ck + j0 + 2);
        s20 = _mm256_fmadd_pd(l, x0, s20);
        s21 = _mm256_fmadd_pd(l, x1, s21);
        l = _mm256_broadcast_sd(ck + j0 + 3);
        s30 = _mm256_fmadd_pd(l, x0, s30);
        s31 = _mm256_fmadd_pd(l, x1, s31);
      }
      subtract(t0, i, s00);
      subtract(t0, i + 4, s01);
      subtract(t1, i, s10);
      subtract(t1, i + 4, s11);
      subtract(t2, i, s20);
      subtract(t2, i + 4, s21);
      subtract(t3, i, s30);
      subtract(t3, i + 4, s31);
    }
    for (; i + 4 <= n; i += 4) {
      __m256d s0 = _mm256_setzero_pd(), s1 = s0, s2 = s0, s3 = s0;
      for (int k = 0; k < j0; ++k) {
        const double* ck = a + static_cast<long>(k) * ld;
        const __m256d x = _mm256_loadu_pd(ck + i);
        s0 = _mm256_fmadd_pd(_mm256_broadcast_sd(ck + j0), x, s0);
        s1 = _mm256_fmadd_pd(_mm256_broadcast_sd(ck + j0 + 1), x, s1);
        s2 = _mm256_fmadd_pd(_mm256_broadcast_sd(ck + j0 + 2), x, s2);
        s3 = _mm256_fmadd_pd(_mm256_broadcast_sd(ck + j0 + 3), x, s3);
      }
      subtract(t0, i, s0);
      subtract(t1, i, s1);
      subtract(t2, i, s2);
      subtract(t3, i, s3);
    }
    for (; i < n; ++i) {
      double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
      for (int k = 0; k < j0; ++k) {
        const double* ck = a + static_cast<long>(k) * ld;
        s0 += ck[j0] * ck[i];
        s1 += ck[j0 + 1] * ck[i];
        s2 += ck[j0 + 2] * ck[i];
        s3 += ck[j0 + 3] * ck[i];
      }
      t0[i] -= s0;
      t1[i] -= s1;
      t2[i] -= s2;
      t3[i] -= s3;
    }
    for (int t = 0; t < 4; ++t) {
      if (!finish_column(a, ld, n, j0 + t, j0)) return false;
    }
  }
  for (int j = j0; j < n; ++j) {
    if (!finish_column(a, ld, n, j, 0)) return false;
  }
  return true;
}
[[gnu::target("avx2,fma")]] void forward_avx2(const double* l, int ld, int n, int first,
                                              double* v) {
  forward_body(l, ld, n, first, v);
}
// 4 x 4 tiles: the tile above the diagonal against the transpose of its mirror (four
// unpack/permute pairs), so both are read as contiguous column segments.
[[gnu::target("avx2")]] bool symmetric_avx2(const double* h, int ld, int n, double tolerance) {
  const int tiled = n - n % 4;
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d tol = _mm256_set1_pd(tolerance);
  const __m256d largest = _mm256_set1_pd(kLargestFinite);
  __m256d bad = _mm256_setzero_pd();
  for (int j = 0; j < tiled; j += 4) {
    for (int i = 0; i <= j; i += 4) {
      const double* upper = h + i + static_cast<long>(j) * ld;  // rows i.., columns j..
      const double* lower = h + j + static_cast<long>(i) * ld;  // rows j.., columns i..
      const __m256d b0 = _mm256_loadu_pd(lower);
      const __m256d b1 = _mm256_loadu_pd(lower + ld);
      const __m256d b2 = _mm256_loadu_pd(lower + 2L * ld);
      const __m256d b3 = _mm256_loadu_pd(lower + 3L * ld);
      const __m256d t0 = _mm256_unpacklo_pd(b0, b1);
      const __m256d t1 = _mm256_unpackhi_pd(b0, b1);
      const __m256d t2 = _mm256_unpacklo_pd(b2, b3);
      const __m256d t3 = _mm256_unpackhi_pd(b2, b3);
      const __m256d mirror[4] = {_mm256_permute2f128_pd(t0, t2, 0x20),
                                 _mm256_permute2f128_pd(t1, t3, 0x20),
                                 _mm256_permute2f128_pd(t0, t2, 0x31),
                                 _mm256_permute2f128_pd(t1, t3, 0x31)};
      for (int c = 0; c < 4; ++c) {
        const __m256d a = _mm256_loadu_pd(upper + static_cast<long>(c) * ld);
        const __m256d abs_a = _mm256_andnot_pd(sign, a);
        const __m256d abs_b = _mm256_andnot_pd(sign, mirror[c]);
        const __m256d scale = _mm256_max_pd(one, _mm256_max_pd(abs_a, abs_b));
        const __m256d diff = _mm256_andnot_pd(sign, _mm256_sub_pd(a, mirror[c]));
        // Not (diff <= tol scale), so that a NaN counts as asymmetric; the cap refuses an
        // infinite difference (an infinite entry).
        const __m256d limit = _mm256_min_pd(_mm256_mul_pd(tol, scale), largest);
        bad = _mm256_or_pd(bad, _mm256_cmp_pd(diff, limit, _CMP_NLE_UQ));
      }
    }
  }
  if (_mm256_movemask_pd(bad) != 0) return false;
  for (int j = tiled; j < n; ++j) {
    for (int i = 0; i <= j; ++i) {
      if (!symmetric_pair(h[i + static_cast<long>(j) * ld], h[j + static_cast<long>(i) * ld],
                          tolerance)) {
        return false;
      }
    }
  }
  return true;
}
[[gnu::target("avx2,fma")]] bool all_finite_avx2(const double* a, int ld, int rows, int cols) {
  return all_finite_body(a, ld, rows, cols);
}
[[gnu::target("avx2,fma")]] void backward_avx2(const double* l, int ld, int n, double* v) {
  backward_body(l, ld, n, v);
}
#endif

}  // namespace

const DenseKernels& dense_kernels() {
  static const DenseKernels portable{"baseline", &cholesky_portable, &forward_portable,
                                     &backward_portable, &symmetric_portable,
                                     &all_finite_portable};
#ifdef STOFT_HAVE_AVX2_QP_KERNELS
  static const DenseKernels avx2{"avx2-fma", &cholesky_avx2, &forward_avx2, &backward_avx2,
                                 &symmetric_avx2, &all_finite_avx2};
  static const bool supported = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return supported ? avx2 : portable;
#else
  return portable;
#endif
}

}  // namespace stoft::solvers::detail

#include "dense_kernels.h"

#include <algorithm>
#include <cmath>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace stoft::solvers::detail {
namespace {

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

// Column-oriented forward substitution: v_j fixed, then subtracted from the rows below.
[[gnu::always_inline]] inline void forward_body(const double* l, int ld, int n, int first, double* v) {
  for (int j = first; j < n; ++j) {
    const double* __restrict cj = l + static_cast<long>(j) * ld;
    const double vj = v[j] / cj[j];
    v[j] = vj;
    if (vj == 0.0) continue;
    double* __restrict below = v;
#pragma omp simd
    for (int i = j + 1; i < n; ++i) below[i] -= vj * cj[i];
  }
}

// Back substitution with L' = U: v_j = (v_j - L(j+1:n, j) . v(j+1:n)) / L(j,j), a dot product
// down column j.
[[gnu::always_inline]] inline void backward_body(const double* l, int ld, int n, double* v) {
  for (int j = n - 1; j >= 0; --j) {
    const double* __restrict cj = l + static_cast<long>(j) * ld;
    const double* __restrict after = v;
    double sum = 0.0;
#pragma omp simd reduction(+ : sum)
    for (int i = j + 1; i < n; ++i) sum += cj[i] * after[i];
    v[j] = (v[j] - sum) / cj[j];
  }
}

[[gnu::always_inline]] inline bool symmetric_pair(double a, double b, double tolerance) {
  return std::abs(a - b) <= tolerance * std::max({1.0, std::abs(a), std::abs(b)});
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
    for (int i = 0; i < j; ++i) {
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
[[gnu::target("avx2,fma")]] bool cholesky_avx2(double* a, int ld, int n) {
  return cholesky_body(a, ld, n);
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
        // Not (diff <= tol scale), so that a NaN counts as asymmetric.
        bad = _mm256_or_pd(bad, _mm256_cmp_pd(diff, _mm256_mul_pd(tol, scale), _CMP_NLE_UQ));
      }
    }
  }
  if (_mm256_movemask_pd(bad) != 0) return false;
  for (int j = tiled; j < n; ++j) {
    for (int i = 0; i < j; ++i) {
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

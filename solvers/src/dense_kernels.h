#pragma once
// Private to the solvers target: the dense Cholesky and triangular-solve kernels of the in-tree
// QP (qp_range_space.cpp), built for the baseline x86-64 target and for AVX2 with FMA in the
// same file and picked once at run time by what the CPU supports (the Cholesky is n^3/3 flops,
// and the baseline target's SSE2 does two per instruction where AVX2's FMA does eight). The two
// builds round differently (FMA rounds once), so a solve's last bits depend on the CPU.
//
// Matrices are column-major with leading dimension ld; the factor and the solves read or write
// only the lower triangle.

namespace stoft::solvers::detail {

struct DenseKernels {
  const char* isa;  // "baseline" or "avx2-fma"
  // L L' = A in place (A's lower triangle in, L out). False when a pivot is not positive and
  // finite (A not positive definite).
  bool (*cholesky)(double* a, int ld, int n);
  // v <- L^-1 v, where v[0..first) is zero (and stays zero).
  void (*forward)(const double* l, int ld, int n, int first, double* v);
  // v <- L^-T v.
  void (*backward)(const double* l, int ld, int n, double* v);
  // Every entry finite and |H_ij - H_ji| <= tolerance max(1, |H_ij|, |H_ji|) for all i, j
  // (H n x n, read whole): one pass for both of QpProblem::validate's tests on H.
  bool (*symmetric)(const double* h, int ld, int n, double tolerance);
  // Every entry of the rows x cols matrix finite.
  bool (*all_finite)(const double* a, int ld, int rows, int cols);
};

const DenseKernels& dense_kernels();

}  // namespace stoft::solvers::detail

#include "sample_kernels.h"

#include <cmath>
#include <limits>
#include <optional>
#include <string_view>

// The loops are `omp simd` loops (this file is built with -fopenmp-simd; no OpenMP runtime is
// linked). Each body is written once, as an always-inline function that the portable and the
// AVX2 entry points inline, so the compiler vectorizes it once per instruction set. The bodies
// use plain doubles only: no Eigen type crosses into the AVX2 code, whose alignment and packet
// types would differ from the rest of the program's.
namespace stoft::planners {
namespace detail {
namespace {

[[gnu::always_inline]] inline SampleBox sample_body(const PieceScreenInput& in,
                                                    const SampleArrays& out) {
  const int count = in.count;
  const double step = in.step;
  double* P = out.p;
  double* V = out.v;
  double* A = out.a;
  {
    // One pass for the three coordinates (their coefficients stay in registers).
    const double* c = in.c.data();
    const double x0 = c[0], x1 = c[1], x2 = c[2], x3 = c[3], x4 = c[4], x5 = c[5];
    const double y0 = c[6], y1 = c[7], y2 = c[8], y3 = c[9], y4 = c[10], y5 = c[11];
    const double z0 = c[12], z1 = c[13], z2 = c[14], z3 = c[15], z4 = c[16], z5 = c[17];
#pragma omp simd
    for (int j = 0; j < count; ++j) {
      const double t = j * step;
      P[j] = x0 + t * (x1 + t * (x2 + t * (x3 + t * (x4 + t * x5))));
      V[j] = x1 + t * (2.0 * x2 + t * (3.0 * x3 + t * (4.0 * x4 + t * (5.0 * x5))));
      A[j] = 2.0 * x2 + t * (6.0 * x3 + t * (12.0 * x4 + t * (20.0 * x5)));
      P[count + j] = y0 + t * (y1 + t * (y2 + t * (y3 + t * (y4 + t * y5))));
      V[count + j] = y1 + t * (2.0 * y2 + t * (3.0 * y3 + t * (4.0 * y4 + t * (5.0 * y5))));
      A[count + j] = 2.0 * y2 + t * (6.0 * y3 + t * (12.0 * y4 + t * (20.0 * y5)));
      P[2 * count + j] = z0 + t * (z1 + t * (z2 + t * (z3 + t * (z4 + t * z5))));
      V[2 * count + j] = z1 + t * (2.0 * z2 + t * (3.0 * z3 + t * (4.0 * z4 + t * (5.0 * z5))));
      A[2 * count + j] = 2.0 * z2 + t * (6.0 * z3 + t * (12.0 * z4 + t * (20.0 * z5)));
    }
  }
  const double hx = in.hip[0], hy = in.hip[1], hz = in.hip[2];
  const double v_limit = in.v_limit, a_limit = in.a_limit, w_limit = in.w_limit,
               z_limit = in.z_limit, half_step = in.half_step, sag = in.sag;
  double* V2 = out.v2;
  double* A2 = out.a2;
  double* W2 = out.w2;
  double* flagged = out.flagged;
  // The bounding box and the largest |v|^2 are reduced in the same pass (std::min and std::max
  // spelled out: GCC 12 vectorizes only that form).
  double lx = P[0], ly = P[count], lz = P[2 * count], ux = lx, uy = ly, uz = lz, v2_max = 0.0;
#pragma omp simd reduction(min : lx, ly, lz) reduction(max : ux, uy, uz, v2_max)
  for (int j = 0; j < count; ++j) {
    const double v2 =
        V[j] * V[j] + V[count + j] * V[count + j] + V[2 * count + j] * V[2 * count + j];
    const double a2 =
        A[j] * A[j] + A[count + j] * A[count + j] + A[2 * count + j] * A[2 * count + j];
    const double dx = P[j] - hx, dy = P[count + j] - hy, dz = P[2 * count + j] - hz;
    const double w2 = dx * dx + dy * dy + dz * dz;
    V2[j] = v2;
    A2[j] = a2;
    W2[j] = w2;
    // A lower bound on the sample's floor dip (see floor_dip) over its whole window.
    const double az = A[2 * count + j];
    const double z_low = P[2 * count + j] - std::fabs(V[2 * count + j]) * half_step +
                         (az < 0.0 ? az : 0.0) * sag;
    // A sum of selects, not an `or` of the comparisons: GCC 12 vectorizes only this form
    // (likewise the ternary above instead of std::min, and std::fabs instead of std::abs).
    flagged[j] = (v2 > v_limit ? 1.0 : 0.0) + (a2 > a_limit ? 1.0 : 0.0) +
                 (w2 > w_limit ? 1.0 : 0.0) + (z_low < z_limit ? 1.0 : 0.0);
    const double px = P[j], py = P[count + j], pz = P[2 * count + j];
    lx = px < lx ? px : lx;
    ly = py < ly ? py : ly;
    lz = pz < lz ? pz : lz;
    ux = px > ux ? px : ux;
    uy = py > uy ? py : uy;
    uz = pz > uz ? pz : uz;
    v2_max = v2 > v2_max ? v2 : v2_max;
  }
  SampleBox box;
  box.lo = {lx, ly, lz};
  box.hi = {ux, uy, uz};
  box.v2_max = v2_max;
  return box;
}

// along[j]: the core segment's parameter nearest to sample j, clamped to [0, 1].
[[gnu::always_inline]] inline void clamp_along_body(const CapsuleScreenInput& in,
                                                    const SampleArrays& io) {
  const int count = in.count;
  const double* P = io.p;
  double* along = io.along;
  const double ax = in.a[0], ay = in.a[1], az = in.a[2];
  const double ux = in.axis[0], uy = in.axis[1], uz = in.axis[2];
  const double inv_length2 = in.inv_length2;
  // A pass of its own, because GCC 12 vectorizes a clamp (std::clamp spelled out) only when
  // its result goes straight to memory.
#pragma omp simd
  for (int j = 0; j < count; ++j) {
    const double px = P[j] - ax, py = P[count + j] - ay, pz = P[2 * count + j] - az;
    double u = (px * ux + py * uy + pz * uz) * inv_length2;
    u = u < 0.0 ? 0.0 : u;
    u = u > 1.0 ? 1.0 : u;
    along[j] = u;
  }
}

[[gnu::always_inline]] inline void flag_capsule_body(const CapsuleScreenInput& in,
                                                     const SampleArrays& io) {
  clamp_along_body(in, io);
  const int count = in.count;
  const double* P = io.p;
  const double* V2 = io.v2;
  const double* along = io.along;
  double* flagged = io.flagged;
  const double ax = in.a[0], ay = in.a[1], az = in.a[2];
  const double ux = in.axis[0], uy = in.axis[1], uz = in.axis[2];
  const double base = in.base, chord_per_v2 = in.chord_per_v2;
#pragma omp simd
  for (int j = 0; j < count; ++j) {
    const double px = P[j] - ax, py = P[count + j] - ay, pz = P[2 * count + j] - az;
    const double ox = px - along[j] * ux, oy = py - along[j] * uy, oz = pz - along[j] * uz;
    const double reach = base + V2[j] * chord_per_v2;
    flagged[j] = flagged[j] + static_cast<double>(ox * ox + oy * oy + oz * oz < reach * reach);
  }
}

[[gnu::always_inline]] inline double nearest_capsule2_body(const CapsuleScreenInput& in,
                                                           const SampleArrays& io) {
  clamp_along_body(in, io);
  const int count = in.count;
  const double* P = io.p;
  const double* along = io.along;
  const double ax = in.a[0], ay = in.a[1], az = in.a[2];
  const double ux = in.axis[0], uy = in.axis[1], uz = in.axis[2];
  double nearest2 = std::numeric_limits<double>::infinity();
#pragma omp simd reduction(min : nearest2)
  for (int j = 0; j < count; ++j) {
    const double px = P[j] - ax, py = P[count + j] - ay, pz = P[2 * count + j] - az;
    const double ox = px - along[j] * ux, oy = py - along[j] * uy, oz = pz - along[j] * uz;
    const double off2 = ox * ox + oy * oy + oz * oz;
    nearest2 = off2 < nearest2 ? off2 : nearest2;
  }
  return nearest2;
}

SampleBox sample_portable(const PieceScreenInput& in, const SampleArrays& out) {
  return sample_body(in, out);
}
void flag_capsule_portable(const CapsuleScreenInput& in, const SampleArrays& io) {
  flag_capsule_body(in, io);
}
double nearest_capsule2_portable(const CapsuleScreenInput& in, const SampleArrays& io) {
  return nearest_capsule2_body(in, io);
}

#if defined(__x86_64__) && defined(__GNUC__)
#define STOFT_HAVE_AVX2_KERNELS 1
// AVX2 without FMA: a fused multiply-add rounds once where the portable build rounds twice.
[[gnu::target("avx2,no-fma")]] SampleBox sample_avx2(const PieceScreenInput& in,
                                                      const SampleArrays& out) {
  return sample_body(in, out);
}
[[gnu::target("avx2,no-fma")]] void flag_capsule_avx2(const CapsuleScreenInput& in,
                                                      const SampleArrays& io) {
  flag_capsule_body(in, io);
}
[[gnu::target("avx2,no-fma")]] double nearest_capsule2_avx2(const CapsuleScreenInput& in,
                                                            const SampleArrays& io) {
  return nearest_capsule2_body(in, io);
}
#endif

}  // namespace

const SampleKernels& portable_sample_kernels() {
  static const SampleKernels kernels{"baseline", &sample_portable, &flag_capsule_portable,
                                     &nearest_capsule2_portable};
  return kernels;
}

const SampleKernels* avx2_sample_kernels() {
#ifdef STOFT_HAVE_AVX2_KERNELS
  static const SampleKernels kernels{"avx2", &sample_avx2, &flag_capsule_avx2,
                                     &nearest_capsule2_avx2};
  static const bool supported = __builtin_cpu_supports("avx2");
  return supported ? &kernels : nullptr;
#else
  return nullptr;
#endif
}

const SampleKernels& sample_kernels(VectorUnit unit) {
  const SampleKernels* avx2 = avx2_sample_kernels();
  return resolve(unit) == VectorUnit::avx2 && avx2 != nullptr ? *avx2 : portable_sample_kernels();
}

}  // namespace detail

std::string_view to_string(VectorUnit unit) {
  switch (unit) {
    case VectorUnit::automatic: return "automatic";
    case VectorUnit::baseline: return "baseline";
    case VectorUnit::avx2: return "avx2";
  }
  return "unknown";
}

std::optional<VectorUnit> parse_vector_unit(std::string_view name) {
  for (VectorUnit u : {VectorUnit::automatic, VectorUnit::baseline, VectorUnit::avx2}) {
    if (name == to_string(u)) return u;
  }
  return std::nullopt;
}

bool vector_unit_available(VectorUnit unit) {
  return unit != VectorUnit::avx2 || detail::avx2_sample_kernels() != nullptr;
}

VectorUnit resolve(VectorUnit unit) {
  if (unit != VectorUnit::automatic) return unit;
  return detail::avx2_sample_kernels() != nullptr ? VectorUnit::avx2 : VectorUnit::baseline;
}

}  // namespace stoft::planners

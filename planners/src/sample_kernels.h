#pragma once
// The vectorized passes over one piece's samples, for the sampled penalties (SwingProblem::
// add_sampled_penalties) and the plan's dense check (check_trajectory): the samples' p, v and
// a, the screens that flag the samples worth a closer look, the per-capsule reach test and the
// nearest sample to a capsule. They work on plain arrays, so they can be built twice: for the
// baseline x86-64 vector unit (SSE2, two doubles per instruction) and for AVX2 (four), picked
// once at run time by what the CPU has.
//
// The two builds give bit-identical results, so a plan never depends on the machine that made
// it: every operation is element-wise IEEE arithmetic with the same rounding in either unit,
// multiply-adds are not fused (the AVX2 build leaves FMA off), and the only reductions are
// minima and maxima, whose result does not depend on their order. The tests compare the two
// bit for bit.
#include <array>
#include <string_view>

#include "stoft/planners/vector_unit.h"

namespace stoft::planners::detail {

// One piece's inputs: its quintic's coefficients and the screens' thresholds (squared where
// the screen compares squares). A threshold of +inf (-inf for the floor) turns its screen off.
struct PieceScreenInput {
  std::array<double, 18> c{};  // c[6 d + k]: coordinate d (x, y, z), power k of local time
  int count = 0;               // samples: t_j = j step, j = 0 .. count - 1
  double step = 0.0;
  double half_step = 0.0;  // a sample's floor window reaches this far each way
  double sag = 0.0;        // step^2 / 8
  std::array<double, 3> hip{};
  double v_limit = 0.0;  // |v|^2 above it flags a sample
  double a_limit = 0.0;  // |a|^2 above it flags a sample
  double w_limit = 0.0;  // |p - hip|^2 above it flags a sample
  double z_limit = 0.0;  // a lower bound on the floor dip below it flags a sample
};

// Per-sample arrays, each of `count` doubles (p, v and a hold three, coordinate after
// coordinate). flagged[j] is non-zero when sample j needs the exact penalties (it counts the
// screens that flagged it).
struct SampleArrays {
  double* p = nullptr;
  double* v = nullptr;
  double* a = nullptr;
  double* v2 = nullptr;  // |v|^2
  double* a2 = nullptr;  // |a|^2
  double* w2 = nullptr;  // |p - hip|^2
  double* flagged = nullptr;
  double* along = nullptr;  // scratch for the capsule test
};

// The arrays laid out one after the other in a buffer of kSampleBufferRows * count doubles.
inline constexpr int kSampleBufferRows = 14;
inline SampleArrays sample_arrays(double* buffer, int count) {
  SampleArrays s;
  s.p = buffer;
  s.v = s.p + 3 * count;
  s.a = s.v + 3 * count;
  s.v2 = s.a + 3 * count;
  s.a2 = s.v2 + count;
  s.w2 = s.a2 + count;
  s.flagged = s.w2 + count;
  s.along = s.flagged + count;
  return s;
}

// The samples' bounding box and their largest |v|^2.
struct SampleBox {
  std::array<double, 3> lo{}, hi{};
  double v2_max = 0.0;
};

// A capsule's core segment a + u axis (u in [0, 1]) and the reach base + |v|^2 chord_per_v2
// within which a sample is flagged.
struct CapsuleScreenInput {
  std::array<double, 3> a{}, axis{};
  double inv_length2 = 0.0;  // 1 / |axis|^2 (0 for a sphere)
  double base = 0.0;
  double chord_per_v2 = 0.0;
  int count = 0;
};

struct SampleKernels {
  std::string_view isa;  // "baseline" (the compiler's default target) or "avx2"
  // Fills p, v, a, v2, a2, w2 and flagged (the rate, workspace and floor screens).
  SampleBox (*sample)(const PieceScreenInput& in, const SampleArrays& out) = nullptr;
  // Adds 1 to flagged[j] where sample j is within the capsule's reach.
  void (*flag_capsule)(const CapsuleScreenInput& in, const SampleArrays& io) = nullptr;
  // The smallest squared distance of a sample to the capsule's core segment (base and
  // chord_per_v2 unused; overwrites along).
  double (*nearest_capsule2)(const CapsuleScreenInput& in, const SampleArrays& io) = nullptr;
};

const SampleKernels& portable_sample_kernels();
// nullptr where the CPU (or the compiler) has no AVX2.
const SampleKernels* avx2_sample_kernels();
// The kernels of `unit` (resolve(unit)); the portable ones when the unit is not available here
// (SwingSpec::validate refuses such a spec before any kernel runs).
const SampleKernels& sample_kernels(VectorUnit unit);

}  // namespace stoft::planners::detail

// The sampled penalties' vectorized kernels (planners/sample_kernels.h): the portable build
// against the definitions written out sample by sample, and the AVX2 build against the portable
// one, bit for bit (a plan must not depend on the CPU that made it).

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string_view>
#include <vector>

#include "sample_kernels.h"  // planners/src: an internal header
#include "common/random.h"

namespace stoft::planners::detail {
namespace {

using test::uniform;

// Buffers for `count` samples, laid out as SwingProblem lays them out.
struct Buffers {
  std::vector<double> data;
  SampleArrays arrays;
  explicit Buffers(int count)
      : data(static_cast<size_t>(kSampleBufferRows * count), -7.0),
        arrays(sample_arrays(data.data(), count)) {}
};

// A random piece: a quintic of foot-like size, a step, limits that flag some samples and not
// others, and now and then a screen turned off (its infinite threshold).
PieceScreenInput random_piece(std::mt19937_64& rng, int count) {
  PieceScreenInput in;
  for (double& c : in.c) c = uniform(rng, -3.0, 3.0);
  in.count = count;
  in.step = uniform(rng, 0.005, 0.08);
  in.half_step = 0.5 * in.step;
  in.sag = in.step * in.step / 8.0;
  in.hip = {uniform(rng, -0.3, 0.3), uniform(rng, -0.3, 0.3), uniform(rng, 0.3, 0.9)};
  const double inf = std::numeric_limits<double>::infinity();
  in.v_limit = rng() % 5 == 0 ? inf : uniform(rng, 0.0, 200.0);
  in.a_limit = rng() % 5 == 0 ? inf : uniform(rng, 0.0, 2000.0);
  in.w_limit = rng() % 5 == 0 ? inf : uniform(rng, 0.0, 40.0);
  in.z_limit = rng() % 5 == 0 ? -inf : uniform(rng, -6.0, 3.0);
  return in;
}

CapsuleScreenInput random_capsule(std::mt19937_64& rng, int count) {
  CapsuleScreenInput cap;
  for (double& a : cap.a) a = uniform(rng, -2.0, 2.0);
  for (double& u : cap.axis) u = uniform(rng, -1.0, 1.0);
  if (rng() % 6 == 0) cap.axis = {0.0, 0.0, 0.0};  // a sphere
  const double length2 =
      cap.axis[0] * cap.axis[0] + cap.axis[1] * cap.axis[1] + cap.axis[2] * cap.axis[2];
  cap.inv_length2 = length2 > 0.0 ? 1.0 / length2 : 0.0;
  cap.base = uniform(rng, 0.1, 2.5);
  cap.chord_per_v2 = uniform(rng, 0.0, 0.01);
  cap.count = count;
  return cap;
}

// The piece's samples written out one by one (powers of t, no Horner).
struct Reference {
  std::vector<std::array<double, 3>> p, v, a;
  std::vector<double> v2, a2, w2, z_low;
};

Reference reference(const PieceScreenInput& in) {
  Reference r;
  for (int j = 0; j < in.count; ++j) {
    const double t = j * in.step;
    std::array<double, 3> p{}, v{}, a{};
    for (size_t d = 0; d < 3; ++d) {
      const double* c = in.c.data() + 6 * d;
      for (int m = 0; m < 6; ++m) {
        p[d] += c[m] * std::pow(t, m);
        if (m >= 1) v[d] += m * c[m] * std::pow(t, m - 1);
        if (m >= 2) a[d] += m * (m - 1) * c[m] * std::pow(t, m - 2);
      }
    }
    r.p.push_back(p);
    r.v.push_back(v);
    r.a.push_back(a);
    r.v2.push_back(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    r.a2.push_back(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    r.w2.push_back(std::pow(p[0] - in.hip[0], 2) + std::pow(p[1] - in.hip[1], 2) +
                   std::pow(p[2] - in.hip[2], 2));
    // The floor screen's bound: the window's lowest point is at least this high.
    r.z_low.push_back(p[2] - std::abs(v[2]) * in.half_step + std::min(0.0, a[2]) * in.sag);
  }
  return r;
}

TEST(SampleKernels, PortableKernelsMatchTheSampleBySampleDefinitions) {
  std::mt19937_64 rng(20261217);
  const SampleKernels& k = portable_sample_kernels();
  const double inf = std::numeric_limits<double>::infinity();
  int flagged = 0, clear = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int count = 2 + static_cast<int>(rng() % 40);
    PieceScreenInput in = random_piece(rng, count);
    const Reference r = reference(in);
    // One screen alone, its threshold a hair (1e-7) to either side of one sample's value, so
    // that the slightest error in that sample's bound flips its flag; or all four screens at
    // random thresholds.
    const int mode = trial % 5;
    if (mode < 4) {
      const size_t s = rng() % static_cast<size_t>(count);
      const double side = rng() % 2 == 0 ? 1.0 : -1.0;
      auto at = [&](const std::vector<double>& q) {
        return q[s] + side * 1e-7 * (1.0 + std::abs(q[s]));
      };
      in.v_limit = mode == 0 ? at(r.v2) : inf;
      in.a_limit = mode == 1 ? at(r.a2) : inf;
      in.w_limit = mode == 2 ? at(r.w2) : inf;
      in.z_limit = mode == 3 ? at(r.z_low) : -inf;
    }
    Buffers b(count);
    const SampleBox box = k.sample(in, b.arrays);
    SampleBox want;
    want.lo = {inf, inf, inf};
    want.hi = {-inf, -inf, -inf};
    for (int j = 0; j < count; ++j) {
      const size_t u = static_cast<size_t>(j);
      for (int d = 0; d < 3; ++d) {
        const size_t e = static_cast<size_t>(d);
        const double scale = 1.0 + std::abs(r.p[u][e]) + std::abs(r.v[u][e]) + std::abs(r.a[u][e]);
        ASSERT_NEAR(b.arrays.p[d * count + j], r.p[u][e], 1e-12 * scale);
        ASSERT_NEAR(b.arrays.v[d * count + j], r.v[u][e], 1e-12 * scale);
        ASSERT_NEAR(b.arrays.a[d * count + j], r.a[u][e], 1e-12 * scale);
        want.lo[e] = std::min(want.lo[e], b.arrays.p[d * count + j]);
        want.hi[e] = std::max(want.hi[e], b.arrays.p[d * count + j]);
      }
      EXPECT_NEAR(b.arrays.v2[j], r.v2[u], 1e-11 * (1.0 + r.v2[u]));
      EXPECT_NEAR(b.arrays.a2[j], r.a2[u], 1e-11 * (1.0 + r.a2[u]));
      EXPECT_NEAR(b.arrays.w2[j], r.w2[u], 1e-11 * (1.0 + r.w2[u]));
      want.v2_max = std::max(want.v2_max, b.arrays.v2[j]);
      const bool expected = r.v2[u] > in.v_limit || r.a2[u] > in.a_limit ||
                            r.w2[u] > in.w_limit || r.z_low[u] < in.z_limit;
      // Exactly on a threshold the rounding of the two computations decides; skip those.
      const double eps = 1e-9;
      const bool near_threshold = std::abs(r.v2[u] - in.v_limit) < eps * (1 + r.v2[u]) ||
                                  std::abs(r.a2[u] - in.a_limit) < eps * (1 + r.a2[u]) ||
                                  std::abs(r.w2[u] - in.w_limit) < eps * (1 + r.w2[u]) ||
                                  std::abs(r.z_low[u] - in.z_limit) <
                                      eps * (1 + std::abs(r.z_low[u]));
      if (!near_threshold) {
        EXPECT_EQ(b.arrays.flagged[j] != 0.0, expected) << "trial " << trial << " sample " << j;
        (expected ? flagged : clear) += 1;
      }
    }
    for (size_t d = 0; d < 3; ++d) {
      EXPECT_EQ(box.lo[d], want.lo[d]);
      EXPECT_EQ(box.hi[d], want.hi[d]);
    }
    EXPECT_EQ(box.v2_max, want.v2_max);

    // The capsule test: flagged goes up by one exactly where the sample is within reach.
    const CapsuleScreenInput cap = random_capsule(rng, count);
    const std::vector<double> before(b.arrays.flagged, b.arrays.flagged + count);
    k.flag_capsule(cap, b.arrays);
    double nearest2 = std::numeric_limits<double>::infinity();
    for (int j = 0; j < count; ++j) {
      double ap[3], u = 0.0;
      for (int d = 0; d < 3; ++d) {
        ap[d] = b.arrays.p[d * count + j] - cap.a[static_cast<size_t>(d)];
        u += ap[d] * cap.axis[static_cast<size_t>(d)];
      }
      u = std::clamp(u * cap.inv_length2, 0.0, 1.0);
      double off2 = 0.0;
      for (int d = 0; d < 3; ++d) off2 += std::pow(ap[d] - u * cap.axis[static_cast<size_t>(d)], 2);
      nearest2 = std::min(nearest2, off2);
      const double reach = cap.base + b.arrays.v2[j] * cap.chord_per_v2;
      if (std::abs(off2 - reach * reach) < 1e-9 * (1 + off2)) continue;
      EXPECT_EQ(b.arrays.flagged[j] - before[static_cast<size_t>(j)],
                off2 < reach * reach ? 1.0 : 0.0)
          << "trial " << trial << " sample " << j;
    }
    // The nearest sample's squared distance to the core segment (what check_trajectory uses).
    EXPECT_NEAR(k.nearest_capsule2(cap, b.arrays), nearest2, 1e-12 * (1.0 + nearest2));
  }
  // The random pieces exercise both outcomes of the screens.
  EXPECT_GT(flagged, 2000);
  EXPECT_GT(clear, 2000);
}

TEST(SampleKernels, Avx2KernelsAreBitIdenticalToThePortableOnes) {
  const SampleKernels* avx2 = avx2_sample_kernels();
  if (avx2 == nullptr) GTEST_SKIP() << "this CPU has no AVX2";
  EXPECT_EQ(avx2->isa, "avx2");
  // The planner uses them on this CPU unless told otherwise.
  EXPECT_EQ(sample_kernels(VectorUnit::automatic).isa, "avx2");
  EXPECT_EQ(sample_kernels(VectorUnit::baseline).isa, "baseline");
  EXPECT_EQ(resolve(VectorUnit::automatic), VectorUnit::avx2);
  const SampleKernels& portable = portable_sample_kernels();
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 500; ++trial) {
    // Every remainder of the vector loops (counts 1 to 40), and the dense check's 101.
    const int count = trial % 50 == 49 ? 101 : 1 + trial % 40;
    const PieceScreenInput in = random_piece(rng, count);
    Buffers x(count), y(count);
    const SampleBox bx = portable.sample(in, x.arrays);
    const SampleBox by = avx2->sample(in, y.arrays);
    EXPECT_EQ(std::memcmp(&bx, &by, sizeof(SampleBox)), 0) << "trial " << trial;
    for (int c = 0; c < 3; ++c) {
      const CapsuleScreenInput cap = random_capsule(rng, count);
      portable.flag_capsule(cap, x.arrays);
      avx2->flag_capsule(cap, y.arrays);
      const double nx = portable.nearest_capsule2(cap, x.arrays);
      const double ny = avx2->nearest_capsule2(cap, y.arrays);
      EXPECT_EQ(std::memcmp(&nx, &ny, sizeof(double)), 0) << "trial " << trial;
    }
    ASSERT_EQ(std::memcmp(x.data.data(), y.data.data(), x.data.size() * sizeof(double)), 0)
        << "trial " << trial << ", count " << count;
  }
}

}  // namespace
}  // namespace stoft::planners::detail

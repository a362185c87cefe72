#include "stoft/runtime/loop_stats.h"

#include <algorithm>
#include <cmath>

namespace stoft::runtime {

namespace {
constexpr int kBins = 100000;  // 1 us each
}

Histogram::Histogram() : bins_(kBins, 0) {}

void Histogram::add(double us) {
  if (!(us >= 0.0)) us = 0.0;
  const long bin = std::min<long>(kBins - 1, std::lround(std::floor(us)));
  ++bins_[static_cast<size_t>(bin)];
  max_ = std::max(max_, us);
  ++count_;
}

TimingSummary Histogram::summary() const {
  TimingSummary s;
  s.count = count_;
  s.max = max_;
  if (count_ == 0) return s;
  // The smallest bin whose cumulative count reaches q of the samples (its upper edge).
  auto at = [this](double q) {
    const double need = std::ceil(q * static_cast<double>(count_));
    double sum = 0.0;
    for (int b = 0; b < kBins; ++b) {
      sum += bins_[static_cast<size_t>(b)];
      if (sum >= need) return std::min(max_, b + 1.0);
    }
    return max_;
  };
  s.p50 = at(0.5);
  s.p99 = at(0.99);
  s.p999 = at(0.999);
  return s;
}

}  // namespace stoft::runtime

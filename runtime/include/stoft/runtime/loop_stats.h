#pragma once
// Timing of a periodic loop: the period between consecutive wake-ups and the compute time of
// each tick, kept as 1-microsecond histograms (up to 100 ms; longer samples land in the last
// bin and in the exact maximum), so that percentiles cost no allocation after construction.
// An overrun is a tick that ended after the next deadline.

#include <cstdint>
#include <vector>

namespace stoft::runtime {

struct TimingSummary {
  double p50 = 0.0, p99 = 0.0, p999 = 0.0, max = 0.0;  // microseconds
  long count = 0;
};

class Histogram {
 public:
  Histogram();
  void add(double microseconds);
  TimingSummary summary() const;

 private:
  std::vector<std::uint32_t> bins_;
  double max_ = 0.0;
  long count_ = 0;
};

class LoopStats {
 public:
  void record(double period_us, double compute_us, bool overrun) {
    period_.add(period_us);
    compute_.add(compute_us);
    ++ticks_;
    if (overrun) ++overruns_;
  }
  void missed(long deadlines) { overruns_ += deadlines; missed_ += deadlines; }
  TimingSummary period() const { return period_.summary(); }
  TimingSummary compute() const { return compute_.summary(); }
  long ticks() const { return ticks_; }
  long overruns() const { return overruns_; }
  long missed_deadlines() const { return missed_; }

 private:
  Histogram period_, compute_;
  long ticks_ = 0, overruns_ = 0, missed_ = 0;
};

}  // namespace stoft::runtime

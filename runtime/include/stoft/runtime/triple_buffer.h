#pragma once
// A single-writer, single-reader triple buffer: the writer fills back() and publish()es it; the
// reader take()s the newest published value, if any came since its last take, and reads it at
// front(). Three slots rotate through one atomic index, so neither side ever waits for the
// other, no value is read while it is written, and nothing allocates after construction. A
// value published twice before a take is superseded (the reader sees only the newer one).

#include <array>
#include <atomic>

namespace stoft::runtime {

template <class T>
class TripleBuffer {
 public:
  // Writer side.
  T& back() { return slots_[back_]; }
  void publish() { back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & kIndex; }

  // Reader side: true when a value newer than front() was published; front() is then it.
  bool take() {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    return true;
  }
  const T& front() const { return slots_[front_]; }

 private:
  static constexpr unsigned kIndex = 3u, kFresh = 4u;
  std::array<T, 3> slots_{};
  std::atomic<unsigned> middle_{1u};
  unsigned back_ = 0u, front_ = 2u;
};

}  // namespace stoft::runtime

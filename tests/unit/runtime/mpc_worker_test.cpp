// The MPC off the tick: the triple buffer hands over whole values only, the newest one, without
// either side waiting; the worker solves the newest request and skips superseded ones.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "stoft/runtime/mpc_worker.h"
#include "stoft/runtime/triple_buffer.h"

namespace stoft::runtime {
namespace {

TEST(TripleBuffer, HandsOverTheNewestValueOnce) {
  TripleBuffer<int> b;
  EXPECT_FALSE(b.take());
  b.back() = 1;
  b.publish();
  b.back() = 2;
  b.publish();
  ASSERT_TRUE(b.take());
  EXPECT_EQ(b.front(), 2);  // 1 was superseded
  EXPECT_FALSE(b.take());
  EXPECT_EQ(b.front(), 2);
  b.back() = 3;
  b.publish();
  ASSERT_TRUE(b.take());
  EXPECT_EQ(b.front(), 3);
}

// A writer and a reader on two threads: every value read is whole (its fields agree) and the
// sequence never goes back.
TEST(TripleBuffer, ConcurrentReadsAreWholeAndInOrder) {
  struct Value {
    long seq = 0;
    std::array<long, 32> copies{};
  };
  TripleBuffer<Value> b;
  constexpr long kWrites = 200000;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (long i = 1; i <= kWrites; ++i) {
      Value& v = b.back();
      v.seq = i;
      v.copies.fill(i);
      b.publish();
    }
    done.store(true);
  });
  long last = 0, reads = 0, torn = 0, backwards = 0;
  for (;;) {
    const bool finished = done.load();  // read before the take: a value published before it is seen
    if (!b.take()) {
      if (finished) break;
      continue;
    }
    const Value& v = b.front();
    ++reads;
    for (long c : v.copies) torn += c != v.seq;
    backwards += v.seq <= last;
    last = v.seq;
  }
  writer.join();
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(backwards, 0);
  EXPECT_GT(reads, 0);
  EXPECT_EQ(last, kWrites);
}

// Answers with a vertical force equal to the request's x, after a solve longer than a tick.
class SlowPlanner final : public control::WrenchPlanner {
 public:
  bool plan(const control::WrenchRequest& request, control::WrenchResult* result) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
    result->wrench[0].setZero();
    result->wrench[0](2) = request.position.x();
    result->ok = request.position.x() >= 0.0;
    calls.fetch_add(1);
    return result->ok;
  }
  std::atomic<int> calls{0};
};

TEST(MpcWorker, SolvesTheNewestRequestAndNeverBlocksTheSubmitter) {
  SlowPlanner planner;
  MpcWorker worker(planner);
  std::string warning;
  ASSERT_TRUE(worker.start(0, &warning)) << warning;
  EXPECT_EQ(worker.take(), nullptr);
  control::WrenchRequest request;
  // Ten requests within about a solve: the first is taken at once, the rest collapse.
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 1; i <= 10; ++i) {
    request.position.x() = i;
    worker.submit(request, 0.001 * i);
  }
  const double submit_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(submit_s, 0.003);  // ten submits took less than one solve: they did not wait for it
  const MpcResult* last = nullptr;
  for (int wait = 0; wait < 400; ++wait) {
    if (const MpcResult* r = worker.take()) last = r;
    if (last && last->result.wrench[0](2) == 10.0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_NE(last, nullptr);
  EXPECT_EQ(last->result.wrench[0](2), 10.0);
  EXPECT_DOUBLE_EQ(last->request_time, 0.010);
  EXPECT_TRUE(last->result.ok);
  EXPECT_LE(planner.calls.load(), 3);  // the first, perhaps one in between, the newest

  request.position.x() = -1.0;  // a failed solve is handed over as not ok
  worker.submit(request, 0.5);
  const MpcResult* failed = nullptr;
  for (int wait = 0; wait < 400 && !failed; ++wait) {
    failed = worker.take();
    if (!failed) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_NE(failed, nullptr);
  EXPECT_FALSE(failed->result.ok);
  worker.stop();
  const MpcWorkerStats s = worker.stats();
  EXPECT_EQ(s.requests, 11);
  EXPECT_EQ(s.solves, planner.calls.load());
  EXPECT_EQ(s.failed, 1);
  EXPECT_GE(s.solve_us.p50, 3000.0);
}

}  // namespace
}  // namespace stoft::runtime

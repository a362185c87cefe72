#pragma once
// The stance-wrench MPC off the 1 kHz tick: the tick hands each request the controller prepares
// (ControllerOptions::external_mpc) to a thread of its own that solves it and hands the wrenches
// back, each way through a TripleBuffer, so the tick never waits on the solve and a solve
// longer than a tick costs the tick nothing. submit() wakes the thread through a semaphore
// (sem_post never blocks). A request that arrives while the thread is still solving supersedes
// any older one still waiting: the thread always solves from the newest state. Neither side
// allocates after start().

#include <semaphore.h>

#include <atomic>
#include <string>
#include <thread>

#include "stoft/control/wrench_planner.h"
#include "stoft/runtime/loop_stats.h"
#include "stoft/runtime/triple_buffer.h"

namespace stoft::runtime {

struct MpcRequest {
  control::WrenchRequest request;
  double time = 0.0;  // s, the tick's time when it was submitted
};

struct MpcResult {
  control::WrenchResult result;
  double request_time = 0.0;  // s, of the request it answers
};

struct MpcWorkerStats {
  long requests = 0, solves = 0, failed = 0;
  TimingSummary solve_us;  // wall time of plan() on the worker thread
};

class MpcWorker {
 public:
  // `planner` must outlive the worker and be used by nobody else while it runs.
  explicit MpcWorker(control::WrenchPlanner& planner);
  ~MpcWorker();
  MpcWorker(const MpcWorker&) = delete;
  MpcWorker& operator=(const MpcWorker&) = delete;

  // Starts the thread; with priority > 0 it asks for SCHED_FIFO at that priority (a warning in
  // *warning, and normal priority, when not permitted). False only when no thread could start.
  // `thread_init` (optional) runs first on the new thread (tests count its allocations).
  bool start(int priority, std::string* warning, void (*thread_init)() = nullptr);
  // Joins the thread (also done by the destructor).
  void stop();
  bool running() const { return thread_.joinable(); }

  // Tick side: never blocks, never allocates.
  void submit(const control::WrenchRequest& request, double time);
  // The newest result not yet taken, or null.
  const MpcResult* take();

  // Valid after stop().
  MpcWorkerStats stats() const;

 private:
  void loop();

  control::WrenchPlanner& planner_;
  TripleBuffer<MpcRequest> requests_;
  TripleBuffer<MpcResult> results_;
  sem_t wake_{};
  std::atomic<bool> stop_{false};
  std::thread thread_;
  long requests_submitted_ = 0;  // tick side
  long solves_ = 0, failed_ = 0;  // worker side
  Histogram solve_us_;
};

}  // namespace stoft::runtime

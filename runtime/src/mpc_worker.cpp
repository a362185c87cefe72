#include "stoft/runtime/mpc_worker.h"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <cerrno>
#include <cstring>

namespace stoft::runtime {
namespace {

double monotonic_now() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

MpcWorker::MpcWorker(control::WrenchPlanner& planner) : planner_(planner) { sem_init(&wake_, 0, 0); }

MpcWorker::~MpcWorker() {
  stop();
  sem_destroy(&wake_);
}

bool MpcWorker::start(int priority, std::string* warning, void (*thread_init)()) {
  if (thread_.joinable()) return true;
  stop_.store(false);
  try {
    thread_ = std::thread([this, thread_init] {
      if (thread_init) thread_init();
      loop();
    });
  } catch (const std::exception& e) {
    if (warning) *warning = std::string("mpc thread: ") + e.what();
    return false;
  }
  // Set explicitly: a thread inherits its creator's policy, and the tick's priority must stay
  // above the solve's.
  sched_param p{};
  p.sched_priority = priority;
  const int policy = priority > 0 ? SCHED_FIFO : SCHED_OTHER;
  if (priority <= 0) p.sched_priority = 0;
  const int err = pthread_setschedparam(thread_.native_handle(), policy, &p);
  if (err != 0 && warning) {
    *warning = std::string("mpc thread: SCHED_FIFO not permitted (errno ") + std::to_string(err) + ", " +
               std::strerror(err) + "): it solves at normal priority";
  }
  return true;
}

void MpcWorker::stop() {
  if (!thread_.joinable()) return;
  stop_.store(true);
  sem_post(&wake_);
  thread_.join();
}

void MpcWorker::submit(const control::WrenchRequest& request, double time) {
  MpcRequest& slot = requests_.back();
  slot.request = request;
  slot.time = time;
  requests_.publish();
  ++requests_submitted_;
  sem_post(&wake_);
}

const MpcResult* MpcWorker::take() { return results_.take() ? &results_.front() : nullptr; }

void MpcWorker::loop() {
  for (;;) {
    // Several posts may wake it for one published request (superseded ones): take() sorts it.
    while (sem_wait(&wake_) != 0 && errno == EINTR) {
    }
    if (stop_.load()) return;
    if (!requests_.take()) continue;
    const MpcRequest& in = requests_.front();
    MpcResult& out = results_.back();
    const double t0 = monotonic_now();
    out.result.ok = planner_.plan(in.request, &out.result);
    solve_us_.add(1e6 * (monotonic_now() - t0));
    out.request_time = in.time;
    results_.publish();
    ++solves_;
    if (!out.result.ok) ++failed_;
  }
}

MpcWorkerStats MpcWorker::stats() const {
  MpcWorkerStats s;
  s.requests = requests_submitted_;
  s.solves = solves_;
  s.failed = failed_;
  s.solve_us = solve_us_.summary();
  return s;
}

}  // namespace stoft::runtime

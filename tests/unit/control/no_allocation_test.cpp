// The control loop's promise: after construction, SrbMpc::update and the in-tree QP solve
// allocate nothing. This binary interposes the C allocator (glibc lets an executable define
// malloc and friends; every C++ and Eigen allocation goes through them) and counts calls while
// armed.

#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <string>

#include "stoft/control/mpc_scenarios.h"
#include "stoft/control/srb_mpc.h"

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {
std::atomic<bool> armed{false};
std::atomic<long> allocations{0};
void count() {
  if (armed.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* pointer, std::size_t size) {
  count();
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count();
  *out = __libc_memalign(alignment, size);
  return *out == nullptr ? 12 : 0;
}
}

namespace stoft::control {
namespace {

TEST(NoAllocation, InterpositionCounts) {
  armed = true;
  void* p = std::malloc(32);
  std::string* s = new std::string(100, 'x');
  armed = false;
  delete s;
  std::free(p);
  EXPECT_GE(allocations.load(), 2);
  allocations = 0;
}

TEST(NoAllocation, MpcUpdatesAndInhouseSolves) {
  const SrbMpcOptions options;
  const auto cases = make_mpc_cases(options, 3, 5);
  SrbMpc mpc(options);
  ASSERT_TRUE(mpc.update(cases[0].state, cases[0].reference, cases[0].knots));
  int solved = 0;
  allocations = 0;
  armed = true;
  // Every scenario, so the QP size changes from update to update.
  for (const MpcCase& c : cases) solved += mpc.update(c.state, c.reference, c.knots) ? 1 : 0;
  armed = false;
  EXPECT_EQ(solved, static_cast<int>(cases.size()));
  EXPECT_EQ(allocations.load(), 0);
}

}  // namespace
}  // namespace stoft::control

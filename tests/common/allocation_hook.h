#pragma once
// Sees every allocation of a test binary: glibc lets an executable define malloc and friends
// (every C++ and Eigen allocation goes through them); under AddressSanitizer, whose allocator
// must own the memory it frees, its allocation hook is used instead. Include in exactly one
// translation unit of the binary, which defines stoft_test_on_allocation() (called on every
// allocation, from any thread, so it must not allocate).

#include <cstddef>
#include <cstdlib>  // the allocator's declarations come before these definitions

void stoft_test_on_allocation();

#if defined(__SANITIZE_ADDRESS__)
// Declared here: GCC's libasan exports it, but GCC ships no sanitizer headers.
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*on_malloc)(const volatile void*, std::size_t), void (*on_free)(const volatile void*));
namespace {
void stoft_test_asan_on_malloc(const volatile void*, std::size_t) { stoft_test_on_allocation(); }
void stoft_test_asan_on_free(const volatile void*) {}
[[maybe_unused]] const int stoft_test_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(stoft_test_asan_on_malloc, stoft_test_asan_on_free);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) {
  stoft_test_on_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  stoft_test_on_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* pointer, std::size_t size) {
  stoft_test_on_allocation();
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  stoft_test_on_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  stoft_test_on_allocation();
  *out = __libc_memalign(alignment, size);
  return *out == nullptr ? 12 : 0;  // ENOMEM
}
}
#endif

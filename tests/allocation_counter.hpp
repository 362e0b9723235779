// SPDX-License-Identifier: BSD-3-Clause
// Allocation counter for "allocates nothing" tests. Include it in exactly one file of a test
// executable: it replaces malloc and friends for the whole process.
//
// It counts at the malloc level because Eigen's dynamic storage calls std::malloc directly,
// bypassing operator new; operator new itself ends in malloc, so both are seen. Under
// AddressSanitizer, which owns malloc, the sanitizer's allocation hook counts instead.
#pragma once

#include <cstddef>

namespace dmpfield::test {
inline std::size_t g_allocations = 0;
// Pointers escape here so that the compiler cannot elide a probe's allocations.
inline const void* volatile g_escape = nullptr;
inline std::size_t allocations() { return g_allocations; }
}  // namespace dmpfield::test

#if defined(__SANITIZE_ADDRESS__)
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*)(const volatile void*,
                                                                  std::size_t),
                                                         void (*)(const volatile void*));
namespace dmpfield::test {
inline void count_allocation(const volatile void*, std::size_t) { ++g_allocations; }
inline void ignore_free(const volatile void*) {}  // the sanitizer refuses a null hook
inline const int g_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(count_allocation, ignore_free);
}  // namespace dmpfield::test
#else
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* pointer);

void* malloc(std::size_t size) noexcept {
  ++dmpfield::test::g_allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  ++dmpfield::test::g_allocations;
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  ++dmpfield::test::g_allocations;
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  ++dmpfield::test::g_allocations;
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** pointer, std::size_t alignment, std::size_t size) noexcept {
  ++dmpfield::test::g_allocations;
  *pointer = __libc_memalign(alignment, size);
  return *pointer == nullptr ? 12 : 0;  // ENOMEM
}
void free(void* pointer) noexcept { __libc_free(pointer); }
}
#endif

#pragma once
// Counts the heap allocations (malloc, calloc, realloc: operator new and Eigen's dynamic
// matrices both end there) and the mutex locks a piece of code makes on the calling thread, for
// the tests that show a per-sample path allocates and locks nothing (issue 20, "the floor at
// 256"). It replaces this program's malloc and pthread_mutex_lock, so include it in exactly one
// source file of a test program. Under ASan the sanitizer keeps its own malloc: nothing is
// replaced and SEXTANT_COUNTS_ALLOCATIONS is 0 (the tests skip).
#include <dlfcn.h>
#include <pthread.h>

#include <cstddef>

#if defined(__SANITIZE_ADDRESS__)
#define SEXTANT_COUNTS_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SEXTANT_COUNTS_ALLOCATIONS 0
#endif
#endif
#ifndef SEXTANT_COUNTS_ALLOCATIONS
#define SEXTANT_COUNTS_ALLOCATIONS 1
#endif

namespace {
// Allocations made by the thread that counts, while it counts (the logic's main loop runs on
// a thread of its own and is not counted).
thread_local bool t_counting = false;
thread_local long t_allocations = 0;
thread_local long t_locks = 0;
using MutexLock = int (*)(pthread_mutex_t*);
MutexLock g_real_lock = nullptr;
}  // namespace

#if SEXTANT_COUNTS_ALLOCATIONS
// malloc and its kin of this program, counted: every heap allocation goes through them
// (operator new, and Eigen's dynamic matrices, which call malloc directly). glibc's own
// allocator does the work. Under ASan the sanitizer keeps its malloc (the tests skip there).
extern "C" {
void* __libc_malloc(std::size_t size) noexcept;
void* __libc_calloc(std::size_t count, std::size_t size) noexcept;
void* __libc_realloc(void* p, std::size_t size) noexcept;
void __libc_free(void* p) noexcept;
void* malloc(std::size_t size) noexcept {
  if (t_counting) ++t_allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  if (t_counting) ++t_allocations;
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  if (t_counting) ++t_allocations;
  return __libc_realloc(p, size);
}
void free(void* p) noexcept { __libc_free(p); }
}
extern "C" int pthread_mutex_lock(pthread_mutex_t* mutex) noexcept {
  if (g_real_lock == nullptr) {
    g_real_lock = reinterpret_cast<MutexLock>(::dlsym(RTLD_NEXT, "pthread_mutex_lock"));
  }
  if (t_counting) ++t_locks;
  return g_real_lock(mutex);
}
#endif

namespace sextant::testing {

struct Counts {
  long allocations = 0;
  long locks = 0;
};

/// Counts the allocations and mutex locks of `f` made on this thread.
template <class F>
Counts counts_of(F&& f) {
  t_allocations = 0;
  t_locks = 0;
  t_counting = true;
  f();
  t_counting = false;
  return {t_allocations, t_locks};
}

template <class F>
long allocations_of(F&& f) {
  return counts_of(f).allocations;
}

}  // namespace sextant::testing

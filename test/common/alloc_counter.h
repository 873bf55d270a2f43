#pragma once

// Counts heap allocations of this process, all threads: malloc, calloc, realloc,
// posix_memalign, aligned_alloc, memalign, and every replaceable operator new (counted on its
// own and forwarded to glibc directly, so nothing is counted twice). Include it in exactly one
// translation unit of an executable; never under ASan or TSan, which own the allocator.
// Run with G_SLICE=always-malloc so that GLib's slice magazines cannot hide an allocation.

// It replaces the C library's allocator, so it declares glibc's reserved __libc_* entry points
// and defines malloc and operator new in this header, one translation unit at a time.
// NOLINTBEGIN(bugprone-reserved-identifier, misc-definitions-in-headers)

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t align, std::size_t size);
void __libc_free(void* p);
}

namespace dbhg::test {

struct AllocationCounts {
  std::atomic<std::uint64_t> malloc_family{0};
  std::atomic<std::uint64_t> operator_new{0};
  std::uint64_t total() const { return malloc_family.load() + operator_new.load(); }
};
inline AllocationCounts& Allocations() {
  static AllocationCounts counts;
  return counts;
}

/// Allocations since construction.
class AllocationGuard {
 public:
  AllocationGuard()
      : malloc_(Allocations().malloc_family.load()), new_(Allocations().operator_new.load()) {}
  std::uint64_t mallocs() const { return Allocations().malloc_family.load() - malloc_; }
  std::uint64_t news() const { return Allocations().operator_new.load() - new_; }
  std::uint64_t total() const { return mallocs() + news(); }

 private:
  std::uint64_t malloc_;
  std::uint64_t new_;
};

namespace internal {
inline void* CountedNew(std::size_t size) {
  Allocations().operator_new.fetch_add(1, std::memory_order_relaxed);
  void* p = __libc_malloc(size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
inline void* CountedAlignedNew(std::size_t size, std::size_t align) {
  Allocations().operator_new.fetch_add(1, std::memory_order_relaxed);
  void* p = __libc_memalign(align, size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
inline void CountMalloc() { Allocations().malloc_family.fetch_add(1, std::memory_order_relaxed); }
}  // namespace internal

}  // namespace dbhg::test

extern "C" {
void* malloc(std::size_t size) {
  dbhg::test::internal::CountMalloc();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  dbhg::test::internal::CountMalloc();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  dbhg::test::internal::CountMalloc();
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
int posix_memalign(void** out, std::size_t align, std::size_t size) {
  dbhg::test::internal::CountMalloc();
  *out = __libc_memalign(align, size);
  return *out == nullptr ? 12 /* ENOMEM */ : 0;
}
void* aligned_alloc(std::size_t align, std::size_t size) {
  dbhg::test::internal::CountMalloc();
  return __libc_memalign(align, size);
}
void* memalign(std::size_t align, std::size_t size) {
  dbhg::test::internal::CountMalloc();
  return __libc_memalign(align, size);
}
}

void* operator new(std::size_t size) { return dbhg::test::internal::CountedNew(size); }
void* operator new[](std::size_t size) { return dbhg::test::internal::CountedNew(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return dbhg::test::internal::CountedNew(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return dbhg::test::internal::CountedNew(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t a) {
  return dbhg::test::internal::CountedAlignedNew(size, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t size, std::align_val_t a) {
  return dbhg::test::internal::CountedAlignedNew(size, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
// NOLINTEND(bugprone-reserved-identifier, misc-definitions-in-headers)

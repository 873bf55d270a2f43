#pragma once

// A bump allocator over a fixed byte buffer: the memory a hierarchy's behaviors, composites and
// arbiters are placement-constructed in. Allocation fails (nullptr) instead of growing; Reset()
// forgets everything at once (the owner runs the destructors first).

#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>

namespace dbhg::core {

class Arena {
 public:
  Arena(std::byte* buffer, std::size_t capacity_bytes) noexcept
      : buffer_(buffer), capacity_(capacity_bytes) {}
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;

  /// @return `size` bytes aligned to `align` (a power of two), or nullptr when they do not fit.
  void* Allocate(std::size_t size, std::size_t align) noexcept {
    if (align == 0 || (align & (align - 1)) != 0) return nullptr;
    const auto base = reinterpret_cast<std::uintptr_t>(buffer_);
    const std::uintptr_t start = (base + used_ + (align - 1)) & ~(std::uintptr_t{align} - 1);
    const auto offset = static_cast<std::size_t>(start - base);
    if (offset > capacity_ || size > capacity_ - offset) return nullptr;
    used_ = offset + size;
    return buffer_ + offset;
  }
  /// Constructs a T in the arena, or returns nullptr when it does not fit.
  template <class T, class... Args>
  T* Create(Args&&... args) noexcept {
    void* memory = Allocate(sizeof(T), alignof(T));
    if (memory == nullptr) return nullptr;
    return new (memory) T(std::forward<Args>(args)...);
  }
  /// `count` default-constructed Ts, or nullptr.
  template <class T>
  T* CreateArray(std::size_t count) noexcept {
    static_assert(std::is_trivially_destructible_v<T>, "the arena never runs array destructors");
    if (count == 0) count = 1;
    // T may itself be a pointer (arrays of child pointers).
    // NOLINTNEXTLINE(bugprone-sizeof-expression)
    void* memory = Allocate(sizeof(T) * count, alignof(T));
    if (memory == nullptr) return nullptr;
    T* items = static_cast<T*>(memory);
    for (std::size_t i = 0; i < count; ++i) new (items + i) T();
    return items;
  }

  void Reset() noexcept { used_ = 0; }
  std::size_t used() const noexcept { return used_; }
  std::size_t capacity() const noexcept { return capacity_; }

 private:
  std::byte* buffer_;
  std::size_t capacity_;
  std::size_t used_ = 0;
};

template <std::size_t N>
class FixedArena {
 public:
  FixedArena() noexcept
      : arena_(buffer_, N) {}  // NOLINT(cppcoreguidelines-pro-type-member-init): raw storage
  Arena* arena() noexcept { return &arena_; }

 private:
  alignas(std::max_align_t) std::byte buffer_[N];
  Arena arena_;
};

}  // namespace dbhg::core

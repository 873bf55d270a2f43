#pragma once

// A string of at most N-1 bytes stored inline: names that travel in LCM's fixed 32-byte fields.

#include <cstddef>
#include <cstring>
#include <string_view>

namespace dbhg::core {

template <std::size_t N>
class FixedString {
 public:
  static constexpr std::size_t kMaxLength = N - 1;

  FixedString() noexcept { data_[0] = '\0'; }
  /// Truncates to kMaxLength; use Assign() to learn whether it fitted.
  explicit FixedString(std::string_view s) noexcept { Assign(s); }

  /// @return false (and stores a truncated copy) when `s` is longer than kMaxLength.
  bool Assign(std::string_view s) noexcept {
    const std::size_t n = s.size() < kMaxLength ? s.size() : kMaxLength;
    if (n > 0) std::memcpy(data_, s.data(), n);
    data_[n] = '\0';
    size_ = n;
    return n == s.size();
  }

  std::string_view view() const noexcept { return {data_, size_}; }
  const char* c_str() const noexcept { return data_; }
  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  friend bool operator==(const FixedString& a, std::string_view b) noexcept {
    return a.view() == b;
  }
  friend bool operator!=(const FixedString& a, std::string_view b) noexcept {
    return a.view() != b;
  }

 private:
  char data_[N];
  std::size_t size_ = 0;
};

using ShortName = FixedString<32>;  ///< fits a 32-byte LCM name field

}  // namespace dbhg::core

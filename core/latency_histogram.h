#pragma once

// A fixed-memory histogram of latencies in microseconds: 1 us buckets up to kMaxUs, one
// overflow bucket, the exact maximum. Add() never allocates, so the real-time loop can record
// every tick; percentiles are over everything recorded, not a window.

#include <algorithm>
#include <array>
#include <cstdint>

namespace dbhg::core {

class LatencyHistogram {
 public:
  static constexpr int kMaxUs = 20'000;

  void Add(std::int64_t us) noexcept {
    const std::int64_t v = std::max<std::int64_t>(0, us);
    ++buckets_[static_cast<std::size_t>(std::min<std::int64_t>(v, kMaxUs))];
    max_us_ = std::max(max_us_, v);
    ++count_;
  }
  std::uint64_t count() const noexcept { return count_; }
  std::int64_t max_us() const noexcept { return max_us_; }
  /// The smallest value with at least q of the samples at or below it (kMaxUs: at or above
  /// it); 0 when empty.
  std::int64_t Percentile(double q) const noexcept {
    if (count_ == 0) return 0;
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count_ - 1)) + 1;
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < buckets_.size(); ++i) {
      seen += buckets_[i];
      if (seen >= rank) return static_cast<std::int64_t>(i);
    }
    return kMaxUs;
  }
  /// Samples above `us`.
  std::uint64_t Above(std::int64_t us) const noexcept {
    std::uint64_t n = 0;
    for (std::size_t i = static_cast<std::size_t>(std::clamp<std::int64_t>(us + 1, 0, kMaxUs));
         i < buckets_.size(); ++i) {
      n += buckets_[i];
    }
    return n;
  }

 private:
  std::array<std::uint32_t, kMaxUs + 1> buckets_{};
  std::uint64_t count_ = 0;
  std::int64_t max_us_ = 0;
};

}  // namespace dbhg::core

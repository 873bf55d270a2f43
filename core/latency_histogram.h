#pragma once

// Fixed-memory histograms of latencies: Add() never allocates, so the real-time loop can record
// every tick; percentiles are over everything recorded, not a window, and the maximum is exact.
// BucketHistogram<Scale> holds the counts; the scale says which bucket a value falls in.
// LatencyHistogram: 1 us buckets up to kMaxUs, one overflow bucket (the tick lateness).
// core/phase_profile.h has a log-linear scale in nanoseconds (the phases of a frame).

#include <algorithm>
#include <array>
#include <cstdint>

namespace dbhg::core {

/// Counts per bucket of `Scale` (static `kBuckets`, `Index(v)` for v >= 0, the last bucket
/// open-ended, and `UpperEdge(i)`, the largest value bucket i holds), their total and the
/// exact maximum.
template <class Scale>
class BucketHistogram {
 public:
  void Add(std::int64_t value) noexcept {
    const std::int64_t v = std::max<std::int64_t>(0, value);
    ++buckets_[static_cast<std::size_t>(Scale::Index(static_cast<std::uint64_t>(v)))];
    max_ = std::max(max_, v);
    ++count_;
  }
  std::uint64_t count() const noexcept { return count_; }
  std::int64_t max() const noexcept { return max_; }
  /// The largest value of the bucket holding the q-quantile (the smallest value with at least
  /// q of the samples at or below it, to the bucket's resolution), at most max(); the last
  /// bucket's UpperEdge when that open-ended bucket holds it; 0 when empty.
  std::int64_t Percentile(double q) const noexcept {
    if (count_ == 0) return 0;
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count_ - 1)) + 1;
    std::uint64_t seen = 0;
    for (int i = 0; i < Scale::kBuckets; ++i) {
      seen += buckets_[static_cast<std::size_t>(i)];
      if (seen >= rank) {
        const std::int64_t edge = Scale::UpperEdge(i);
        return i == Scale::kBuckets - 1 ? edge : std::min(edge, max_);
      }
    }
    return Scale::UpperEdge(Scale::kBuckets - 1);
  }
  /// Samples in the buckets above the one holding `value` (>= 0).
  std::uint64_t Above(std::int64_t value) const noexcept {
    std::uint64_t n = 0;
    const int from = Scale::Index(static_cast<std::uint64_t>(std::max<std::int64_t>(0, value))) + 1;
    for (int i = from; i < Scale::kBuckets; ++i) n += buckets_[static_cast<std::size_t>(i)];
    return n;
  }
  void Clear() noexcept { *this = BucketHistogram(); }

 private:
  std::array<std::uint32_t, Scale::kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ = 0;
};

/// 1 us buckets from 0 to kMaxUs, the last one holding everything from kMaxUs up.
struct LinearUsScale {
  static constexpr int kMaxUs = 20'000;
  static constexpr int kBuckets = kMaxUs + 1;
  static int Index(std::uint64_t us) noexcept {
    return static_cast<int>(std::min<std::uint64_t>(us, kMaxUs));
  }
  static std::int64_t UpperEdge(int i) noexcept { return i; }
};

/// Latencies in microseconds, 1 us resolution up to kMaxUs (20 ms).
class LatencyHistogram : public BucketHistogram<LinearUsScale> {
 public:
  static constexpr int kMaxUs = LinearUsScale::kMaxUs;
  std::int64_t max_us() const noexcept { return max(); }
};

}  // namespace dbhg::core

#pragma once

// Where a frame's time goes in the controller: the wall time of each phase of one frame (receive
// and decode, checks, sense into state, perception, tick, encode and publish), summed over the
// frame's messages and recorded once per tick into a fixed-memory histogram per phase. Nothing
// here allocates; the clock is std::chrono::steady_clock (CLOCK_MONOTONIC). docs/RUNTIME.md,
// "Where a frame's time goes in the controller".

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>

#include "core/latency_histogram.h"

namespace dbhg::core {

enum class Phase : std::uint8_t {
  kReceive = 0,     ///< LCM's dispatch and the decoder, up to a decoded message
  kChecks = 1,      ///< meaning checks, stamp rule, repeats, the frame's completeness
  kSense = 2,       ///< messages into core::State (controller::Fill)
  kPerception = 3,  ///< laser odometry, visit-grid sightings, frontier search
  kTick = 4,        ///< Controller::Tick
  kPublish = 5,     ///< encoding and publishing P2AT_CMD and UBF_STATUS
};
inline constexpr int kPhaseCount = 6;
/// The phase's name in figures and JSON keys (`receive`, `checks`, ...).
constexpr const char* PhaseName(Phase p) noexcept {
  constexpr const char* kNames[kPhaseCount] = {"receive",    "checks", "sense",
                                               "perception", "tick",   "publish"};
  return kNames[static_cast<int>(p)];
}

/// Durations in nanoseconds with a relative resolution of 1/32: exact below 32 ns, then 32
/// log-linear buckets per power of two, up to about 34 s (the last bucket open-ended).
struct LogLinearNsScale {
  static constexpr int kSubBits = 5;
  static constexpr int kSub = 1 << kSubBits;
  static constexpr int kBuckets = kSub * 32;
  static int Index(std::uint64_t v) noexcept {
    if (v < static_cast<std::uint64_t>(kSub)) return static_cast<int>(v);
    const int msb = 63 - __builtin_clzll(v);  // >= kSubBits
    const int shift = msb - kSubBits;
    const int i = (shift + 1) * kSub + static_cast<int>((v >> shift) - kSub);
    return std::min(i, kBuckets - 1);
  }
  static std::int64_t UpperEdge(int i) noexcept {
    if (i < kSub) return i;
    const int shift = i / kSub - 1;
    const std::int64_t mantissa = kSub + i % kSub;
    return ((mantissa + 1) << shift) - 1;
  }
};

/// Durations in nanoseconds (4 KiB).
class DurationHistogram : public BucketHistogram<LogLinearNsScale> {
 public:
  std::int64_t max_ns() const noexcept { return max(); }
};

/// The phases of the frames a controller handled: time is added to the open frame's phases as
/// it is spent, and EndFrame() records each phase's total of that frame into its histogram.
class PhaseProfile {
 public:
  static std::int64_t NowNs() noexcept {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  void Add(Phase p, std::int64_t ns) noexcept { open_ns_[static_cast<std::size_t>(p)] += ns; }
  /// Closes the open frame: every phase's total (0 for a phase the frame did not pass) into
  /// its histogram, and their sum into total().
  void EndFrame() noexcept {
    std::int64_t sum = 0;
    for (std::size_t i = 0; i < open_ns_.size(); ++i) {
      histograms_[i].Add(open_ns_[i]);
      sum += open_ns_[i];
      open_ns_[i] = 0;
    }
    total_.Add(sum);
  }
  /// The controller's whole work per frame (the phases' sum).
  const DurationHistogram& total() const noexcept { return total_; }
  const DurationHistogram& histogram(Phase p) const noexcept {
    return histograms_[static_cast<std::size_t>(p)];
  }
  std::uint64_t frames() const noexcept { return histograms_[0].count(); }
  /// The q-quantile of the phase per frame [us].
  float PercentileUs(Phase p, double q) const noexcept {
    return static_cast<float>(static_cast<double>(histogram(p).Percentile(q)) / 1000.0);
  }

 private:
  std::array<std::int64_t, kPhaseCount> open_ns_{};
  std::array<DurationHistogram, kPhaseCount> histograms_{};
  DurationHistogram total_;
};

/// Adds the time from construction to destruction to a phase of `profile` (nullptr: nothing).
class ScopedPhase {
 public:
  ScopedPhase(PhaseProfile* profile, Phase phase) noexcept
      : profile_(profile), phase_(phase), start_ns_(PhaseProfile::NowNs()) {}
  ~ScopedPhase() {
    if (profile_ != nullptr) profile_->Add(phase_, PhaseProfile::NowNs() - start_ns_);
  }
  ScopedPhase(const ScopedPhase&) = delete;
  ScopedPhase& operator=(const ScopedPhase&) = delete;

 private:
  PhaseProfile* profile_;
  Phase phase_;
  std::int64_t start_ns_;
};

}  // namespace dbhg::core

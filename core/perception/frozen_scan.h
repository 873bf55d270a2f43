#pragma once

// FrozenScan: tells a range sensor that repeats its last scan (a stuck driver or firmware
// buffer sending old data under fresh headers) from one that measures. A measured scan never
// repeats the one before bit for bit once the robot has moved, since every beam's range changes
// with the pose and carries noise; a robot standing still in a noise-free scene does repeat its
// scans, legitimately (the tests' corridor), which is why a repeat alone proves nothing.
//
// Rule: a scan is frozen when it repeats the scan before it bit for bit, at least kMinReturns of
// its beams are returns (a scan of nothing but maximum ranges looks the same anywhere), and the
// raw odometry (the wheels, not the estimate: matching the first repeats cancels the estimate's
// motion) has moved by more than kMoveM or turned by more than kTurnRad since the first scan of
// the run of repeats. A frozen scan is not news: the controller keeps the laser's stamp at the
// last scan that was, so the stale-data watchdog treats a frozen laser like a silent one, and
// the laser odometry does not match it (it would conclude that the robot stands still).
// Fixed memory: a hash of the last scan and the pose where its repeats began.

#include <cmath>
#include <cstdint>
#include <cstring>

#include "common/geometry.h"
#include "core/state.h"

namespace dbhg::perception {

class FrozenScan {
 public:
  static constexpr int kMinReturns = 10;
  static constexpr double kMoveM = 0.05;
  static constexpr double kTurnRad = 0.05;

  /// The scan `laser` has just arrived, the odometry says `pose`. Returns true when it is
  /// frozen (above); `fresh_stamp_us()` is then the stamp of the last scan that was not.
  bool Frozen(const core::LaserData& laser, const core::Pose2& pose) noexcept {
    // One pass over the beams: the scan's hash and its returns.
    std::uint64_t hash = 0xcbf29ce484222325ULL;
    int returns = 0;
    for (int i = 0; i < laser.count; ++i) {
      const float r = laser.range_m[static_cast<std::size_t>(i)];
      std::uint32_t bits = 0;
      std::memcpy(&bits, &r, sizeof bits);
      hash = (hash ^ bits) * 0x100000001b3ULL;
      if (r < laser.range_max_m) ++returns;
    }
    const bool repeat = have_ && hash == hash_ && laser.count == count_;
    if (!repeat) {
      have_ = true;
      hash_ = hash;
      count_ = laser.count;
      since_ = pose;
      fresh_stamp_us_ = laser.stamp_us;
      frozen_ = false;
      return false;
    }
    if (!frozen_ && returns >= kMinReturns) {
      const double moved = std::hypot(pose.x_m - since_.x_m, pose.y_m - since_.y_m);
      const double turned = std::fabs(geometry::WrapAngle(pose.theta_rad - since_.theta_rad));
      if (moved > kMoveM || turned > kTurnRad) {
        frozen_ = true;
        ++frozen_runs_;
      }
    }
    if (frozen_) ++frozen_scans_;
    return frozen_;
  }

  std::int64_t fresh_stamp_us() const noexcept { return fresh_stamp_us_; }
  /// Scans taken for frozen, and runs of them, since start.
  std::int64_t frozen_scans() const noexcept { return frozen_scans_; }
  std::int64_t frozen_runs() const noexcept { return frozen_runs_; }

 private:
  bool have_ = false;
  bool frozen_ = false;
  std::uint64_t hash_ = 0;
  int count_ = 0;
  core::Pose2 since_{};
  std::int64_t fresh_stamp_us_ = core::kNever;
  std::int64_t frozen_scans_ = 0;
  std::int64_t frozen_runs_ = 0;
};

}  // namespace dbhg::perception

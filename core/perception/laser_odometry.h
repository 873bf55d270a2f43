#pragma once

// LaserOdometry: corrects the wheel odometry with the laser, by matching each scan against a
// reference scan (a keyframe) with point-to-line ICP, seeded by the odometry's own motion since
// that keyframe. Skid steering and a tyre a fraction of a percent smaller than its partner make
// a P2AT's odometry heading drift by degrees per ten metres; the scan's walls do not drift.
//
// The estimate is kept as a correction C (a rigid transform) with  estimate = C * odometry:
// every odometry message is corrected on entry (Correct), so every behavior, the visit grid and
// the status see the corrected pose; a scan that matches updates C. Without laser data (the
// laser off, failed, or a scan that does not match) the estimate follows the odometry's
// increments, C unchanged, which is what the robot would do without this class; but an
// odometry message that jumps further than max_odometry_step_m from the one before is a glitch
// the estimate does not follow (C takes it up; the estimate advances by the step before it),
// with laser odometry on or off.
//
// A match is accepted only when enough points pair up, their residual is small and the result
// stays within a bound of the odometry's guess (a few cm and a degree or two per scan); a prior
// on the odometry's guess keeps the solution defined along a featureless corridor. Fixed memory:
// the keyframe's points and normals live in arrays of the laser's capacity; no allocation.
// Cost: one match per scan, about 15 Gauss-Newton iterations over at most 181 points, each
// paired by projection into the keyframe's beams (no search tree). docs/RUNTIME.md gives the
// figures and the reasoning.

#include <array>
#include <cstdint>

#include "core/perception/scan_map.h"
#include "core/perception/wall_heading.h"
#include "core/state.h"

namespace dbhg::perception {

struct LaserOdometryConfig {
  bool enabled = true;
  int stride = 2;                    ///< every stride-th beam of a scan is matched
  double keyframe_distance_m = 0.4;  ///< a new keyframe after this much motion
  double keyframe_angle_rad = 0.26;  ///< or this much turn (15 deg)
  double max_pair_m = 0.25;          ///< pairs further apart are outliers
  double max_residual_m = 0.04;      ///< RMS point-to-line residual to accept a match
  double min_pair_fraction = 0.45;   ///< of the points with a return
  int min_pairs = 40;
  double max_step_m = 0.15;             ///< largest correction of the odometry's guess per match
  double max_step_rad = 0.06;           ///< (3.4 deg)
  double prior_weight = 4.0;            ///< weight of the odometry's guess, per pair-equivalent
  std::int64_t max_gap_us = 1'000'000;  ///< scans further apart do not match: a new keyframe
  /// An odometry message further than this from the one before is a glitch (the P2AT makes at
  /// most 0.07 m in a 100 ms message); the estimate does not follow it. 0 (the default; the
  /// tests' scripted odometry jumps on purpose): follow everything. ubf_controller
  /// --max-odometry-step-m; tools/lib/run_trial.sh gives 0.5.
  double max_odometry_step_m = 0.0;
  /// Each scan is also matched against the map of every scan so far (core/perception/
  /// scan_map.h), from the keyframe match's result, and then inserted into it at the pose
  /// found: the estimate does not drift on ground seen before. false: keyframe matching only.
  bool scan_to_map = true;
  ScanMapConfig map;
  /// The heading kept from the side sonars' walls while the laser is quiet
  /// (core/perception/wall_heading.h); the directions are learnt from the scans the map accepted.
  WallHeadingConfig walls;
};

class LaserOdometry {
 public:
  explicit LaserOdometry(const LaserOdometryConfig& config = {}) noexcept
      : config_(config), map_(config.map), walls_(config.walls) {}

  /// A raw odometry pose arrives: remembers it and returns the corrected pose.
  core::Pose2 Correct(const core::Pose2& odometry) noexcept;

  /// A scan arrives (robot frame, `laser` filled by controller::Fill), taken at the last
  /// odometry pose given to Correct(). Matches it against the keyframe and updates the
  /// correction; returns true when the match was accepted.
  bool OnScan(const core::LaserData& laser, std::int64_t stamp_us) noexcept;

  /// A sonar message arrives, taken at the last odometry pose given to Correct(): while no scan
  /// matched for a while, a wall it completes along a side may correct the heading
  /// (WallHeading). Returns true when it did.
  bool OnSonar(const core::SonarData& sonar, std::int64_t stamp_us) noexcept;

  /// Forgets the keyframe and the correction.
  void Reset() noexcept;
  /// Takes up a correction saved by an earlier process (core/controller/pose_state.h).
  void Restore(const core::Pose2& correction) noexcept {
    correction_ = correction;
    have_keyframe_ = false;
  }

  const LaserOdometryConfig& config() const noexcept { return config_; }
  std::int64_t matches() const noexcept { return matches_; }
  /// Scans the map matched (scan_to_map) and the ones it refused.
  std::int64_t map_matches() const noexcept { return map_matches_; }
  std::int64_t map_rejects() const noexcept { return map_rejects_; }
  /// Scans whose walls corrected the heading (WallHeadingConfig::scan_heading).
  std::int64_t scan_heading_corrections() const noexcept { return scan_heading_corrections_; }
  const ScanMap& map() const noexcept { return map_; }
  const WallHeading& walls() const noexcept { return walls_; }
  std::int64_t rejects() const noexcept { return rejects_; }
  /// Odometry messages whose jump the estimate did not follow (max_odometry_step_m).
  std::int64_t odometry_jumps() const noexcept { return odometry_jumps_; }
  /// The corrected pose of the last odometry given to Correct().
  core::Pose2 estimate() const noexcept;
  /// The correction applied to the odometry (estimate = correction * odometry).
  const core::Pose2& correction() const noexcept { return correction_; }
  /// The last raw odometry pose given to Correct() (what the wheels say, uncorrected).
  const core::Pose2& odometry() const noexcept { return odometry_; }

 private:
  struct Scan {
    int count = 0;
    std::array<double, core::LaserData::kCapacity> x{};
    std::array<double, core::LaserData::kCapacity> y{};
  };
  /// The scan's returns as points (robot frame), every stride-th beam when `stride` > 1.
  static void ToPoints(const core::LaserData& laser, int stride, Scan* out) noexcept;
  void SetKeyframe(const core::LaserData& laser, std::int64_t stamp_us) noexcept;
  /// ICP of the scan's points against the keyframe from `guess` (keyframe frame to scan frame);
  /// true with *result when accepted.
  bool Match(const core::Pose2& guess, core::Pose2* result) noexcept;
  /// Turns the estimate by `gain` times the heading error the scan's walls show
  /// (WallHeading::ScanHeadingError), keeping the keyframe consistent (`relative`: the scan's
  /// pose in the keyframe's frame). True when it did.
  bool LevelHeading(const core::LaserData& laser, const core::Pose2& relative,
                    double gain) noexcept;

  LaserOdometryConfig config_;
  core::Pose2 correction_{};  // estimate = correction_ * odometry
  core::Pose2 odometry_{};    // last raw odometry
  bool have_odometry_ = false;
  core::Pose2 last_step_{};  // the last odometry increment followed (robot frame)
  std::int64_t odometry_jumps_ = 0;

  // The keyframe: its points with their normals (keyframe robot frame), indexed by beam so that
  // a point projects onto its neighbours; where it was, by odometry and by the estimate.
  bool have_keyframe_ = false;
  std::int64_t keyframe_us_ = 0;
  core::Pose2 keyframe_odometry_{};
  core::Pose2 keyframe_estimate_{};
  int key_count_ = 0;
  float key_angle_min_rad_ = 0.0F;
  float key_increment_rad_ = 0.0F;
  double key_mount_x_m_ = 0.0;
  double key_mount_y_m_ = 0.0;
  double key_mount_yaw_rad_ = 0.0;
  std::array<bool, core::LaserData::kCapacity> key_valid_{};
  std::array<double, core::LaserData::kCapacity> key_x_{};
  std::array<double, core::LaserData::kCapacity> key_y_{};
  std::array<double, core::LaserData::kCapacity> key_nx_{};
  std::array<double, core::LaserData::kCapacity> key_ny_{};
  std::int64_t last_scan_us_ = -1;

  Scan scan_;  // the scan being matched

  std::int64_t matches_ = 0;
  std::int64_t rejects_ = 0;

  ScanMap map_;
  std::int64_t map_matches_ = 0;
  std::int64_t map_rejects_ = 0;
  std::int64_t scan_heading_corrections_ = 0;

  WallHeading walls_;
};

// Rigid transforms written as poses (common/geometry.h).
using geometry::Compose;
using geometry::Invert;

}  // namespace dbhg::perception

#pragma once

// ScanMap: the laser's map of the ground the robot has covered, fine enough to localize against
// (5 cm cells over 25.6 m), and the scan-to-map matcher that keeps the pose estimate from
// drifting. Scan-to-keyframe matching (LaserOdometry) measures motion between two scans; its
// small errors add up over a mission. Matching every scan against everything seen so far ties
// the estimate to the walls the robot saw at the start: on returning to mapped ground the error
// does not grow with the distance driven.
//
// The map is a likelihood field: each return splats exp(-d^2 / 2 sigma^2) (d: distance to the
// return, sigma 6 cm, out to 3 cells) into the cells around it, keeping the larger value, so the
// field is smooth and has a gradient up to 15 cm from a wall. A surface is mapped from its first
// view only (a return within about 10 cm of a mapped one is not inserted), so that it stays as
// thin as one view made it and the map does not follow the estimate's drift. A match is
// Gauss-Newton on sum (1 - M(T p))^2 over the scan's points p (bilinear M), with a prior on the
// guess so that the solution stays defined along a featureless corridor (as Hector mapping's,
// without its pyramid: the guess comes from the keyframe match and is within centimetres). Fixed
// memory (one byte per cell, 256 KiB), no allocation; a match is at most 12 iterations over at most
// 361 points, an insert 49 cells per return.
//
// Frame: the map lives in the estimate's frame (the odometry frame, corrected). The first
// Insert() centres the map on the pose. Std only.

#include <array>
#include <cstdint>

#include "core/state.h"

namespace dbhg::perception {

struct ScanMapConfig {
  int stride = 1;         ///< every stride-th beam is matched and inserted
  double sigma_m = 0.06;  ///< width of a return's splat
  int max_iterations = 12;
  double prior_weight = 2.0;  ///< weight of the guess, in point-equivalents
  double max_step_m = 0.25;   ///< a match further than this from the guess is refused
  double max_step_rad = 0.12;
  int min_points = 30;              ///< points that land on mapped ground (M > 0.05)
  double min_fit = 0.55;            ///< mean M over those points to accept
  double max_insert_range_m = 7.0;  ///< returns further away are not inserted (noisier)
  /// A return where the map already has this likelihood (within about 10 cm of a mapped
  /// return) is not inserted again.
  double mapped_likelihood = 0.25;
};

struct ScanMatch {
  core::Pose2 pose;  ///< the matched pose (estimate frame)
  int points = 0;    ///< scan points on mapped ground
  double fit = 0.0;  ///< their mean likelihood, 0..1
};

class ScanMap {
 public:
  static constexpr int kCells = 512;
  static constexpr double kCellM = 0.05;

  explicit ScanMap(const ScanMapConfig& config = {}) noexcept : config_(config) {}

  /// Splats the scan's returns (robot frame, as core::LaserData holds them) into the map from
  /// `pose`. The first call centres the map on the pose.
  void Insert(const core::LaserData& laser, const core::Pose2& pose) noexcept;

  /// Matches the scan against the map from `guess`; true with *out when accepted (enough points
  /// on mapped ground, a good fit, within the step bounds). *out is filled either way (the
  /// refused solution, for the caller's statistics).
  bool Match(const core::LaserData& laser, const core::Pose2& guess, ScanMatch* out) noexcept;

  /// The likelihood at a world point, 0..1 (bilinear; 0 off the map or before the first Insert).
  double Likelihood(double x_m, double y_m) const noexcept;

  bool anchored() const noexcept { return anchored_; }
  void Clear() noexcept;
  const ScanMapConfig& config() const noexcept { return config_; }

 private:
  /// Likelihood and its gradient at a world point (bilinear over the four cells around it).
  double Sample(double x_m, double y_m, double* gx, double* gy) const noexcept;
  std::uint8_t At(int ix, int iy) const noexcept {
    if (ix < 0 || iy < 0 || ix >= kCells || iy >= kCells) return 0;
    return cells_[static_cast<std::size_t>(iy) * kCells + static_cast<std::size_t>(ix)];
  }
  void Splat(double x_m, double y_m) noexcept;

  ScanMapConfig config_;
  bool anchored_ = false;
  double origin_x_m_ = 0.0;  ///< world position of cell (0, 0)'s corner
  double origin_y_m_ = 0.0;
  std::array<std::uint8_t, static_cast<std::size_t>(kCells) * kCells> cells_{};
  /// exp(-d^2 / 2 sigma^2) * 255 over d^2 in [0, kSplatReach^2], kTable steps: no exp per cell.
  static constexpr int kTable = 256;
  std::array<std::uint8_t, kTable> splat_{};
  std::array<double, core::LaserData::kCapacity> fresh_x_{};  ///< Insert()'s new returns
  std::array<double, core::LaserData::kCapacity> fresh_y_{};
  double splat_scale_ = 0.0;  ///< table index per m^2
  bool splat_ready_ = false;
};

}  // namespace dbhg::perception

#pragma once

// VFH: Borenstein and Koren's vector field histogram (IEEE Trans. Robotics and Automation
// 7(3), 1991) on the laser, driving to (x, y) as GoToXY does (paper Table 3: vote 6 constant).
//
//  - Histogram grid: a world-frame certainty grid (cell_m 0.1 m, 64 x 64 cells, recentred as
//    the robot moves), updated once per laser scan by HIMM (Borenstein and Koren 1991,
//    "Histogramic in-motion mapping"): +3 at each return, -1 along the beam, values 0..15.
//  - Polar histogram: over the active window (33 x 33 cells, circular), each occupied cell adds
//    m = c^2 (a - b d) to its sector (alpha = 5 deg, 72 sectors), with a - b d_max = 0. Obstacles
//    are enlarged by the robot's half width plus safety_m (the enlargement angle of VFH+,
//    Ulrich and Borenstein 1998), then smoothed with l = 2 (B&K use l = 5 without enlargement).
//  - Valley selection: runs of sectors below threshold; a valley narrower than s_max (18
//    sectors) is steered through its middle, a wide one at s_max/2 from its border nearest the
//    target, or straight at the target when it lies deeper inside. The valley whose steering
//    direction is nearest the target wins.
//  - Speed: v = v_max (1 - h_c / h_m) in the current heading's sector, reduced while turning;
//    turns in place when the steering error exceeds turn_first_rad.
//  - Goal heading (our extension of Table 3, so that VFH can serve GOTO_XYT as GoToXYT does):
//    when the task gives `theta`, VFH turns in place to it within tolerance_rad once inside
//    tolerance_m of (x, y). Without `theta` it stops there, as GoToXY does.

#include <array>
#include <bitset>
#include <cstdint>

#include "behaviors/common.h"
#include "core/behavior.h"

namespace dbhg::behaviors {

class Vfh final : public core::Behavior {
 public:
  static constexpr int kGridCells = 64;
  static constexpr int kSectors = 72;

  /// The steering direction of the last tick [rad, world frame], for tests and logs.
  double steer_rad() const noexcept { return steer_rad_; }
  /// Smoothed polar density of sector k (world frame, k * 5 deg) after the last tick.
  double density(int k) const noexcept { return smoothed_[k]; }

 protected:
  core::ConfigureResult DoConfigure(const core::Params& params) noexcept override;
  void DoReset() noexcept override;
  double DoTick(const core::State& state, core::Action* action) noexcept override;

 private:
  void Recentre(double x_m, double y_m) noexcept;
  void UpdateGrid(const core::State& state) noexcept;
  void BuildHistogram(double x_m, double y_m) noexcept;
  /// Steering direction [rad, world]; false when every sector is blocked.
  bool SelectDirection(double target_rad, double* steer_rad) const noexcept;
  int CellIndex(int i, int j) const noexcept { return j * kGridCells + i; }

  struct Config {
    double x_m = 0.0;
    double y_m = 0.0;
    double tolerance_m = 0.1;
    bool has_theta = false;  ///< `theta` given: turn to it at the goal
    double theta_rad = 0.0;
    double tolerance_rad = 0.1;
    double cell_m = 0.1;
    int window_cells = 33;
    int smoothing_l = 2;
    int s_max = 18;
    double threshold = 400.0;
    double h_m = 1500.0;
    double safety_m = 0.1;
    double turn_first_rad = 1.0;
    double vote = 6.0;
    SpeedLimits limits{0.5, 1.0};
  };
  Config config_;
  std::array<std::uint8_t, kGridCells * kGridCells> grid_{};
  std::bitset<kGridCells * kGridCells> hit_;      // cells with a return in this scan
  std::bitset<kGridCells * kGridCells> touched_;  // cells decremented in this scan
  double origin_x_m_ = 0.0;                       ///< world position of cell (0, 0)'s corner
  double origin_y_m_ = 0.0;
  bool origin_set_ = false;
  std::int64_t last_scan_us_ = core::kNever;
  std::array<double, kSectors> polar_{};
  std::array<double, kSectors> smoothed_{};
  double steer_rad_ = 0.0;
};

}  // namespace dbhg::behaviors

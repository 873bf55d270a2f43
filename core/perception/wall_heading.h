#pragma once

// WallHeading: keeps the pose estimate's heading while the laser is off, from the walls the side
// sonars run along. A P2AT's tyres differ in radius by a fraction of a percent, so its odometry
// turns by a constant rate per metre driven (docs/MISSIONS.md: 0.3 deg/m in a typical run); with
// the laser on, scan matching takes that out, with the laser off nothing did, and a 15 m sonar
// leg ended half a metre off. Buildings are made of a few wall directions, and the laser saw
// them: while scans match, every straight stretch of a scan adds its length to a histogram of
// directions (1 deg bins, modulo 180 deg). A direction that one scan saw over at least
// `min_support_m` is a *known direction*. With the laser quiet, each side sonar (a transducer
// looking 80 to 100 deg off the heading) collects its echoes, placed in the estimate's frame, while
// the robot drives; once they span `min_span_m` and lie on a line (RMS residual under
// `max_rms_m`), the line is a wall seen along its length. Its direction differs from the known
// direction nearest it only by the estimate's heading error (the wall does not turn, the
// estimate did): an error up to `max_error_rad`, with no second known direction within twice
// that, is taken out, turning the estimate about its own position.
//
// The walls also measure the drift's rate. The odometry's heading error grows by kappa times the
// signed distance driven (kappa = (e_r - e_l) / track, the tyres' radius errors; fitted on the
// power world's trials, this explains the heading error to about 0.8 deg over the first 80 s,
// docs/MISSIONS.md). From the moment the laser goes quiet (the estimate right then), each wall
// gives the odometry's own error (what it found, less every turn applied since) against the
// signed distance driven since: a least-squares estimate of kappa with a prior towards 0
// (`kappa_prior_m2`); and while the laser is quiet every odometry step turns the estimate by
// -kappa times its length, so that the heading holds between walls too, and so does the
// position that integrates it. A wall whose error kappa does not explain (more than
// `max_residual_rad`: a collision, a wheel slipping against an obstacle) is corrected, does not
// enter kappa, and starts the count again from itself.
//
// Directions from the sonar itself (learn_from_sonar): when the laser never ran (a mission that
// starts on sonar) or never saw a wall's direction, a sonar wall of no known direction (none
// within 2 max_error_rad) becomes a known direction, carrying the bound of the heading it was
// measured with. That bound is 0 at the start (the odometry's origin), when the laser goes quiet
// and after a correction by one of the laser's directions, the learnt direction's own bound after
// a correction by it, and grows by learn_rad_m per metre driven and learn_rad_rad per radian
// turned; a wall is learnt while the bound is at most learn_max_rad, and a learnt direction
// corrects the heading only when its bound is smaller than the heading's by learn_gain_rad
// (the correction can only make it better). Its walls enter kappa by their error's change since
// the direction was learnt, against the distance driven since. A learnt direction never competes
// with the laser's: one within 2 max_error_rad of a direction the laser saw gives way to it.
//
// Nothing here knows a world: the directions are the laser's, or the sonar's own from while the
// heading was good, and a wall counts when it is parallel to one seen before, as walls of one
// building are. A sonar line whose direction is no known one (a diagonal board, an object) and
// comes too late to be learnt changes nothing. Fixed memory, no allocation; a scan costs one
// atan2 per straight stretch of four beams, a sonar message a line fit over at most kMaxPoints
// echoes per side transducer.

#include <array>
#include <cstdint>

#include "core/state.h"

namespace dbhg::perception {

struct WallHeadingConfig {
  bool enabled = true;
  double min_support_m = 1.5;  ///< straight length one scan saw for a direction to be known
  double min_span_m = 1.0;     ///< length of a sonar wall
  double max_rms_m = 0.025;    ///< its echoes' RMS distance from their line
  double min_range_m = 0.2;    ///< side-sonar echoes used
  double max_range_m = 4.2;
  double max_turn_rad = 0.15;        ///< heading change of the robot while one wall is collected
  double max_wall_angle_rad = 0.17;  ///< wall direction off the robot's heading (sonar cone)
  /// Largest heading error a wall may correct (14 deg: before the first wall has measured kappa,
  /// 15 m of driving at 0.015 rad/m is 13 deg); a second known direction within twice this
  /// makes the wall ambiguous.
  double max_error_rad = 0.25;
  /// Prior of the kappa estimate, in m^2 of signed distance: (sigma_wall / sigma_kappa)^2
  /// with a wall's heading good to about 0.015 rad and kappa's spread about 0.008 rad/m.
  double kappa_prior_m2 = 3.5;
  double gain = 0.7;  ///< fraction of a wall's error taken out
  /// A wall's error must be one the odometry could have made since the last wall: at most
  /// plausible_rad plus plausible_rad_m per metre driven and plausible_rad_rad per radian
  /// turned (a cone's edge on a box corner can look like a wall a few degrees off).
  double plausible_rad = 0.035;
  double plausible_rad_m = 0.03;
  double plausible_rad_rad = 0.03;
  double max_residual_rad = 0.05;  ///< a wall's error that kappa leaves unexplained, for kappa
  double max_kappa_rad_m = 0.05;   ///< kappa is kept within +-this (3 deg per metre)
  /// Sonar walls correct only when no scan matched for this long (the laser off or failing),
  /// or when no scan ever came.
  std::int64_t laser_quiet_us = 1'000'000;
  /// A sonar wall of no known direction becomes one while the heading's bound (learn_rad_m per
  /// metre driven plus learn_rad_rad per radian turned since the reference: the start, the laser
  /// going quiet, a laser direction's correction) is at most learn_max_rad: 8 m straight at the
  /// defaults (kappa's spread is 0.008 rad/m, docs/MISSIONS.md).
  bool learn_from_sonar = true;
  double learn_max_rad = 0.1;
  double learn_rad_m = 0.012;
  double learn_rad_rad = 0.005;
  double learn_gain_rad = 0.015;      ///< a learnt direction corrects when this much better
  std::int64_t max_gap_us = 500'000;  ///< a transducer silent this long starts a new wall
  /// Scans keep the heading of what they map (ScanHeadingError): before a scan extends the map
  /// onto ground it has not seen, the scan's straight stretches within scan_max_error_rad of a
  /// known direction measure the estimate's heading error, and scan_gain of it is taken out when
  /// the stretches within scan_inlier_rad of their weighted median add up to scan_min_support_m.
  bool scan_heading = true;
  double scan_max_error_rad = 0.06;
  double scan_inlier_rad = 0.03;
  double scan_min_support_m = 2.0;
  double scan_gain = 1.0;
};

class WallHeading {
 public:
  static constexpr int kBins = 180;      ///< 1 deg, modulo 180 deg
  static constexpr int kMaxPoints = 64;  ///< echoes per side transducer
  static constexpr int kMaxSides = 4;    ///< side transducers followed
  static constexpr int kMaxLearnt = 8;   ///< directions learnt from the sonar

  explicit WallHeading(const WallHeadingConfig& config = {}) noexcept : config_(config) {}

  /// A scan that matched (or started the map), taken at `pose`: its straight stretches add to
  /// the direction histogram.
  void LearnFromScan(const core::LaserData& laser, const core::Pose2& pose,
                     std::int64_t stamp_us) noexcept;

  /// The heading error of `pose` that the scan's straight stretches show against the known
  /// directions of the laser (length-weighted mean, rad; subtract it from the heading), with the
  /// stretches' length behind it in *support_m (0 when none, or when they disagree).
  double ScanHeadingError(const core::LaserData& laser, const core::Pose2& pose,
                          double* support_m) noexcept;

  /// The odometry moved `forward_m` (signed, along its heading) and turned `turn_rad`. Returns
  /// the heading change to
  /// apply to the estimate for it (-kappa x forward_m while the laser is quiet, else 0).
  double OnOdometry(double forward_m, double turn_rad) noexcept;

  /// A sonar message taken at `estimate`. Returns the heading correction to apply (rad, to be
  /// added to the estimate's heading), 0 when none.
  double OnSonar(const core::SonarData& sonar, const core::Pose2& estimate,
                 std::int64_t stamp_us) noexcept;

  /// The known direction nearest `direction_rad` (modulo pi) within `max_rad`, and whether it
  /// stands alone (no second known one within 2 max_rad). False when none. `learnt` (optional):
  /// the index of the learnt direction it is, -1 for one of the laser's.
  bool NearestKnown(double direction_rad, double max_rad, double* known_rad,
                    int* learnt = nullptr) const noexcept;
  /// The bound of the heading's error now (learn_from_sonar's bookkeeping), rad.
  double HeadingBound() const noexcept;

  /// Forgets the histogram and the walls being collected.
  void Reset() noexcept;

  const WallHeadingConfig& config() const noexcept { return config_; }
  /// Sonar walls that corrected the heading, and the ones refused (no known direction).
  std::int64_t corrections() const noexcept { return corrections_; }
  /// Directions learnt from sonar walls (learn_from_sonar).
  int learnt() const noexcept { return learnt_count_; }
  std::int64_t refused() const noexcept { return refused_; }
  /// Sum of |correction| applied by walls, rad.
  double corrected_rad() const noexcept { return corrected_rad_; }
  /// The odometry's heading drift per metre driven, as the walls measured it (rad/m).
  double kappa() const noexcept { return kappa_; }

 private:
  struct Side {
    int sonar = -1;  ///< transducer index this slot follows
    int count = 0;
    std::int64_t last_us = -1;
    std::array<double, kMaxPoints> x{};
    std::array<double, kMaxPoints> y{};
    std::array<double, kMaxPoints> heading{};
  };
  void ClearSides() noexcept;
  /// The scan's straight stretches into stretch_rad_ (robot frame) and stretch_w_ (length per
  /// beam); returns how many.
  int Stretches(const core::LaserData& laser) noexcept;
  /// Fits a line to the side's echoes: true with its direction when they span min_span_m and
  /// lie on it.
  bool FitWall(const Side& s, double* direction_rad, bool* too_rough) const noexcept;
  static void DropOldest(Side* s, int n) noexcept;
  /// The laser's known directions (histogram peaks) within `max_rad` of `direction_rad`: how
  /// many, and the nearest one's direction and distance.
  int LaserKnown(double direction_rad, double max_rad, double* nearest_rad,
                 double* nearest_diff) const noexcept;
  /// The laser's known directions (histogram peaks, folded to [0, pi)) into *out; how many.
  int KnownPeaks(std::array<double, kBins>* out) const noexcept;
  /// Among `count` peaks, those within `max_rad` of `direction_rad`: how many, and the nearest.
  static int NearestPeak(const std::array<double, kBins>& peaks, int count, double direction_rad,
                         double max_rad, double* nearest_rad, double* nearest_diff) noexcept;
  /// One observation of the odometry's heading error against the signed distance driven.
  void AddToKappa(double distance_m, double error_rad) noexcept;
  /// A wall of no known direction, found while the heading was trustworthy: learnt.
  bool Learn(double direction_rad) noexcept;

  WallHeadingConfig config_;
  std::array<float, kBins> support_m_{};      ///< longest straight length one scan saw
  std::array<double, kBins> weight_{};        ///< sums over every scan, for the mean direction
  std::array<double, kBins> weighted_rad_{};  ///< sum of weight x (direction - bin centre)
  std::array<float, kBins> scan_m_{};         ///< one scan's lengths (scratch)
  std::array<double, core::LaserData::kCapacity> stretch_rad_{};  ///< Stretches() (scratch)
  std::array<double, core::LaserData::kCapacity> stretch_w_{};
  std::array<double, core::LaserData::kCapacity> error_rad_{};  ///< ScanHeadingError (scratch)
  std::array<double, core::LaserData::kCapacity> error_w_{};
  std::array<int, core::LaserData::kCapacity> order_{};
  std::array<double, kBins> peaks_{};
  std::int64_t last_scan_us_ = -1;
  std::array<Side, kMaxSides> sides_{};
  struct Learnt {
    double rad = 0.0;        ///< folded to [0, pi)
    double bound_rad = 0.0;  ///< the heading's bound when it was learnt
    double segment_m = 0.0;  ///< the segment's distance and turns then (for kappa)
    double segment_rad = 0.0;
    int segment = 0;  ///< which segment
  };
  std::array<Learnt, kMaxLearnt> learnt_{};
  int learnt_count_ = 0;
  double base_bound_rad_ = 0.0;  ///< the heading's bound at the last reference
  int segment_id_ = 0;
  bool quiet_ = false;  ///< the laser quiet at the last sonar message
  // The segment: from the laser going quiet (or from a wall kappa could not explain) on, the
  // signed distance driven and the turns applied (walls' and kappa's).
  double segment_m_ = 0.0;
  double segment_rad_ = 0.0;
  double driven_m_ = 0.0;    ///< distance driven since the last wall (or since quiet)
  double turned_rad_ = 0.0;  ///< turned since then
  double sum_ss_ = 0.0;      ///< kappa's least squares: sum of distance^2
  double sum_es_ = 0.0;      ///< and of error x distance
  double kappa_ = 0.0;
  std::int64_t corrections_ = 0;
  std::int64_t refused_ = 0;
  double corrected_rad_ = 0.0;
};

}  // namespace dbhg::perception

#pragma once

// Exploration: WallFollow (sonar or laser; paper section 4.2; the library's SonarWallFollow),
// CoverageExplore, the coverage explorer that serves EXPLORE in the library (its
// SonarCoverageExplore and LaserCoverageExplore), and Wander.

#include <array>
#include <cstdint>

#include "behaviors/common.h"
#include "core/behavior.h"

namespace dbhg::behaviors {

/// Follows the wall on one side at follow_m from the robot's flank. The wall is a line through
/// two returns on that side (the side sonars at 90 deg front and rear, or the laser beams at
/// 90 and 60 deg); the turn rate corrects the distance error and the wall angle. A wall ahead
/// inside front_m makes it turn away (in place when very close). Without a wall within lost_m
/// it arcs towards the side for round_s (rounding the wall's end) and then drives straight
/// into the open until it meets the next wall, which makes it an explorer that does not orbit
/// an isolated obstacle. When sonar is present,
/// turns in place and reversing check the rear ring, which the laser cannot see.
/// Votes `vote` (2) whenever its range sensor has data.
/// Params: sensor (sonar|laser, required), side (left|right, left), follow_m (0.5),
/// front_m (0.7), lost_m (1.5), round_s (3), max_speed_m_s (0.35), max_rot_rad_s (0.8), vote.
class WallFollow final : public core::Behavior {
 protected:
  core::ConfigureResult DoConfigure(const core::Params& params) noexcept override;
  void DoReset() noexcept override { wall_seen_us_ = -1; }
  double DoTick(const core::State& state, core::Action* action) noexcept override;

 private:
  struct Wall {
    bool found = false;
    double gap_m = 0.0;      ///< flank to wall
    double angle_rad = 0.0;  ///< wall direction relative to the heading
  };
  Wall FindWall(const core::State& state) const noexcept;
  bool SwingBlocked(const core::State& state, double turn_sign) const noexcept;

  struct Config {
    RangeSensor sensor = RangeSensor::kSonar;
    double side = 1.0;  // +1 left, -1 right
    double follow_m = 0.5;
    double front_m = 0.7;
    double lost_m = 1.5;
    double k_dist = 1.2;   // [rad/s per m]
    double k_angle = 1.0;  // [1/s]
    double vote = 2.0;
    std::int64_t round_us = 3000000;
    SpeedLimits limits{0.35, 0.8};
  };
  Config config_;
  std::int64_t wall_seen_us_ = -1;  ///< when a wall was last found on the side
};

/// Coverage explorer (serves EXPLORE as SonarCoverageExplore and LaserCoverageExplore): drives
/// towards the least-visited open direction. Where the robot has been comes from the state's
/// visit grid (core::VisitGrid), which the controller keeps across hierarchies, so that a second
/// search does not cover again what the first one did. Every tick it measures, for kDirections
/// headings (5 deg apart, all round), how far a corridor of the robot's width plus margin_m is
/// free of range returns (the laser ahead, the sonar ring all round). Every decide_s (sooner
/// when the chosen heading closes up) it picks the heading whose free ray, out to look_m, crosses
/// the least-visited cells (sum of 1 / (1 + visits) per cell) less turn_cost per radian of turn,
/// among those free for at least open_m; a doorway shows up as an open ray into unvisited cells.
/// It steers along the free heading nearest to the chosen one, centres itself between close side
/// returns, turns in place beyond 50 deg (after checking the rear swing with the sonar ring) and
/// slows with the free distance ahead. Without progress (less than 0.25 m in stuck_s while
/// commanding motion) it marks the cells ahead as a dead end (its own overlay on the grid, kept
/// for this hierarchy), backs off briefly and decides again. Frontier pull: when the state's grid
/// has a frontier (the controller's breadth-first search over the cells its laser has seen
/// free, for the nearest one beside a cell never seen), each decision adds frontier_gain *
/// cos(difference) to each heading's score towards the search path's waypoint 2 m out: the way
/// to ground not yet seen (round the end of a wall that hides a doorway) even when no free ray of
/// look_m reaches it.
/// Remembered walls (map_clip, the sonar explorer): a sonar ring sees a wall only when a
/// transducer faces it within about 40 deg, so what a heading looks like free depends on where
/// the robot faces, and near walls every turn towards the chosen heading showed it closed and
/// another open (in a corner, a new heading every second or two and no progress, the laser
/// failed: docs/MISSIONS.md). When choosing, each heading's free distance is also cut at the
/// first cell the state's grid holds as a wall by the laser's returns (VisitGrid::Walled: what
/// the laser saw before it went off; a sonar's return lies anywhere across its cone and is not
/// used), which does not turn with the robot. Steering still goes by the sensor alone.
/// Votes `vote` whenever its range sensor has data. Params: sensor (sonar|laser, required),
/// look_m (4.0), open_m (0.7), margin_m (0.08), decide_s (1.0), turn_cost (0.6),
/// discount (0.8 per cell), opening_gain (3), frontier_gain (2; 0: off), stuck_s (5),
/// map_clip (1; 0: off), max_speed_m_s (0.5), max_rot_rad_s (0.8), vote (2).
class CoverageExplore final : public core::Behavior {
 public:
  static constexpr int kDirections = 72;  ///< candidate headings, 5 deg apart

 protected:
  core::ConfigureResult DoConfigure(const core::Params& params) noexcept override;
  void DoReset() noexcept override;
  double DoTick(const core::State& state, core::Action* action) noexcept override;

 private:
  void MeasureFree(const core::State& state) noexcept;
  void AddReturn(double x_m, double y_m, double bearing_rad) noexcept;
  /// Visits of the cell holding the world point, dead-end marks included; VisitGrid::kOutside
  /// outside the grid.
  int Visits(const core::VisitGrid& grid, double x_m, double y_m) const noexcept;
  void FindDoorways(const core::State& state) noexcept;
  void Decide(const core::State& state, const core::Pose2& pose) noexcept;
  /// Free distance (for the paddle tips) along candidate heading k before the first cell of the
  /// grid the laser saw as a wall; kInf when none within look_m.
  double MapFreeM(const core::VisitGrid& grid, const core::Pose2& pose, int k) const noexcept;
  bool SwingBlocked(const core::State& state, double turn_sign) const noexcept;

  struct Config {
    RangeSensor sensor = RangeSensor::kSonar;
    double look_m = 4.0;
    double open_m = 0.7;
    double margin_m = 0.08;
    double turn_cost = 0.6;
    double opening_gain = 3.0;
    double frontier_gain = 2.0;
    double discount = 0.8;
    bool map_clip = true;
    double vote = 2.0;
    std::int64_t decide_us = 1000000;
    std::int64_t stuck_us = 5000000;
    SpeedLimits limits{0.5, 0.8};
  };
  Config config_;
  static constexpr int kGridCells = core::VisitGrid::kCells * core::VisitGrid::kCells;
  /// Dead ends found by this hierarchy's run, added to the state's visits (same cells).
  std::array<std::uint8_t, kGridCells> dead_ends_{};

  std::array<double, kDirections> free_m_{};  ///< per robot-frame heading k * 5 deg
  /// Nearest returns (squared distances from the centre) per sector, from the last MeasureFree.
  struct Around {
    double left2 = kInf;         ///< 45 to 135 deg
    double right2 = kInf;        ///< -135 to -45 deg
    double front_left2 = kInf;   ///< 0 to 100 deg
    double front_right2 = kInf;  ///< -100 to 0 deg
    double rear_left2 = kInf;    ///< 90 to 180 deg
    double rear_right2 = kInf;   ///< -180 to -90 deg
  };
  Around around_;
  struct Doorway {
    double x_m = 0.0;  ///< centre of the gap, robot frame
    double y_m = 0.0;
  };
  static constexpr int kMaxDoorways = 4;
  std::array<Doorway, kMaxDoorways> doors_{};
  int door_count_ = 0;
  bool goal_set_ = false;
  double goal_rad_ = 0.0;  ///< chosen heading, odometry frame
  std::int64_t decided_us_ = 0;
  double steer_sign_ = 0.0;
  double turn_sign_ = 0.0;      ///< turning in place (+1 left, -1 right), 0 when not
  bool turn_reversed_ = false;  ///< this turn in place was reversed once (a blocked swing)
  std::int64_t turn_until_us_ = -1;
  // Progress watch.
  core::Pose2 watch_pose_;
  std::int64_t watch_us_ = -1;
  core::Pose2 long_watch_pose_;
  std::int64_t long_watch_us_ = -1;
  std::int64_t backoff_until_us_ = -1;
};

/// Wander: drives at cruise speed and changes its turn rate at random intervals (xorshift,
/// `seed`), steering away from sonar returns inside avoid_m and turning in place inside
/// stop_m. Votes `vote` (1). Params: seed, avoid_m (1.0), stop_m (0.3), max_speed_m_s (0.3),
/// max_rot_rad_s (0.6), vote.
class Wander final : public core::Behavior {
 protected:
  core::ConfigureResult DoConfigure(const core::Params& params) noexcept override;
  void DoReset() noexcept override;
  double DoTick(const core::State& state, core::Action* action) noexcept override;

 private:
  double NextUniform() noexcept;  ///< [0, 1)
  std::uint64_t seed_ = 0x9E3779B97F4A7C15ULL;
  std::uint64_t rng_ = 0x9E3779B97F4A7C15ULL;
  double avoid_m_ = 1.0;
  double stop_m_ = 0.3;
  double vote_ = 1.0;
  SpeedLimits limits_{0.3, 0.6};
  double wander_rate_ = 0.0;
  std::int64_t next_change_us_ = 0;
  double escape_sign_ = 0.0;
};

}  // namespace dbhg::behaviors

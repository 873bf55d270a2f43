#pragma once

// State: the snapshot of sensor data and time a behavior sees in one tick. Plain fixed-size
// data, filled by the controller from the bus and by tests by hand.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "common/geometry.h"
#include "core/visit_grid.h"
#include "core/vocabulary.h"

namespace dbhg::core {

/// Stamp of data never received.
inline constexpr std::int64_t kNever = -1;

/// [m, m, rad] (common/geometry.h).
using geometry::Pose2;

/// Wheel-encoder odometry; serves the data sources `position` and `odometry`.
struct OdometryData {
  std::int64_t stamp_us = kNever;
  Pose2 pose;
  double velocity_m_s = 0.0;
  double rotation_velocity_rad_s = 0.0;
  bool stalled = false;
  bool motors_enabled = true;
};

/// Sonar ring; transducer poses in the robot frame (x forward, y left) travel with the data.
struct SonarData {
  static constexpr int kCapacity = 16;
  std::int64_t stamp_us = kNever;
  int count = 0;
  float max_range_m = 4.335F;  ///< a reading at or above it means nothing was seen
  float min_range_m = 0.1F;
  float cone_rad = 0.26F;
  std::array<float, kCapacity> range_m{};
  std::array<float, kCapacity> x_m{};
  std::array<float, kCapacity> y_m{};
  std::array<float, kCapacity> yaw_rad{};
};

/// One laser scan, counterclockwise from angle_min_rad in the scanner frame.
struct LaserData {
  static constexpr int kCapacity = 361;
  std::int64_t stamp_us = kNever;
  int count = 0;
  float angle_min_rad = 0.0F;
  float angle_increment_rad = 0.0F;
  float range_max_m = 8.19F;  ///< a reading at or above it means nothing was seen
  float mount_x_m = 0.0F;
  float mount_y_m = 0.0F;
  float mount_yaw_rad = 0.0F;
  std::array<float, kCapacity> range_m{};

  /// Beam i's bearing in the robot frame.
  float BearingRad(int i) const noexcept {
    return mount_yaw_rad + angle_min_rad + angle_increment_rad * static_cast<float>(i);
  }

  /// cos and sin of BearingRad(i): from the tables below when they are current (the controller
  /// keeps them), else computed (a scan filled by hand without UpdateBearings()).
  void Direction(int i, double* c, double* s) const noexcept {
    if (BearingsCurrent()) {
      *c = static_cast<double>(cos_bearing[static_cast<std::size_t>(i)]);
      *s = static_cast<double>(sin_bearing[static_cast<std::size_t>(i)]);
    } else {
      const double b = static_cast<double>(BearingRad(i));
      *c = std::cos(b);
      *s = std::sin(b);
    }
  }

  /// cos and sin of BearingRad(i) for i < count, so that behaviors need no trigonometry per
  /// beam. The controller refreshes them whenever the scan geometry changes; code that fills a
  /// LaserData by hand calls UpdateBearings() after setting count and the angles.
  std::array<float, kCapacity> cos_bearing{};
  std::array<float, kCapacity> sin_bearing{};
  /// The geometry the tables were computed for (count, angles, mount yaw); see UpdateBearings().
  bool BearingsCurrent() const noexcept {
    return bearings_count_ == count && bearings_min_ == angle_min_rad &&
           bearings_increment_ == angle_increment_rad && bearings_yaw_ == mount_yaw_rad;
  }
  void UpdateBearings() noexcept {
    const int n = count < 0 ? 0 : (count > kCapacity ? kCapacity : count);
    for (int i = 0; i < n; ++i) {
      const double b = static_cast<double>(BearingRad(i));
      cos_bearing[i] = static_cast<float>(std::cos(b));
      sin_bearing[i] = static_cast<float>(std::sin(b));
    }
    bearings_count_ = count;
    bearings_min_ = angle_min_rad;
    bearings_increment_ = angle_increment_rad;
    bearings_yaw_ = mount_yaw_rad;
  }

 private:
  int bearings_count_ = -1;
  float bearings_min_ = 0.0F;
  float bearings_increment_ = 0.0F;
  float bearings_yaw_ = 0.0F;
};

struct Blob {
  std::uint32_t color_rgb = 0;  ///< 0xRRGGBB
  int area_px = 0;
  float x_px = 0.0F;
  float y_px = 0.0F;
  int left_px = 0;
  int right_px = 0;
  int top_px = 0;
  int bottom_px = 0;
  float range_m = -1.0F;     ///< < 0 when unknown
  float bearing_rad = 0.0F;  ///< robot frame, left positive
};

struct BlobData {
  static constexpr int kCapacity = 16;
  std::int64_t stamp_us = kNever;
  int image_width_px = 0;
  int image_height_px = 0;
  float fov_h_rad = 0.0F;
  float camera_pan_rad = 0.0F;
  float camera_tilt_rad = 0.0F;
  int count = 0;
  std::array<Blob, kCapacity> blobs{};
};

enum class Paddles : std::uint8_t { kOpen = 0, kClosed = 1, kMoving = 2 };
enum class Lift : std::uint8_t { kDown = 0, kUp = 1, kMoving = 2 };

struct GripperData {
  std::int64_t stamp_us = kNever;
  Paddles paddles = Paddles::kOpen;
  Lift lift = Lift::kDown;
  float paddle_gap_m = 0.0F;
  float lift_height_m = 0.0F;
  bool inner_beam_broken = false;
  bool outer_beam_broken = false;
  bool holding = false;
};

struct BumperData {
  static constexpr int kCapacity = 10;
  std::int64_t stamp_us = kNever;
  int count = 0;
  std::array<bool, kCapacity> pressed{};
  std::array<float, kCapacity> x_m{};
  std::array<float, kCapacity> y_m{};

  bool AnyPressed() const noexcept {
    for (int i = 0; i < count; ++i) {
      if (pressed[i]) return true;
    }
    return false;
  }
};

struct State {
  std::int64_t now_us = 0;  ///< tick time: sim time in lockstep, monotonic time in real time
  std::int64_t tick = 0;
  OdometryData odometry;
  SonarData sonar;
  LaserData laser;
  BlobData blobs;
  GripperData gripper;
  BumperData bumpers;
  /// Where the robot has been (odometry frame), marked by the controller from each odometry
  /// message and kept across hierarchies; by tests by hand (Mark()).
  VisitGrid visits;

  /// When the data source was last received, or kNever.
  std::int64_t StampUs(DataSource d) const noexcept {
    switch (d) {
      case DataSource::kPosition:
      case DataSource::kOdometry:
        return odometry.stamp_us;
      case DataSource::kSonar:
        return sonar.stamp_us;
      case DataSource::kLaser:
        return laser.stamp_us;
      case DataSource::kBlobfinder:
        return blobs.stamp_us;
      case DataSource::kGripper:
        return gripper.stamp_us;
      case DataSource::kBumpers:
        return bumpers.stamp_us;
      case DataSource::kPoseEstimate:
      case DataSource::kMap:
        // Both follow every odometry message: the estimate corrects it on entry, the grid marks
        // the cell it reaches (Controller::OnOdometry).
        return odometry.stamp_us;
    }
    return kNever;
  }
  bool Has(DataSource d) const noexcept { return StampUs(d) != kNever; }
  /// Age of the data source at now_us; the largest int64 when never received.
  std::int64_t AgeUs(DataSource d) const noexcept {
    const std::int64_t s = StampUs(d);
    return s == kNever ? std::numeric_limits<std::int64_t>::max() : now_us - s;
  }
};

}  // namespace dbhg::core

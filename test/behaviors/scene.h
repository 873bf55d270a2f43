#pragma once

// Constructed sensor states for the behavior tests: a 2-D world of wall segments and round
// posts, ray cast into the P2AT's 16 sonars (reference poses, three rays per cone) and a SICK
// LMS200 (181 or 361 beams) at its reference mount, plus helpers for blobs, gripper and bumpers.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "behaviors/common.h"
#include "core/state.h"

namespace dbhg::behaviors::test {

/// Front-most point of the robot (the gripper's paddle tips): gaps ahead start here.
inline constexpr double kReach = kFrontReachM;

struct Segment {
  double x0, y0, x1, y1;
};
struct Post {
  double x, y, radius;
};

class Scene {
 public:
  Scene& Wall(double x0, double y0, double x1, double y1) {
    walls_.push_back({x0, y0, x1, y1});
    return *this;
  }
  Scene& AddPost(double x, double y, double radius) {
    posts_.push_back({x, y, radius});
    return *this;
  }
  /// A hallway along +x from x0 to x1, walls at y = y_right and y = y_left.
  Scene& Hallway(double x0, double x1, double y_right, double y_left) {
    Wall(x0, y_left, x1, y_left);
    return Wall(x0, y_right, x1, y_right);
  }

  /// Forgets where the renders have been.
  void ClearVisits() { visits_.Clear(); }

  /// Distance along the ray from (x, y) at angle a to the first surface, or max_m.
  double Cast(double x, double y, double a, double max_m) const {
    const double dx = std::cos(a);
    const double dy = std::sin(a);
    double best = max_m;
    for (const Segment& s : walls_) {
      const double ex = s.x1 - s.x0;
      const double ey = s.y1 - s.y0;
      const double den = dx * ey - dy * ex;
      if (std::abs(den) < 1e-12) continue;
      const double t = ((s.x0 - x) * ey - (s.y0 - y) * ex) / den;
      const double u = ((s.x0 - x) * dy - (s.y0 - y) * dx) / den;
      if (t > 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
    }
    for (const Post& p : posts_) {
      const double fx = x - p.x;
      const double fy = y - p.y;
      const double b = fx * dx + fy * dy;
      const double c = fx * fx + fy * fy - p.radius * p.radius;
      const double disc = b * b - c;
      if (disc < 0.0) continue;
      const double t = -b - std::sqrt(disc);
      if (t > 0.0) best = std::min(best, t);
    }
    return best;
  }

  /// A state with odometry, sonar and laser rendered at `pose`, stamped now_us. The scene keeps
  /// a visit grid across renders and marks the pose in it, as the controller does from each
  /// odometry message; the state carries a copy.
  core::State Render(const core::Pose2& pose, std::int64_t now_us = 1000000,
                     int laser_beams = 361) const {
    core::State s;
    s.now_us = now_us;
    s.odometry.stamp_us = now_us;
    s.odometry.pose = pose;
    visits_.Mark(pose.x_m, pose.y_m, now_us);
    s.visits = visits_;
    RenderSonar(pose, now_us, &s.sonar);
    RenderLaser(pose, now_us, laser_beams, &s.laser);
    return s;
  }

  void RenderSonar(const core::Pose2& pose, std::int64_t now_us, core::SonarData* sonar) const {
    // [x_mm, y_mm, heading_deg] from ../shared/p2at_reference.yaml.
    static constexpr double kPoses[16][3] = {
        {147, 136, 90},    {193, 119, 50},     {227, 79, 30},     {245, 27, 10},
        {245, -27, -10},   {227, -79, -30},    {193, -119, -50},  {147, -136, -90},
        {-144, -136, -90}, {-189, -119, -130}, {-223, -79, -150}, {-241, -27, -170},
        {-241, 27, 170},   {-223, 79, 150},    {-189, 119, 130},  {-144, 136, 90}};
    sonar->stamp_us = now_us;
    sonar->count = 16;
    const double c = std::cos(pose.theta_rad);
    const double sn = std::sin(pose.theta_rad);
    for (int i = 0; i < 16; ++i) {
      const double lx = kPoses[i][0] / 1000.0;
      const double ly = kPoses[i][1] / 1000.0;
      const double yaw = kPoses[i][2] * M_PI / 180.0;
      sonar->x_m[i] = static_cast<float>(lx);
      sonar->y_m[i] = static_cast<float>(ly);
      sonar->yaw_rad[i] = static_cast<float>(yaw);
      const double wx = pose.x_m + c * lx - sn * ly;
      const double wy = pose.y_m + sn * lx + c * ly;
      const double max_m = static_cast<double>(sonar->max_range_m);
      double r = max_m;
      const double half_cone = static_cast<double>(sonar->cone_rad) / 2.0;
      for (double off : {-half_cone, 0.0, half_cone}) {
        r = std::min(r, Cast(wx, wy, pose.theta_rad + yaw + off, max_m));
      }
      sonar->range_m[i] = static_cast<float>(r);
    }
  }

  void RenderLaser(const core::Pose2& pose, std::int64_t now_us, int beams,
                   core::LaserData* laser) const {
    laser->stamp_us = now_us;
    laser->count = beams;
    laser->angle_min_rad = static_cast<float>(-M_PI / 2.0);
    laser->angle_increment_rad = static_cast<float>(M_PI / (beams - 1));
    laser->mount_x_m = 0.160F;
    laser->mount_y_m = 0.007F;
    laser->mount_yaw_rad = 0.0F;
    const double c = std::cos(pose.theta_rad);
    const double sn = std::sin(pose.theta_rad);
    const double mx = pose.x_m + c * 0.160 - sn * 0.007;
    const double my = pose.y_m + sn * 0.160 + c * 0.007;
    for (int i = 0; i < beams; ++i) {
      const double b = static_cast<double>(laser->BearingRad(i));
      laser->range_m[i] = static_cast<float>(
          Cast(mx, my, pose.theta_rad + b, static_cast<double>(laser->range_max_m)));
    }
  }

 private:
  std::vector<Segment> walls_;
  std::vector<Post> posts_;
  mutable core::VisitGrid visits_;  // marked by Render(), like the controller's
};

/// A blob of colour rgb at bearing (robot frame) and range, 320 x 240 image, 60 deg FOV.
inline void AddBlob(core::State* s, std::uint32_t rgb, double bearing_rad, double range_m,
                    int area_px = 400) {
  core::BlobData& b = s->blobs;
  b.stamp_us = s->now_us;
  b.image_width_px = 320;
  b.image_height_px = 240;
  b.fov_h_rad = static_cast<float>(60.0 * M_PI / 180.0);
  core::Blob& blob = b.blobs[b.count++];
  blob.color_rgb = rgb;
  blob.area_px = area_px;
  blob.bearing_rad = static_cast<float>(bearing_rad);
  blob.range_m = static_cast<float>(range_m);
  blob.x_px = static_cast<float>(160.0 - (bearing_rad - static_cast<double>(b.camera_pan_rad)) /
                                             (M_PI / 3.0) * 320.0);
  blob.y_px = 120.0F;
}

/// Blobfinder data with no blob.
inline void NoBlobs(core::State* s, double camera_pan_rad = 0.0) {
  s->blobs.stamp_us = s->now_us;
  s->blobs.image_width_px = 320;
  s->blobs.image_height_px = 240;
  s->blobs.count = 0;
  s->blobs.camera_pan_rad = static_cast<float>(camera_pan_rad);
}

inline void SetGripper(core::State* s, core::Paddles paddles, core::Lift lift, bool inner,
                       bool outer, bool holding) {
  core::GripperData& g = s->gripper;
  g.stamp_us = s->now_us;
  g.paddles = paddles;
  g.lift = lift;
  g.inner_beam_broken = inner;
  g.outer_beam_broken = outer;
  g.holding = holding;
}

/// Five front and five rear bumpers (the P2AT's bumper rings); pressed: indexes.
inline void SetBumpers(core::State* s, std::initializer_list<int> pressed) {
  core::BumperData& b = s->bumpers;
  b.stamp_us = s->now_us;
  b.count = 10;
  for (int i = 0; i < 10; ++i) {
    const bool front = i < 5;
    const double lateral = (2 - (i % 5)) * 0.1;  // i = 0: left end, 4: right end (front)
    b.x_m[i] = static_cast<float>(front ? 0.313 : -0.313);
    b.y_m[i] = static_cast<float>(front ? lateral : -lateral);
    b.pressed[i] = false;
  }
  for (int i : pressed) b.pressed[i] = true;
}

}  // namespace dbhg::behaviors::test

#pragma once

// Stand-ins for the P2AT behaviors of a Find/Get hierarchy (paper Table 6a), doing comparable
// work per tick: projecting every laser beam and sonar into the robot frame, searching the scan
// for the widest gap, matching blobs by colour. bench_controller reports the planned Find/Get
// with them beside its headline figures (the same hierarchy with behaviors/' implementations), so
// that a change of tick time can be told apart from a change in behaviors/; they are not the
// real behaviors and make no claim to drive a robot well.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "core/behavior.h"
#include "core/hierarchy_description.h"
#include "core/registry.h"
#include "core/state.h"

namespace dbhg::test::bench {

/// Laser: is anything inside the path rectangle ahead? Turns to the more open side. Vote 7 close.
class LaserAround final : public core::Behavior {
 protected:
  core::ConfigureResult DoConfigure(const core::Params& p) noexcept override {
    threshold_m_ = p.NumberOr("threshold_m", 0.6);
    half_width_m_ = p.NumberOr("half_width_m", 0.3);
    vote_ = p.NumberOr("vote_close", 7.0);
    return threshold_m_ > 0.0 ? core::ConfigureResult::Ok()
                              : core::ConfigureResult::Bad("threshold_m > 0");
  }
  double DoTick(const core::State& s, core::Action* a) noexcept override {
    const core::LaserData& l = s.laser;
    bool close = false;
    double left = 0.0, right = 0.0;
    // The controller keeps cos/sin of every beam's bearing with the scan: no trigonometry here.
    for (int i = 0; i < l.count; ++i) {
      const float r = l.range_m[i];
      const float x = l.mount_x_m + r * l.cos_bearing[i];
      const float y = l.mount_y_m + r * l.sin_bearing[i];
      if (x > 0.0F && static_cast<double>(x) < threshold_m_ &&
          std::abs(static_cast<double>(y)) < half_width_m_) {
        close = true;
      }
      (l.sin_bearing[i] > 0.0F ? left : right) += std::min(static_cast<double>(r), 3.0);
    }
    if (!close) return 0.0;
    a->SetVelocity(0.05);
    a->SetRotationVelocity(left >= right ? 0.6 : -0.6);
    return vote_;
  }

 private:
  double threshold_m_ = 0.6, half_width_m_ = 0.3, vote_ = 7.0;
};

/// Sonar: the same over the ring, vote 4 close.
class SonarAround final : public core::Behavior {
 protected:
  double DoTick(const core::State& s, core::Action* a) noexcept override {
    const core::SonarData& so = s.sonar;
    bool close = false;
    double left = 0.0, right = 0.0;
    for (int i = 0; i < so.count; ++i) {
      const double r = static_cast<double>(so.range_m[i]);
      const double yaw = static_cast<double>(so.yaw_rad[i]);
      const double x = static_cast<double>(so.x_m[i]) + r * std::cos(yaw);
      const double y = static_cast<double>(so.y_m[i]) + r * std::sin(yaw);
      if (x > 0.0 && x < 0.6 && std::abs(y) < 0.3) close = true;
      (so.yaw_rad[i] > 0.0F ? left : right) += std::min(r, 3.0);
    }
    if (!close) return 0.0;
    a->SetVelocity(0.0);
    a->SetRotationVelocity(left >= right ? 0.5 : -0.5);
    return 4.0;
  }
};

/// Explore: heads for the middle of the widest free gap in the laser scan. Vote 1.
class LaserWander final : public core::Behavior {
 protected:
  double DoTick(const core::State& s, core::Action* a) noexcept override {
    const core::LaserData& l = s.laser;
    int best_start = 0, best_len = 0, start = 0, len = 0;
    for (int i = 0; i < l.count; ++i) {
      if (l.range_m[i] > 1.5F) {
        if (len == 0) start = i;
        if (++len > best_len) {
          best_len = len;
          best_start = start;
        }
      } else {
        len = 0;
      }
    }
    const double bearing =
        best_len > 0 ? static_cast<double>(l.BearingRad(best_start + best_len / 2)) : 0.0;
    a->SetVelocity(best_len > 0 ? 0.3 : 0.0);
    a->SetRotationVelocity(std::clamp(0.8 * bearing, -0.8, 0.8));
    return 1.0;
  }
};

inline int FindBlob(const core::BlobData& b, std::uint32_t rgb, int tolerance) {
  int best = -1;
  for (int i = 0; i < b.count; ++i) {
    const std::uint32_t c = b.blobs[i].color_rgb;
    bool match = true;
    for (unsigned shift = 0; shift <= 16; shift += 8) {
      const int d =
          static_cast<int>((c >> shift) & 0xFFU) - static_cast<int>((rgb >> shift) & 0xFFU);
      match = match && std::abs(d) <= tolerance;
    }
    if (match && (best < 0 || b.blobs[i].area_px > b.blobs[best].area_px)) best = i;
  }
  return best;
}

/// VisualTrackObject: turns to and approaches the largest blob of its colour. Vote 5 when seen.
class BlobTrack final : public core::Behavior {
 protected:
  double DoTick(const core::State& s, core::Action* a) noexcept override {
    const int i = FindBlob(s.blobs, 0xFFFF00U, 40);
    if (i < 0) return 0.0;
    const core::Blob& b = s.blobs.blobs[i];
    a->SetRotationVelocity(std::clamp(1.2 * static_cast<double>(b.bearing_rad), -0.8, 0.8));
    a->SetVelocity(b.range_m > 0.5F ? 0.25 : 0.05);
    return 5.0;
  }
};

/// Points the camera at the blob (vote 3), or sweeps (vote 1).
class CameraTrack final : public core::Behavior {
 protected:
  void DoReset() noexcept override { phase_ = 0.0; }
  double DoTick(const core::State& s, core::Action* a) noexcept override {
    const int i = FindBlob(s.blobs, 0xFFFF00U, 40);
    if (i >= 0) {
      a->SetCamera({s.blobs.camera_pan_rad + 0.5F * s.blobs.blobs[i].bearing_rad, 0.0F});
      return 3.0;
    }
    phase_ += 0.1;
    a->SetCamera({static_cast<float>(0.8 * std::sin(phase_)), 0.0F});
    return 1.0;
  }

 private:
  double phase_ = 0.0;
};

/// Grab: closes the paddles once the outer beam is broken. Vote 6.
class Grab final : public core::Behavior {
 protected:
  double DoTick(const core::State& s, core::Action* a) noexcept override {
    if (s.gripper.holding) {
      a->SetGripper(core::GripperCommand::kLiftUp);
      return 2.0;
    }
    a->SetGripper(s.gripper.outer_beam_broken ? core::GripperCommand::kClose
                                              : core::GripperCommand::kOpen);
    return 6.0;
  }
};

/// GoToXY on odometry. Vote 2.
class GoToXY final : public core::Behavior {
 protected:
  core::ConfigureResult DoConfigure(const core::Params& p) noexcept override {
    if (!p.Number("x") || !p.Number("y")) return core::ConfigureResult::Missing("x and y");
    x_ = *p.Number("x");
    y_ = *p.Number("y");
    return core::ConfigureResult::Ok();
  }
  double DoTick(const core::State& s, core::Action* a) noexcept override {
    const core::Pose2& p = s.odometry.pose;
    const double dx = x_ - p.x_m, dy = y_ - p.y_m;
    const double d = std::hypot(dx, dy);
    if (d < 0.05) return 0.0;
    const double err = std::remainder(std::atan2(dy, dx) - p.theta_rad, 2.0 * M_PI);
    a->SetRotationVelocity(std::clamp(1.5 * err, -0.8, 0.8));
    a->SetVelocity(std::abs(err) > 0.5 ? 0.0 : std::min(0.4, d));
    return 2.0;
  }

 private:
  double x_ = 0.0, y_ = 0.0;
};

/// A trivial action (the BehaviorTree.CPP comparison): writes one control, vote 1.
class Trivial final : public core::Behavior {
 protected:
  double DoTick(const core::State& s, core::Action* a) noexcept override {
    a->SetVelocity(static_cast<double>(s.tick & 1));
    return 1.0;
  }
};

inline void Register(core::Registry* r) {
  r->behaviors.Add<LaserAround>("bench_laser_around");
  r->behaviors.Add<SonarAround>("bench_sonar_around");
  r->behaviors.Add<LaserWander>("bench_wander");
  r->behaviors.Add<BlobTrack>("bench_visual_track");
  r->behaviors.Add<CameraTrack>("bench_camera_track");
  r->behaviors.Add<Grab>("bench_grab");
  r->behaviors.Add<GoToXY>("bench_go_to_xy");
  r->behaviors.Add<Trivial>("bench_trivial");
}

/// The stand-in for a behaviors/ implementation (and its sensor), bench_trivial for the rest.
inline const char* StandInFor(std::string_view implementation, std::string_view sensor) {
  if (implementation == "around_obstacle") {
    return sensor == "laser" ? "bench_laser_around" : "bench_sonar_around";
  }
  if (implementation == "approach_target" || implementation == "visual_track_object") {
    return "bench_visual_track";
  }
  if (implementation == "coverage_explore" || implementation == "wander") return "bench_wander";
  if (implementation == "locate_target") return "bench_camera_track";
  if (implementation == "grab") return "bench_grab";
  if (implementation == "go_to_xy" || implementation == "go_to_xyt") return "bench_go_to_xy";
  return "bench_trivial";
}

/// `planned` with every behavior replaced by its stand-in: the same shape, arbiters, gates and
/// conditions (evaluated by the registry's predicates), other behaviors' work.
inline core::HierarchyDescription WithStandIns(core::HierarchyDescription planned) {
  for (auto& n : planned.nodes) {
    if (n.kind != core::NodeKind::kBehavior) continue;
    n.type.Assign(StandInFor(n.type.view(), n.params.Text("sensor").value_or("")));
  }
  return planned;
}

inline core::NodeDescription Node(core::NodeKind kind, int parent, const char* type, int rank,
                                  int controls, double vote_max) {
  core::NodeDescription n;
  n.kind = kind;
  n.parent = parent;
  n.type.Assign(type);
  n.name.Assign(type);
  n.rank = rank;
  n.vote_min = 0.0;
  n.vote_max = vote_max;
  n.controls = controls;
  return n;
}

/// BehaviorTree.CPP's comparison tree (DESIGN.md section 9): 2 arbiters over 6 trivial actions
/// under a root, 9 nodes.
inline core::HierarchyDescription Trivial8(std::int64_t id) {
  using core::NodeKind;
  core::HierarchyDescription d;
  d.id = id;
  d.name.Assign("trivial");
  d.nodes.push(Node(NodeKind::kArbiter, -1, "utility_fusion", 0, 15, 100));
  for (int g = 0; g < 2; ++g) {
    const int parent = static_cast<int>(d.nodes.size());
    d.nodes.push(Node(NodeKind::kArbiter, 0, "utility_fusion", 0, 15, 100));
    for (int i = 0; i < 3; ++i)
      d.nodes.push(Node(NodeKind::kBehavior, parent, "bench_trivial", 0, 1, 1));
  }
  return d;
}

}  // namespace dbhg::test::bench

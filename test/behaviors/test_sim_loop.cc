// The behaviors in closed loop with the ODE simulator and the real controller::Controller, no
// bus (test/behaviors/controller_loop.h): the simulator's frame messages go into the controller
// as ubf_controller receives them, a hand-written description (the one the sequencer plans for
// the OP) is handed to it as a received UBF_HIERARCHY, one Controller::Tick per frame, and its
// command is the simulator's. These are the paper's tasks: Deliver to (5.5, -5.5), the hallway
// to (5, 4) with and without VFH, and Find/Get then Drop of the first target of the power world.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "behaviors/registry.h"
#include "dbhg/device_cmd_t.hpp"
#include "dbhg/device_t.hpp"
#include "dbhg/truth_t.hpp"
#include "sim_ode/simulator.h"
#include "sim_ode/world.h"
#include "test/behaviors/controller_loop.h"

namespace dbhg::behaviors::test {
namespace {

const std::string kWorlds = std::string(DBHG_WORLDS_DIR);

struct NodeSpec {
  const char* name;
  const char* type;
  int parent;
  int rank;
  double vote_min;
  double vote_max;
  core::ControlMask controls;
  std::vector<std::pair<const char*, double>> numbers;
  std::vector<std::pair<const char*, const char*>> texts;
  std::vector<std::pair<int, bool>> gates;
};

constexpr core::ControlMask kDrive =
    core::Bit(core::Control::kVelocity) | core::Bit(core::Control::kRotationVelocity);
constexpr core::ControlMask kGrip = core::Bit(core::Control::kGripper);
constexpr core::ControlMask kCam = core::Bit(core::Control::kCamera);

sim::WorldSpec WithCapacity(sim::WorldSpec w, double capacity_wh) {
  if (capacity_wh > 0.0) w.battery.capacity_wh = capacity_wh;
  return w;
}

class Loop {
 public:
  explicit Loop(const std::string& world, double capacity_wh = 0.0)
      : Loop(WithCapacity(sim::LoadWorld(world), capacity_wh)) {}
  explicit Loop(const sim::WorldSpec& world)
      : sim_(world, sim::SimOptions{}), registry_(std::make_unique<core::Registry>()) {
    REQUIRE(RegisterAll(registry_.get()));
    loop_ = std::make_unique<ControllerLoop>(registry_.get());
  }

  void Dispatch(
      std::int64_t id, const std::vector<NodeSpec>& nodes,
      const std::vector<std::pair<const char*, std::vector<std::pair<const char*, double>>>>&
          conditions,
      const std::vector<std::pair<const char*, const char*>>& condition_texts = {}) {
    core::HierarchyDescription d;
    d.id = id;
    d.data_mask = static_cast<std::int64_t>(core::kAllData);
    for (const NodeSpec& n : nodes) {
      core::NodeDescription nd;
      nd.kind =
          n.type == std::string("highest_activation") || n.type == std::string("utility_fusion")
              ? core::NodeKind::kArbiter
              : core::NodeKind::kBehavior;
      nd.parent = n.parent;
      nd.type.Assign(n.type);
      nd.name.Assign(n.name);
      nd.rank = n.rank;
      nd.vote_min = n.vote_min;
      nd.vote_max = n.vote_max;
      nd.controls = n.controls;
      for (const auto& [k, v] : n.numbers) nd.params.AddNumber(k, v);
      for (const auto& [k, v] : n.texts) nd.params.AddText(k, v);
      for (const auto& [c, v] : n.gates)
        REQUIRE(nd.gates.push(core::GateTerm{static_cast<std::int16_t>(c), v}));
      REQUIRE(d.nodes.push(nd));
    }
    for (const auto& [name, params] : conditions) {
      core::ConditionDescription c;
      c.name.Assign(name);
      for (const auto& [k, v] : params) c.params.AddNumber(k, v);
      for (const auto& [k, v] : condition_texts) c.params.AddText(k, v);
      REQUIRE(d.conditions.push(c));
    }
    loop_->Dispatch(d);
  }

  /// One frame through the controller: sensors in, one tick, its command into the simulator.
  void Step() {
    loop_->Step(&sim_);
    last_v_ = loop_->cmd().velocity_m_s;
    last_w_ = loop_->cmd().rotation_velocity_rad_s;
    if (sim_.collisions() != last_collisions_) {
      last_collisions_ = sim_.collisions();
      if (std::getenv("DBHG_TRACE") != nullptr) {
        const sim::Pose2 p = sim_.truth_pose();
        std::printf("  t=%.1f collision %d at (%.2f, %.2f, %.0f deg), winner %d, v %.2f w %.2f\n",
                    sim_.now_s(), last_collisions_, p.x_m, p.y_m, p.theta_rad * 180.0 / 3.14159265,
                    last_winner_, last_v_, last_w_);
      }
    }
    // The winner of the velocity, for switch counting.
    const int w = loop_->winner(core::Control::kVelocity);
    if (w != last_winner_) {
      ++switches_;
      last_winner_ = w;
    }
  }

  void Trace(double every_s) {
    const sim::Pose2 p = sim_.truth_pose();
    const core::State& state_ = loop_->controller().state();
    // DBHG_TRACE=1 prints every every_s; DBHG_TRACE=0.1 (any number below 1) every that many
    // seconds.
    const char* trace = std::getenv("DBHG_TRACE");
    if (trace != nullptr && std::atof(trace) > 0.0 && std::atof(trace) < 1.0)
      every_s = std::atof(trace);
    if (trace != nullptr && std::fmod(sim_.now_s() + 1e-6, every_s) < 0.1) {
      std::printf(
          "  t=%.1f truth (%.2f, %.2f, %.0f deg) winner %d v %.2f w %.2f beams %d%d hold %d blobs "
          "%d",
          sim_.now_s(), p.x_m, p.y_m, p.theta_rad * 180.0 / 3.14159265, last_winner_, last_v_,
          last_w_, state_.gripper.inner_beam_broken, state_.gripper.outer_beam_broken,
          state_.gripper.holding, state_.blobs.count);
      if (state_.blobs.count > 0) {
        std::printf(" b0 rgb %06x area %d range %.2f bearing %.2f", state_.blobs.blobs[0].color_rgb,
                    state_.blobs.blobs[0].area_px,
                    static_cast<double>(state_.blobs.blobs[0].range_m),
                    static_cast<double>(state_.blobs.blobs[0].bearing_rad));
      }
      std::printf(" stalled %d\n", state_.odometry.stalled);
    }
  }

  /// Steps until every condition holds or `timeout_s` of sim time passes; @return sim time.
  double RunUntilAll(double timeout_s) {
    while (sim_.now_s() < timeout_s) {
      Step();
      Trace(1.0);
      const int count = loop_->status().condition_count;
      bool all = count > 0;
      for (int i = 0; i < count; ++i) all &= loop_->condition(i) == core::ConditionValue::kTrue;
      if (all) return sim_.now_s();
    }
    return -1.0;
  }

  sim::Simulator& sim() { return sim_; }
  const controller::Controller& controller() const { return loop_->controller(); }
  int switches() const { return switches_; }
  /// The node that won the velocity at the last step (-1: none).
  int winner() const { return last_winner_; }
  /// Every condition of the running hierarchy holds.
  bool AllHold() {
    const int count = loop_->status().condition_count;
    bool all = count > 0;
    for (int i = 0; i < count; ++i) all &= loop_->condition(i) == core::ConditionValue::kTrue;
    return all;
  }

 private:
  sim::Simulator sim_;
  std::unique_ptr<core::Registry> registry_;
  std::unique_ptr<ControllerLoop> loop_;
  int last_winner_ = -2;
  double last_v_ = 0.0;
  double last_w_ = 0.0;
  int switches_ = 0;
  int last_collisions_ = 0;
};

double TruthError(const sim::Simulator& s, double x, double y) {
  const sim::Pose2 p = s.truth_pose();
  return std::hypot(p.x_m - x, p.y_m - y);
}

// Deliver (Table 5): GOTO_XYT (5.5, -5.5, 0) under AVOID_OBSTACLE_TARGET, as Table 6b "Both".
std::vector<NodeSpec> Deliver(bool vfh = false, double x = 5.5, double y = -5.5,
                              bool theta = true) {
  std::vector<NodeSpec> n = {
      {"root", "highest_activation", -1, 2, 0, 7, kDrive, {}, {}, {}},
      {"LaserAroundObstacle",
       "around_obstacle",
       0,
       2,
       0,
       7,
       kDrive,
       {{"threshold_m", 0.6}, {"vote_close", 7}},
       {{"sensor", "laser"}},
       {}},
      {"SonarAroundObstacle",
       "around_obstacle",
       0,
       2,
       0,
       4,
       kDrive,
       {{"threshold_m", 0.6}, {"vote_close", 4}},
       {{"sensor", "sonar"}},
       {}},
  };
  if (theta) {
    n.push_back(
        {"GoToXYT", "go_to_xyt", 0, 1, 3, 3, kDrive, {{"x", x}, {"y", y}, {"theta", 0.0}}, {}, {}});
  } else {
    n.push_back({"GoToXY", "go_to_xy", 0, 1, 3, 3, kDrive, {{"x", x}, {"y", y}}, {}, {}});
  }
  if (vfh) {
    n.push_back({"VFH",
                 "vfh",
                 0,
                 1,
                 6,
                 6,
                 kDrive,
                 {{"x", x}, {"y", y}, {"threshold", 400}, {"s_max", 18}},
                 {},
                 {}});
  }
  return n;
}

TEST_CASE("Deliver: GoToXYT with both avoiders reaches (5.5, -5.5) in the power world", "[sim]") {
  Loop loop(kWorlds + "/power.yaml");
  loop.Dispatch(1, Deliver(),
                {{"desired-x-location", {{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}}},
                 {"desired-y-location", {{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}}},
                 {"desired-theta", {{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}}}});
  const double t = loop.RunUntilAll(120.0);
  std::printf(
      "deliver: done at %.1f s sim, truth error %.3f m, collisions %d, velocity switches %d\n", t,
      TruthError(loop.sim(), 5.5, -5.5), loop.sim().collisions(), loop.switches());
  CHECK(t > 0.0);
  CHECK(TruthError(loop.sim(), 5.5, -5.5) < 0.3);
  CHECK(loop.sim().collisions() == 0);
}

// Placing what it carries (docs/BEHAVIORS.md): Deliver's GOTO_XYT with lead_m 0.42 (where the
// gripper holds a target) ends with that point, not the centre, at (5.5, -5.5) facing theta 0.
// The conditions read lead_m too, so the OP completes there. Without lead_m the point ends 0.42 m
// east of the goal, outside this check.
TEST_CASE("Deliver with lead_m puts the point ahead of the robot at the goal", "[sim]") {
  Loop loop(kWorlds + "/power.yaml");
  const std::vector<std::pair<const char*, double>> goal = {
      {"x", 5.5}, {"y", -5.5}, {"theta", 0.0}, {"lead_m", 0.42}};
  std::vector<NodeSpec> n = Deliver();
  n[3].numbers = goal;
  loop.Dispatch(
      1, n, {{"desired-x-location", goal}, {"desired-y-location", goal}, {"desired-theta", goal}});
  const double t = loop.RunUntilAll(120.0);
  const sim::Pose2 p = loop.sim().truth_pose();
  const double ahead_x = p.x_m + 0.42 * std::cos(p.theta_rad);
  const double ahead_y = p.y_m + 0.42 * std::sin(p.theta_rad);
  std::printf(
      "deliver with lead: done at %.1f s, the point ahead %.3f m from the goal, centre %.3f m\n", t,
      std::hypot(ahead_x - 5.5, ahead_y + 5.5), TruthError(loop.sim(), 5.5, -5.5));
  CHECK(t > 0.0);
  CHECK(std::hypot(ahead_x - 5.5, ahead_y + 5.5) < 0.3);
  CHECK(loop.sim().collisions() == 0);
}

// The P2AT's footprint in the robot frame, counterclockwise: the body (626 x 505 mm,
// p2at_reference.yaml) and the gripper's paddles to their tips 0.50 m ahead, 0.13 m either side
// of the axis (sim_ode/p2at.h: a 0.22 m gap between paddles 2 cm thick).
constexpr double kFootprint[8][2] = {{-0.313, -0.2525}, {0.313, -0.2525}, {0.313, -0.13},
                                     {0.50, -0.13},     {0.50, 0.13},     {0.313, 0.13},
                                     {0.313, 0.2525},   {-0.313, 0.2525}};

double PointSegment(double px, double py, double ax, double ay, double bx, double by) {
  const double dx = bx - ax;
  const double dy = by - ay;
  const double len2 = dx * dx + dy * dy;
  const double t =
      len2 > 0.0 ? std::clamp(((px - ax) * dx + (py - ay) * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(px - ax - t * dx, py - ay - t * dy);
}

double SegmentSegment(const double (&a)[2], const double (&b)[2], const double (&c)[2],
                      const double (&d)[2]) {
  auto cross = [](const double(&o)[2], const double(&p)[2], const double(&q)[2]) {
    return (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0]);
  };
  if (cross(c, d, a) * cross(c, d, b) < 0.0 && cross(a, b, c) * cross(a, b, d) < 0.0) return 0.0;
  return std::min({PointSegment(a[0], a[1], c[0], c[1], d[0], d[1]),
                   PointSegment(b[0], b[1], c[0], c[1], d[0], d[1]),
                   PointSegment(c[0], c[1], a[0], a[1], b[0], b[1]),
                   PointSegment(d[0], d[1], a[0], a[1], b[0], b[1])});
}

/// The world's static geometry as segments with a half thickness: walls, box faces, cylinders
/// (a point with the radius).
struct Obstacle {
  double a[2];
  double b[2];
  double half_m;
};
std::vector<Obstacle> Obstacles(const sim::WorldSpec& w) {
  std::vector<Obstacle> out;
  for (const auto& wall : w.walls)
    out.push_back({{wall.from.x, wall.from.y}, {wall.to.x, wall.to.y}, wall.thickness_m / 2});
  for (const auto& box : w.boxes) {
    const double c = std::cos(box.yaw_rad);
    const double s = std::sin(box.yaw_rad);
    double p[4][2];
    const double hx[4] = {-1, 1, 1, -1};
    const double hy[4] = {-1, -1, 1, 1};
    for (int i = 0; i < 4; ++i) {
      const double x = hx[i] * box.size_x_m / 2;
      const double y = hy[i] * box.size_y_m / 2;
      p[i][0] = box.center.x + c * x - s * y;
      p[i][1] = box.center.y + s * x + c * y;
    }
    for (int i = 0; i < 4; ++i)
      out.push_back({{p[i][0], p[i][1]}, {p[(i + 1) % 4][0], p[(i + 1) % 4][1]}, 0.0});
  }
  for (const auto& cyl : w.cylinders)
    out.push_back({{cyl.center.x, cyl.center.y}, {cyl.center.x, cyl.center.y}, cyl.radius_m});
  return out;
}

/// Distance from the robot's centre at (x, y) to the nearest obstacle surface.
double CentreClearance(const std::vector<Obstacle>& obstacles, double x, double y) {
  double best = 1e9;
  for (const Obstacle& o : obstacles)
    best = std::min(best, PointSegment(x, y, o.a[0], o.a[1], o.b[0], o.b[1]) - o.half_m);
  return best;
}

/// Distance from the footprint at pose (x, y, theta) to the nearest obstacle surface; <= 0 when
/// the robot would stand inside something.
double FootprintClearance(const std::vector<Obstacle>& obstacles, double x, double y,
                          double theta) {
  double p[8][2];
  for (int i = 0; i < 8; ++i) {
    p[i][0] = x + std::cos(theta) * kFootprint[i][0] - std::sin(theta) * kFootprint[i][1];
    p[i][1] = y + std::sin(theta) * kFootprint[i][0] + std::cos(theta) * kFootprint[i][1];
  }
  double best = 1e9;
  for (int i = 0; i < 8; ++i) {
    for (const Obstacle& o : obstacles)
      best = std::min(best, SegmentSegment(p[i], p[(i + 1) % 8], o.a, o.b) - o.half_m);
  }
  return best;
}

// Goal poses near walls and corners (docs/BEHAVIORS.md, "Near a wall"): Deliver's hierarchy
// (GoToXYT under both avoiders) drives to 20 poses of the power world, one after the other, the
// robot's centre 0.5 to 1.5 m from the nearest wall surface (the corners' within 1.2 m of two),
// headings all round (18 deg apart; many face a wall). Every pose is feasible: its footprint
// (body and paddles) clears every wall, box and post by at least 0.1 m, which the test checks
// from the world file first. Each is reached (every condition holds) within 60 s of sim time,
// with at most 2 changes of the velocity's winner once the robot is within 1 m of the goal
// (truth), and without contact.
TEST_CASE("GoToXYT with Deliver's avoiders reaches poses near walls and corners without see-saw",
          "[sim]") {
  const double goals[20][2] = {{6.0, -3.0},  {6.3, -6.3},  {3.0, -6.2},  {-1.0, -6.35},
                               {-5.5, -6.0}, {-6.3, -5.8}, {-6.0, -1.5}, {-6.3, -0.3},
                               {-2.0, -6.0}, {0.5, -5.8},  {5.0, -6.4},  {6.35, -4.5},
                               {5.8, -1.0},  {6.2, 1.5},   {6.4, 3.5},   {6.0, 6.0},
                               {3.5, 6.3},   {1.0, 5.6},   {5.5, 5.8},   {6.3, 0.0}};
  const std::vector<Obstacle> obstacles = Obstacles(sim::LoadWorld(kWorlds + "/power.yaml"));
  for (int k = 0; k < 20; ++k) {
    const double theta = std::remainder(k * 18.0 * 3.14159265358979 / 180.0, 2 * 3.14159265358979);
    INFO("goal " << k << " (" << goals[k][0] << ", " << goals[k][1] << ", " << theta << ")");
    const double centre = CentreClearance(obstacles, goals[k][0], goals[k][1]);
    CHECK(centre >= 0.5);
    CHECK(centre <= 1.5);
    CHECK(FootprintClearance(obstacles, goals[k][0], goals[k][1], theta) >= 0.1);
  }
  Loop loop(kWorlds + "/power.yaml", 259.2);
  int worst_changes = 0;
  double worst_s = 0.0;
  for (int k = 0; k < 20; ++k) {
    const double x = goals[k][0];
    const double y = goals[k][1];
    const double theta = std::remainder(k * 18.0 * 3.14159265358979 / 180.0, 2 * 3.14159265358979);
    std::vector<NodeSpec> n = Deliver(false, x, y, true);
    n[3].numbers = {{"x", x}, {"y", y}, {"theta", theta}};
    const std::vector<std::pair<const char*, double>> goal = {{"x", x}, {"y", y}, {"theta", theta}};
    loop.Dispatch(
        10 + k, n,
        {{"desired-x-location", goal}, {"desired-y-location", goal}, {"desired-theta", goal}});
    const double t0 = loop.sim().now_s();
    int changes = 0;
    int last = -2;
    bool reached = false;
    while (loop.sim().now_s() < t0 + 60.0) {
      loop.Step();
      loop.Trace(1.0);
      if (TruthError(loop.sim(), x, y) < 1.0) {
        if (last != -2 && loop.winner() != last) ++changes;
        last = loop.winner();
      }
      if (loop.AllHold()) {
        reached = true;
        break;
      }
    }
    const double took = loop.sim().now_s() - t0;
    std::printf(
        "near wall %2d: (%.1f, %.1f, %4.0f deg) %s in %.1f s, truth error %.3f m, winner changes "
        "in the "
        "last metre %d, collisions %d\n",
        k, x, y, theta * 180.0 / 3.14159265358979, reached ? "reached" : "NOT reached", took,
        TruthError(loop.sim(), x, y), changes, loop.sim().collisions());
    INFO("goal " << k << " (" << x << ", " << y << ", " << theta << ")");
    CHECK(reached);
    CHECK(changes <= 2);
    CHECK(TruthError(loop.sim(), x, y) < 0.35);  // the tolerance (0.1 m) plus the odometry's drift
    worst_changes = std::max(worst_changes, changes);
    worst_s = std::max(worst_s, took);
  }
  std::printf(
      "near walls: slowest %.1f s, most winner changes in the last metre %d, collisions %d\n",
      worst_s, worst_changes, loop.sim().collisions());
  CHECK(loop.sim().collisions() == 0);
}

TEST_CASE("Hallway to (5, 4): GoToXY with the avoiders, then with VFH added", "[sim]") {
  const std::vector<std::pair<const char*, std::vector<std::pair<const char*, double>>>> goal = {
      {"desired-x-location", {{"x", 5.0}, {"y", 4.0}}},
      {"desired-y-location", {{"x", 5.0}, {"y", 4.0}}}};
  Loop base(kWorlds + "/hallway.yaml");
  base.Dispatch(1, Deliver(false, 5.0, 4.0, false), goal);
  const double t_base = base.RunUntilAll(120.0);
  Loop vfh(kWorlds + "/hallway.yaml");
  vfh.Dispatch(1, Deliver(true, 5.0, 4.0, false), goal);
  const double t_vfh = vfh.RunUntilAll(120.0);
  std::printf("hallway baseline: %.1f s, truth error %.3f m, collisions %d, switches %d\n", t_base,
              TruthError(base.sim(), 5.0, 4.0), base.sim().collisions(), base.switches());
  std::printf("hallway vfh:      %.1f s, truth error %.3f m, collisions %d, switches %d\n", t_vfh,
              TruthError(vfh.sim(), 5.0, 4.0), vfh.sim().collisions(), vfh.switches());
  // Both reach the goal without contact; VFH (the add-on) gets there sooner and with fewer
  // switches of the winning behavior than the see-saw of GoToXY and the avoiders (paper Fig. 3).
  CHECK(t_base > 0.0);
  CHECK(TruthError(base.sim(), 5.0, 4.0) < 0.3);
  CHECK(base.sim().collisions() == 0);
  CHECK(t_vfh > 0.0);
  CHECK(TruthError(vfh.sim(), 5.0, 4.0) < 0.3);
  CHECK(vfh.sim().collisions() == 0);
  CHECK(t_vfh < t_base);
  CHECK(vfh.switches() < base.switches());
}

// Find/Get as our library plans it (Table 6a, "Both" or "Sonar"): one driving group under
// highest_activation, Grab and LocateTarget on their own controls, fused at the root. Grab
// (sequence 2) is gated on the completion of VISUAL_TRACK_OBJECT (target-visible, condition 0).
// The explorers' parameters as lib.yaml gives them (the last one is the vote).
const std::vector<std::pair<const char*, double>> kExploreParams = {
    {"look_m", 4.0}, {"open_m", 0.7}, {"max_speed_m_s", 0.6}, {"vote", 2.0}};

void DispatchFindGet(Loop* loop, std::int64_t id, bool laser) {
  std::vector<NodeSpec> n = {
      {"root", "utility_fusion", -1, 1, 0, 6, core::kAllControls, {}, {}, {}},
      {"drive", "highest_activation", 0, 1, 0, 6, kDrive, {}, {}, {}},
      {"SonarApproachTarget",
       "approach_target",
       1,
       1,
       0,
       5,
       kDrive,
       {},
       {{"sensor", "sonar"}, {"color", "yellow"}},
       {}},
      {"SonarCoverageExplore",
       "coverage_explore",
       1,
       1,
       0,
       2,
       kDrive,
       kExploreParams,
       {{"sensor", "sonar"}},
       {}},
      {"Grab", "grab", 0, 1, 0, 5, kGrip, {}, {}, {{0, true}}},
      {"LocateTarget", "locate_target", 0, 1, 0, 1, kCam, {}, {{"color", "yellow"}}, {}},
  };
  if (laser) {
    n.insert(n.begin() + 2, NodeSpec{"LaserApproachTarget",
                                     "approach_target",
                                     1,
                                     1,
                                     0,
                                     6,
                                     kDrive,
                                     {},
                                     {{"sensor", "laser"}, {"color", "yellow"}},
                                     {}});
    std::vector<std::pair<const char*, double>> laser_params = kExploreParams;
    laser_params.back().second = 3.0;  // vote 3, as lib.yaml
    n.insert(n.begin() + 5, NodeSpec{"LaserCoverageExplore",
                                     "coverage_explore",
                                     1,
                                     1,
                                     0,
                                     3,
                                     kDrive,
                                     laser_params,
                                     {{"sensor", "laser"}},
                                     {}});
  }
  loop->Dispatch(
      id, n, {{"target-visible", {}}, {"target-in-gripper", {}}, {"carrying", {}}, {"lift-up", {}}},
      {{"color", "yellow"}});
}

void CollectFirstTarget(bool laser) {
  INFO((laser ? "laser and sonar" : "sonar only"));
  // The real pack: this loop has no Resource Manager, so every device stays on, and the world's
  // scaled 2.7 Wh (sized for the power experiment's strategies) would be empty after about 150 s.
  Loop loop(kWorlds + "/power.yaml", 259.2);
  DispatchFindGet(&loop, 2, laser);
  const double t_get = loop.RunUntilAll(300.0);
  std::printf("%s find/get: done at %.1f s sim, holding %d, collisions %d\n",
              laser ? "both " : "sonar", t_get, loop.sim().gripper().holding() ? 1 : 0,
              loop.sim().collisions());
  REQUIRE(t_get > 0.0);
  CHECK(loop.sim().gripper().holding());
  // Table 6a's Find/Get has no obstacle avoider: through the real controller (its laser-corrected
  // pose and visit map feeding the explorers) the robot touches an obstacle once, at about
  // (1.2, 1.6), on its way to the target, in both variants (driven bare by core::Hierarchy it did
  // not). Reported, not asserted; Deliver and Drop carry the avoiders and must touch nothing.
  const int collisions_find_get = loop.sim().collisions();

  // Deliver (Table 6b): carrying the target to (5.5, -5.5), facing 0.
  std::vector<NodeSpec> deliver = Deliver();
  if (!laser) deliver.erase(deliver.begin() + 1);  // no LaserAroundObstacle
  loop.Dispatch(3, deliver,
                {{"desired-x-location", {{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}}},
                 {"desired-y-location", {{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}}},
                 {"desired-theta", {{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}}}});
  const double t_deliver = loop.RunUntilAll(t_get + 120.0);
  std::printf(
      "%s deliver: done at %.1f s sim, still holding %d, truth error %.3f m, collisions %d\n",
      laser ? "both " : "sonar", t_deliver, loop.sim().gripper().holding() ? 1 : 0,
      TruthError(loop.sim(), 5.5, -5.5), loop.sim().collisions());
  REQUIRE(t_deliver > 0.0);
  CHECK(loop.sim().gripper().holding());

  // Drop (Table 6c).
  loop.Dispatch(4,
                {{"root", "highest_activation", -1, 1, 0, 5, kGrip, {}, {}, {}},
                 {"Release", "release", 0, 1, 0, 5, kGrip, {}, {}, {}}},
                {{"not-carrying", {}}, {"gripper-open", {}}, {"lift-down", {}}});
  const double t_drop = loop.RunUntilAll(t_deliver + 30.0);
  std::printf("%s drop: done at %.1f s sim, target state %d\n", laser ? "both " : "sonar", t_drop,
              loop.sim().target_state(0));
  CHECK(t_drop > 0.0);
  CHECK_FALSE(loop.sim().gripper().holding());
  CHECK(loop.sim().target_state(0) == dbhg::truth_t::TARGET_DELIVERED);  // inside the delivery area
  CHECK(loop.sim().collisions() == collisions_find_get);
}

TEST_CASE("Collection cycle, laser and sonar: Find/Get, Deliver and Drop the first target",
          "[sim]") {
  CollectFirstTarget(true);
}

// The first target's Find/Get, Deliver and Drop (with the laser, or on the sonar alone).
void FirstCycle(Loop* loop, bool laser) {
  DispatchFindGet(loop, 2, laser);
  REQUIRE(loop->RunUntilAll(300.0) > 0.0);
  std::vector<NodeSpec> deliver = Deliver();
  if (!laser) deliver.erase(deliver.begin() + 1);
  loop->Dispatch(3, deliver,
                 {{"desired-x-location", {{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}}},
                  {"desired-y-location", {{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}}},
                  {"desired-theta", {{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}}}});
  REQUIRE(loop->RunUntilAll(loop->sim().now_s() + 120.0) > 0.0);
  loop->Dispatch(4,
                 {{"root", "highest_activation", -1, 1, 0, 5, kGrip, {}, {}, {}},
                  {"Release", "release", 0, 1, 0, 5, kGrip, {}, {}, {}}},
                 {{"not-carrying", {}}, {"gripper-open", {}}, {"lift-down", {}}});
  REQUIRE(loop->RunUntilAll(loop->sim().now_s() + 30.0) > 0.0);
}

// The laser switched off in the simulator (no Resource Manager in this loop).
void LaserOff(Loop* loop) {
  dbhg::device_cmd_t off{};
  off.request_id = 1;
  off.count = 1;
  off.device[0] = dbhg::device_t::LASER;
  loop->sim().ApplyDeviceCommand(off);
}

TEST_CASE("Second target, in the cluttered room (informational)", "[.][sim]") {
  for (bool laser : {true, false}) {
    // The real pack (259.2 Wh): the world's scaled 2.7 Wh is empty after about 180 s.
    Loop loop(kWorlds + "/power.yaml", 259.2);
    FirstCycle(&loop, laser);
    const double t0 = loop.sim().now_s();
    DispatchFindGet(&loop, 5, laser);
    const double t = loop.RunUntilAll(t0 + 600.0);
    const sim::Pose2 p = loop.sim().truth_pose();
    std::printf(
        "%s second find/get: %.1f s after the first drop (at %.1f s), at (%.2f, %.2f), stuck %d, "
        "collisions %d, "
        "battery %.0f %%\n",
        laser ? "both " : "sonar", t < 0 ? -1.0 : t - t0, t0, p.x_m, p.y_m,
        loop.sim().stuck() ? 1 : 0, loop.sim().collisions(), loop.sim().battery().charge_pct());
  }
}
// The laser fails for good once the first target is delivered (tools/fault-trials laser_fails,
// docs/RELIABILITY.md): the second Find/Get runs on the sonar from the delivery corner, where
// the first cycle's visits crowd the grid.
TEST_CASE("Second Find/Get on the sonar after the laser failed at the delivery corner", "[sim]") {
  Loop loop(kWorlds + "/power.yaml", 259.2);
  FirstCycle(&loop, true);
  LaserOff(&loop);
  const double t0 = loop.sim().now_s();
  DispatchFindGet(&loop, 5, false);
  double t = -1.0;
  for (double until = t0 + 10.0; until <= t0 + 200.0 + 1e-9 && t < 0.0; until += 10.0) {
    t = loop.RunUntilAll(until);
    const sim::Pose2 p = loop.sim().truth_pose();
    std::printf("  %.0f s: (%.2f, %.2f) %.2f rad\n", loop.sim().now_s() - t0, p.x_m, p.y_m,
                p.theta_rad);
  }
  const sim::Pose2 p = loop.sim().truth_pose();
  std::printf(
      "laser failed, sonar second find/get: %.1f s (from %.1f s), at (%.2f, %.2f), "
      "collisions %d\n",
      t < 0 ? -1.0 : t - t0, t0, p.x_m, p.y_m, loop.sim().collisions());
  CHECK(t > 0.0);
  CHECK(loop.sim().gripper().holding());
}

TEST_CASE("Collection cycle, sonar only: Find/Get, Deliver and Drop the first target", "[sim]") {
  CollectFirstTarget(false);
}

constexpr double kOdometryScale = 0.006;

// Predictive's first cycle (docs/MISSIONS.md): the laser sees the start for 0.5 s and is then
// switched off; Find/Get and Deliver run on the sonar. The wheels' radius errors are drawn twice
// the default (odometry_scale 0.006), so the raw odometry's heading drifts by degrees in metres.
// (Measured, seed 1: raw 15.7 deg and 2.39 m off at the end of Deliver, the estimate 6.1 deg and
// 0.81 m, 9 walls; at 0.01 the turning scale error dominates and kappa, a per-metre rate, makes
// it worse: 13.2 deg raw, 23.9 estimated.) The side sonars' walls (core/perception/wall_heading.h)
// keep the controller's estimate: at the end of Deliver its heading and position are compared with
// the truth and with the raw odometry's.
struct SonarLegs {
  double raw_rad = 0.0;  ///< heading error of the raw odometry at the end of Deliver
  double est_rad = 0.0;  ///< and of the controller's estimate
  double raw_m = 0.0;
  double est_m = 0.0;
  std::int64_t walls = 0;
  int learnt = 0;
};

// The laser on for `glimpse_s` (0: never), then sonar Find/Get and Deliver.
SonarLegs RunSonarLegs(double glimpse_s) {
  sim::WorldSpec world = WithCapacity(sim::LoadWorld(kWorlds + "/power.yaml"), 259.2);
  world.noise.odometry_scale = kOdometryScale;
  Loop loop(world);
  while (loop.sim().now_s() < glimpse_s) loop.Step();  // the laser's glimpse: the start's scans
  LaserOff(&loop);
  DispatchFindGet(&loop, 2, false);
  const double t_get = loop.RunUntilAll(300.0);
  REQUIRE(t_get > 0.0);
  std::vector<NodeSpec> deliver = Deliver();
  deliver.erase(deliver.begin() + 1);  // no LaserAroundObstacle
  loop.Dispatch(3, deliver,
                {{"desired-x-location", {{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}}},
                 {"desired-y-location", {{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}}},
                 {"desired-theta", {{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}}}});
  const double t_deliver = loop.RunUntilAll(t_get + 120.0);
  REQUIRE(t_deliver > 0.0);
  const sim::Pose2 truth = loop.sim().truth_pose();
  const sim::Pose2 odometry = loop.sim().odometry_pose();
  const core::Pose2 estimate = loop.controller().state().odometry.pose;
  const auto& walls = loop.controller().laser_odometry().walls();
  SonarLegs r;
  r.raw_rad = std::abs(std::remainder(odometry.theta_rad - truth.theta_rad, 2 * 3.14159265358979));
  r.est_rad = std::abs(std::remainder(estimate.theta_rad - truth.theta_rad, 2 * 3.14159265358979));
  r.raw_m = std::hypot(odometry.x_m - truth.x_m, odometry.y_m - truth.y_m);
  r.est_m = std::hypot(estimate.x_m - truth.x_m, estimate.y_m - truth.y_m);
  r.walls = walls.corrections();
  r.learnt = walls.learnt();
  std::printf(
      "sonar legs (laser %.1f s): find/get %.1f s, deliver %.1f s; heading error raw "
      "%.1f deg, estimate %.1f deg; position error raw %.2f m, estimate %.2f m; %lld "
      "walls, %d directions learnt from the sonar, kappa %.4f rad/m\n",
      glimpse_s, t_get, t_deliver, r.raw_rad * 57.2958, r.est_rad * 57.2958, r.raw_m, r.est_m,
      static_cast<long long>(r.walls), r.learnt, walls.kappa());
  return r;
}

TEST_CASE("Sonar legs after a glimpse of the laser: the walls keep the heading and the drift rate",
          "[sim]") {
  const SonarLegs r = RunSonarLegs(0.5);
  CHECK(r.walls >= 3);
  CHECK(r.est_rad < 0.5 * r.raw_rad);
  CHECK(r.est_m < 0.5 * r.raw_m);
}

// With the laser off from the start (predictive's first cycle when no scan came before the
// laser went off, results/power_real30 seed 30) the walls' directions come from the sonar's own
// (WallHeadingConfig::learn_from_sonar). GoToXYT with its sonar avoider takes the robot 4 m
// south to the south wall and then 5.5 m west along it, 1 m off: the wall is learnt when first
// seen, and its later stretches hold the heading from there, and measure kappa, while the raw
// odometry drifts on.
TEST_CASE("Sonar walls with no laser at all: a direction learnt from the sonar holds the heading",
          "[sim]") {
  sim::WorldSpec world = WithCapacity(sim::LoadWorld(kWorlds + "/power.yaml"), 259.2);
  world.noise.odometry_scale = kOdometryScale;
  Loop loop(world);
  LaserOff(&loop);
  auto heading_error = [&loop](double theta_rad) {
    const double truth = loop.sim().truth_pose().theta_rad;
    return std::abs(std::remainder(theta_rad - truth, 2 * 3.14159265358979));
  };
  double heading_at_wall = -1.0;
  std::int64_t id = 2;
  for (const auto& [x, y] : {std::pair{0.0, -6.0}, std::pair{-5.5, -6.0}}) {
    std::vector<NodeSpec> go = Deliver(false, x, y);
    go.erase(go.begin() + 1);  // no LaserAroundObstacle
    loop.Dispatch(id++, go,
                  {{"desired-x-location", {{"x", x}, {"y", y}, {"theta", 0.0}}},
                   {"desired-y-location", {{"x", x}, {"y", y}, {"theta", 0.0}}},
                   {"desired-theta", {{"x", x}, {"y", y}, {"theta", 0.0}}}});
    REQUIRE(loop.RunUntilAll(loop.sim().now_s() + 120.0) > 0.0);
    if (heading_at_wall < 0.0) {
      heading_at_wall = heading_error(loop.controller().state().odometry.pose.theta_rad);
    }
  }
  const auto& walls = loop.controller().laser_odometry().walls();
  const double raw_rad = heading_error(loop.sim().odometry_pose().theta_rad);
  const double est_rad = heading_error(loop.controller().state().odometry.pose.theta_rad);
  std::printf(
      "sonar walls, no laser: heading error at the wall %.1f deg; at its end raw %.1f deg, "
      "estimate %.1f deg; %d directions learnt, %lld walls, kappa %.4f rad/m\n",
      heading_at_wall * 57.2958, raw_rad * 57.2958, est_rad * 57.2958, walls.learnt(),
      static_cast<long long>(walls.corrections()), walls.kappa());
  CHECK(walls.learnt() >= 1);
  CHECK(walls.corrections() >= 3);
  CHECK(est_rad < 0.5 * raw_rad);
}

}  // namespace
}  // namespace dbhg::behaviors::test

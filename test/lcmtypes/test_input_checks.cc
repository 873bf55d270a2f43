// The meaning checks of every received field (lcmtypes/bus/validate.cc, limits.h), the stamp rule,
// and the drop counters and rate-limited log of bus::Subscriber (docs/RELIABILITY.md). One test
// case per channel: the sample passes, and each mutation is dropped for its own reason.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/limits.h"
#include "test/lcmtypes/samples.h"

namespace {

using dbhg::samples::Fill;
namespace L = dbhg::bus::limits;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <class T>
struct Mutation {
  const char* what;
  std::function<void(T*)> apply;
  const char* reason;  // a substring of the reason Check() must give
};

/// The sample passes; every mutation of it fails with its reason.
template <class T>
void ExpectChecks(const std::vector<Mutation<T>>& mutations) {
  T valid{};
  Fill(&valid);
  REQUIRE(dbhg::bus::Check(valid) == nullptr);
  for (const auto& m : mutations) {
    T msg{};
    Fill(&msg);
    m.apply(&msg);
    const char* reason = dbhg::bus::Check(msg);
    INFO(m.what);
    REQUIRE(reason != nullptr);
    CHECK_THAT(std::string(reason), Catch::Contains(m.reason));
  }
}

/// Header mutations every type is checked for.
template <class T>
std::vector<Mutation<T>> HeaderMutations() {
  return {
      {"negative stamp", [](T* m) { m->header.utime = -4'800'000'000'000'000LL; }, "utime < 0"},
      {"negative seq", [](T* m) { m->header.seq = -1; }, "seq < 0"},
      {"frame below -1", [](T* m) { m->header.frame = -3; }, "frame < -1"},
  };
}

template <class T>
std::vector<Mutation<T>> With(std::vector<Mutation<T>> own) {
  auto all = HeaderMutations<T>();
  all.insert(all.end(), own.begin(), own.end());
  return all;
}

template <class T>
std::vector<std::uint8_t> Encode(const T& msg) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  REQUIRE(msg.encode(bytes.data(), 0, static_cast<int>(bytes.size())) ==
          static_cast<int>(bytes.size()));
  return bytes;
}

}  // namespace

TEST_CASE("P2AT_ODOMETRY: pose and velocities within what the robot can do", "[lcmtypes][input]") {
  using T = dbhg::odometry_t;
  ExpectChecks<T>(With<T>({
      {"NaN x", [](T* m) { m->x_m = kNaN; }, "position"},
      {"y beyond 1 km", [](T* m) { m->y_m = 1e6; }, "position"},
      {"infinite heading", [](T* m) { m->theta_rad = kInf; }, "theta_rad"},
      {"heading of 10 rad", [](T* m) { m->theta_rad = 10.0; }, "theta_rad"},
      {"velocity of 20 m/s", [](T* m) { m->velocity_m_s = 20.0; }, "velocity"},
      {"wheel NaN", [](T* m) { m->left_wheel_m_s = kNaN; }, "velocity"},
      {"wheel -10 m/s", [](T* m) { m->right_wheel_m_s = -10.0; }, "velocity"},
      {"rotation of 50 rad/s", [](T* m) { m->rotation_velocity_rad_s = 50.0; }, "rotation"},
  }));
}

TEST_CASE("P2AT_SONAR: readings within the board's limits", "[lcmtypes][input]") {
  using T = dbhg::sonar_t;
  ExpectChecks<T>(With<T>({
      {"count 17", [](T* m) { m->count = 17; }, "count"},
      {"count -1", [](T* m) { m->count = -1; }, "count"},
      {"max range 6 m", [](T* m) { m->max_range_m = 6.0F; }, "max_range_m"},
      {"max range NaN", [](T* m) { m->max_range_m = static_cast<float>(kNaN); }, "max_range_m"},
      {"min above max", [](T* m) { m->min_range_m = 4.5F; }, "min_range_m"},
      {"cone of 2 rad", [](T* m) { m->cone_rad = 2.0F; }, "cone_rad"},
      {"reading beyond the maximum", [](T* m) { m->range_m[3] = 4.4F; }, "range_m"},
      {"negative reading", [](T* m) { m->range_m[0] = -0.1F; }, "range_m"},
      {"infinite reading", [](T* m) { m->range_m[15] = static_cast<float>(kInf); }, "range_m"},
      {"transducer 3 m away", [](T* m) { m->pose_x_m[2] = 3.0F; }, "pose"},
      {"transducer yaw NaN", [](T* m) { m->pose_yaw_rad[5] = static_cast<float>(kNaN); }, "pose"},
  }));
  // Only the first `count` readings are read: a NaN beyond them is not a reason.
  T m{};
  Fill(&m);
  m.count = 4;
  m.range_m[10] = static_cast<float>(kNaN);
  CHECK(dbhg::bus::Check(m) == nullptr);
}

TEST_CASE("P2AT_LASER: an LMS200 scan and no more", "[lcmtypes][input]") {
  using T = dbhg::laser_t;
  ExpectChecks<T>(With<T>({
      {"count 362", [](T* m) { m->count = 362; }, "count"},
      {"count -5", [](T* m) { m->count = -5; }, "count"},
      {"angle_min NaN", [](T* m) { m->angle_min_rad = static_cast<float>(kNaN); }, "angle_min"},
      {"angle_min -4 rad", [](T* m) { m->angle_min_rad = -4.0F; }, "angle_min"},
      {"negative increment", [](T* m) { m->angle_increment_rad = -0.01F; }, "increment"},
      {"zero increment", [](T* m) { m->angle_increment_rad = 0.0F; }, "increment"},
      {"361 beams at 1 degree", [](T* m) { m->angle_increment_rad = 0.0174533F; }, "180 deg"},
      {"range_max 80 m", [](T* m) { m->range_max_m = 80.0F; }, "range_max_m"},
      {"range_max 0", [](T* m) { m->range_max_m = 0.0F; }, "range_max_m"},
      {"reading beyond range_max", [](T* m) { m->range_m[100] = 9.0F; }, "range_m"},
      {"NaN reading", [](T* m) { m->range_m[360] = static_cast<float>(kNaN); }, "range_m"},
      {"mount 2 m away", [](T* m) { m->mount_y_m = 2.0F; }, "mount"},
  }));
}

TEST_CASE("P2AT_BLOBS: blobs inside the image", "[lcmtypes][input]") {
  using T = dbhg::blobs_t;
  ExpectChecks<T>(With<T>({
      {"count 17", [](T* m) { m->count = 17; }, "count"},
      {"zero width", [](T* m) { m->image_width_px = 0; }, "image size"},
      {"huge height", [](T* m) { m->image_height_px = 30000; }, "image size"},
      {"fov 0", [](T* m) { m->fov_h_rad = 0.0F; }, "fov"},
      {"pan NaN", [](T* m) { m->camera_pan_rad = static_cast<float>(kNaN); }, "pan or tilt"},
      {"tilt 2 rad", [](T* m) { m->camera_tilt_rad = 2.0F; }, "pan or tilt"},
      {"colour beyond 24 bits", [](T* m) { m->blobs[0].color_rgb = 0x1000000; }, "color_rgb"},
      {"centroid beyond the image", [](T* m) { m->blobs[1].x_px = 400.0F; }, "centroid"},
      {"centroid NaN", [](T* m) { m->blobs[1].y_px = static_cast<float>(kNaN); }, "centroid"},
      {"box inverted", [](T* m) { m->blobs[2].left_px = 200; }, "bounding box"},
      {"box beyond the image", [](T* m) { m->blobs[2].bottom_px = 240; }, "bounding box"},
      {"area beyond the box", [](T* m) { m->blobs[3].area_px = 100000; }, "area_px"},
      {"negative area", [](T* m) { m->blobs[3].area_px = -1; }, "area_px"},
      {"range NaN", [](T* m) { m->blobs[4].range_m = static_cast<float>(kNaN); }, "range_m"},
      {"range 1 km", [](T* m) { m->blobs[4].range_m = 1000.0F; }, "range_m"},
      {"bearing 4 rad", [](T* m) { m->blobs[5].bearing_rad = 4.0F; }, "bearing_rad"},
  }));
  // The box's sides are whole pixels, the area is not: a row and a column of slack.
  T rounded{};
  Fill(&rounded);
  rounded.blobs[0].area_px = (9 + 1) * (21 + 1);  // its box is 9 x 21 px
  CHECK(dbhg::bus::Check(rounded) == nullptr);
  rounded.blobs[0].area_px = (9 + 1) * (21 + 1) + 1;
  CHECK(dbhg::bus::Check(rounded) != nullptr);
  T unknown_range{};
  Fill(&unknown_range);
  unknown_range.blobs[0].range_m = -1.0F;  // "unknown" (blob_t.lcm)
  CHECK(dbhg::bus::Check(unknown_range) == nullptr);
}

TEST_CASE("P2AT_GRIPPER: states and sizes of the 2-DOF gripper", "[lcmtypes][input]") {
  using T = dbhg::gripper_t;
  ExpectChecks<T>(With<T>({
      {"paddles 7", [](T* m) { m->paddles = 7; }, "paddles"},
      {"lift -1", [](T* m) { m->lift = -1; }, "lift"},
      {"gap 1 m", [](T* m) { m->paddle_gap_m = 1.0F; }, "paddle_gap_m"},
      {"gap NaN", [](T* m) { m->paddle_gap_m = static_cast<float>(kNaN); }, "paddle_gap_m"},
      {"lift height negative", [](T* m) { m->lift_height_m = -0.1F; }, "lift_height_m"},
  }));
}

TEST_CASE("P2AT_BUMPERS: switches on the robot", "[lcmtypes][input]") {
  using T = dbhg::bumpers_t;
  ExpectChecks<T>(With<T>({
      {"count 11", [](T* m) { m->count = 11; }, "count"},
      {"switch 5 m away", [](T* m) { m->pose_x_m[0] = 5.0F; }, "pose"},
      {"switch NaN", [](T* m) { m->pose_y_m[9] = static_cast<float>(kNaN); }, "pose"},
  }));
}

TEST_CASE("P2AT_FRAME: a period and known channel bits", "[lcmtypes][input]") {
  using T = dbhg::frame_t;
  ExpectChecks<T>(With<T>({
      {"period 0", [](T* m) { m->period_us = 0; }, "period_us"},
      {"period one hour", [](T* m) { m->period_us = 3'600'000'000LL; }, "period_us"},
      {"unknown channel bit", [](T* m) { m->channels |= 0x100; }, "channels"},
      {"republished -1", [](T* m) { m->republished = -1; }, "republished"},
  }));
}

TEST_CASE("P2AT_CMD: commands within the P2AT's maximum velocities", "[lcmtypes][input]") {
  using T = dbhg::cmd_t;
  ExpectChecks<T>(With<T>({
      {"hierarchy id -1", [](T* m) { m->hierarchy_id = -1; }, "hierarchy_id"},
      {"velocity 1.3 m/s", [](T* m) { m->velocity_m_s = 1.3; }, "velocity_m_s"},
      {"velocity NaN", [](T* m) { m->velocity_m_s = kNaN; }, "velocity_m_s"},
      {"rotation 6 rad/s", [](T* m) { m->rotation_velocity_rad_s = -6.0; }, "rotation"},
      {"gripper 9", [](T* m) { m->gripper = 9; }, "gripper"},
      {"pan infinite", [](T* m) { m->camera_pan_rad = static_cast<float>(kInf); }, "camera"},
  }));
  T at_max{};
  Fill(&at_max);
  at_max.velocity_m_s = -L::kMaxVelocityMS;
  at_max.rotation_velocity_rad_s = L::kMaxRotVelocityRadS;
  CHECK(dbhg::bus::Check(at_max) == nullptr);
}

TEST_CASE("P2AT_DEVICE_CMD: known devices, each once", "[lcmtypes][input]") {
  using T = dbhg::device_cmd_t;
  ExpectChecks<T>(With<T>({
      {"request id -2", [](T* m) { m->request_id = -2; }, "request_id"},
      {"count 9", [](T* m) { m->count = 9; }, "count"},
      {"device 8", [](T* m) { m->device[3] = 8; }, "device"},
      {"device twice", [](T* m) { m->device[3] = 1; }, "twice"},
  }));
}

TEST_CASE("P2AT_POWER: charge 0..100 % and a consistent battery", "[lcmtypes][input]") {
  using T = dbhg::power_t;
  ExpectChecks<T>(With<T>({
      // The flood of issue 14: the sequencer took 54,861 % and logged charge_restored.
      {"charge 54,861 %", [](T* m) { m->charge_pct = 54861.0; }, "charge_pct"},
      {"charge -1 %", [](T* m) { m->charge_pct = -1.0; }, "charge_pct"},
      {"charge NaN", [](T* m) { m->charge_pct = kNaN; }, "charge_pct"},
      {"capacity 0", [](T* m) { m->capacity_wh = 0.0; }, "capacity_wh"},
      {"energy above capacity", [](T* m) { m->energy_wh = 11.0; }, "energy_wh"},
      {"voltage 400 V", [](T* m) { m->voltage_v = 400.0; }, "voltage_v"},
      {"draw negative", [](T* m) { m->draw_w = -5.0; }, "draw_w"},
      {"request id -1", [](T* m) { m->last_request_id = -1; }, "last_request_id"},
      {"count 9", [](T* m) { m->count = 9; }, "count"},
      {"device twice", [](T* m) { m->device[7] = 0; }, "twice"},
      {"state 4", [](T* m) { m->state[2] = 4; }, "state"},
      {"device draw NaN", [](T* m) { m->device_draw_w[1] = static_cast<float>(kNaN); },
       "device_draw"},
  }));
}

TEST_CASE("SIM_TRUTH: plausible ground truth", "[lcmtypes][input]") {
  using T = dbhg::truth_t;
  ExpectChecks<T>(With<T>({
      {"x infinite", [](T* m) { m->x_m = kInf; }, "position"},
      {"heading NaN", [](T* m) { m->theta_rad = kNaN; }, "theta_rad"},
      {"velocity 100 m/s", [](T* m) { m->velocity_m_s = 100.0; }, "velocity"},
      {"odometry error negative", [](T* m) { m->odometry_error_m = -1.0; }, "odometry error"},
      {"charge 101 %", [](T* m) { m->charge_pct = 101.0; }, "charge_pct"},
      {"collisions -1", [](T* m) { m->collisions = -1; }, "collisions"},
      {"target count 17", [](T* m) { m->target_count = 17; }, "target_count"},
      {"target NaN", [](T* m) { m->target_x_m[0] = static_cast<float>(kNaN); }, "target position"},
      {"target state 3", [](T* m) { m->target_state[1] = 3; }, "target_state"},
      {"delivered more than exist", [](T* m) { m->delivered = 17; }, "delivered"},
  }));
}

TEST_CASE("UBF_HIERARCHY: capacities, names and values", "[lcmtypes][input]") {
  using T = dbhg::ubf_hierarchy_t;
  // The compact layout (docs/CONTRACTS.md): names carry their size, parameters travel once in a
  // table that nodes and conditions index.
  ExpectChecks<T>(With<T>({
      {"id -1", [](T* m) { m->hierarchy_id = -1; }, "hierarchy_id"},
      {"257 nodes", [](T* m) { m->node_count = 257; }, "node_count"},
      {"257 conditions", [](T* m) { m->condition_count = 257; }, "condition_count"},
      {"129 parameters", [](T* m) { m->param_count = 129; }, "param_count"},
      {"name with a NUL",
       [](T* m) {
         m->name = {'a', 0, 'b'};
         m->name_size = 3;
       },
       "NUL"},
      {"unknown data bit", [](T* m) { m->data_mask = 0x200; }, "data_mask"},
      {"param NaN",
       [](T* m) {
         auto& p = m->params.at(0);
         p.is_text = false;
         p.text = {};
         p.text_size = 0;
         p.value = kNaN;
       },
       "value not finite"},
      {"param index beyond the table", [](T* m) { m->nodes[1].params = {999}; }, "params"},
      {"129 gates", [](T* m) { m->nodes[3].gate_count = 129; }, "gate_count"},
      {"vote NaN", [](T* m) { m->nodes[4].vote_max = static_cast<float>(kNaN); }, "vote range"},
      {"vote inverted", [](T* m) { m->nodes[4].vote_min = 9.0F; }, "vote range"},
      {"unknown control bit", [](T* m) { m->nodes[5].controls = 0x10; }, "controls"},
  }));
}

TEST_CASE("UBF_STATUS: the controller's report as the controller can make it",
          "[lcmtypes][input]") {
  using T = dbhg::ubf_status_t;
  ExpectChecks<T>(With<T>({
      {"tick -1", [](T* m) { m->tick = -1; }, "tick"},
      {"mode 2", [](T* m) { m->mode = 2; }, "mode"},
      {"state 3", [](T* m) { m->state = 3; }, "state"},
      {"hierarchy id -7", [](T* m) { m->hierarchy_id = -7; }, "hierarchy id"},
      {"reject reason 10", [](T* m) { m->reject_reason = 10; }, "reject_reason"},
      {"negative counter", [](T* m) { m->deadline_misses = -1; }, "counter"},
      {"257 nodes", [](T* m) { m->node_count = 257; }, "node_count"},
      {"vote NaN", [](T* m) { m->node_vote[0] = static_cast<float>(kNaN); }, "node_vote"},
      {"winner beyond the nodes", [](T* m) { m->winner[1] = m->node_count; }, "winner"},
      {"condition value 2", [](T* m) { m->condition_value[0] = 2; }, "condition_value"},
      {"unknown stale bit", [](T* m) { m->stale_mask = 0x200; }, "masks"},
      {"tick time NaN", [](T* m) { m->tick_us_p99 = static_cast<float>(kNaN); }, "tick durations"},
      {"phase time negative", [](T* m) { m->phase_us_p99[3] = -1.0F; }, "phase durations"},
      {"pose infinite", [](T* m) { m->pose_y_m = kInf; }, "pose"},
      {"17 reject keys", [](T* m) { m->input_reject_count = 17; }, "input_reject_count"},
      {"negative reject total",
       [](T* m) {
         m->input_reject_count = 1;
         m->input_reject_total[0] = -1;
       },
       "input_reject_total"},
      {"reject key of 96 bytes", [](T* m) { m->input_reject_key[3] += "y"; }, "95 bytes"},
      {"reject key empty", [](T* m) { m->input_reject_key[0].clear(); }, "input_reject_key"},
      {"reject key with a NUL", [](T* m) { m->input_reject_key[2][4] = '\0'; }, "NUL"},
      {"fewer votes than nodes", [](T* m) { m->node_vote.resize(9); }, "shorter"},
      {"fewer condition values than conditions", [](T* m) { m->condition_value.resize(0); },
       "shorter"},
      {"fewer reject totals than keys", [](T* m) { m->input_reject_total.resize(15); }, "shorter"},
  }));
}

TEST_CASE("DBHG_OP: enumerations, plausible sizes, finite parameters", "[lcmtypes][input]") {
  using T = dbhg::op_t;
  ExpectChecks<T>(With<T>({
      {"op id -1", [](T* m) { m->op_id = -1; }, "op_id"},
      {"command 2", [](T* m) { m->command = 2; }, "command"},
      {"policy 9", [](T* m) { m->policy = 9; }, "policy"},
      {"name of 1000 characters", [](T* m) { m->name.assign(1000, 'x'); }, "256 characters"},
      {"name with a NUL inside", [](T* m) { m->name = std::string("Del\0iver", 8); }, "NUL"},
      {"goal with a NUL inside", [](T* m) { m->tasks[0].goal += std::string(1, '\0'); }, "NUL"},
      {"task seq -1", [](T* m) { m->tasks[0].seq = -1; }, "seq or rank"},
      {"param NaN", [](T* m) { m->tasks[1].params[0].value = kNaN; }, "value not finite"},
      {"100 tasks",
       [](T* m) {
         m->tasks.resize(100, m->tasks[0]);
         m->task_count = 100;
       },
       "task_count"},
  }));
}

TEST_CASE("DBHG_STATUS: the executive's report as the sequencer can make it", "[lcmtypes][input]") {
  using T = dbhg::dbhg_status_t;
  ExpectChecks<T>(With<T>({
      {"executive state 5", [](T* m) { m->executive_state = 5; }, "executive_state"},
      {"current op -2", [](T* m) { m->current_op_id = -2; }, "none value"},
      {"policy 3", [](T* m) { m->policy = 3; }, "policy"},
      {"charge 54,861 %", [](T* m) { m->charge_pct = 54861.0; }, "charge_pct"},
      {"item status 99", [](T* m) { m->items.at(0).status = 99; }, "status unknown"},
      {"item op id -1", [](T* m) { m->items.at(0).op_id = -1; }, "dbhg_item_t id"},
      {"explanation with a NUL", [](T* m) { m->items.at(0).explanation[0] += '\0'; }, "NUL"},
      {"items omitted -1", [](T* m) { m->items_omitted = -1; }, "items_omitted"},
      {"negative reject total",
       [](T* m) {
         m->input_reject_key = {"P2AT_POWER: x"};
         m->input_reject_total = {-3};
         m->input_reject_count = 1;
       },
       "input_reject_total"},
  }));
}

TEST_CASE("the stamp rule: not older than the last by 0.5 s, no leap, not ahead of the clock",
          "[lcmtypes][input]") {
  const std::int64_t now = 1'800'000'000'000'000LL;  // CLOCK_REALTIME, 2027
  dbhg::bus::StampGuard g;
  CHECK(g.Admit(10'000'000, now) == nullptr);
  CHECK(g.Admit(10'100'000, now) == nullptr);
  SECTION("a stamp up to the tolerance back is accepted (reordering, republication)") {
    CHECK(g.Admit(10'100'000 - L::kStampBackToleranceUs, now) == nullptr);
    CHECK(g.last() == 10'100'000);
  }
  SECTION("an older one is dropped") {
    CHECK(g.Admit(10'100'000 - L::kStampBackToleranceUs - 1, now) == dbhg::bus::kReasonStampStale);
    CHECK(g.Admit(10'200'000, now) == nullptr);
  }
  SECTION("a stamp ahead of the clock is dropped and does not move the timeline") {
    CHECK(g.Admit(now + L::kStampFutureToleranceUs + 1, now) == dbhg::bus::kReasonStampFuture);
    CHECK(g.Admit(10'200'000, now) == nullptr);
    CHECK(g.last() == 10'200'000);
  }
  SECTION("a restarted sender is believed after 5 stamps that do not decrease") {
    for (int i = 0; i < L::kStampRestartRun - 1; ++i) {
      CHECK(g.Admit(100'000 * i, now) == dbhg::bus::kReasonStampStale);
    }
    CHECK(g.Admit(100'000 * (L::kStampRestartRun - 1), now) == nullptr);
    CHECK(g.restarts() == 1);
    CHECK(g.Admit(100'000 * L::kStampRestartRun, now) == nullptr);
    CHECK(g.Admit(10'000'000, now) == nullptr);  // the old timeline now is the future of the new
  }
  SECTION("a leap of more than an hour is dropped (a wall-clock stamp among sim-time ones)") {
    CHECK(g.Admit(now - 1'000, now) == dbhg::bus::kReasonStampLeap);
    CHECK(g.Admit(10'300'000, now) == nullptr);
    CHECK(g.last() == 10'300'000);
  }
  SECTION("a sender back after more than an hour is believed after 5 stamps") {
    const std::int64_t later = 10'100'000 + L::kStampLeapUs + 1;
    for (int i = 0; i < L::kStampRestartRun - 1; ++i) {
      CHECK(g.Admit(later + 100'000 * i, now) == dbhg::bus::kReasonStampLeap);
    }
    CHECK(g.Admit(later + 100'000 * L::kStampRestartRun, now) == nullptr);
  }
  SECTION("after stamps of 0 (no time yet) the first real stamp is no leap") {
    dbhg::bus::StampGuard fresh;
    CHECK(fresh.Admit(0, now) == nullptr);
    CHECK(fresh.Admit(now - 1'000, now) == nullptr);
  }
  SECTION("scattered old stamps never adopt a timeline") {
    for (int i = 0; i < 100; ++i) {
      const std::int64_t t = (i % 2 == 0) ? 5'000'000 - i : 1'000;
      CHECK(g.Admit(t, now) == dbhg::bus::kReasonStampStale);
    }
    CHECK(g.restarts() == 0);
  }
}

namespace {
std::int64_t g_mono_us = 0;
std::int64_t g_wall_us = 1'800'000'000'000'000LL;
std::int64_t TestMono() noexcept { return g_mono_us; }
std::int64_t TestWall() noexcept { return g_wall_us; }
std::vector<std::string> g_lines;
void CaptureLine(const char* line) noexcept { g_lines.emplace_back(line); }

struct CaptureLog {
  CaptureLog() {
    g_lines.clear();
    previous = dbhg::bus::SetRejectLogSink(&CaptureLine);
  }
  ~CaptureLog() { dbhg::bus::SetRejectLogSink(previous); }
  dbhg::bus::RejectLogSink previous;
};
}  // namespace

TEST_CASE("a dropped message never reaches the handler, and is counted per reason",
          "[lcmtypes][input]") {
  CaptureLog capture;
  std::string error;
  auto bus = dbhg::bus::Bus::Open("memq://", &error);
  REQUIRE(bus != nullptr);
  std::vector<double> delivered;
  {
    dbhg::bus::Subscriber<dbhg::power_t> sub(
        bus.get(), dbhg::bus::kChannelPower,
        [&](const dbhg::power_t& m) { delivered.push_back(m.charge_pct); });
    sub.SetClocks({&TestWall, &TestMono});
    g_mono_us = 0;
    dbhg::power_t good{};
    Fill(&good);
    const auto good_bytes = Encode(good);
    sub.Receive(good_bytes.data(), good_bytes.size());

    // The flood's P2AT_POWER: 54,861 % charge, stamped -4.8e12 s.
    dbhg::power_t bad = good;
    bad.charge_pct = 54861.0;
    const auto charge_bytes = Encode(bad);
    bad.charge_pct = 50.0;
    bad.header.utime = -4'800'000'000'000'000'000LL;
    const auto stamp_bytes = Encode(bad);
    // Stale stamps that keep going back (a restarted sender's would not).
    auto stale = [&](int i) {
      bad.header.utime = good.header.utime - 2 * L::kStampBackToleranceUs - i;
      return Encode(bad);
    };
    for (int i = 0; i < 1000; ++i) {
      g_mono_us += 100;  // 1000 messages within 0.1 s
      sub.Receive(charge_bytes.data(), charge_bytes.size());
      sub.Receive(stamp_bytes.data(), stamp_bytes.size());
      if (i % 100 == 0) {
        const auto stale_bytes = stale(i);
        sub.Receive(stale_bytes.data(), stale_bytes.size());
      }
    }
    sub.Receive(good_bytes.data(), 10);  // truncated

    CHECK(delivered == std::vector<double>{good.charge_pct});
    CHECK(sub.counters().accepted == 1);
    CHECK(sub.counters().rejected == 2010);
    CHECK(sub.counters().undecodable == 1);
    const auto& t = sub.rejects();
    CHECK(t.total() == 2011);
    CHECK(t.CountOf("power_t.charge_pct outside 0..100") == 1000);
    CHECK(t.CountOf("header.utime < 0") == 1000);
    CHECK(t.CountOf(dbhg::bus::kReasonStampStale) == 10);
    CHECK(t.CountOf(dbhg::bus::kReasonUndecodable) == 1);
    // Logged once per reason in that tenth of a second, never per message.
    CHECK(g_lines.size() == 4);

    SECTION("a second later each reason that kept coming gets one more line, with its count") {
      g_mono_us += 1'000'000;
      sub.Receive(charge_bytes.data(), charge_bytes.size());
      REQUIRE(g_lines.size() == 5);
      CHECK_THAT(g_lines.back(), Catch::Contains("P2AT_POWER: dropped 1001 (+1000) messages: "
                                                 "power_t.charge_pct outside 0..100"));
      g_lines.clear();
    }
  }
  // At exit: one summary line per reason.
  REQUIRE(g_lines.size() >= 4);
  CHECK_THAT(g_lines[g_lines.size() - 4], Catch::Contains("P2AT_POWER: at exit"));
}

TEST_CASE("a DBHG_STATUS without drops after one with drops decodes without them",
          "[lcmtypes][input]") {
  // lcm-gen's decoder leaves a primitive array as it was when its count is 0: the subscriber
  // clears its message first (a restarted sequencer's statuses were dropped before).
  CaptureLog capture;
  std::string error;
  auto bus = dbhg::bus::Bus::Open("memq://", &error);
  REQUIRE(bus != nullptr);
  std::vector<std::size_t> totals;
  dbhg::bus::Subscriber<dbhg::dbhg_status_t> sub(
      bus.get(), dbhg::bus::kChannelDbhgStatus,
      [&](const dbhg::dbhg_status_t& m) { totals.push_back(m.input_reject_total.size()); });
  dbhg::dbhg_status_t with{};
  Fill(&with);
  with.input_reject_key = {"P2AT_POWER: x", "P2AT_POWER: y"};
  with.input_reject_total = {4, 5};
  with.input_reject_count = 2;
  dbhg::dbhg_status_t without{};
  Fill(&without);
  const auto a = Encode(with);
  const auto b = Encode(without);
  sub.Receive(a.data(), a.size());
  sub.Receive(b.data(), b.size());
  CHECK(totals == std::vector<std::size_t>{2, 0});
  CHECK(sub.counters().rejected == 0);
}

TEST_CASE("drop counts reach UBF_STATUS and DBHG_STATUS per channel and reason",
          "[lcmtypes][input]") {
  CaptureLog capture;
  dbhg::bus::RejectTable sonar(dbhg::bus::kChannelSonar);
  dbhg::bus::RejectTable power(dbhg::bus::kChannelPower);
  sonar.Count("sonar_t.range_m outside 0..max_range_m", 0);
  sonar.Count("sonar_t.range_m outside 0..max_range_m", 1);
  power.Count("power_t.charge_pct outside 0..100", 2);
  dbhg::ubf_status_t u{};
  Fill(&u);
  dbhg::bus::FillInputRejects({&sonar, &power}, &u);
  REQUIRE(u.input_reject_count == 2);
  CHECK(u.input_reject_key[0] == "P2AT_SONAR: sonar_t.range_m outside 0..max_range_m");
  CHECK(u.input_reject_total[0] == 2);
  CHECK(u.input_reject_key[1] == "P2AT_POWER: power_t.charge_pct outside 0..100");
  CHECK(u.input_reject_total[1] == 1);
  CHECK(u.input_reject_other == 0);
  CHECK(dbhg::bus::Check(u) == nullptr);

  dbhg::dbhg_status_t d{};
  dbhg::bus::FillInputRejects({&sonar, &power}, &d);
  REQUIRE(d.input_reject_count == 2);
  CHECK(d.input_reject_key[1] == "P2AT_POWER: power_t.charge_pct outside 0..100");
  CHECK(d.input_reject_total == std::vector<std::int64_t>{2, 1});

  SECTION("beyond 16 keys the rest is counted in input_reject_other") {
    static const char* const kReasons[] = {"r0",  "r1",  "r2",  "r3",  "r4",  "r5",
                                           "r6",  "r7",  "r8",  "r9",  "r10", "r11",
                                           "r12", "r13", "r14", "r15", "r16"};
    for (const char* r : kReasons) power.Count(r, 5);  // the 17th does not fit in the table
    dbhg::bus::FillInputRejects({&sonar, &power}, &u);
    CHECK(u.input_reject_count == 16);
    CHECK(u.input_reject_other == 3);  // 2 keys beyond 16, plus the one the table had no room for
    CHECK(dbhg::bus::Check(u) == nullptr);
    // DBHG_STATUS lists every key, and the drops the table had no room for under their own.
    dbhg::bus::FillInputRejects({&sonar, &power}, &d);
    REQUIRE(d.input_reject_count == 18);
    CHECK(d.input_reject_key.back() == "P2AT_POWER: reasons beyond the first 16");
    CHECK(d.input_reject_total.back() == 2);  // the two reasons the table had no room for
    CHECK(dbhg::bus::Check(d) == nullptr);
  }
}

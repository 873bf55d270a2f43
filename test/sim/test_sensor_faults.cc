// Sensor faults applied to built frames (sim_ode/sensor_faults.h), keyed on sim time: a stalled
// sensor's channel leaves the frame while P2AT_POWER still reports it publishing; a repeating one
// sends the data of the fault's start with fresh headers; an odometry jump displaces the
// odometry's pose for good and leaves the truth alone; the flags are checked.

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "sim_ode/sensor_faults.h"
#include "test/sim/sim_test_util.h"

using dbhg::frame_t;
using namespace dbhg::sim;
using namespace dbhg::sim::test;

namespace {

constexpr char kBox[] = R"(
name: box
walls:
  - {from: [3.0, -3.0], to: [3.0, 3.0], thickness_m: 0.1}
  - {from: [-3.0, -3.0], to: [-3.0, 3.0], thickness_m: 0.1}
)";

using Kind = SensorFaultSpec::Kind;

// Steps the driver with a command, applying the faults to every frame; returns the frame.
const FrameMessages& StepWith(Driver* d, SensorFaults* faults, double v, double w) {
  d->Drive(v, w, 1);
  auto& m = const_cast<FrameMessages&>(d->msgs());
  faults->Apply(d->sim().now_s(), &m);
  return m;
}

}  // namespace

TEST_CASE("sensor faults: a stalled laser is left out of the frame from T until U",
          "[sim][faults]") {
  Driver d(MakeWorld(kBox));
  SensorFaults faults({ParseSensorFault(Kind::kStall, "laser@1.0:2.0")});
  for (int i = 0; i < 30; ++i) {
    const FrameMessages& m = StepWith(&d, &faults, 0.0, 0.3);
    const double t = d.sim().now_s();
    const bool stalled = t >= 1.0 - 1e-9 && t < 2.0 - 1e-9;
    CHECK(((m.channels & frame_t::HAS_LASER) == 0) == stalled);
    CHECK(m.frame.channels == m.channels);
    CHECK((m.channels & frame_t::HAS_SONAR) != 0);
  }
}

TEST_CASE("sensor faults: a repeating laser sends its scan of T with fresh headers",
          "[sim][faults]") {
  Driver d(MakeWorld(kBox));
  SensorFaults faults({ParseSensorFault(Kind::kRepeat, "laser@1.0:2.0")});
  std::vector<float> at_start;
  std::int64_t last_seq = -1;
  bool changed_after = false;
  for (int i = 0; i < 30; ++i) {
    const FrameMessages& m = StepWith(&d, &faults, 0.0, 0.5);  // turning: every scan differs
    const double t = d.sim().now_s();
    REQUIRE((m.channels & frame_t::HAS_LASER) != 0);
    CHECK(m.laser.header.seq > last_seq);
    CHECK(m.laser.header.utime == d.sim().now_us());
    last_seq = m.laser.header.seq;
    const std::vector<float> ranges(m.laser.range_m, m.laser.range_m + m.laser.count);
    if (t >= 1.0 - 1e-9 && t < 2.0 - 1e-9) {
      if (at_start.empty()) {
        at_start = ranges;
      } else {
        CHECK(ranges == at_start);
      }
    } else if (t >= 2.0 && !at_start.empty() && ranges != at_start) {
      changed_after = true;
    }
  }
  CHECK_FALSE(at_start.empty());
  CHECK(changed_after);
}

TEST_CASE("sensor faults: an odometry jump displaces the odometry, not the truth",
          "[sim][faults]") {
  Driver plain(MakeWorld(kBox));
  Driver jumped(MakeWorld(kBox));
  SensorFaults none({});
  SensorFaults faults({ParseSensorFault(Kind::kOdometryJump, "1@1.5")});
  for (int i = 0; i < 30; ++i) {
    const FrameMessages& a = StepWith(&plain, &none, 0.3, 0.2);
    const FrameMessages& b = StepWith(&jumped, &faults, 0.3, 0.2);
    const double t = plain.sim().now_s();
    const double shift =
        std::hypot(b.odometry.x_m - a.odometry.x_m, b.odometry.y_m - a.odometry.y_m);
    CHECK(shift == Approx(t >= 1.5 - 1e-9 ? 1.0 : 0.0).margin(1e-9));
    CHECK(b.truth.x_m == a.truth.x_m);
    CHECK(b.odometry.theta_rad == a.odometry.theta_rad);
  }
}

TEST_CASE("sensor faults: bad flag values are refused with the flag named", "[sim][faults]") {
  CHECK_THROWS_WITH(ParseSensorFault(Kind::kStall, "motors@1"), Catch::Contains("--stall"));
  CHECK_THROWS_WITH(ParseSensorFault(Kind::kRepeat, "laser"), Catch::Contains("--repeat"));
  CHECK_THROWS_WITH(ParseSensorFault(Kind::kRepeat, "laser@3:2"), Catch::Contains("UNTIL"));
  CHECK_THROWS_WITH(ParseSensorFault(Kind::kOdometryJump, "1"), Catch::Contains("--odometry-jump"));
  CHECK_THROWS_WITH(ParseSensorFault(Kind::kOdometryJump, "x@2"), Catch::Contains("METRES"));
  CHECK(ParseSensorFault(Kind::kOdometryJump, "-1.5@2").jump_m == -1.5);
}

// Resource Manager: available data from device states, battery and policy; switching sets.

#include <catch2/catch.hpp>

#include <algorithm>

#include "sequencer/resource_manager.h"

namespace dbhg::sequencer {
namespace {

using core::DataSource;

PowerReport Report(double charge_pct,
                   std::initializer_list<std::pair<Device, DeviceState>> states) {
  PowerReport r;
  r.charge_pct = charge_pct;
  r.state.fill(DeviceState::kOff);
  r.state[static_cast<int>(Device::kEncoders)] = DeviceState::kPublishing;
  for (const auto& [d, s] : states) r.state[static_cast<int>(d)] = s;
  return r;
}

bool Has(const std::set<DataSource>& set, DataSource d) { return set.count(d) == 1; }

TEST_CASE("off but allowed is plannable, failed and forbidden are not", "[resource]") {
  ResourceManager rm;
  rm.OnPower(Report(
      80, {{Device::kSonar, DeviceState::kPublishing}, {Device::kLaser, DeviceState::kOff}}));
  auto available = rm.Available(PowerPolicy::kNone, std::nullopt);
  CHECK(Has(available, DataSource::kLaser));  // off: the manager will switch it on
  CHECK(Has(available, DataSource::kSonar));
  CHECK(Has(available, DataSource::kPosition));
  CHECK(Has(available, DataSource::kBlobfinder));

  rm.OnPower(Report(80, {{Device::kLaser, DeviceState::kFailed}}));
  available = rm.Available(PowerPolicy::kNone, std::nullopt);
  CHECK_FALSE(Has(available, DataSource::kLaser));
  CHECK(Has(available, DataSource::kSonar));
  const auto why = rm.Unavailable(PowerPolicy::kNone, std::nullopt);
  REQUIRE(why.size() == 1);
  CHECK(why[0] == "laser: device laser failed");

  // Forbidden by the OP: allowed data only.
  const std::set<DataSource> allowed = {DataSource::kPosition, DataSource::kOdometry,
                                        DataSource::kSonar};
  available = rm.Available(PowerPolicy::kNone, allowed);
  // The derived data come with the odometry they are made from (core::DerivedFrom).
  std::set<DataSource> with_derived = allowed;
  with_derived.insert({DataSource::kPoseEstimate, DataSource::kMap});
  CHECK(available == with_derived);
  CHECK(rm.Unavailable(PowerPolicy::kNone, allowed).size() == 4);
}

TEST_CASE("pose-estimate and map: allowed, available and off with the odometry", "[resource]") {
  CHECK(core::DerivedFrom(DataSource::kPoseEstimate) == DataSource::kOdometry);
  CHECK(core::DerivedFrom(DataSource::kMap) == DataSource::kOdometry);
  CHECK_FALSE(core::DerivedFrom(DataSource::kLaser).has_value());
  CHECK(core::ParseDataSource("pose-estimate") == DataSource::kPoseEstimate);
  CHECK(core::ParseDataSource("map") == DataSource::kMap);
  CHECK(DeviceFor(DataSource::kMap) == Device::kEncoders);
  CHECK(DevicesFor(core::Bit(DataSource::kMap) | core::Bit(DataSource::kPoseEstimate)).empty());

  ResourceManager rm;
  rm.OnPower(Report(80, {{Device::kSonar, DeviceState::kPublishing}}));
  // An OP that does not allow the odometry does not get what is made from it.
  const std::set<DataSource> sonar_only = {DataSource::kSonar};
  auto available = rm.Available(PowerPolicy::kNone, sonar_only);
  CHECK_FALSE(Has(available, DataSource::kMap));
  CHECK_FALSE(Has(available, DataSource::kPoseEstimate));
  const auto why = rm.Unavailable(PowerPolicy::kNone, sonar_only);
  CHECK(std::count(why.begin(), why.end(), "map: not allowed by the OP") == 1);
  // Failed encoders take them away with the odometry.
  rm.OnPower(Report(80, {{Device::kEncoders, DeviceState::kFailed}}));
  available = rm.Available(PowerPolicy::kNone, std::nullopt);
  CHECK_FALSE(Has(available, DataSource::kOdometry));
  CHECK_FALSE(Has(available, DataSource::kMap));
  CHECK_FALSE(Has(available, DataSource::kPoseEstimate));
}

TEST_CASE("policies: strict never plans the laser, lenient until 15 % with hysteresis",
          "[resource]") {
  ResourceManager rm;
  rm.OnPower(Report(50, {{Device::kLaser, DeviceState::kPublishing}}));
  CHECK(Has(rm.Available(PowerPolicy::kNone, std::nullopt), DataSource::kLaser));
  CHECK_FALSE(Has(rm.Available(PowerPolicy::kStrict, std::nullopt), DataSource::kLaser));
  CHECK(Has(rm.Available(PowerPolicy::kStrict, std::nullopt), DataSource::kSonar));
  CHECK(Has(rm.Available(PowerPolicy::kLenient, std::nullopt), DataSource::kLaser));

  rm.OnPower(Report(15.01, {{Device::kLaser, DeviceState::kPublishing}}));
  CHECK(Has(rm.Available(PowerPolicy::kLenient, std::nullopt), DataSource::kLaser));
  rm.OnPower(Report(15.0, {{Device::kLaser, DeviceState::kPublishing}}));
  CHECK(rm.low_charge());
  CHECK_FALSE(Has(rm.Available(PowerPolicy::kLenient, std::nullopt), DataSource::kLaser));
  CHECK(Has(rm.Available(PowerPolicy::kLenient, std::nullopt), DataSource::kSonar));
  CHECK(Has(rm.Available(PowerPolicy::kNone, std::nullopt), DataSource::kLaser));
  // A noisy gauge just above the threshold does not bring the laser back...
  rm.OnPower(Report(15.6, {{Device::kLaser, DeviceState::kPublishing}}));
  CHECK_FALSE(Has(rm.Available(PowerPolicy::kLenient, std::nullopt), DataSource::kLaser));
  // ...a charged battery does.
  rm.OnPower(Report(16.5, {{Device::kLaser, DeviceState::kPublishing}}));
  CHECK(Has(rm.Available(PowerPolicy::kLenient, std::nullopt), DataSource::kLaser));
}

TEST_CASE("switch on what is needed and not powered, off what is powered and not needed",
          "[resource]") {
  ResourceManager rm;
  const core::DataMask deliver = core::Bit(DataSource::kLaser) | core::Bit(DataSource::kSonar) |
                                 core::Bit(DataSource::kPosition) |
                                 core::Bit(DataSource::kOdometry);
  // Before any report every switchable device is unknown: switch on.
  CHECK(rm.ToSwitchOn(deliver) == std::vector<Device>{Device::kSonar, Device::kLaser});
  CHECK_FALSE(rm.Ready(deliver));

  rm.OnPower(Report(90, {{Device::kSonar, DeviceState::kPublishing},
                         {Device::kLaser, DeviceState::kOn},
                         {Device::kCamera, DeviceState::kPublishing},
                         {Device::kGripper, DeviceState::kOn}}));
  CHECK(rm.ToSwitchOn(deliver).empty());  // the laser is warming up
  CHECK(rm.NotReady(deliver) == std::vector<Device>{Device::kLaser});
  CHECK(rm.ToSwitchOff(deliver) == std::vector<Device>{Device::kCamera, Device::kGripper});

  rm.OnPower(Report(90, {{Device::kSonar, DeviceState::kPublishing},
                         {Device::kLaser, DeviceState::kPublishing}}));
  CHECK(rm.Ready(deliver));
  CHECK(rm.ToSwitchOff(0) == std::vector<Device>{Device::kSonar, Device::kLaser});
  // Encoders, motors and the PC are never switched.
  CHECK(DevicesFor(core::Bit(DataSource::kPosition)).empty());
  CHECK_FALSE(Switchable(Device::kEncoders));
  CHECK_FALSE(Switchable(Device::kMotors));
}

TEST_CASE("a device that never publishes is unavailable until it does", "[resource]") {
  ResourceManager rm;
  rm.OnPower(Report(90, {{Device::kLaser, DeviceState::kOn}}));
  rm.MarkNotStarting(Device::kLaser);
  CHECK_FALSE(Has(rm.Available(PowerPolicy::kNone, std::nullopt), DataSource::kLaser));
  CHECK(rm.Unavailable(PowerPolicy::kNone, std::nullopt).front().find("never published") !=
        std::string::npos);
  rm.OnPower(Report(90, {{Device::kLaser, DeviceState::kOn}}));
  CHECK_FALSE(Has(rm.Available(PowerPolicy::kNone, std::nullopt), DataSource::kLaser));
  rm.OnPower(Report(90, {{Device::kLaser, DeviceState::kPublishing}}));
  CHECK(Has(rm.Available(PowerPolicy::kNone, std::nullopt), DataSource::kLaser));
}

TEST_CASE("data to devices follows DESIGN.md section 12", "[resource]") {
  CHECK(DeviceFor(DataSource::kPosition) == Device::kEncoders);
  CHECK(DeviceFor(DataSource::kOdometry) == Device::kEncoders);
  CHECK(DeviceFor(DataSource::kSonar) == Device::kSonar);
  CHECK(DeviceFor(DataSource::kLaser) == Device::kLaser);
  CHECK(DeviceFor(DataSource::kBlobfinder) == Device::kCamera);
  CHECK(DeviceFor(DataSource::kGripper) == Device::kGripper);
  CHECK(DeviceFor(DataSource::kBumpers) == Device::kBumpers);
  CHECK(ParseDevice("controller_pc") == Device::kControllerPc);
  CHECK_FALSE(ParseDevice("lidar").has_value());
  CHECK(ParsePolicy("lenient") == PowerPolicy::kLenient);
  CHECK_FALSE(ParsePolicy("predictive").has_value());
}

}  // namespace
}  // namespace dbhg::sequencer

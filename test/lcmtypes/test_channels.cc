// The channel names of a fleet on one bus (lcmtypes/bus/channels.h, docs/CONTRACTS.md): without
// a robot the names of DESIGN.md section 2; under a robot ROBOT/SHORT, every one within 15
// characters; bad robot names refused with the reason; --robot taken out of argv. A process sets
// its robot once, so this is one case, in an executable of its own.

#include <catch2/catch.hpp>

#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "lcmtypes/bus/channels.h"

namespace {

using dbhg::bus::kAllChannels;

TEST_CASE("channels: DESIGN.md's names, then a robot's, and bad robot names refused",
          "[channels]") {
  // Without a robot: DESIGN.md's names.
  CHECK(std::string(dbhg::bus::Robot()).empty());
  CHECK(std::string(dbhg::bus::kChannelDeviceCmd) == "P2AT_DEVICE_CMD");
  CHECK(std::string(dbhg::bus::kChannelAck) == "LOCKSTEP_ACK");
  CHECK(dbhg::bus::AllChannelsPattern() == ".*");
  for (const auto* c : kAllChannels) CHECK(std::strcmp(c->name(), c->base()) == 0);

  // Bad robot names: refused with the reason, nothing set.
  std::string error;
  CHECK_FALSE(dbhg::bus::ValidRobotName("", &error));
  CHECK_THAT(error, Catch::Contains("empty"));
  CHECK_FALSE(dbhg::bus::ValidRobotName("robot1", &error));
  CHECK_THAT(error, Catch::Contains("at most 4") && Catch::Contains("has 6"));
  CHECK_FALSE(dbhg::bus::ValidRobotName("1ab", &error));
  CHECK_THAT(error, Catch::Contains("starts with a lowercase letter"));
  CHECK_FALSE(dbhg::bus::ValidRobotName("a.b", &error));  // '.' would be a regex in lcm_subscribe
  CHECK_THAT(error, Catch::Contains("'.'"));
  CHECK_FALSE(dbhg::bus::ValidRobotName("aB", &error));
  CHECK(dbhg::bus::ValidRobotName("p2at", &error));
  CHECK_FALSE(dbhg::bus::SetRobot("toolong", &error));
  CHECK(std::string(dbhg::bus::Robot()).empty());

  // --robot taken out of argv; every channel under the robot.
  std::vector<std::string> args{"prog", "--lcm-url", "memq://", "--robot", "r12", "--x"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int argc = static_cast<int>(args.size());
  dbhg::bus::TakeRobotOption(&argc, argv.data(), "prog");
  REQUIRE(argc == 4);
  CHECK(std::string(argv[1]) == "--lcm-url");
  CHECK(std::string(argv[2]) == "memq://");
  CHECK(std::string(argv[3]) == "--x");
  CHECK(argv[4] == nullptr);
  CHECK(std::string(dbhg::bus::Robot()) == "r12");
  CHECK(std::string(dbhg::bus::kChannelDeviceCmd) == "r12/DEVICE_CMD");
  CHECK(std::string(dbhg::bus::kChannelHierarchy) == "r12/HIERARCHY");
  CHECK(dbhg::bus::AllChannelsPattern() == "r12/.*");
  // Content comparison, not pointers.
  const std::string status = "r12/UBF_STATUS";
  CHECK(status == dbhg::bus::kChannelUbfStatus);
  CHECK(status.c_str() == dbhg::bus::kChannelUbfStatus);
  CHECK(status != dbhg::bus::kChannelCmd);
  CHECK(dbhg::bus::SetRobot("r12", &error));  // the same robot again: nothing changes
  CHECK_FALSE(dbhg::bus::SetRobot("r13", &error));
  CHECK_THAT(error, Catch::Contains("already 'r12'"));

  // The names are ROBOT/SHORT: under the longest robot name (one more character than r12)
  // every one still fits 15 characters, and all are distinct.
  std::set<std::string> names;
  for (const auto* c : kAllChannels) {
    const std::string n = c->name();
    CHECK(n.size() + (dbhg::bus::kMaxRobotName - 3) <= 15);
    CHECK(n.rfind("r12/", 0) == 0);
    names.insert(n);
  }
  CHECK(names.size() == static_cast<std::size_t>(dbhg::bus::kChannelCount));  // all distinct
}

}  // namespace

#pragma once

// Command-line checks shared by the simulator's programs (p2at_sim, p2at_bridge), on top of
// common/cli.h: a bad argument is reported as "PROGRAM: what" with the --help hint, exit 2.

#include <array>
#include <sstream>
#include <string>

#include "common/cli.h"
#include "sim_ode/world.h"

namespace dbhg::sim::cli {

/// The devices named in the comma-separated `list` (index: Device), or bad input when a name is
/// not a switchable device.
inline std::array<bool, kDeviceCount> SwitchableDevices(const char* program,
                                                        const std::string& flag,
                                                        const std::string& list) {
  std::array<bool, kDeviceCount> named{};
  std::stringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    const auto d = ParseDevice(name);
    if (!d || *d == Device::kEncoders || *d == Device::kControllerPc) {
      dbhg::cli::Fail(program, flag + ": '" + name +
                                   "' is not a switchable device (sonar laser camera gripper "
                                   "bumpers motors)");
    }
    named[static_cast<int>(*d)] = true;
  }
  return named;
}

}  // namespace dbhg::sim::cli

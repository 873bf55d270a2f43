#pragma once

// Command-line helpers shared by the simulator's programs (p2at_sim, p2at_drive): a bad argument
// is reported as "PROGRAM: what" with the --help hint, and the program exits 2.

#include <array>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>

#include "sim_ode/world.h"

namespace dbhg::sim::cli {

[[noreturn]] inline void BadInput(const char* program, const std::string& what) {
  std::cerr << program << ": " << what << "\n(see " << program << " --help)\n";
  std::exit(2);
}

/// The finite number in `text`, or BadInput naming `flag`.
inline double Number(const char* program, const std::string& flag, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) {
    BadInput(program, flag + " expects a number, got '" + text + "'");
  }
  return v;
}

/// The devices named in the comma-separated `list` (index: Device), or BadInput when a name is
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
      BadInput(program,
               flag + ": '" + name +
                   "' is not a switchable device (sonar laser camera gripper bumpers motors)");
    }
    named[static_cast<int>(*d)] = true;
  }
  return named;
}

}  // namespace dbhg::sim::cli

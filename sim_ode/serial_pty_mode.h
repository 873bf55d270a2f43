#pragma once

// p2at_sim --serial-pty: the simulator in real time behind two pseudo-terminals, its
// microcontroller speaking P2OS on one and its laser speaking the LMS200 protocol on the other
// (sim_ode/wire_devices.h). The robot's own channels are then the business of whatever client
// attaches (tools/bridge/p2at_bridge); on LCM the simulator keeps only what no serial device of
// a P2AT carries: P2AT_BLOBS (it stands in for the camera and its blobfinder, which take
// P2AT_DEVICE_CMD's camera entries and P2AT_CMD's pan and tilt) and SIM_TRUTH.

#include <atomic>

#include "lcmtypes/bus/bus.h"
#include "sim_ode/simulator.h"

namespace dbhg::sim {

struct SerialPtyOptions {
  double duration_s = -1.0;  // stop after this much simulated time; < 0: until stopped
  bool quiet = false;
};

/// Creates the pseudo-terminals, prints "p2os: PATH" and "lms200: PATH" on stdout (flushed) and
/// runs until `stop` or the duration. @return the process's exit status.
int RunSerialPty(Simulator* sim, bus::Bus* bus, const SerialPtyOptions& options,
                 const std::atomic<bool>& stop);

}  // namespace dbhg::sim

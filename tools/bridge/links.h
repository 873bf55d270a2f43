#pragma once

// The bridge's two serial conversations: the P2OS handshake (SYNC0, SYNC1, SYNC2, then OPEN) and
// the LMS200's start-up (line speed, angular variant, continuous output), each driven by the
// clock it is given so that a lost reply or a scanner that rebooted only costs a retry.

#include <cstdint>
#include <string>
#include <vector>

#include "sim_ode/wire/lms200.h"
#include "sim_ode/wire/p2os.h"
#include "sim_ode/wire/serial_port.h"

namespace dbhg::bridge {

struct RobotIdentity {
  std::string name, robot_class, subclass;
};

/// Connects to P2OS on `port`: CLOSE (in case a previous client left it open), the three SYNCs
/// with their echoes, the SYNC2 reply, OPEN. Blocks for at most `timeout_s`. @return false with
/// the reason in `*error`.
bool P2osHandshake(wire::SerialPort* port, wire::p2os::PacketReader* reader, double timeout_s,
                   RobotIdentity* identity, std::string* error);

class LaserLink {
 public:
  enum class State : std::uint8_t { kIdle, kBaud, kVariant, kStart, kStreaming };

  /// `readings`: 181 (1 degree) or 361 (0.5 degree); `baud`: the speed to switch to after the
  /// scanner's power-up 9600.
  LaserLink(wire::SerialPort* port, int readings, int baud);

  /// Reads the scanner and advances the start-up; `wanted`: the laser is switched on. Complete
  /// scans go to `scans` (latest last).
  void Tick(std::int64_t now_us, bool wanted, std::vector<std::vector<std::uint16_t>>* scans);

  State state() const { return state_; }
  std::uint64_t restarts() const { return restarts_; }
  std::uint64_t refusals() const { return refusals_; }
  const wire::lms200::TelegramReader::Counters& reader_counters() const {
    return reader_.counters();
  }

 private:
  void Request(const std::vector<std::uint8_t>& bytes, State next, std::int64_t now_us);
  void Restart(std::int64_t now_us);

  wire::SerialPort* port_;
  int readings_;
  int baud_;
  State state_ = State::kIdle;
  std::int64_t deadline_us_ = 0;
  std::int64_t last_scan_us_ = 0;
  std::int64_t retry_at_us_ = 0;
  std::uint64_t restarts_ = 0;
  std::uint64_t refusals_ = 0;
  wire::lms200::TelegramReader reader_{wire::lms200::kReplyAddress};
  std::vector<std::uint8_t> in_;
  std::vector<std::uint16_t> ranges_;
};

}  // namespace dbhg::bridge

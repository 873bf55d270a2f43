#pragma once

// The simulated P2AT as its serial devices: the P2OS microcontroller and the SICK LMS200, each
// reading the client's bytes and answering in the wire protocols of sim_ode/wire/. They act on
// a Simulator and read its frames; p2at_sim --serial-pty puts them on pseudo-terminals. No I/O
// here: a test feeds them bytes.

#include <cstdint>
#include <string>
#include <vector>

#include "sim_ode/simulator.h"
#include "sim_ode/wire/lms200.h"
#include "sim_ode/wire/p2os.h"

namespace dbhg::sim {

/// The digital output whose level powers the laser (docs/ROBOT.md: our wiring convention).
inline constexpr int kLaserPowerDigout = 0;

class P2osDevice {
 public:
  enum class State : std::uint8_t { kWaitSync0, kWaitSync1, kWaitSync2, kConnected, kOpen };
  struct Counters {
    std::uint64_t commands = 0;
    std::uint64_t unknown_commands = 0;
    std::uint64_t malformed = 0;
    std::uint64_t sips = 0;
  };

  explicit P2osDevice(Simulator* sim);

  /// Bytes from the client; replies (SYNC echoes) are appended to `out`.
  void Receive(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>* out);
  /// Appends the standard SIP of the frame just built, when the client has opened the server.
  void AppendSip(const FrameMessages& frame, std::vector<std::uint8_t>* out);
  /// The SIP of the simulator's present state (what AppendSip frames).
  wire::p2os::Sip BuildSip(const FrameMessages& frame) const;

  State state() const { return state_; }
  std::uint8_t digout() const { return digout_; }
  const Counters& counters() const { return counters_; }
  const wire::p2os::PacketReader::Counters& reader_counters() const { return reader_.counters(); }

 private:
  void Handle(const wire::p2os::Packet& packet, std::vector<std::uint8_t>* out);
  void Execute(const wire::p2os::Command& c);
  void Power(std::int8_t device, bool on);
  void Drive();

  Simulator* sim_;
  State state_ = State::kWaitSync0;
  wire::p2os::PacketReader reader_;
  dbhg::cmd_t drive_{};         // the velocities in force
  std::uint8_t digout_ = 0xFF;  // every output high at power-up: the laser is powered
  Counters counters_;
  std::vector<std::uint8_t> payload_;
};

class Lms200Device {
 public:
  struct Counters {
    std::uint64_t requests = 0;
    std::uint64_t refused = 0;
    std::uint64_t scans = 0;
  };

  /// `readings`: the simulated scanner's mode (181 or 361), fixed by the world.
  Lms200Device(const Simulator* sim, int readings);

  void Receive(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>* out);
  /// Appends the scan of the frame just built, when the host asked for continuous output.
  void AppendScan(const FrameMessages& frame, std::vector<std::uint8_t>* out);

  bool streaming() const { return streaming_; }
  int baud() const { return baud_; }
  const Counters& counters() const { return counters_; }
  const wire::lms200::TelegramReader::Counters& reader_counters() const {
    return reader_.counters();
  }

 private:
  /// Follows the laser's power; a scanner switched on again starts as it boots. @return powered.
  bool UpdatePower();
  void Reply(std::uint8_t command, const std::vector<std::uint8_t>& data,
             std::vector<std::uint8_t>* out);
  void Handle(const wire::lms200::Telegram& t, std::vector<std::uint8_t>* out);

  const Simulator* sim_;
  int readings_;
  bool was_powered_ = true;
  bool streaming_ = false;
  int baud_ = 9600;
  wire::lms200::TelegramReader reader_{wire::lms200::kHostAddress};
  Counters counters_;
};

}  // namespace dbhg::sim

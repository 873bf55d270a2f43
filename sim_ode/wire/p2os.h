#pragma once

// P2OS, the serial protocol of the Pioneer 2's microcontroller, as docs/ROBOT.md describes it
// (sources: ARIA's ArRobotPacket, ArCommands and ArRobot::processMotorPacket; Player's p2os
// driver). Plain codecs with no I/O: a test drives them with byte sequences.
//
// A packet is 0xFA 0xFB, a byte count N (payload bytes + 2, at most 200), the payload (its first
// byte is the command number or the SIP type), and a checksum: the payload summed as big-endian
// 16-bit words, a last odd byte XORed in, sent high byte first.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace dbhg::wire::p2os {

inline constexpr std::uint8_t kHeader0 = 0xFA;
inline constexpr std::uint8_t kHeader1 = 0xFB;
/// The largest byte count P2OS accepts (payload of 198 bytes).
inline constexpr int kMaxCount = 200;
inline constexpr int kMaxPayload = kMaxCount - 2;

/// Client command numbers (ArCommands). SYNC0..2 share numbers 0..2 with PULSE, OPEN, CLOSE: the
/// server reads them as SYNCs until the handshake is done.
namespace cmd {
inline constexpr std::uint8_t kSync0 = 0;
inline constexpr std::uint8_t kSync1 = 1;
inline constexpr std::uint8_t kSync2 = 2;
inline constexpr std::uint8_t kPulse = 0;
inline constexpr std::uint8_t kOpen = 1;
inline constexpr std::uint8_t kClose = 2;
inline constexpr std::uint8_t kEnable = 4;    // int: 1 motors on, 0 off
inline constexpr std::uint8_t kVel = 11;      // int: forward velocity [mm/s]
inline constexpr std::uint8_t kRvel = 21;     // int: rotation velocity [deg/s]
inline constexpr std::uint8_t kSonar = 28;    // int: 1 sonar on, 0 off
inline constexpr std::uint8_t kStop = 29;     // stop the wheels, motors stay enabled
inline constexpr std::uint8_t kDigout = 30;   // int: high byte mask, low byte levels
inline constexpr std::uint8_t kVel2 = 32;     // int: low byte right, high byte left [x20 mm/s]
inline constexpr std::uint8_t kGripper = 33;  // int: gripper::k*
}  // namespace cmd

/// Argument types that follow the command number.
inline constexpr std::uint8_t kArgInt = 0x3B;     // positive integer, LSB then MSB
inline constexpr std::uint8_t kArgNegInt = 0x1B;  // negative integer: its magnitude, LSB, MSB
inline constexpr std::uint8_t kArgString = 0x2B;  // length byte, then the characters

/// GRIPPER arguments (P2 gripper manual; Player's p2os.h).
namespace gripper {
inline constexpr int kOpen = 1;
inline constexpr int kClose = 2;
inline constexpr int kStop = 3;
inline constexpr int kLiftUp = 4;
inline constexpr int kLiftDown = 5;
inline constexpr int kLiftStop = 6;
}  // namespace gripper

/// Standard SIP types: 0x3s, s = 2 stopped, 3 moving.
inline constexpr std::uint8_t kSipStopped = 0x32;
inline constexpr std::uint8_t kSipMoving = 0x33;

/// P2AT conversion factors (ARIA ArRobotP2AT, params/p2at.p).
inline constexpr double kDistConvMm = 1.32;        // xpos, ypos unit
inline constexpr double kAngleConvRad = 0.001534;  // theta unit (2 pi / 4096)
inline constexpr double kVelConvMmS = 1.0;         // lvel, rvel unit
inline constexpr double kRangeConvMm = 0.268;      // sonar range unit
inline constexpr double kDiffConv = 0.0034;      // rot_vel [rad/s] = (rvel - lvel) * kDiffConv / 2
inline constexpr double kVel2DivisorMmS = 20.0;  // VEL2 wheel unit
/// xpos and ypos are 15-bit counters that wrap.
inline constexpr int kPositionModulus = 0x8000;
inline constexpr int kThetaModulus = 4096;

/// Flags word (ARIA myFlags): bit 0 motors enabled, bits 1-4 sonar arrays on.
inline constexpr std::uint16_t kFlagMotors = 0x0001;
inline constexpr std::uint16_t kFlagSonars = 0x001E;

/// Gripper switch byte, the second byte after the sonar readings (ARIA ArGripper, GENIO type).
namespace grip_bits {
inline constexpr std::uint8_t kNotOpen = 0x01;       // clear: paddles at the open limit
inline constexpr std::uint8_t kLiftNotMaxed = 0x02;  // clear: the lift at its top or bottom
inline constexpr std::uint8_t kOuterBeam = 0x04;     // set: outer break beam broken
inline constexpr std::uint8_t kInnerBeam = 0x08;     // set: inner break beam broken
inline constexpr std::uint8_t kLeftPaddle = 0x10;    // clear: left paddle contact triggered
inline constexpr std::uint8_t kRightPaddle = 0x20;   // clear: right paddle contact triggered
inline constexpr std::uint8_t kLiftMoving = 0x40;
inline constexpr std::uint8_t kPaddlesMoving = 0x80;
}  // namespace grip_bits

/// The checksum of `n` payload bytes.
std::uint16_t Checksum(const std::uint8_t* payload, std::size_t n);

/// Appends the framed packet of `payload` (1..198 bytes) to `out`. @return false if too long.
bool AppendPacket(const std::uint8_t* payload, std::size_t n, std::vector<std::uint8_t>* out);

/// A command with no argument (SYNC0..2, PULSE, OPEN, CLOSE, STOP).
std::vector<std::uint8_t> EncodeCommand(std::uint8_t number);
/// A command with an integer argument; |value| is clamped to 65535.
std::vector<std::uint8_t> EncodeCommandInt(std::uint8_t number, int value);

/// One packet's payload (command number or SIP type first), as the reader delivered it.
struct Packet {
  std::array<std::uint8_t, kMaxPayload> payload{};
  std::size_t size = 0;
  std::uint8_t type() const { return size > 0 ? payload[0] : 0; }
};

/// A command as the server reads it.
struct Command {
  enum class Arg : std::uint8_t { kNone, kInt, kString };
  std::uint8_t number = 0;
  Arg arg = Arg::kNone;
  int value = 0;     // kInt: signed value
  std::string text;  // kString
};

/// Decodes a command packet. @return false when the argument is malformed (a type byte we do
/// not know, a truncated integer or string).
bool DecodeCommand(const Packet& packet, Command* command);

/// Finds packets in a byte stream: hunts for the header, checks the count and the checksum, and
/// resynchronizes on the next header after a bad packet. Bytes may arrive in any pieces.
class PacketReader {
 public:
  struct Counters {
    std::uint64_t packets = 0;
    std::uint64_t bad_checksum = 0;
    std::uint64_t bad_count = 0;      // byte count below 3 or above 200
    std::uint64_t skipped_bytes = 0;  // bytes discarded while hunting for a header
  };

  void Feed(const std::uint8_t* data, std::size_t n);
  /// The next complete, valid packet. @return false when none is buffered yet.
  bool Next(Packet* packet);
  /// Drops what is buffered (a reconnect).
  void Reset() { buffer_.clear(); }
  const Counters& counters() const { return counters_; }
  std::size_t buffered() const { return buffer_.size(); }

 private:
  std::vector<std::uint8_t> buffer_;
  Counters counters_;
};

/// The standard SIP, in the wire's units.
struct Sip {
  static constexpr int kMaxSonarReadings = 32;
  bool moving = false;
  std::uint16_t x_raw = 0;  // 15-bit counters of kDistConvMm
  std::uint16_t y_raw = 0;
  std::int16_t theta_raw = 0;  // kAngleConvRad units
  std::int16_t left_vel = 0;   // kVelConvMmS units
  std::int16_t right_vel = 0;
  std::uint8_t battery_dv = 0;  // 0.1 V
  bool left_stall = false;
  bool right_stall = false;
  std::uint8_t rear_bumpers = 0;  // bit i: bumper switch i of the ring
  std::uint8_t front_bumpers = 0;
  std::int16_t control = 0;
  std::uint16_t flags = 0;
  std::uint8_t compass = 0;
  int sonar_count = 0;
  std::array<std::uint8_t, kMaxSonarReadings> sonar_number{};
  std::array<std::uint16_t, kMaxSonarReadings> sonar_range{};  // kRangeConvMm units
  // Optional tail (newer P2OS): present when has_io.
  bool has_io = false;
  std::uint8_t analog_port = 0;
  std::uint8_t grip_switches = 0;  // grip_bits
  std::uint8_t analog = 0;
  std::uint8_t digin = 0;
  std::uint8_t digout = 0;
  bool has_battery_x10 = false;
  std::uint16_t battery_x10 = 0;  // 0.1 V
};

/// The SIP's payload (type byte first). @return false if it does not fit in one packet.
bool EncodeSip(const Sip& sip, std::vector<std::uint8_t>* payload);
/// Decodes a SIP payload. @return false when the type is not 0x32/0x33 or the payload is
/// shorter than its fields say.
bool DecodeSip(const Packet& packet, Sip* sip);

/// The SYNC2 reply: the robot's name, class and subclass, each NUL terminated.
std::vector<std::uint8_t> EncodeSync2Reply(const std::string& name, const std::string& robot_class,
                                           const std::string& subclass);
/// @return false when the payload is not a SYNC2 reply with three strings.
bool DecodeSync2Reply(const Packet& packet, std::string* name, std::string* robot_class,
                      std::string* subclass);

/// The signed difference to -> from of a counter with `modulus`, the shorter way round.
int WrapDelta(int from, int to, int modulus);

}  // namespace dbhg::wire::p2os

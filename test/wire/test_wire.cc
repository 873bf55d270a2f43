// The wire protocols of the real robot with no bus and no serial line: P2OS and LMS200 codecs
// against byte sequences written out from the specifications (never produced by our encoders),
// checksum and CRC errors, truncated packets, a stream cut mid-packet that resynchronizes; the
// simulator's serial devices; p2at_bridge's logic (odometry, device states, its watchdog).

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "dbhg/device_t.hpp"
#include "sim_ode/p2at.h"
#include "sim_ode/simulator.h"
#include "sim_ode/wire/lms200.h"
#include "sim_ode/wire/p2os.h"
#include "sim_ode/wire/serial_port.h"
#include "sim_ode/wire_devices.h"
#include "sim_ode/world.h"
#include "tools/bridge/bridge.h"
#include "tools/bridge/links.h"

namespace {

namespace p2os = dbhg::wire::p2os;
namespace lms = dbhg::wire::lms200;
using Bytes = std::vector<std::uint8_t>;

// Every packet the reader finds in `bytes`, fed in pieces of `chunk` bytes.
std::vector<p2os::Packet> ReadAll(p2os::PacketReader* reader, const Bytes& bytes,
                                  std::size_t chunk = 1) {
  std::vector<p2os::Packet> found;
  for (std::size_t i = 0; i < bytes.size(); i += chunk) {
    reader->Feed(bytes.data() + i, std::min(chunk, bytes.size() - i));
    p2os::Packet p;
    while (reader->Next(&p)) found.push_back(p);
  }
  return found;
}

Bytes Payload(const p2os::Packet& p) {
  return Bytes(p.payload.begin(), p.payload.begin() + p.size);
}

// A standard SIP written out field by field (P2OS manual, ARIA's processMotorPacket):
// type 0x33 (moving); xpos 0x1234; ypos 0x0010; theta 1024 (90 deg); lvel 100, rvel -100 mm/s;
// battery 12.3 V; left stall with rear switch 3 (bit 1); front switch 0 (bit 4); control 1024;
// flags 0x001F (motors, sonar); compass 0; two sonar readings: #3 at 1000 units, #12 at 16175;
// analog port 0, gripper switches 0x34 (open, lift at a limit, outer beam broken, no paddle
// contact), analog 0, digin 0, digout 0xFF, battery x10 = 123. Its checksum, summed by hand as
// big-endian words with the odd last byte XORed in: 0xA3C7.
const Bytes kSipPacket = {0xFA, 0xFB, 0x23, 0x33, 0x34, 0x12, 0x10, 0x00, 0x00, 0x04,
                          0x64, 0x00, 0x9C, 0xFF, 0x7B, 0x05, 0x20, 0x00, 0x04, 0x1F,
                          0x00, 0x00, 0x02, 0x03, 0xE8, 0x03, 0x0C, 0x2F, 0x3F, 0x00,
                          0x34, 0x00, 0x00, 0xFF, 0x7B, 0x00, 0xA3, 0xC7};

p2os::Sip HandSip() {
  p2os::Sip s;
  s.moving = true;
  s.x_raw = 0x1234;
  s.y_raw = 0x0010;
  s.theta_raw = 1024;
  s.left_vel = 100;
  s.right_vel = -100;
  s.battery_dv = 123;
  s.left_stall = true;
  s.rear_bumpers = 0x02;
  s.front_bumpers = 0x10;
  s.control = 1024;
  s.flags = 0x001F;
  s.sonar_count = 2;
  s.sonar_number[0] = 3;
  s.sonar_range[0] = 1000;
  s.sonar_number[1] = 12;
  s.sonar_range[1] = 16175;
  s.has_io = true;
  s.grip_switches = 0x34;
  s.digout = 0xFF;
  s.has_battery_x10 = true;
  s.battery_x10 = 123;
  return s;
}

dbhg::sim::WorldSpec World() { return dbhg::sim::LoadWorld(DBHG_WORLDS_DIR "/power.yaml"); }

}  // namespace

TEST_CASE("p2os: commands encode to the bytes of the specification", "[wire][p2os]") {
  // SYNC0..2 (and PULSE, OPEN, CLOSE, which share their numbers): one byte, its own checksum.
  CHECK(p2os::EncodeCommand(p2os::cmd::kSync0) == Bytes{0xFA, 0xFB, 0x03, 0x00, 0x00, 0x00});
  CHECK(p2os::EncodeCommand(p2os::cmd::kSync1) == Bytes{0xFA, 0xFB, 0x03, 0x01, 0x00, 0x01});
  CHECK(p2os::EncodeCommand(p2os::cmd::kSync2) == Bytes{0xFA, 0xFB, 0x03, 0x02, 0x00, 0x02});
  // ENABLE 1: 04 3B 01 00, checksum 0x043B + 0x0100 = 0x053B.
  CHECK(p2os::EncodeCommandInt(p2os::cmd::kEnable, 1) ==
        Bytes{0xFA, 0xFB, 0x06, 0x04, 0x3B, 0x01, 0x00, 0x05, 0x3B});
  // SONAR 0: 1C 3B 00 00, checksum 0x1C3B.
  CHECK(p2os::EncodeCommandInt(p2os::cmd::kSonar, 0) ==
        Bytes{0xFA, 0xFB, 0x06, 0x1C, 0x3B, 0x00, 0x00, 0x1C, 0x3B});
  // VEL 300 mm/s: 0B 3B 2C 01, checksum 0x0B3B + 0x2C01 = 0x373C.
  CHECK(p2os::EncodeCommandInt(p2os::cmd::kVel, 300) ==
        Bytes{0xFA, 0xFB, 0x06, 0x0B, 0x3B, 0x2C, 0x01, 0x37, 0x3C});
  // VEL -200: the magnitude after the negative-integer type 0x1B; 0x0B1B + 0xC800 = 0xD31B.
  CHECK(p2os::EncodeCommandInt(p2os::cmd::kVel, -200) ==
        Bytes{0xFA, 0xFB, 0x06, 0x0B, 0x1B, 0xC8, 0x00, 0xD3, 0x1B});
  // RVEL 20 deg/s: 15 3B 14 00, checksum 0x153B + 0x1400 = 0x293B.
  CHECK(p2os::EncodeCommandInt(p2os::cmd::kRvel, 20) ==
        Bytes{0xFA, 0xFB, 0x06, 0x15, 0x3B, 0x14, 0x00, 0x29, 0x3B});
  // GRIPPER 2 (close): 21 3B 02 00, checksum 0x213B + 0x0200 = 0x233B.
  CHECK(p2os::EncodeCommandInt(p2os::cmd::kGripper, 2) ==
        Bytes{0xFA, 0xFB, 0x06, 0x21, 0x3B, 0x02, 0x00, 0x23, 0x3B});
}

TEST_CASE("p2os: the checksum sums big-endian words and XORs an odd last byte", "[wire][p2os]") {
  const std::uint8_t odd[] = {0x12, 0x34, 0x0F};
  CHECK(p2os::Checksum(odd, 3) == 0x123B);  // 0x1234 ^ 0x0F (a sum would give 0x1243)
  const std::uint8_t wrap[] = {0xFF, 0xFF, 0x00, 0x02};
  CHECK(p2os::Checksum(wrap, 4) == 0x0001);  // the sum is kept to 16 bits
}

TEST_CASE("p2os: a SIP written out by hand decodes field by field, and encodes back",
          "[wire][p2os]") {
  p2os::PacketReader reader;
  const auto packets = ReadAll(&reader, kSipPacket, 5);
  REQUIRE(packets.size() == 1);
  p2os::Sip s;
  REQUIRE(p2os::DecodeSip(packets[0], &s));
  CHECK(s.moving);
  CHECK(s.x_raw == 0x1234);
  CHECK(s.y_raw == 0x0010);
  CHECK(s.theta_raw == 1024);
  CHECK(s.theta_raw * p2os::kAngleConvRad == Approx(M_PI / 2).margin(0.002));
  CHECK(s.left_vel == 100);
  CHECK(s.right_vel == -100);
  CHECK(s.battery_dv == 123);
  CHECK(s.left_stall);
  CHECK_FALSE(s.right_stall);
  CHECK(s.rear_bumpers == 0x02);
  CHECK(s.front_bumpers == 0x10);
  CHECK(s.flags == 0x001F);
  REQUIRE(s.sonar_count == 2);
  CHECK(s.sonar_number[0] == 3);
  CHECK(s.sonar_range[0] * p2os::kRangeConvMm == Approx(268.0));
  CHECK(s.sonar_number[1] == 12);
  CHECK(s.sonar_range[1] * p2os::kRangeConvMm == Approx(4334.9).margin(0.1));
  REQUIRE(s.has_io);
  CHECK(s.grip_switches == 0x34);
  CHECK(s.digout == 0xFF);
  REQUIRE(s.has_battery_x10);
  CHECK(s.battery_x10 == 123);

  Bytes payload;
  REQUIRE(p2os::EncodeSip(HandSip(), &payload));
  Bytes framed;
  REQUIRE(p2os::AppendPacket(payload.data(), payload.size(), &framed));
  CHECK(framed == kSipPacket);
}

TEST_CASE("p2os: commands decode, including VEL2's two signed bytes", "[wire][p2os]") {
  p2os::PacketReader reader;
  // VEL -200 as above; VEL2 right +5 (100 mm/s), left -3 (-60 mm/s): the short 0xFD05 = -763
  // travels as 0x1B with magnitude 0x02FB; 0x201B + 0xFB02 = 0x1B1D (kept to 16 bits).
  const Bytes stream = {0xFA, 0xFB, 0x06, 0x0B, 0x1B, 0xC8, 0x00, 0xD3, 0x1B,
                        0xFA, 0xFB, 0x06, 0x20, 0x1B, 0xFB, 0x02, 0x1B, 0x1D};
  const auto packets = ReadAll(&reader, stream);
  REQUIRE(packets.size() == 2);
  p2os::Command c;
  REQUIRE(p2os::DecodeCommand(packets[0], &c));
  CHECK(c.number == p2os::cmd::kVel);
  CHECK(c.value == -200);
  REQUIRE(p2os::DecodeCommand(packets[1], &c));
  CHECK(c.number == p2os::cmd::kVel2);
  const int u = c.value & 0xFFFF;
  CHECK(static_cast<std::int8_t>(u & 0xFF) == 5);
  CHECK(static_cast<std::int8_t>(u >> 8) == -3);
  // A truncated integer argument is malformed.
  p2os::Packet bad;
  bad.payload[0] = p2os::cmd::kVel;
  bad.payload[1] = p2os::kArgInt;
  bad.payload[2] = 0x10;
  bad.size = 3;
  CHECK_FALSE(p2os::DecodeCommand(bad, &c));
}

TEST_CASE("p2os: bad checksums and counts are dropped, a cut stream resynchronizes",
          "[wire][p2os]") {
  const Bytes enable = {0xFA, 0xFB, 0x06, 0x04, 0x3B, 0x01, 0x00, 0x05, 0x3B};
  SECTION("a checksum error drops the packet, the next one is read") {
    Bytes corrupt = enable;
    corrupt[5] = 0x02;  // the argument changed in transit
    Bytes stream = corrupt;
    stream.insert(stream.end(), enable.begin(), enable.end());
    p2os::PacketReader reader;
    const auto packets = ReadAll(&reader, stream);
    REQUIRE(packets.size() == 1);
    CHECK(Payload(packets[0]) == Bytes{0x04, 0x3B, 0x01, 0x00});
    CHECK(reader.counters().bad_checksum == 1);
  }
  SECTION("a byte count above 200 is refused") {
    Bytes stream = {0xFA, 0xFB, 0xC9, 0x00};
    stream.insert(stream.end(), enable.begin(), enable.end());
    p2os::PacketReader reader;
    const auto packets = ReadAll(&reader, stream);
    REQUIRE(packets.size() == 1);
    CHECK(reader.counters().bad_count == 1);
  }
  SECTION("a truncated packet waits, then a SIP cut mid-way is skipped for the next one") {
    p2os::PacketReader reader;
    // The first 20 bytes of the SIP, then the line drops them; the next SIP arrives whole.
    Bytes stream(kSipPacket.begin(), kSipPacket.begin() + 20);
    auto packets = ReadAll(&reader, stream);
    CHECK(packets.empty());  // incomplete: nothing yet
    stream.assign(kSipPacket.begin(), kSipPacket.end());
    stream.insert(stream.end(), kSipPacket.begin(), kSipPacket.end());
    packets = ReadAll(&reader, stream, 7);
    REQUIRE(packets.size() == 2);
    p2os::Sip s;
    CHECK(p2os::DecodeSip(packets[0], &s));
    CHECK(s.x_raw == 0x1234);
    CHECK(reader.counters().bad_checksum >= 1);
  }
  SECTION("noise before a header is skipped") {
    Bytes stream = {0x00, 0xFA, 0x13, 0xFB, 0xFA};
    stream.insert(stream.end(), enable.begin(), enable.end());
    p2os::PacketReader reader;
    CHECK(ReadAll(&reader, stream).size() == 1);
    CHECK(reader.counters().skipped_bytes == 5);
  }
  SECTION("a SIP shorter than its sonar count says is refused") {
    p2os::PacketReader reader;
    const auto packets = ReadAll(&reader, kSipPacket);
    REQUIRE(packets.size() == 1);
    p2os::Packet cut = packets[0];
    cut.size = 22;  // ends inside the first sonar reading
    p2os::Sip s;
    CHECK_FALSE(p2os::DecodeSip(cut, &s));
  }
}

TEST_CASE("p2os: the counters wrap the short way round", "[wire][p2os]") {
  CHECK(p2os::WrapDelta(0x7FF0, 0x0010, p2os::kPositionModulus) == 0x20);
  CHECK(p2os::WrapDelta(0x0010, 0x7FF0, p2os::kPositionModulus) == -0x20);
  CHECK(p2os::WrapDelta(2047, -2048, p2os::kThetaModulus) == 1);
}

TEST_CASE("lms200: requests encode to the telegrams of SICK's listing", "[wire][lms200]") {
  // STX, address 0, length 2, the command and mode, CRC low byte first.
  CHECK(lms::EncodeModeChange(lms::mode::kContinuousAll) ==
        Bytes{0x02, 0x00, 0x02, 0x00, 0x20, 0x24, 0x34, 0x08});
  CHECK(lms::EncodeModeChange(lms::mode::kStopContinuous) ==
        Bytes{0x02, 0x00, 0x02, 0x00, 0x20, 0x25, 0x35, 0x08});
  CHECK(lms::EncodeModeChange(lms::mode::kBaud9600) ==
        Bytes{0x02, 0x00, 0x02, 0x00, 0x20, 0x42, 0x52, 0x08});
  CHECK(lms::EncodeModeChange(lms::mode::kBaud500k) ==
        Bytes{0x02, 0x00, 0x02, 0x00, 0x20, 0x48, 0x58, 0x08});
  // The 180 degree, 0.5 degree variant: 3B B4 00 32 00.
  CHECK(lms::EncodeVariant(180, 50) ==
        Bytes{0x02, 0x00, 0x05, 0x00, 0x3B, 0xB4, 0x00, 0x32, 0x00, 0x3B, 0x1F});
  // Status request 31: its CRC is 0x1215.
  const std::uint8_t status[] = {0x02, 0x00, 0x01, 0x00, 0x31};
  CHECK(lms::Crc(status, 5) == 0x1215);
}

TEST_CASE("lms200: the reader skips the ACK byte, checks the CRC and resynchronizes",
          "[wire][lms200]") {
  // The scanner's answer to a mode change: ACK (06), then 02 80 03 00 A0 00 10 and CRC 0A16.
  const Bytes reply = {0x06, 0x02, 0x80, 0x03, 0x00, 0xA0, 0x00, 0x10, 0x16, 0x0A};
  SECTION("a good reply") {
    lms::TelegramReader reader(lms::kReplyAddress);
    reader.Feed(reply.data(), reply.size());
    lms::Telegram t;
    REQUIRE(reader.Next(&t));
    CHECK(t.command == lms::cmd::kModeChangeReply);
    REQUIRE(t.size == 2);
    CHECK(t.data[0] == 0x00);  // done
    CHECK(t.data[1] == 0x10);  // status
    CHECK(reader.counters().acks == 1);
  }
  SECTION("a CRC error drops it; a cut telegram is skipped for the next whole one") {
    Bytes bad = reply;
    bad[6] = 0x01;
    Bytes stream = bad;
    stream.insert(stream.end(), reply.begin() + 1, reply.begin() + 6);  // cut after 5 bytes
    stream.insert(stream.end(), reply.begin(), reply.end());
    lms::TelegramReader reader(lms::kReplyAddress);
    lms::Telegram t;
    int found = 0;
    for (std::uint8_t b : stream) {
      reader.Feed(&b, 1);
      while (reader.Next(&t)) ++found;
    }
    CHECK(found == 1);
    CHECK(t.data[0] == 0x00);
    CHECK(reader.counters().bad_crc >= 1);
  }
}

TEST_CASE("lms200: a scan round-trips and its count is checked", "[wire][lms200]") {
  // A 3-value scan by hand: B0, count word 0x4003 (mm), 1000 mm, 8191 mm, 0 mm, status 0x10.
  const std::uint8_t body[] = {0x02, 0x80, 0x0A, 0x00, 0xB0, 0x03, 0x40,
                               0xE8, 0x03, 0xFF, 0x1F, 0x00, 0x00, 0x10};
  const std::uint16_t crc = lms::Crc(body, sizeof(body));
  Bytes stream(body, body + sizeof(body));
  stream.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  stream.push_back(static_cast<std::uint8_t>(crc >> 8));
  const std::uint16_t ranges[] = {1000, 8191, 0};
  CHECK(lms::EncodeScan(ranges, 3, 0x10) == stream);
  lms::TelegramReader reader(lms::kReplyAddress);
  reader.Feed(stream.data(), stream.size());
  lms::Telegram t;
  REQUIRE(reader.Next(&t));
  std::vector<std::uint16_t> mm;
  REQUIRE(lms::DecodeScan(t, &mm));
  CHECK(mm == std::vector<std::uint16_t>{1000, 8191, 0});
  t.size -= 2;  // one value short of its count
  CHECK_FALSE(lms::DecodeScan(t, &mm));
}

TEST_CASE("sim: the P2OS device does the handshake, obeys commands and reports in its SIP",
          "[wire][device]") {
  dbhg::sim::Simulator sim(World(), {});
  dbhg::sim::P2osDevice dev(&sim);
  Bytes out;
  auto send = [&](const Bytes& b) {
    out.clear();
    dev.Receive(b.data(), b.size(), &out);
  };
  send(p2os::EncodeCommand(p2os::cmd::kSync1));  // out of order: ignored
  CHECK(out.empty());
  send(p2os::EncodeCommand(p2os::cmd::kSync0));
  CHECK(out == p2os::EncodeCommand(p2os::cmd::kSync0));
  send(p2os::EncodeCommand(p2os::cmd::kSync1));
  CHECK(out == p2os::EncodeCommand(p2os::cmd::kSync1));
  send(p2os::EncodeCommand(p2os::cmd::kSync2));
  p2os::PacketReader reader;
  auto packets = ReadAll(&reader, out, out.size());
  REQUIRE(packets.size() == 1);
  std::string name, cls, sub;
  REQUIRE(p2os::DecodeSync2Reply(packets[0], &name, &cls, &sub));
  CHECK(sub == "p2at");
  auto frame = std::make_unique<dbhg::sim::FrameMessages>();
  sim.BuildFrame(false, frame.get());
  out.clear();
  dev.AppendSip(*frame, &out);
  CHECK(out.empty());  // no SIPs before OPEN
  send(p2os::EncodeCommand(p2os::cmd::kOpen));
  send(p2os::EncodeCommandInt(p2os::cmd::kVel, 400));
  for (int i = 0; i < 20; ++i) {
    sim.Step();
    sim.BuildFrame(false, frame.get());
  }
  out.clear();
  dev.AppendSip(*frame, &out);
  packets = ReadAll(&reader, out, out.size());
  REQUIRE(packets.size() == 1);
  p2os::Sip s;
  REQUIRE(p2os::DecodeSip(packets[0], &s));
  CHECK(s.moving);
  CHECK(s.left_vel > 300);
  CHECK(s.right_vel > 300);
  // The start heading is the firmware's x axis: 2 s at up to 0.4 m/s is forward, along x.
  CHECK(s.x_raw * p2os::kDistConvMm > 300.0);
  CHECK(std::abs(p2os::WrapDelta(0, s.y_raw, p2os::kPositionModulus)) * p2os::kDistConvMm < 30.0);
  CHECK(s.battery_dv >= 115);
  CHECK((s.flags & p2os::kFlagMotors) != 0);
  CHECK(s.sonar_count == 16);
  CHECK((s.grip_switches & p2os::grip_bits::kNotOpen) == 0);  // the paddles start open
  // SONAR 0 switches the sonar off: no readings, flags say so.
  send(p2os::EncodeCommandInt(p2os::cmd::kSonar, 0));
  sim.Step();
  sim.BuildFrame(false, frame.get());
  CHECK(sim.device_state(dbhg::sim::Device::kSonar) == dbhg::sim::DeviceState::kOff);
  const p2os::Sip quiet = dev.BuildSip(*frame);
  CHECK(quiet.sonar_count == 0);
  CHECK((quiet.flags & p2os::kFlagSonars) == 0);
  // DIGOUT clears output 0: the laser loses power; setting it again powers it.
  send(p2os::EncodeCommandInt(p2os::cmd::kDigout, 0x0100));
  CHECK(sim.device_state(dbhg::sim::Device::kLaser) == dbhg::sim::DeviceState::kOff);
  CHECK(dev.digout() == 0xFE);
  send(p2os::EncodeCommandInt(p2os::cmd::kDigout, 0x0101));
  CHECK(sim.device_state(dbhg::sim::Device::kLaser) == dbhg::sim::DeviceState::kOn);
  // CLOSE: back to waiting for SYNC0, no more SIPs.
  send(p2os::EncodeCommand(p2os::cmd::kClose));
  CHECK(dev.state() == dbhg::sim::P2osDevice::State::kWaitSync0);
}

TEST_CASE("sim: the P2OS device's firmware stops the wheels 2 s after the last packet",
          "[wire][device]") {
  // Any packet restarts P2OS's watchdog, a PULSE too: that is why p2at_bridge stops the wheels
  // itself when the controller falls silent.
  for (const bool pulses : {false, true}) {
    INFO("pulses " << pulses);
    dbhg::sim::Simulator sim(World(), {});
    dbhg::sim::P2osDevice dev(&sim);
    Bytes out;
    for (std::uint8_t c :
         {p2os::cmd::kSync0, p2os::cmd::kSync1, p2os::cmd::kSync2, p2os::cmd::kOpen}) {
      const Bytes b = p2os::EncodeCommand(c);
      dev.Receive(b.data(), b.size(), &out);
    }
    REQUIRE(dev.state() == dbhg::sim::P2osDevice::State::kOpen);
    const Bytes vel = p2os::EncodeCommandInt(p2os::cmd::kVel, 400);
    dev.Receive(vel.data(), vel.size(), &out);
    const Bytes pulse = p2os::EncodeCommand(p2os::cmd::kPulse);
    for (int frame = 1; frame <= 45; ++frame) {
      if (pulses && frame % 5 == 0) dev.Receive(pulse.data(), pulse.size(), &out);
      sim.Step();
    }
    // 4.5 s: without packets the watchdog fired at 2 s and 0.4 m/s braked away at 0.3 m/s^2.
    if (pulses) {
      CHECK(sim.truth_velocity_m_s() > 0.35);
    } else {
      CHECK(std::abs(sim.truth_velocity_m_s()) < 0.02);
    }
  }
}

TEST_CASE("sim: the LMS200 device answers its start-up and streams the world's scans",
          "[wire][device]") {
  dbhg::sim::Simulator sim(World(), {});
  const int readings = sim.world().laser_readings;
  dbhg::sim::Lms200Device dev(&sim, readings);
  Bytes out;
  lms::TelegramReader reader(lms::kReplyAddress);
  lms::Telegram t;
  auto request = [&](const Bytes& b) {
    out.clear();
    dev.Receive(b.data(), b.size(), &out);
    reader.Feed(out.data(), out.size());
    REQUIRE(reader.Next(&t));
  };
  request(lms::EncodeModeChange(lms::mode::kBaud38400));
  CHECK(out[0] == lms::kAck);
  CHECK(t.command == lms::cmd::kModeChangeReply);
  CHECK(t.data[0] == 0x00);
  CHECK(dev.baud() == 38400);
  // The other resolution than the world's is refused.
  request(lms::EncodeVariant(180, readings == 181 ? 50 : 100));
  CHECK(t.command == lms::cmd::kVariantReply);
  CHECK(t.data[0] == 0);
  request(lms::EncodeVariant(180, readings == 181 ? 100 : 50));
  CHECK(t.data[0] == 1);
  auto frame = std::make_unique<dbhg::sim::FrameMessages>();
  sim.BuildFrame(false, frame.get());
  out.clear();
  dev.AppendScan(*frame, &out);
  CHECK(out.empty());  // not streaming yet
  request(lms::EncodeModeChange(lms::mode::kContinuousAll));
  CHECK(dev.streaming());
  out.clear();
  dev.AppendScan(*frame, &out);
  reader.Feed(out.data(), out.size());
  REQUIRE(reader.Next(&t));
  std::vector<std::uint16_t> mm;
  REQUIRE(lms::DecodeScan(t, &mm));
  REQUIRE(static_cast<int>(mm.size()) == readings);
  for (int i = 0; i < readings; ++i) {
    CHECK(mm[i] == Approx(static_cast<double>(frame->laser.range_m[i]) * 1000.0).margin(0.6));
  }
}

TEST_CASE("bridge: SIPs become the frame p2at_sim publishes; odometry follows the counters",
          "[wire][bridge]") {
  dbhg::bridge::BridgeConfig config;
  config.start_x_m = 1.0;
  config.start_y_m = 2.0;
  config.start_theta_rad = M_PI / 2;
  dbhg::bridge::Bridge bridge(config);
  Bytes out;
  bridge.Start(0, &out);
  // The start-up turns the motors and the sonar on and powers the laser (DIGOUT 0x0101).
  p2os::PacketReader reader;
  const auto sent = ReadAll(&reader, out, out.size());
  std::vector<int> numbers;
  for (const auto& p : sent) numbers.push_back(p.type());
  CHECK(std::count(numbers.begin(), numbers.end(), p2os::cmd::kEnable) == 1);
  CHECK(std::count(numbers.begin(), numbers.end(), p2os::cmd::kSonar) == 1);
  CHECK(std::count(numbers.begin(), numbers.end(), p2os::cmd::kDigout) == 1);

  auto frame = std::make_unique<dbhg::bridge::BridgeFrame>();
  p2os::Sip sip = HandSip();
  sip.x_raw = 0x7FF0;  // near the top of the 15-bit counter
  bridge.OnSip(sip, 0, 1000, frame.get(), &out);
  CHECK(frame->odometry.x_m == Approx(1.0));
  CHECK(frame->odometry.y_m == Approx(2.0));
  CHECK(frame->frame.header.frame == 0);
  sip.x_raw = 0x0010;  // wrapped: 0x20 counts forward
  sip.theta_raw = 1024 + 100;
  bridge.OnSip(sip, 100000, 1100, frame.get(), &out);
  // 32 counts of 1.32 mm along the start heading (world +y).
  CHECK(frame->odometry.x_m == Approx(1.0).margin(1e-9));
  CHECK(frame->odometry.y_m == Approx(2.0 + 0.032 * 1.32));
  CHECK(frame->odometry.theta_rad == Approx(M_PI / 2 + 100 * p2os::kAngleConvRad));
  CHECK(frame->odometry.rotation_velocity_rad_s == Approx(100 * p2os::kAngleConvRad / 0.1));
  CHECK(frame->odometry.velocity_m_s == Approx(0.0));
  CHECK(frame->odometry.stalled);
  CHECK(frame->frame.header.frame == 1);
  CHECK(frame->frame.header.utime == 1100);
  CHECK(frame->odometry.header.utime == 1100);
  CHECK_FALSE(frame->frame.lockstep);
  using F = dbhg::frame_t;
  CHECK(frame->channels ==
        (F::HAS_ODOMETRY | F::HAS_SONAR | F::HAS_GRIPPER | F::HAS_BUMPERS | F::HAS_POWER));
  CHECK(frame->sonar.range_m[3] == Approx(0.268));
  CHECK(frame->sonar.range_m[0] == Approx(dbhg::sim::p2at::kSonarMaxRangeM));  // never read
  CHECK(frame->bumpers.pressed[0]);  // front switch 0 is bit 4
  CHECK(frame->bumpers.pressed[8]);  // rear switch 3 is bit 1
  CHECK(frame->gripper.paddles == dbhg::gripper_t::PADDLES_OPEN);
  CHECK(frame->gripper.outer_beam_broken);
  CHECK_FALSE(frame->gripper.holding);
  CHECK(frame->power.voltage_v == Approx(12.3));
  CHECK(frame->power.charge_pct > 40.0);
  CHECK(frame->power.charge_pct < 70.0);
  // A scan is published in the next frame only.
  bridge.OnScan(std::vector<std::uint16_t>(181, 2500), 150000);
  bridge.OnSip(sip, 200000, 1200, frame.get(), &out);
  REQUIRE((frame->channels & F::HAS_LASER) != 0);
  CHECK(frame->laser.count == 181);
  CHECK(frame->laser.range_m[90] == Approx(2.5));
  bridge.OnSip(sip, 300000, 1300, frame.get(), &out);
  CHECK((frame->channels & F::HAS_LASER) == 0);
}

TEST_CASE("bridge: its watchdog stops the motors long before the firmware's 2 s",
          "[wire][bridge]") {
  dbhg::bridge::Bridge bridge({});
  auto frame = std::make_unique<dbhg::bridge::BridgeFrame>();
  Bytes out;
  dbhg::cmd_t cmd{};
  cmd.velocity_m_s = 0.3;
  cmd.rotation_velocity_rad_s = -0.5;
  bridge.OnCommand(cmd, 0, &out);
  CHECK(out == [] {
    Bytes b = p2os::EncodeCommandInt(p2os::cmd::kVel, 300);
    const Bytes r = p2os::EncodeCommandInt(p2os::cmd::kRvel, -29);
    b.insert(b.end(), r.begin(), r.end());
    return b;
  }());
  const p2os::Sip sip = HandSip();
  out.clear();
  bridge.OnSip(sip, 400000, 0, frame.get(), &out);
  CHECK(out.empty());  // 0.4 s: still within the 0.5 s timeout
  bridge.OnSip(sip, 500000, 0, frame.get(), &out);
  Bytes stop = p2os::EncodeCommandInt(p2os::cmd::kVel, 0);
  const Bytes rstop = p2os::EncodeCommandInt(p2os::cmd::kRvel, 0);
  stop.insert(stop.end(), rstop.begin(), rstop.end());
  CHECK(out == stop);
  CHECK(bridge.counters().watchdog_stops == 1);
  out.clear();
  bridge.OnSip(sip, 600000, 0, frame.get(), &out);
  CHECK(out.empty());  // once
  bridge.KeepAlive(1400000, &out);
  CHECK(out.empty());
  bridge.KeepAlive(1500000, &out);
  CHECK(out == p2os::EncodeCommand(p2os::cmd::kPulse));  // a second after the last packet
}

TEST_CASE("bridge: device states follow the switches and the data", "[wire][bridge]") {
  using D = dbhg::device_t;
  dbhg::bridge::BridgeConfig config;
  config.initially_on[D::LASER] = false;
  dbhg::bridge::Bridge bridge(config);
  Bytes out;
  bridge.Start(0, &out);
  CHECK(bridge.device_state(D::LASER, 0) == D::STATE_OFF);
  CHECK_FALSE(bridge.laser_wanted());
  dbhg::device_cmd_t on{};
  on.request_id = 42;
  on.count = 2;
  on.device[0] = D::LASER;
  on.on[0] = true;
  on.device[1] = D::CAMERA;
  on.on[1] = true;
  out.clear();
  bridge.OnDeviceCommand(on, 1000000, &out);
  CHECK(out == p2os::EncodeCommandInt(p2os::cmd::kDigout, 0x0101));
  CHECK(bridge.laser_wanted());
  CHECK(bridge.device_state(D::LASER, 1000000) == D::STATE_ON);
  bridge.OnScan(std::vector<std::uint16_t>(181, 1000), 2000000);
  CHECK(bridge.device_state(D::LASER, 2100000) == D::STATE_PUBLISHING);
  // Scans stop: failed once the grace has passed.
  CHECK(bridge.device_state(D::LASER, 6000000) == D::STATE_ON);
  CHECK(bridge.device_state(D::LASER, 7100000) == D::STATE_FAILED);
  // The camera is the blobfinder's: publishing while P2AT_BLOBS arrives.
  CHECK(bridge.device_state(D::CAMERA, 1500000) == D::STATE_ON);
  bridge.OnBlobs(1600000);
  CHECK(bridge.device_state(D::CAMERA, 1700000) == D::STATE_PUBLISHING);
  // Motors enabled but the SIP says disabled for a second: failed (the stop button).
  auto frame = std::make_unique<dbhg::bridge::BridgeFrame>();
  p2os::Sip sip = HandSip();
  sip.flags = 0;
  bridge.OnSip(sip, 1500000, 0, frame.get(), &out);
  CHECK(frame->power.last_request_id == 42);
  CHECK(frame->power.state[D::MOTORS] == D::STATE_FAILED);
  CHECK(frame->odometry.motors_enabled == false);
  // No laser port: the laser is failed whatever the switches say.
  dbhg::bridge::BridgeConfig no_laser;
  no_laser.have_laser = false;
  dbhg::bridge::Bridge without(no_laser);
  CHECK(without.device_state(D::LASER, 0) == D::STATE_FAILED);
  CHECK_FALSE(without.laser_wanted());
}

TEST_CASE("bridge: the laser link starts the simulated LMS200 over a pseudo-terminal",
          "[wire][bridge]") {
  // The bridge's side on the terminal a client would open, the scanner on its master side.
  for (const int readings : {181, 361}) {
    for (const bool matching : {true, false}) {
      INFO(readings << " beams, the scanner set to " << (matching ? "the same" : "the other"));
      dbhg::sim::WorldSpec world = World();
      world.laser_readings = matching ? readings : (readings == 181 ? 361 : 181);
      dbhg::sim::Simulator sim(world, {});
      dbhg::sim::Lms200Device scanner(&sim, world.laser_readings);
      dbhg::wire::PtyPair pty;
      std::string error;
      REQUIRE(pty.Open(&error));
      dbhg::wire::SerialPort port;
      REQUIRE(port.Open(pty.slave_path(), 9600, &error));
      dbhg::bridge::LaserLink link(&port, readings, 38400);
      auto frame = std::make_unique<dbhg::sim::FrameMessages>();
      std::vector<std::vector<std::uint16_t>> scans;
      Bytes in, out;
      std::int64_t now_us = 0;
      for (int step = 0; step < 60; ++step, now_us += 50000) {
        link.Tick(now_us, true, &scans);
        in.clear();
        pty.master().Read(&in);
        out.clear();
        scanner.Receive(in.data(), in.size(), &out);
        if (step % 2 == 0) {  // a frame every 100 ms
          sim.Step();
          sim.BuildFrame(false, frame.get());
          scanner.AppendScan(*frame, &out);
        }
        if (!out.empty()) REQUIRE(pty.master().Write(out));
      }
      if (matching) {
        CHECK(link.state() == dbhg::bridge::LaserLink::State::kStreaming);
        CHECK(scanner.baud() == 38400);
        REQUIRE_FALSE(scans.empty());
        CHECK(static_cast<int>(scans.back().size()) == readings);
        CHECK(link.refusals() == 0);
      } else {
        CHECK(scans.empty());
        CHECK(link.refusals() > 0);  // the variant is refused, and asked again
        CHECK(link.state() != dbhg::bridge::LaserLink::State::kStreaming);
      }
    }
  }
}

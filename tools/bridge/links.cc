#include "tools/bridge/links.h"

#include <poll.h>

#include "sim_ode/wall_clock.h"

namespace dbhg::bridge {
namespace {

namespace p2os = wire::p2os;
namespace lms = wire::lms200;
using sim::MonotonicUs;

constexpr std::int64_t kReplyTimeoutUs = 1000000;
constexpr std::int64_t kScanTimeoutUs = 1500000;

// Waits up to `timeout_us` for a packet whose type is `type`; other packets (SIPs of a server
// still open) are dropped. @return false on timeout or a dead line.
bool AwaitPacket(wire::SerialPort* port, p2os::PacketReader* reader, std::uint8_t type,
                 std::int64_t timeout_us, p2os::Packet* packet) {
  const std::int64_t end = MonotonicUs() + timeout_us;
  std::vector<std::uint8_t> in;
  for (;;) {
    while (reader->Next(packet)) {
      if (packet->type() == type) return true;
    }
    const std::int64_t left = end - MonotonicUs();
    if (left <= 0) return false;
    pollfd p{port->fd(), POLLIN, 0};
    ::poll(&p, 1, static_cast<int>(left / 1000) + 1);
    in.clear();
    if (port->Read(&in) < 0) return false;
    reader->Feed(in.data(), in.size());
  }
}

}  // namespace

bool P2osHandshake(wire::SerialPort* port, p2os::PacketReader* reader, double timeout_s,
                   RobotIdentity* identity, std::string* error) {
  const std::int64_t end = MonotonicUs() + static_cast<std::int64_t>(timeout_s * 1e6);
  p2os::Packet packet;
  while (MonotonicUs() < end) {
    reader->Reset();
    if (!port->Write(p2os::EncodeCommand(p2os::cmd::kClose)) ||
        !port->Write(p2os::EncodeCommand(p2os::cmd::kSync0))) {
      *error = "cannot write to the port";
      return false;
    }
    if (!AwaitPacket(port, reader, p2os::cmd::kSync0, 500000, &packet)) continue;
    port->Write(p2os::EncodeCommand(p2os::cmd::kSync1));
    if (!AwaitPacket(port, reader, p2os::cmd::kSync1, 500000, &packet)) continue;
    port->Write(p2os::EncodeCommand(p2os::cmd::kSync2));
    if (!AwaitPacket(port, reader, p2os::cmd::kSync2, 500000, &packet)) continue;
    if (!p2os::DecodeSync2Reply(packet, &identity->name, &identity->robot_class,
                                &identity->subclass)) {
      continue;
    }
    port->Write(p2os::EncodeCommand(p2os::cmd::kOpen));
    return true;
  }
  *error = "no P2OS handshake within " + std::to_string(timeout_s) + " s";
  return false;
}

LaserLink::LaserLink(wire::SerialPort* port, int readings, int baud)
    : port_(port), readings_(readings), baud_(baud) {}

void LaserLink::Request(const std::vector<std::uint8_t>& bytes, State next, std::int64_t now_us) {
  port_->Write(bytes);
  state_ = next;
  deadline_us_ = now_us + kReplyTimeoutUs;
}

void LaserLink::Restart(std::int64_t now_us) {
  // The scanner may have rebooted (it starts at 9600 baud): begin again from there.
  ++restarts_;
  state_ = State::kIdle;
  retry_at_us_ = now_us + kReplyTimeoutUs / 2;
  reader_.Reset();
}

void LaserLink::Tick(std::int64_t now_us, bool wanted,
                     std::vector<std::vector<std::uint16_t>>* scans) {
  in_.clear();
  port_->Read(&in_);
  reader_.Feed(in_.data(), in_.size());
  lms::Telegram t;
  while (reader_.Next(&t)) {
    if (t.command == lms::cmd::kScanReply) {
      if (lms::DecodeScan(t, &ranges_)) {
        scans->push_back(ranges_);
        last_scan_us_ = now_us;
        if (state_ == State::kStart) state_ = State::kStreaming;
      }
      continue;
    }
    const bool done = t.size >= 1 && t.data[0] == (t.command == lms::cmd::kVariantReply ? 1 : 0);
    if (t.command == lms::cmd::kModeChangeReply && state_ == State::kBaud) {
      if (!done) {
        ++refusals_;
        Restart(now_us);
        continue;
      }
      port_->SetBaud(baud_);
      Request(lms::EncodeVariant(180, readings_ == 361 ? 50 : 100), State::kVariant, now_us);
    } else if (t.command == lms::cmd::kVariantReply && state_ == State::kVariant) {
      if (!done) {
        ++refusals_;  // this scanner does not offer the resolution asked for
        Restart(now_us);
        continue;
      }
      Request(lms::EncodeModeChange(lms::mode::kContinuousAll), State::kStart, now_us);
    } else if (t.command == lms::cmd::kModeChangeReply && state_ == State::kStart) {
      if (!done) {
        ++refusals_;
        Restart(now_us);
        continue;
      }
      state_ = State::kStreaming;
      last_scan_us_ = now_us;
    }
  }

  if (!wanted) {
    if (state_ != State::kIdle) {
      port_->Write(lms::EncodeModeChange(lms::mode::kStopContinuous));
      state_ = State::kIdle;
    }
    return;
  }
  switch (state_) {
    case State::kIdle:
      if (now_us < retry_at_us_) return;
      port_->SetBaud(9600);
      if (baud_ == 9600) {
        Request(lms::EncodeVariant(180, readings_ == 361 ? 50 : 100), State::kVariant, now_us);
      } else {
        const std::uint8_t mode = baud_ == 38400   ? lms::mode::kBaud38400
                                  : baud_ == 19200 ? lms::mode::kBaud19200
                                                   : lms::mode::kBaud500k;
        Request(lms::EncodeModeChange(mode), State::kBaud, now_us);
      }
      return;
    case State::kBaud:
    case State::kVariant:
    case State::kStart:
      if (now_us > deadline_us_) Restart(now_us);
      return;
    case State::kStreaming:
      if (now_us - last_scan_us_ > kScanTimeoutUs) Restart(now_us);
      return;
  }
}

}  // namespace dbhg::bridge

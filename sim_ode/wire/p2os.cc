#include "sim_ode/wire/p2os.h"

#include <algorithm>
#include <cstdlib>

namespace dbhg::wire::p2os {
namespace {

void PutU16Le(std::uint16_t v, std::vector<std::uint8_t>* out) {
  out->push_back(static_cast<std::uint8_t>(v & 0xFF));
  out->push_back(static_cast<std::uint8_t>(v >> 8));
}

// A little-endian reader over a payload that remembers running off its end.
class Cursor {
 public:
  Cursor(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t U8() {
    if (pos_ + 1 > size_) {
      short_ = true;
      return 0;
    }
    return data_[pos_++];
  }
  std::uint16_t U16() {
    const std::uint8_t lo = U8();
    const std::uint8_t hi = U8();
    return static_cast<std::uint16_t>(lo | (hi << 8));
  }
  std::int16_t S16() { return static_cast<std::int16_t>(U16()); }
  std::size_t left() const { return pos_ < size_ ? size_ - pos_ : 0; }
  bool ran_short() const { return short_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool short_ = false;
};

}  // namespace

std::uint16_t Checksum(const std::uint8_t* payload, std::size_t n) {
  std::uint32_t c = 0;
  std::size_t i = 0;
  for (; i + 1 < n; i += 2) c = (c + ((payload[i] << 8) | payload[i + 1])) & 0xFFFF;
  if (i < n) c ^= payload[i];
  return static_cast<std::uint16_t>(c);
}

bool AppendPacket(const std::uint8_t* payload, std::size_t n, std::vector<std::uint8_t>* out) {
  if (n == 0 || n > static_cast<std::size_t>(kMaxPayload)) return false;
  out->push_back(kHeader0);
  out->push_back(kHeader1);
  out->push_back(static_cast<std::uint8_t>(n + 2));
  out->insert(out->end(), payload, payload + n);
  const std::uint16_t sum = Checksum(payload, n);
  out->push_back(static_cast<std::uint8_t>(sum >> 8));
  out->push_back(static_cast<std::uint8_t>(sum & 0xFF));
  return true;
}

std::vector<std::uint8_t> EncodeCommand(std::uint8_t number) {
  std::vector<std::uint8_t> out;
  AppendPacket(&number, 1, &out);
  return out;
}

std::vector<std::uint8_t> EncodeCommandInt(std::uint8_t number, int value) {
  const int magnitude = std::min(std::abs(value), 0xFFFF);
  const std::uint8_t payload[4] = {number, value < 0 ? kArgNegInt : kArgInt,
                                   static_cast<std::uint8_t>(magnitude & 0xFF),
                                   static_cast<std::uint8_t>(magnitude >> 8)};
  std::vector<std::uint8_t> out;
  AppendPacket(payload, sizeof(payload), &out);
  return out;
}

bool DecodeCommand(const Packet& packet, Command* command) {
  if (packet.size == 0) return false;
  command->number = packet.payload[0];
  command->arg = Command::Arg::kNone;
  command->value = 0;
  command->text.clear();
  if (packet.size == 1) return true;
  const std::uint8_t type = packet.payload[1];
  if (type == kArgInt || type == kArgNegInt) {
    if (packet.size < 4) return false;
    const int magnitude = packet.payload[2] | (packet.payload[3] << 8);
    command->arg = Command::Arg::kInt;
    command->value = type == kArgInt ? magnitude : -magnitude;
    return true;
  }
  if (type == kArgString) {
    if (packet.size < 3) return false;
    const std::size_t len = packet.payload[2];
    if (packet.size < 3 + len) return false;
    command->arg = Command::Arg::kString;
    command->text.assign(reinterpret_cast<const char*>(&packet.payload[3]), len);
    return true;
  }
  return false;
}

void PacketReader::Feed(const std::uint8_t* data, std::size_t n) {
  buffer_.insert(buffer_.end(), data, data + n);
}

bool PacketReader::Next(Packet* packet) {
  for (;;) {
    // Hunt for the header; a lone 0xFA at the end may be the first half of one.
    std::size_t start = 0;
    while (start < buffer_.size() &&
           !(buffer_[start] == kHeader0 &&
             (start + 1 == buffer_.size() || buffer_[start + 1] == kHeader1))) {
      ++start;
    }
    if (start > 0) {
      counters_.skipped_bytes += start;
      buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start));
    }
    if (buffer_.size() < 3) return false;
    const int count = buffer_[2];
    if (count < 3 || count > kMaxCount) {
      ++counters_.bad_count;
      buffer_.erase(buffer_.begin());  // resynchronize on the next header
      continue;
    }
    const std::size_t total = 3 + static_cast<std::size_t>(count);
    if (buffer_.size() < total) return false;  // wait for the rest
    const std::size_t n = static_cast<std::size_t>(count) - 2;
    const std::uint8_t* payload = &buffer_[3];
    const std::uint16_t sent = static_cast<std::uint16_t>((payload[n] << 8) | payload[n + 1]);
    if (Checksum(payload, n) != sent) {
      ++counters_.bad_checksum;
      // The header may have been noise inside a good packet's stream: rescan after it.
      buffer_.erase(buffer_.begin());
      continue;
    }
    std::copy(payload, payload + n, packet->payload.begin());
    packet->size = n;
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(total));
    ++counters_.packets;
    return true;
  }
}

bool EncodeSip(const Sip& sip, std::vector<std::uint8_t>* payload) {
  payload->clear();
  payload->push_back(sip.moving ? kSipMoving : kSipStopped);
  PutU16Le(static_cast<std::uint16_t>(sip.x_raw & 0x7FFF), payload);
  PutU16Le(static_cast<std::uint16_t>(sip.y_raw & 0x7FFF), payload);
  PutU16Le(static_cast<std::uint16_t>(sip.theta_raw), payload);
  PutU16Le(static_cast<std::uint16_t>(sip.left_vel), payload);
  PutU16Le(static_cast<std::uint16_t>(sip.right_vel), payload);
  payload->push_back(sip.battery_dv);
  payload->push_back(static_cast<std::uint8_t>((sip.left_stall ? 1 : 0) | (sip.rear_bumpers << 1)));
  payload->push_back(
      static_cast<std::uint8_t>((sip.right_stall ? 1 : 0) | (sip.front_bumpers << 1)));
  PutU16Le(static_cast<std::uint16_t>(sip.control), payload);
  PutU16Le(sip.flags, payload);
  payload->push_back(sip.compass);
  const int count = std::clamp(sip.sonar_count, 0, Sip::kMaxSonarReadings);
  payload->push_back(static_cast<std::uint8_t>(count));
  for (int i = 0; i < count; ++i) {
    payload->push_back(sip.sonar_number[i]);
    PutU16Le(sip.sonar_range[i], payload);
  }
  if (sip.has_io) {
    payload->push_back(sip.analog_port);
    payload->push_back(sip.grip_switches);
    payload->push_back(sip.analog);
    payload->push_back(sip.digin);
    payload->push_back(sip.digout);
    if (sip.has_battery_x10) PutU16Le(sip.battery_x10, payload);
  }
  return payload->size() <= static_cast<std::size_t>(kMaxPayload);
}

bool DecodeSip(const Packet& packet, Sip* sip) {
  if (packet.size == 0 || (packet.type() != kSipStopped && packet.type() != kSipMoving)) {
    return false;
  }
  Cursor c(packet.payload.data() + 1, packet.size - 1);
  sip->moving = packet.type() == kSipMoving;
  sip->x_raw = static_cast<std::uint16_t>(c.U16() & 0x7FFF);
  sip->y_raw = static_cast<std::uint16_t>(c.U16() & 0x7FFF);
  sip->theta_raw = c.S16();
  sip->left_vel = c.S16();
  sip->right_vel = c.S16();
  sip->battery_dv = c.U8();
  const std::uint8_t left = c.U8();
  const std::uint8_t right = c.U8();
  sip->left_stall = (left & 1) != 0;
  sip->rear_bumpers = static_cast<std::uint8_t>(left >> 1);
  sip->right_stall = (right & 1) != 0;
  sip->front_bumpers = static_cast<std::uint8_t>(right >> 1);
  sip->control = c.S16();
  sip->flags = c.U16();
  sip->compass = c.U8();
  sip->sonar_count = c.U8();
  if (c.ran_short() || sip->sonar_count > Sip::kMaxSonarReadings) return false;
  for (int i = 0; i < sip->sonar_count; ++i) {
    sip->sonar_number[i] = c.U8();
    sip->sonar_range[i] = c.U16();
  }
  if (c.ran_short()) return false;
  sip->has_io = c.left() >= 5;
  sip->has_battery_x10 = false;
  if (sip->has_io) {
    sip->analog_port = c.U8();
    sip->grip_switches = c.U8();
    sip->analog = c.U8();
    sip->digin = c.U8();
    sip->digout = c.U8();
    if (c.left() >= 2) {
      sip->has_battery_x10 = true;
      sip->battery_x10 = c.U16();
    }
  }
  return true;
}

std::vector<std::uint8_t> EncodeSync2Reply(const std::string& name, const std::string& robot_class,
                                           const std::string& subclass) {
  std::vector<std::uint8_t> payload{cmd::kSync2};
  for (const std::string* s : {&name, &robot_class, &subclass}) {
    payload.insert(payload.end(), s->begin(), s->end());
    payload.push_back(0);
  }
  std::vector<std::uint8_t> out;
  AppendPacket(payload.data(), payload.size(), &out);
  return out;
}

bool DecodeSync2Reply(const Packet& packet, std::string* name, std::string* robot_class,
                      std::string* subclass) {
  if (packet.size < 4 || packet.type() != cmd::kSync2) return false;
  std::string* out[3] = {name, robot_class, subclass};
  std::size_t pos = 1;
  for (std::string* s : out) {
    s->clear();
    while (pos < packet.size && packet.payload[pos] != 0) {
      s->push_back(static_cast<char>(packet.payload[pos++]));
    }
    if (pos >= packet.size) return false;  // no terminating NUL
    ++pos;
  }
  return true;
}

int WrapDelta(int from, int to, int modulus) {
  int d = (to - from) % modulus;
  if (d < 0) d += modulus;
  if (d > modulus / 2) d -= modulus;
  return d;
}

}  // namespace dbhg::wire::p2os

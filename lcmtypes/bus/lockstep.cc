#include "lcmtypes/bus/lockstep.h"

#include <cstring>
#include <stdexcept>

namespace dbhg::bus {

bool FromSimulator(const char* channel) noexcept {
  static const char* const kSim[] = {kChannelOdometry, kChannelSonar,   kChannelLaser,
                                     kChannelBlobs,    kChannelGripper, kChannelBumpers,
                                     kChannelPower,    kChannelTruth,   kChannelFrame};
  for (const char* c : kSim) {
    if (std::strcmp(c, channel) == 0) return true;
  }
  return false;
}

std::int64_t ActedOnAt(const char* channel, std::int64_t message_frame) noexcept {
  return FromSimulator(channel) ? message_frame : message_frame + 1;
}

LockstepParticipant::LockstepParticipant(Bus* bus, const std::string& name, OnFrame on_frame)
    : name_(name), on_frame_(std::move(on_frame)), ack_pub_(bus, kChannelAck) {
  if (name.empty() || name.size() >= sizeof(ack_.participant)) {
    throw std::invalid_argument("lockstep participant name must be 1 to 31 bytes: '" + name + "'");
  }
  frame_sub_ = std::make_unique<Subscriber<dbhg::frame_t>>(
      bus, kChannelFrame, [this](const dbhg::frame_t& f) { OnFrameMessage(f); });
}

void LockstepParticipant::Seen(std::int32_t has_bit, const dbhg::header_t& h) noexcept {
  for (int i = 0; i < 8; ++i) {
    if (has_bit == (1 << i)) {
      seen_frame_[i] = h.frame;
      seen_utime_[i] = h.utime;
    }
  }
}

void LockstepParticipant::OnFrameMessage(const dbhg::frame_t& f) {
  if (!f.lockstep || left_) return;
  if (f.header.frame == frame_ && f.header.utime == utime_) {
    ++reacked_;
    ack_pub_.Publish(ack_);  // a republication: the same answer
    return;
  }
  for (int i = 0; i < 8; ++i) {
    const std::int32_t bit = 1 << i;
    if ((required_ & f.channels & bit) == 0) continue;
    if (seen_frame_[i] != f.header.frame || seen_utime_[i] != f.header.utime) {
      ++incomplete_;  // the republication will complete it
      return;
    }
  }
  published_ = 0;
  if (f.header.frame >= 1 && on_frame_) {
    on_frame_(f);
    ++acted_;
  }
  frame_ = f.header.frame;
  utime_ = f.header.utime;
  ack_.header.utime = f.header.utime;
  ack_.header.frame = f.header.frame;
  ack_.header.seq = seq_++;
  SetName(ack_.participant, name_.c_str());
  ack_.leaving = leaving_;
  ack_.published = published_;
  ack_pub_.Publish(ack_);
  if (leaving_) left_ = true;
}

}  // namespace dbhg::bus

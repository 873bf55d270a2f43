#pragma once

// The lockstep protocol's participant side (docs/CONTRACTS.md, "Lockstep"), for every process
// that decides except the controller, whose P2AT_CMD is its acknowledgement.
//
//  - On the first P2AT_FRAME of frame k (k >= 1) the participant acts: the callback processes
//    what the process received since the previous frame and publishes its outputs. Then it
//    acknowledges k on LOCKSTEP_ACK. The simulator steps to k+1 only when every participant has
//    acknowledged k, so every output of frame k has reached every socket before frame k+1.
//  - Frame 0 is the roll call: acknowledged, never acted on. When the simulator publishes frame 1
//    every participant is subscribed, so no message that matters is sent before someone listens.
//  - A republished frame (same number and stamp) gets the same acknowledgement, byte for byte.
//  - Leave(): the next acknowledgement says `leaving`; the simulator stops waiting for it.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dbhg/ack_t.hpp"
#include "dbhg/frame_t.hpp"
#include "lcmtypes/bus/bus.h"

namespace dbhg::bus {

/// When an input is acted on, by the frame it carries (header.frame): a message the simulator
/// sends with frame k is acted on at frame k (it precedes P2AT_FRAME k); a message a participant
/// sends while acting on frame k is acted on at frame k + 1. Live and replay agree on this.
std::int64_t ActedOnAt(const char* channel, std::int64_t message_frame) noexcept;
/// True for the channels the simulator publishes (sensors, power, truth, frame).
bool FromSimulator(const char* channel) noexcept;

/// Lockstep, acting on frame `k`: hands `act` every message of `queue` (in arrival order) that is
/// due by ActedOnAt (<= k) and removes it; a message another participant sent while acting on
/// frame k itself stays queued for k + 1. A participant normally acts on k before those arrive,
/// but not when it acts on k only at the frame's republication (it missed one of the frame's
/// datagrams, or joined while the frame was being published): taking them then made it decide
/// one frame early, and two runs of one seed differ (CI, 17 Dec 2026). `header` gives a queued
/// element's header.
template <class T, class Header, class Act>
void TakeDue(const char* channel, std::int64_t k, std::vector<T>* queue, Header header, Act act) {
  std::size_t kept = 0;
  for (std::size_t i = 0; i < queue->size(); ++i) {
    T& m = (*queue)[i];
    if (ActedOnAt(channel, header(m).frame) == k + 1) {
      if (kept != i) (*queue)[kept] = std::move(m);
      ++kept;
    } else {
      act(m);
    }
  }
  queue->erase(queue->begin() + static_cast<std::ptrdiff_t>(kept), queue->end());
}

class LockstepParticipant {
 public:
  /// Called once per frame k >= 1, before the acknowledgement.
  using OnFrame = std::function<void(const dbhg::frame_t& frame)>;

  /// `name` is the participant's name in `p2at_sim --lockstep-with` (at most 31 bytes).
  LockstepParticipant(Bus* bus, const std::string& name, OnFrame on_frame);

  /// The participant needs the simulator's message `has_bit` (frame_t::HAS_*) of every frame
  /// that lists it: it acts on a frame only once that message has arrived for it (Seen), and
  /// otherwise waits for the republication, so a lost datagram or a join in the middle of a
  /// frame never makes it act on part of one.
  void Require(std::int32_t has_bit) noexcept { required_ |= has_bit; }
  /// The process's subscriber accepted the simulator's message `has_bit` with header `h`.
  void Seen(std::int32_t has_bit, const dbhg::header_t& h) noexcept;
  /// Frames not acted on yet because a required message was missing.
  std::uint64_t incomplete() const noexcept { return incomplete_; }

  /// The next acknowledgement carries `leaving`.
  void Leave() noexcept { leaving_ = true; }
  /// True once an acknowledgement with `leaving` went out.
  bool left() const noexcept { return left_; }
  /// The last frame acknowledged (-1 before any) and its stamp.
  std::int64_t frame() const noexcept { return frame_; }
  std::int64_t utime() const noexcept { return utime_; }
  /// Count a message published while acting (reported in the acknowledgement).
  void CountPublished(int n = 1) noexcept { published_ += n; }
  /// Frames acted on, and republications answered again.
  std::uint64_t frames_acted() const noexcept { return acted_; }
  std::uint64_t reacknowledged() const noexcept { return reacked_; }
  const std::string& name() const noexcept { return name_; }

 private:
  void OnFrameMessage(const dbhg::frame_t& f);

  std::string name_;
  OnFrame on_frame_;
  Publisher<dbhg::ack_t> ack_pub_;
  std::unique_ptr<Subscriber<dbhg::frame_t>> frame_sub_;
  dbhg::ack_t ack_{};
  std::int64_t frame_ = -1;
  std::int64_t utime_ = -1;
  std::int64_t seq_ = 0;
  int published_ = 0;
  bool leaving_ = false;
  bool left_ = false;
  std::uint64_t acted_ = 0;
  std::uint64_t incomplete_ = 0;
  std::int32_t required_ = 0;
  std::int64_t seen_frame_[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
  std::int64_t seen_utime_[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
  std::uint64_t reacked_ = 0;
};

}  // namespace dbhg::bus

#pragma once

// dbhg_sequencer --journal PATH (lockstep): the sequencer's inputs kept across a crash. The
// journal holds, in the order they arrived and in the lcm-logger format, every datagram of
// DBHG_OP, P2AT_POWER, UBF_STATUS and P2AT_FRAME the process received, and after each frame it
// acted on a mark (channel kJournalActed, the frame number as text), written before the frame's
// acknowledgement goes out. A sequencer killed and started again with the same PATH replays the
// frames marked acted into its fresh node, outputs and log silenced (the node is deterministic
// in lockstep: docs/CONTRACTS.md, "Replay"), and hands the node the inputs of the later frames
// as if they had just arrived. It then stands where the killed one stood: the same items and
// queue, the same hierarchy dispatched under the same id (the controller runs it on, it is not
// sent again), the same ids to come. No hierarchy is lost or run twice, and the deliberator sees
// its OP shown throughout (docs/RELIABILITY.md).

#include <cstdint>
#include <string>
#include <vector>

#include <lcm/lcm.h>

#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/lcm_log.h"

namespace dbhg::sequencer {

class SequencerNode;
class NodeSubscriptions;

/// The mark's channel in the journal (never on the bus).
inline constexpr char kJournalActed[] = "SEQUENCER_JOURNAL_ACTED";

class SequencerJournal {
 public:
  SequencerJournal() = default;
  ~SequencerJournal();
  SequencerJournal(const SequencerJournal&) = delete;
  SequencerJournal& operator=(const SequencerJournal&) = delete;

  /// Reads what PATH holds (nothing when it does not exist; a torn last event, left by a kill
  /// during a write, is not read), writes it again to PATH.tmp, renames that over PATH (a kill
  /// meanwhile leaves PATH as it was) and appends from then on. False with *error set when PATH
  /// cannot be read or written.
  bool Open(const std::string& path, std::string* error);
  /// Records the four channels' datagrams from `bus`. Call it before the node's subscriptions
  /// and the lockstep participant subscribe: LCM calls a channel's handlers in the order they
  /// subscribed, so a datagram is in the journal before the process acts on it.
  void Subscribe(bus::Bus* bus);
  /// Frame `frame` has been acted on (call it before the acknowledgement goes out).
  void MarkActed(std::int64_t frame);

  /// What PATH held at Open (the killed process's journal; empty on a first start).
  const std::vector<bus::LogEvent>& previous() const { return previous_; }

 private:
  static void OnDatagram(const lcm_recv_buf_t* rbuf, const char* channel, void* self);
  bus::LcmLogWriter writer_;
  std::vector<bus::LogEvent> previous_;
  bus::Bus* bus_ = nullptr;
  std::vector<lcm_subscription_t*> subscriptions_;
};

/// Replays `events` (a journal) into `node` through `subscriptions`: every frame marked acted,
/// its inputs first, as the live process took them; then the inputs due at later frames. The
/// caller silences the node's outputs and log meanwhile. @return the last frame replayed (-1:
/// none), which the restarted process must not act on again when it is republished.
std::int64_t ReplayJournal(const std::vector<bus::LogEvent>& events, SequencerNode* node,
                           NodeSubscriptions* subscriptions);

}  // namespace dbhg::sequencer

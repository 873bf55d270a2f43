#pragma once

// The live Behavior Executive's adapter to the bus messages, shared by the live process and
// `dbhg_sequencer --replay` (docs/CONTRACTS.md, "Lockstep" and "Replay").
//  - Real time: every message is handed to the executive when it arrives; the executive counts
//    the robot's clock (RobotClock).
//  - Lockstep: messages are kept until the next P2AT_FRAME, then taken in a fixed order (power,
//    controller status, OPs; each in arrival order), the executive ticks at the frame's sim time,
//    and DBHG_STATUS goes out on a change or every status period of sim time. Inputs of frame 0
//    (the roll call) are ignored. Ids start at `id_base + 1000 * first frame`, so a restarted
//    sequencer never repeats one and two runs of one seed use the same.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <vector>

#include "dbhg/dbhg_status_t.hpp"
#include "dbhg/device_cmd_t.hpp"
#include "dbhg/frame_t.hpp"
#include "dbhg/op_t.hpp"
#include "dbhg/power_t.hpp"
#include "dbhg/ubf_hierarchy_t.hpp"
#include "dbhg/ubf_status_t.hpp"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/chunks.h"
#include "lcmtypes/bus/lockstep.h"
#include "sequencer/executive.h"
#include "sequencer/library_loader.h"
#include "sequencer/robot_clock.h"

namespace dbhg::sequencer {

/// Where the node's messages go: the bus, or a replay's comparison.
class NodeOutputs {
 public:
  virtual ~NodeOutputs() = default;
  /// An encoded UBF_HIERARCHY (the codec of lcmtypes/bus/hierarchy_codec.h).
  virtual void Hierarchy(const std::vector<std::uint8_t>& bytes) = 0;
  /// One UBF_CHUNK datagram of a hierarchy too large for one fragment (lcmtypes/bus/chunks.h).
  virtual void HierarchyChunk(const std::uint8_t* data, std::size_t size) = 0;
  /// The signer of UBF_HIERARCHY, or nullptr: a chunked hierarchy is signed before it is split
  /// (with the signer that signs the whole ones, so its counter only grows).
  virtual bus::auth::Signer* HierarchySigner() { return nullptr; }
  virtual void Devices(const dbhg::device_cmd_t& msg) = 0;
  virtual void Status(const dbhg::dbhg_status_t& msg) = 0;
};

struct NodeOptions {
  ExecutiveOptions executive;
  std::int64_t status_period_us = 1'000'000;
  bool lockstep = false;
  /// Ids derive from it; without it (real time only) from the start time.
  std::optional<std::int64_t> id_base;
  /// A hierarchy datagram above this many bytes goes in UBF_CHUNKs of at most this many (0: above
  /// one fragment, in chunks of ubf_chunk_t::MAX_DATA; `--chunk-above`, for tests).
  std::size_t chunk_above = 0;
  /// Real time: the monotonic clock [us] (a replay substitutes the recorded receive times).
  std::function<std::int64_t()> monotonic_us;
};

class SequencerNode : public ExecutiveOutput {
 public:
  /// `library`, `outputs` and `log` (nullptr: no log lines) must outlive the node.
  SequencerNode(const Library* library, const NodeOptions& options, NodeOutputs* outputs,
                std::ostream* log);
  ~SequencerNode() override;

  void OnOp(const dbhg::op_t& msg);
  void OnBadOp(const dbhg::op_t& msg, const char* reason);
  void OnPower(const dbhg::power_t& msg);
  void OnStatus(const dbhg::ubf_status_t& msg);

  /// Lockstep: acts on frame `frame` (k >= 1) with what arrived since the last one.
  void ActOnFrame(const dbhg::frame_t& frame);
  /// Real time: resends, timeouts, the status heartbeat; `monotonic_us` is the wall clock.
  void TickRealtime(std::int64_t monotonic_us);

  std::int64_t first_hierarchy_id() const { return first_id_; }
  /// Called on every DBHG_STATUS before it goes out (the subscriptions' drop counts).
  void SetStatusFill(std::function<void(dbhg::dbhg_status_t*)> fill) {
    status_fill_ = std::move(fill);
  }
  const Executive* executive() const { return executive_.get(); }
  /// Where the log lines go from now on (nullptr: nowhere); a journal's replay silences them.
  void SetLog(std::ostream* log) { log_ = log; }

 private:
  void SendHierarchy(const HierarchyDispatch& dispatch) override;
  void SendChunkSet(std::uint64_t chunks);
  void SendDevices(const DeviceCommand& command) override;
  void Log(const LogEntry& entry) override;
  void EnsureExecutive(std::int64_t first_id);
  void HandleOp(std::int64_t now_us, const dbhg::op_t& msg, const char* reject_reason);
  void PublishStatus();

  const Library* library_;
  NodeOptions options_;
  NodeOutputs* outputs_;
  std::ostream* log_;
  std::unique_ptr<Executive> executive_;
  RobotClock clock_;
  std::int64_t first_id_ = 0;
  std::int64_t stamp_ = 0;  // header.utime of what the node publishes
  std::int64_t frame_ = 0;  // header.frame of what the node publishes
  std::int64_t last_status_us_ = 0;
  bool status_sent_ = false;
  std::int64_t hierarchy_seq_ = 0;
  std::int64_t devices_seq_ = 0;
  std::int64_t status_seq_ = 0;
  std::vector<std::uint8_t> hierarchy_bytes_;
  // Hierarchies larger than one fragment: the transfer under way and the controller's latest
  // acknowledgement of it (UBF_STATUS, taken like every status).
  bus::ChunkSender chunks_;
  bus::ChunkAck chunk_ack_;
  std::int64_t chunk_seq_ = 0;
  std::function<void(dbhg::dbhg_status_t*)> status_fill_;
  std::unique_ptr<dbhg::dbhg_status_t> status_msg_;
  // Lockstep: what arrived since the last frame.
  struct PendingOp {
    dbhg::op_t msg;
    const char* reject_reason = nullptr;  // nullptr: it passed the bus checks
  };
  std::vector<dbhg::power_t> powers_;
  std::vector<dbhg::ubf_status_t> statuses_;
  std::vector<PendingOp> ops_;
};

/// The node's subscriptions (DBHG_OP, P2AT_POWER, UBF_STATUS), the same live and in a replay:
/// the bus delivers to them, or a replay hands them the recorded datagrams (Inject).
class NodeSubscriptions {
 public:
  /// `lockstep` (nullptr in real time and in a replay) is told of every P2AT_POWER accepted.
  NodeSubscriptions(bus::Bus* bus, SequencerNode* node, bool lockstep,
                    bus::LockstepParticipant* participant = nullptr);
  /// From now on DBHG_OP is accepted only with a valid trailer of `session`'s keys
  /// (docs/SECURITY.md). Configure time; `session` outlives the subscriptions.
  void Authenticate(bus::auth::Session* session) {
    ops_.Authenticate(session->MakeVerifier(bus::kChannelOp));
  }
  /// A datagram as if it had arrived on `channel`; other channels are ignored.
  void Inject(const std::string& channel, const void* data, std::size_t size);
  /// The drops of the three subscriptions per reason, into a DBHG_STATUS.
  void FillInputRejects(dbhg::dbhg_status_t* msg) const;

 private:
  bus::Subscriber<dbhg::op_t> ops_;
  bus::Subscriber<dbhg::power_t> power_;
  bus::Subscriber<dbhg::ubf_status_t> status_;
};

}  // namespace dbhg::sequencer

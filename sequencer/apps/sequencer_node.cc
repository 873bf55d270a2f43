#include "sequencer/apps/sequencer_node.h"

#include <ctime>
#include <iostream>

#include "lcmtypes/bus/datagram.h"
#include "sequencer/hierarchy_msg.h"
#include "sequencer/planner.h"
#include "sequencer/script.h"
#include "sequencer/status_fit.h"

namespace dbhg::sequencer {
namespace {

std::int64_t RealtimeMicros() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

std::int64_t MonotonicMicros() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

// Inputs of the roll call (frame 0) are ignored in lockstep: a participant that joined late may
// not have heard them (docs/CONTRACTS.md).
template <class T>
bool AfterRollCall(const T& msg) {
  return msg.header.frame >= 1;
}

}  // namespace

SequencerNode::SequencerNode(const Library* library, const NodeOptions& options,
                             NodeOutputs* outputs, std::ostream* log)
    : library_(library),
      options_(options),
      outputs_(outputs),
      log_(log),
      status_msg_(std::make_unique<dbhg::dbhg_status_t>()) {
  if (!options_.monotonic_us) options_.monotonic_us = MonotonicMicros;
  // Real time: ids unique across restarts from the start time in microseconds (a run sends far
  // fewer than one hierarchy per microsecond), unless the run names its base.
  if (!options_.lockstep) EnsureExecutive(options_.id_base.value_or(RealtimeMicros()));
}

SequencerNode::~SequencerNode() = default;

void SequencerNode::EnsureExecutive(std::int64_t first_id) {
  if (executive_) return;
  first_id_ = first_id;
  ExecutiveOptions e = options_.executive;
  e.first_hierarchy_id = first_id;
  e.first_request_id = first_id;
  executive_ = std::make_unique<Executive>(
      library_,
      [](const Library& lib, const Op& op, const PlanContext& context) {
        return PlanOp(lib, op, context);
      },
      this, e);
}

void SequencerNode::HandleOp(std::int64_t now_us, const dbhg::op_t& msg,
                             const char* reject_reason) {
  if (reject_reason != nullptr) {
    // It failed the bus checks (meaning or stamp rule): dropped whole, and counted and logged by
    // the subscriber. Its op_id is no more to be trusted than the rest, so it names no item: in
    // the bus flood a mutated copy of the deliberator's Deliver made Deliver FAILED, and the
    // mission failed (docs/RELIABILITY.md, "Flood").
    (void)now_us;
    return;
  }
  Op op;
  OpCommand command{};
  std::string why;
  if (FromMessage(msg, &op, &command, &why)) {
    executive_->OnOp(now_us, op, command);
  } else {
    executive_->OnBadOp(now_us, msg.op_id, msg.name, why);
  }
}

void SequencerNode::OnOp(const dbhg::op_t& msg) {
  if (options_.lockstep) {
    if (AfterRollCall(msg)) ops_.push_back({msg, nullptr});
    return;
  }
  HandleOp(clock_.Now(options_.monotonic_us()), msg, nullptr);
}

void SequencerNode::OnBadOp(const dbhg::op_t& msg, const char* reason) {
  if (options_.lockstep) {
    if (AfterRollCall(msg)) ops_.push_back({msg, reason});
    return;
  }
  HandleOp(clock_.Now(options_.monotonic_us()), msg, reason);
}

void SequencerNode::OnPower(const dbhg::power_t& msg) {
  if (options_.lockstep) {
    if (AfterRollCall(msg)) powers_.push_back(msg);
    return;
  }
  const std::int64_t mono = options_.monotonic_us();
  clock_.OnStamp(msg.header.utime, std::nullopt, mono);
  stamp_ = clock_.stamp();
  executive_->OnPower(clock_.Now(mono), FromMessage(msg));
}

void SequencerNode::OnStatus(const dbhg::ubf_status_t& msg) {
  if (options_.lockstep) {
    if (AfterRollCall(msg)) statuses_.push_back(msg);
    return;
  }
  const std::int64_t mono = options_.monotonic_us();
  clock_.OnStamp(msg.header.utime, msg.mode == dbhg::ubf_status_t::MODE_LOCKSTEP, mono);
  stamp_ = clock_.stamp();
  chunk_ack_ = bus::ReadChunkAck(msg);
  executive_->OnStatus(clock_.Now(mono), FromMessage(msg));
}

void SequencerNode::ActOnFrame(const dbhg::frame_t& frame) {
  EnsureExecutive(options_.id_base.value_or(1) + 1000 * frame.header.frame);
  const std::int64_t now = frame.header.utime;
  stamp_ = now;
  frame_ = frame.header.frame;
  const std::int64_t k = frame.header.frame;
  bus::TakeDue(
      bus::kChannelPower, k, &powers_, [](const dbhg::power_t& m) { return m.header; },
      [&](const dbhg::power_t& m) { executive_->OnPower(now, FromMessage(m)); });
  bus::TakeDue(
      bus::kChannelUbfStatus, k, &statuses_, [](const dbhg::ubf_status_t& m) { return m.header; },
      [&](const dbhg::ubf_status_t& m) {
        chunk_ack_ = bus::ReadChunkAck(m);
        executive_->OnStatus(now, FromMessage(m));
      });
  bus::TakeDue(
      bus::kChannelOp, k, &ops_, [](const PendingOp& o) { return o.msg.header; },
      [&](const PendingOp& o) { HandleOp(now, o.msg, o.reject_reason); });
  executive_->Tick(now);
  if (executive_->TakeChanged() || !status_sent_ ||
      now - last_status_us_ >= options_.status_period_us) {
    last_status_us_ = now;
    PublishStatus();
  }
}

void SequencerNode::TickRealtime(std::int64_t monotonic_us) {
  executive_->Tick(clock_.Now(monotonic_us));
  // The heartbeat is on the wall clock: the deliberator watches it even before a frame.
  if (executive_->TakeChanged() || !status_sent_ ||
      monotonic_us - last_status_us_ >= options_.status_period_us) {
    last_status_us_ = monotonic_us;
    PublishStatus();
  }
}

void SequencerNode::PublishStatus() {
  status_sent_ = true;
  ToStatusMessage(*executive_, stamp_, status_seq_++, status_msg_.get());
  status_msg_->header.frame = frame_;
  if (status_fill_) status_fill_(status_msg_.get());
  // One datagram at a 1,500-byte MTU, whatever the queue holds (status_fit.h, docs/LINKS.md).
  FitStatus(bus::OneFragmentPayload(bus::kChannelDbhgStatus.name()), executive_->history().size(),
            status_msg_.get());
  outputs_->Status(*status_msg_);
}

void SequencerNode::SendHierarchy(const HierarchyDispatch& dispatch) {
  const std::int64_t id = dispatch.hierarchy_id;
  // A resend of a chunked hierarchy the controller is assembling: the chunks it still misses,
  // from the bytes sent first (docs/CONTRACTS.md, "Chunked hierarchies").
  if (chunks_.active() && chunks_.hierarchy_id() == id) {
    if (const std::uint64_t missing = chunks_.Missing(chunk_ack_)) {
      SendChunkSet(missing);
      return;
    }
  }
  std::string error;
  const std::int64_t transfer = hierarchy_seq_++;
  if (!EncodeDispatch(dispatch, stamp_, transfer, &hierarchy_bytes_, &error, frame_)) {
    // CheckFits ran when the item was planned; reaching here is a programming error.
    std::cerr << "dbhg_sequencer: hierarchy " << id << " not sent: " << error << "\n";
    return;
  }
  switch (chunks_.Prepare(id, transfer, hierarchy_bytes_.data(), hierarchy_bytes_.size(),
                          outputs_->HierarchySigner(), options_.chunk_above)) {
    case bus::ChunkSender::Route::kWhole:
      outputs_->Hierarchy(hierarchy_bytes_);
      return;
    case bus::ChunkSender::Route::kChunks:
      // Too large for one fragment: a new transfer, every chunk.
      SendChunkSet(chunks_.all());
      return;
    case bus::ChunkSender::Route::kTooLarge:
      std::cerr << "dbhg_sequencer: hierarchy " << id << " not sent: " << hierarchy_bytes_.size()
                << " bytes exceed the chunks' capacity\n";
      return;
  }
}

void SequencerNode::SendChunkSet(std::uint64_t chunks) {
  for (int i = 0; i < chunks_.count(); ++i) {
    if (((chunks >> i) & 1U) == 0) continue;
    const std::size_t n = chunks_.Encode(i, stamp_, chunk_seq_++, frame_);
    if (n > 0) outputs_->HierarchyChunk(chunks_.chunk(), n);
  }
}

void SequencerNode::SendDevices(const DeviceCommand& command) {
  dbhg::device_cmd_t msg{};
  ToMessage(command, stamp_, devices_seq_++, &msg);
  msg.header.frame = frame_;
  outputs_->Devices(msg);
}

void SequencerNode::Log(const LogEntry& entry) {
  if (log_ == nullptr) return;
  // Log lines carry the robot's time (sim time in lockstep), as every stamp sent does.
  LogEntry stamped = entry;
  stamped.time_us = stamp_;
  *log_ << LogEntryToJson(stamped) << std::endl;
}

NodeSubscriptions::NodeSubscriptions(bus::Bus* bus, SequencerNode* node, bool lockstep,
                                     bus::LockstepParticipant* participant)
    : ops_(
          bus, bus::kChannelOp, [node](const dbhg::op_t& msg) { node->OnOp(msg); },
          [node](const dbhg::op_t& msg, const char* reason) { node->OnBadOp(msg, reason); }),
      power_(
          bus, bus::kChannelPower,
          [node, participant](const dbhg::power_t& msg) {
            if (participant != nullptr) participant->Seen(dbhg::frame_t::HAS_POWER, msg.header);
            node->OnPower(msg);
          },
          // A rejected report still completes its frame (dropped, counted, not acted on).
          [participant](const dbhg::power_t& msg, const char*) {
            if (participant != nullptr) participant->Seen(dbhg::frame_t::HAS_POWER, msg.header);
          }),
      status_(bus, bus::kChannelUbfStatus,
              [node](const dbhg::ubf_status_t& msg) { node->OnStatus(msg); }) {
  if (lockstep) power_.DropRepeats();  // a republished frame repeats its P2AT_POWER
}

void NodeSubscriptions::FillInputRejects(dbhg::dbhg_status_t* msg) const {
  bus::FillInputRejects({&ops_.rejects(), &power_.rejects(), &status_.rejects()}, msg);
}

void NodeSubscriptions::Inject(const std::string& channel, const void* data, std::size_t size) {
  if (channel == bus::kChannelOp) ops_.Receive(data, size);
  if (channel == bus::kChannelPower) power_.Receive(data, size);
  if (channel == bus::kChannelUbfStatus) status_.Receive(data, size);
}

}  // namespace dbhg::sequencer

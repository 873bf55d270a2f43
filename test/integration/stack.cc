#include "test/integration/stack.h"

#include <algorithm>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "dbhg/dbhg_item_t.hpp"
#include "dbhg/device_t.hpp"
#include "dbhg/ubf_node_t.hpp"

namespace dbhg::integration {

// ---------------------------------------------------------------------------------------------
// BusLog

bool OpHistory::Saw(std::int8_t status) const {
  return std::any_of(changes.begin(), changes.end(),
                     [status](const ItemChange& c) { return c.status == status; });
}

BusLog::BusLog(bus::Bus* bus) : bus_(bus) {
  dbhg_status_sub_ = std::make_unique<bus::Subscriber<dbhg_status_t>>(
      bus, bus::kChannelDbhgStatus, [this](const dbhg_status_t& m) { OnDbhgStatus(m); });
  hierarchy_sub_ = std::make_unique<bus::Subscriber<ubf_hierarchy_t>>(
      bus, bus::kChannelHierarchy, [this](const ubf_hierarchy_t& m) { OnHierarchy(m); });
  ubf_status_sub_ = std::make_unique<bus::Subscriber<ubf_status_t>>(
      bus, bus::kChannelUbfStatus, [this](const ubf_status_t& m) { OnUbfStatus(m); });
  power_sub_ = std::make_unique<bus::Subscriber<power_t>>(bus, bus::kChannelPower,
                                                          [this](const power_t& m) { OnPower(m); });
  truth_sub_ = std::make_unique<bus::Subscriber<truth_t>>(bus, bus::kChannelTruth,
                                                          [this](const truth_t& m) { OnTruth(m); });
  op_sub_ = std::make_unique<bus::Subscriber<op_t>>(bus, bus::kChannelOp, [this](const op_t&) {
    if (op_count_++ == 0) first_op_wall_s_ = WallNowS();
  });
}

void BusLog::Narrow() {
  dbhg_status_sub_.reset();
  hierarchy_sub_.reset();
  ubf_status_sub_.reset();
  power_sub_.reset();
}

void BusLog::JoinLockstep() {
  lockstep_ = std::make_unique<bus::LockstepParticipant>(bus_, "listener", nullptr);
}

void BusLog::Handle(int timeout_ms) { bus_->Handle(timeout_ms); }

bool BusLog::HandleUntil(const std::function<bool()>& done, double timeout_s) {
  const double end = WallNowS() + timeout_s;
  while (!done()) {
    if (WallNowS() >= end) return false;
    bus_->Handle(20);
  }
  return true;
}

void BusLog::OnDbhgStatus(const dbhg_status_t& m) {
  ++dbhg_status_count_;
  const double sim_s = static_cast<double>(m.header.utime) * 1e-6;
  for (const dbhg_item_t& item : m.items) {
    auto [it, inserted] = ops_.try_emplace(item.op_id);
    OpHistory& op = it->second;
    if (inserted) {
      op.op_id = item.op_id;
      op.name = item.name;
      op_order_.push_back(item.op_id);
    }
    const bool changed = op.changes.empty() || op.last().status != item.status ||
                         op.last().hierarchy_id != item.hierarchy_id ||
                         op.last().behaviors != item.behaviors;
    if (changed) {
      op.changes.push_back(
          ItemChange{sim_s, item.status, item.hierarchy_id, item.behaviors, item.explanation});
    }
  }
}

void BusLog::OnHierarchy(const ubf_hierarchy_t& m) {
  auto& slot = hierarchies_[m.hierarchy_id];
  if (!slot) slot = std::make_unique<ubf_hierarchy_t>();
  *slot = m;
}

void BusLog::OnUbfStatus(const ubf_status_t& m) {
  ++ubf_status_count_;
  RunStats& run = runs_[m.hierarchy_id];
  ++run.statuses;
  const int w = m.winner[0];
  if (w >= 0 && std::find(run.velocity_winners.begin(), run.velocity_winners.end(), w) ==
                    run.velocity_winners.end()) {
    run.velocity_winners.push_back(w);
  }
}

void BusLog::OnPower(const power_t& m) {
  ++power_count_;
  for (int i = 0; i < m.count && i < 8; ++i) {
    const int d = m.device[i];
    if (d < 0 || d >= 8) continue;
    device_state_[d] = m.state[i];
    if (m.state[i] == device_t::STATE_FAILED && failed_since_s_[d] < 0) {
      failed_since_s_[d] = static_cast<double>(m.header.utime) * 1e-6;
    }
  }
}

void BusLog::OnTruth(const truth_t& m) {
  ++truth_count_;
  truth_ = m;
  for (int i = 0; i < m.target_count && i < 16; ++i) {
    target_state_since_s_.try_emplace({i, m.target_state[i]},
                                      static_cast<double>(m.header.utime) * 1e-6);
  }
}

std::vector<const OpHistory*> BusLog::Ops() const {
  std::vector<const OpHistory*> r;
  for (std::int64_t id : op_order_) r.push_back(&ops_.at(id));
  return r;
}

const OpHistory* BusLog::LastOp(const std::string& name) const {
  const OpHistory* found = nullptr;
  for (std::int64_t id : op_order_) {
    const OpHistory& op = ops_.at(id);
    if (op.name == name) found = &op;
  }
  return found;
}

const ubf_hierarchy_t* BusLog::Hierarchy(std::int64_t id) const {
  auto it = hierarchies_.find(id);
  return it == hierarchies_.end() ? nullptr : it->second.get();
}

const RunStats* BusLog::Run(std::int64_t id) const {
  auto it = runs_.find(id);
  return it == runs_.end() ? nullptr : &it->second;
}

std::vector<std::string> BusLog::BehaviorNames(const ubf_hierarchy_t& h) {
  std::vector<std::string> names;
  for (int i = 0; i < h.node_count && i < ubf_hierarchy_t::MAX_NODES; ++i) {
    if (h.nodes[i].kind == ubf_node_t::KIND_BEHAVIOR) {
      names.emplace_back(bus::GetName(h.nodes[i].name));
    }
  }
  return names;
}

int BusLog::DeviceState(int device) const {
  return device >= 0 && device < 8 ? device_state_[device] : -1;
}

double BusLog::FailedSinceS(int device) const {
  return device >= 0 && device < 8 ? failed_since_s_[device] : -1.0;
}

double BusLog::TargetStateSinceS(int i, std::int8_t state) const {
  auto it = target_state_since_s_.find({i, state});
  return it == target_state_since_s_.end() ? -1.0 : it->second;
}

// ---------------------------------------------------------------------------------------------
// Stack

namespace {

launch::StackConfig ConfigOf(const StackOptions& o) {
  launch::StackConfig c;
  c.out_dir = o.out_dir;
  c.world = o.world;
  c.plan = o.plan;
  c.strategy = o.strategy;
  c.seed = o.seed;
  c.behaviors = o.behaviors;
  c.sim_args = o.sim_args;
  c.controller_args = o.controller_args;
  c.with_recorder = o.with_recorder;
  c.recorder_trial_mode = false;  // the recorder ends by its own arguments
  c.recorder_args = o.recorder_args;
  if (o.listener_participates) c.extra_participants = {"listener"};
  c.placement = o.placement;
  return c;
}

}  // namespace

Stack::Stack(const StackOptions& o, const Executables& exe, BusLog* log)
    : options_(o), stack_(ConfigOf(o), exe) {
  if (o.listener_participates) log->JoinLockstep();
  const launch::Readiness readiness(log->bus(), stack_.config());
  // Frame 1 follows the roll call; its DBHG_STATUS is the first the listener records.
  stack_.Start(
      readiness, [log](int ms) { log->Handle(ms); }, o.start_timeout_s);
  if (!log->HandleUntil([&] { return log->seen_dbhg_status(); }, o.start_timeout_s)) {
    const std::string tails = stack_.LogTails();
    stack_.StopAll(0.5);
    throw std::runtime_error("the stack came up but dbhg_sequencer sent no DBHG_STATUS within " +
                             std::to_string(o.start_timeout_s) + " s\n" + tails);
  }
}

Stack::~Stack() { StopAll(); }

// ---------------------------------------------------------------------------------------------

const char* ItemStatusName(int status) {
  switch (status) {
    case dbhg_item_t::QUEUED:
      return "queued";
    case dbhg_item_t::PLANNED:
      return "planned";
    case dbhg_item_t::PLAN_FAILED:
      return "plan_failed";
    case dbhg_item_t::DISPATCHED:
      return "dispatched";
    case dbhg_item_t::RUNNING:
      return "running";
    case dbhg_item_t::COMPLETE:
      return "complete";
    case dbhg_item_t::FAILED:
      return "failed";
    case dbhg_item_t::CANCELLED:
      return "cancelled";
    default:
      return "unknown";
  }
}

std::string Describe(const BusLog& log) {
  std::ostringstream s;
  s << "sim time " << log.sim_s() << " s, delivered " << log.truth().delivered << "\n";
  for (const OpHistory* op : log.Ops()) {
    s << "  OP " << op->op_id << " " << op->name << ":\n";
    for (const ItemChange& c : op->changes) {
      s << "    t=" << c.sim_s << " " << ItemStatusName(c.status) << " hierarchy " << c.hierarchy_id
        << " [";
      for (std::size_t i = 0; i < c.behaviors.size(); ++i) s << (i ? " " : "") << c.behaviors[i];
      s << "]";
      for (const std::string& e : c.explanation) s << " | " << e;
      s << "\n";
    }
  }
  return s.str();
}

}  // namespace dbhg::integration

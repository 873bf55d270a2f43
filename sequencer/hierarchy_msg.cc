#include "sequencer/hierarchy_msg.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "dbhg/device_t.hpp"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/hierarchy_codec.h"

namespace dbhg::sequencer {

namespace {

static_assert(static_cast<int>(Device::kEncoders) == dbhg::device_t::ENCODERS &&
                  static_cast<int>(Device::kSonar) == dbhg::device_t::SONAR &&
                  static_cast<int>(Device::kLaser) == dbhg::device_t::LASER &&
                  static_cast<int>(Device::kCamera) == dbhg::device_t::CAMERA &&
                  static_cast<int>(Device::kGripper) == dbhg::device_t::GRIPPER &&
                  static_cast<int>(Device::kBumpers) == dbhg::device_t::BUMPERS &&
                  static_cast<int>(Device::kMotors) == dbhg::device_t::MOTORS &&
                  static_cast<int>(Device::kControllerPc) == dbhg::device_t::CONTROLLER_PC &&
                  kDeviceCount == dbhg::device_t::COUNT,
              "Device must match device_t");
static_assert(core::Bit(core::DataSource::kLaser) == dbhg::ubf_hierarchy_t::DATA_LASER &&
                  core::Bit(core::DataSource::kBumpers) == dbhg::ubf_hierarchy_t::DATA_BUMPERS,
              "data bits must match ubf_hierarchy_t");
static_assert(core::Bit(core::Control::kCamera) == dbhg::ubf_hierarchy_t::CONTROL_CAMERA,
              "control bits must match ubf_hierarchy_t");
static_assert(kCondUnknown == dbhg::ubf_status_t::COND_UNKNOWN &&
                  kCondTrue == dbhg::ubf_status_t::COND_TRUE,
              "condition values must match ubf_status_t");

bool NameFits(const std::string& what, const std::string& name, std::string* error) {
  if (name.size() > static_cast<std::size_t>(core::kMaxNameLength)) {
    *error = what + " '" + name + "' is " + std::to_string(name.size()) +
             " bytes; at most 31 fit a 32-byte field";
    return false;
  }
  if (name.find('\0') != std::string::npos) {
    *error = what + " '" + name + "' contains a NUL byte";
    return false;
  }
  return true;
}

}  // namespace

bool CheckFits(const core::HierarchyDescription& h, const std::string& name, std::string* error) {
  if (!NameFits("OP name", name, error)) return false;
  if (h.nodes.empty()) {
    *error = "the hierarchy has no nodes";
    return false;
  }
  if (const char* why = core::CheckWireTotals(h)) {
    *error = why;
    return false;
  }
  for (std::size_t i = 0; i < h.nodes.size(); ++i) {
    const core::NodeDescription& n = h.nodes[i];
    const std::string owner = "node " + std::to_string(i) + " (" + n.name.c_str() + ")";
    if ((i == 0) != (n.parent == -1) ||
        (i > 0 && (n.parent < 0 || n.parent >= static_cast<int>(i)))) {
      *error = owner + " has parent " + std::to_string(n.parent) +
               "; node 0 is the root (parent -1), others name an earlier node";
      return false;
    }
    for (const auto& gate : n.gates) {
      if (gate.condition < 0 || gate.condition >= static_cast<int>(h.conditions.size())) {
        *error = owner + " gates on condition " + std::to_string(gate.condition) + " of " +
                 std::to_string(h.conditions.size());
        return false;
      }
    }
    if (n.seq < std::numeric_limits<std::int16_t>::min() ||
        n.seq > std::numeric_limits<std::int16_t>::max()) {
      *error = owner + " sequence step " + std::to_string(n.seq) + " does not fit int16";
      return false;
    }
    if (!std::isfinite(n.vote_min) || !std::isfinite(n.vote_max) || !n.params.AllFinite()) {
      *error = owner + " vote range or a parameter is not finite";
      return false;
    }
  }
  for (const auto& c : h.conditions) {
    if (!c.params.AllFinite()) {
      *error = std::string("condition ") + c.name.c_str() + " has a parameter that is not finite";
      return false;
    }
  }
  return true;
}

bool EncodeDispatch(const HierarchyDispatch& d, std::int64_t utime, std::int64_t seq,
                    std::vector<std::uint8_t>* bytes, std::string* error, std::int64_t frame) {
  bus::HierarchyEnvelope envelope;
  envelope.utime = utime;
  envelope.seq = seq;
  envelope.frame = frame;
  envelope.clear = d.clear;
  // The description travels as planned, with the dispatch's id, name and seed.
  auto desc = std::make_unique<core::HierarchyDescription>();
  if (d.clear) {
    desc->Clear();
    desc->name.Assign("AllStop");
  } else {
    if (!CheckFits(d.hierarchy, d.name, error)) return false;
    *desc = d.hierarchy;
    desc->name.Assign(d.name);
  }
  desc->id = d.hierarchy_id;
  desc->seed = static_cast<std::uint64_t>(d.hierarchy_id);
  *bytes = bus::EncodeHierarchy(envelope, *desc, error);
  return !bytes->empty();
}

PowerReport FromMessage(const dbhg::power_t& m) {
  PowerReport r;
  r.charge_pct = m.charge_pct;
  r.last_request_id = m.last_request_id;
  for (int i = 0; i < m.count && i < dbhg::device_t::COUNT; ++i) {
    const int id = m.device[i];
    if (id < 0 || id >= kDeviceCount) continue;
    switch (m.state[i]) {
      case dbhg::device_t::STATE_OFF:
        r.state[id] = DeviceState::kOff;
        break;
      case dbhg::device_t::STATE_ON:
        r.state[id] = DeviceState::kOn;
        break;
      case dbhg::device_t::STATE_PUBLISHING:
        r.state[id] = DeviceState::kPublishing;
        break;
      case dbhg::device_t::STATE_FAILED:
        r.state[id] = DeviceState::kFailed;
        break;
      default:
        r.state[id] = DeviceState::kUnknown;
        break;
    }
  }
  return r;
}

ControllerStatus FromMessage(const dbhg::ubf_status_t& m) {
  ControllerStatus s;
  s.hierarchy_id = m.hierarchy_id;
  // The count says how many are in use (Check(ubf_status_t) has seen that the array holds them).
  const std::size_t count = std::min(static_cast<std::size_t>(std::max<int>(0, m.condition_count)),
                                     m.condition_value.size());
  s.condition_values.assign(m.condition_value.begin(),
                            m.condition_value.begin() + static_cast<std::ptrdiff_t>(count));
  s.last_rejected_id = m.last_rejected_id;
  s.hierarchies_rejected = m.hierarchies_rejected;
  s.reject_reason = m.reject_reason;
  s.reject_detail = std::string(bus::GetName(m.reject_detail));
  return s;
}

void ToMessage(const DeviceCommand& command, std::int64_t utime, std::int64_t seq,
               dbhg::device_cmd_t* msg) {
  *msg = dbhg::device_cmd_t{};
  msg->header.utime = utime;
  msg->header.seq = seq;
  msg->request_id = command.request_id;
  int n = 0;
  for (const auto& sw : command.switches) {
    if (n >= dbhg::device_t::COUNT) break;
    msg->device[n] = static_cast<std::int8_t>(sw.device);
    msg->on[n] = sw.on;
    ++n;
  }
  msg->count = static_cast<std::int8_t>(n);
}

namespace {

void FillItem(const Item& item, dbhg::dbhg_item_t* out) {
  out->op_id = item.op.op_id;
  out->name = item.op.name;
  out->status = objectives::ToWire(item.status);
  out->hierarchy_id = item.hierarchy_id;
  const bool ok = item.planned && item.plan.status == PlanStatus::kOk;
  out->arbiter = ok ? item.plan.arbiter : "";
  out->behaviors = ok ? item.plan.behaviors : std::vector<std::string>{};
  out->behavior_count = static_cast<std::int16_t>(out->behaviors.size());
  out->ordering.clear();
  if (ok) {
    for (const auto& [a, b] : item.plan.ordering) out->ordering.push_back(a + "<" + b);
  }
  out->ordering_count = static_cast<std::int16_t>(out->ordering.size());
  out->explanation = item.explanation;
  out->explanation_count = static_cast<std::int16_t>(out->explanation.size());
}

}  // namespace

void ToStatusMessage(const Executive& e, std::int64_t utime, std::int64_t seq,
                     dbhg::dbhg_status_t* msg) {
  msg->header.utime = utime;
  msg->header.seq = seq;
  msg->header.frame = 0;
  msg->executive_state = objectives::ToWire(e.state());
  const Item* current = e.current();
  msg->current_op_id = current != nullptr ? current->op.op_id : -1;
  msg->hierarchy_id = e.dispatched_id();
  msg->last_completed_op_id = e.last_completed_op_id();
  msg->last_failed_op_id = e.last_failed_op_id();
  const PowerPolicy policy = current != nullptr   ? current->op.policy
                             : !e.queue().empty() ? e.queue().front().op.policy
                                                  : PowerPolicy::kNone;
  msg->policy = static_cast<std::int8_t>(policy);
  msg->charge_pct = e.resources().charge_pct();
  msg->available_data.clear();
  const auto& allowed =
      current != nullptr ? current->op.allowed : std::optional<std::set<core::DataSource>>{};
  for (auto data : e.resources().Available(policy, allowed)) {
    msg->available_data.emplace_back(core::Name(data));
  }
  msg->available_count = static_cast<std::int16_t>(msg->available_data.size());
  // History first (oldest to newest), then the current item and the queue in order.
  msg->items.clear();
  for (const Item& item : e.history()) {
    msg->items.emplace_back();
    FillItem(item, &msg->items.back());
  }
  for (const Item& item : e.queue()) {
    msg->items.emplace_back();
    FillItem(item, &msg->items.back());
  }
  msg->item_count = static_cast<std::int16_t>(msg->items.size());
  // The process adds its input drop counts (bus::FillInputRejects); none here.
  msg->input_reject_key.clear();
  msg->input_reject_total.clear();
  msg->input_reject_count = 0;
}

}  // namespace dbhg::sequencer

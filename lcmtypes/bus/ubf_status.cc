#include "lcmtypes/bus/ubf_status.h"

#include "lcmtypes/bus/bus.h"

namespace dbhg::bus {
namespace {
constexpr auto kNodes = static_cast<std::size_t>(status_wire::kMaxNodes);
constexpr auto kConditions = static_cast<std::size_t>(status_wire::kMaxConditions);
constexpr auto kRejects = static_cast<std::size_t>(status_wire::kMaxRejects);
}  // namespace

void ReserveUbfStatus(dbhg::ubf_status_t* status) {
  status->node_vote.resize(kNodes);
  status->node_gate.resize(kNodes);
  status->condition_value.resize(kConditions);
  status->input_reject_key.resize(kRejects);
  for (std::string& key : status->input_reject_key) key.reserve(status_wire::kMaxKey);
  status->input_reject_total.resize(kRejects);
}

std::unique_ptr<dbhg::ubf_status_t> MakeUbfStatus() {
  auto status = std::make_unique<dbhg::ubf_status_t>();
  ReserveUbfStatus(status.get());
  return status;
}

void ReserveDecoded(dbhg::ubf_status_t* msg) { ReserveUbfStatus(msg); }

bool UbfStatusReserved(const dbhg::ubf_status_t& status) noexcept {
  if (status.node_vote.size() < kNodes || status.node_gate.size() < kNodes ||
      status.condition_value.size() < kConditions || status.input_reject_key.size() < kRejects ||
      status.input_reject_total.size() < kRejects) {
    return false;
  }
  for (const std::string& key : status.input_reject_key) {
    if (key.capacity() < status_wire::kMaxKey) return false;
  }
  return true;
}

}  // namespace dbhg::bus

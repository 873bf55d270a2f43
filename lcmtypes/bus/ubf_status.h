#pragma once

// UBF_STATUS's size and the storage the controller fills it from (docs/LINKS.md, "What crosses
// the link"). The message's per-node, per-condition and input-reject arrays are variable length:
// lcm-gen's encoder writes only the first node_count, condition_count and input_reject_count
// entries, whatever the vectors' sizes. The controller's status is sized to every capacity once
// (MakeUbfStatus, at configure time) and its counts say how much of it is in use, so filling and
// encoding it never allocates. A received status (lcm-gen's decoder) has vectors of its counts'
// sizes; Check(ubf_status_t) refuses one whose counts its vectors do not hold.

#include <cstddef>
#include <memory>

#include "dbhg/ubf_hierarchy_t.hpp"
#include "dbhg/ubf_status_t.hpp"
#include "lcmtypes/bus/datagram.h"

namespace dbhg::bus {

namespace status_wire {
/// Every field of ubf_status_t that is not a variable-length array, with the fingerprint.
inline constexpr std::size_t kFixed = 396;
inline constexpr std::size_t kPerNode = 4 /*node_vote*/ + 1 /*node_gate*/;
inline constexpr std::size_t kPerCondition = 1;
/// One input reject without its key's bytes: the string's length and NUL, and its total.
inline constexpr std::size_t kPerReject = 4 + 1 + 8;
inline constexpr int kMaxNodes = dbhg::ubf_hierarchy_t::MAX_NODES;
inline constexpr int kMaxConditions = dbhg::ubf_hierarchy_t::MAX_CONDITIONS;
inline constexpr int kMaxRejects = dbhg::ubf_status_t::MAX_INPUT_REJECTS;
inline constexpr std::size_t kMaxKey = dbhg::ubf_status_t::MAX_INPUT_REJECT_KEY;
}  // namespace status_wire

/// Encoded bytes of a status with `nodes` nodes, `conditions` conditions and `rejects` input
/// rejects whose keys have `key_bytes` bytes in all.
constexpr std::size_t UbfStatusBytes(int nodes, int conditions, int rejects,
                                     std::size_t key_bytes) {
  using namespace status_wire;
  return kFixed + static_cast<std::size_t>(nodes) * kPerNode +
         static_cast<std::size_t>(conditions) * kPerCondition +
         static_cast<std::size_t>(rejects) * kPerReject + key_bytes;
}

/// The largest status: every capacity full, every key 95 bytes (3,636 bytes, 3 fragments).
inline constexpr std::size_t kMaxUbfStatusBytes =
    UbfStatusBytes(status_wire::kMaxNodes, status_wire::kMaxConditions, status_wire::kMaxRejects,
                   status_wire::kMaxRejects* status_wire::kMaxKey);

/// Sizes `status`'s arrays to the capacities (keys with room for 95 bytes). Configure time: it
/// allocates; afterwards the controller writes into this storage and sets the counts.
void ReserveUbfStatus(dbhg::ubf_status_t* status);
/// A status reserved by ReserveUbfStatus, all counts 0.
std::unique_ptr<dbhg::ubf_status_t> MakeUbfStatus();
/// Whether ReserveUbfStatus sized `status` (what the controller's fill relies on).
bool UbfStatusReserved(const dbhg::ubf_status_t& status) noexcept;

}  // namespace dbhg::bus

#pragma once

// The objectives plan on the bus (docs/CONTRACTS.md): an Op to and from DBHG_OP, and the item
// and executive states of DBHG_STATUS from their wire values. The enums' values are the
// messages' constants (static_assert in objectives.cc), so a value crosses as it is.

#include <cstdint>
#include <optional>
#include <string>

#include "dbhg/dbhg_item_t.hpp"
#include "dbhg/dbhg_status_t.hpp"
#include "dbhg/op_t.hpp"
#include "objectives/plan.h"

namespace dbhg::objectives {

/// Reads a DBHG_OP (already through bus::Check). @return false with `*error` for names outside
/// the vocabulary, an unknown policy or command, or an enqueue without tasks.
bool FromMessage(const dbhg::op_t& msg, Op* op, OpCommand* command, std::string* error);

/// The DBHG_OP of `op` (a RESET without tasks is named "clear"). Parameters travel in name
/// order, the state sorted; `op.allowed` unset sends no list (every data source allowed).
void ToMessage(const Op& op, OpCommand command, std::int64_t utime, std::int64_t seq,
               dbhg::op_t* msg);

/// ItemStatus::k* as std::int8_t: dbhg_item_t's field.
inline std::int8_t ToWire(ItemStatus status) { return static_cast<std::int8_t>(status); }
inline std::int8_t ToWire(ExecState state) { return static_cast<std::int8_t>(state); }
/// nullopt for a value outside the enumeration.
std::optional<ItemStatus> ItemStatusFromWire(std::int8_t value) noexcept;
std::optional<ExecState> ExecStateFromWire(std::int8_t value) noexcept;

}  // namespace dbhg::objectives

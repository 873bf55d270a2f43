#pragma once

// DBHG_STATUS within one datagram (docs/LINKS.md, "What crosses the link"). The status carries
// the executive's history and queue, which grow with the mission; across a lossy link a status
// of k fragments arrives whole with probability (1 - loss)^k. FitStatus trims it to a byte
// budget in an order that keeps what its readers act on: the oldest finished items go first
// (their outcome stays in last_completed_op_id / last_failed_op_id), then explanation lines (the
// last item's last lines first), then input-reject keys (folded into one key whose total is
// theirs, so the counts still add up), then the plans of queued items (the item itself stays
// listed, so an OP in flight is still shown to the deliberator), and last the queue's tail. The
// current item always stays whole.

#include <cstddef>

#include "dbhg/dbhg_status_t.hpp"

namespace dbhg::sequencer {

/// The key the folded input rejects are counted under.
inline constexpr const char* kRejectsOmittedKey = "DBHG_STATUS: keys omitted to fit one datagram";

/// Trims `*msg`, whose first `history` items are finished ones, until it encodes to at most
/// `budget` bytes or nothing more can go (the header, the current item's own fields and one
/// reject key stay). Sets item_count and items_omitted. @return the encoded size.
std::size_t FitStatus(std::size_t budget, std::size_t history, dbhg::dbhg_status_t* msg);

}  // namespace dbhg::sequencer

#pragma once

// The checks of the controller's UBF_HIERARCHY input (HierarchySubscriber), as one verdict: what
// bus::Subscriber does for every other channel, on top of the codec's allocation-free decoder
// (docs/RELIABILITY.md). tools/fuzz-bus calls the same function to know what the controller
// will count for each message it sends.

#include <cstddef>

#include "core/hierarchy_description.h"
#include "core/reject.h"
#include "lcmtypes/bus/hierarchy_codec.h"

namespace dbhg::bus {

struct HierarchyVerdict {
  /// nullptr: the message goes on to the stamp rule and then the controller. Otherwise the reason
  /// it is dropped and counted for (a static string).
  const char* reason = nullptr;
  /// The decoder rejected it (a count, name, kind or parameter index): the controller also
  /// reports it as rejected (UBF_STATUS.last_rejected_id, reject_reason).
  bool decoder_rejected = false;
};

/// Decodes `data` into `*envelope` and `*desc` and checks, in order: shape (undecodable), the
/// header (bus::Check's header rule), the id (not negative), then the decoder's own rejections.
/// Allocation free.
HierarchyVerdict CheckHierarchyInput(const void* data, std::size_t size,
                                     HierarchyEnvelope* envelope, core::HierarchyDescription* desc,
                                     core::BuildError* error) noexcept;

/// The reason counted for a decoder rejection of `reason`'s kind (a static string).
const char* DecoderRejectReason(core::RejectReason reason) noexcept;

}  // namespace dbhg::bus

#include "lcmtypes/bus/hierarchy_input.h"

#include "dbhg/header_t.hpp"
#include "lcmtypes/bus/input_guard.h"
#include "lcmtypes/bus/validate.h"

namespace dbhg::bus {

const char* DecoderRejectReason(core::RejectReason reason) noexcept {
  switch (reason) {
    case core::RejectReason::kCapacity:
      return "ubf_hierarchy_t rejected by the decoder: a count above capacity";
    case core::RejectReason::kName:
      return "ubf_hierarchy_t rejected by the decoder: a name too long, empty or with a NUL";
    case core::RejectReason::kShape:
      return "ubf_hierarchy_t rejected by the decoder: a node kind unknown";
    case core::RejectReason::kParameter:
      return "ubf_hierarchy_t rejected by the decoder: a parameter index out of range or repeated";
    default:
      return "ubf_hierarchy_t rejected by the decoder";
  }
}

HierarchyVerdict CheckHierarchyInput(const void* data, std::size_t size,
                                     HierarchyEnvelope* envelope, core::HierarchyDescription* desc,
                                     core::BuildError* error) noexcept {
  HierarchyVerdict v;
  const DecodeStatus status = DecodeHierarchy(data, size, envelope, desc, error);
  if (status == DecodeStatus::kUndecodable) {
    v.reason = kReasonUndecodable;
    return v;
  }
  // The header and the id are read before anything the decoder can reject.
  dbhg::header_t h{};
  h.utime = envelope->utime;
  h.seq = envelope->seq;
  h.frame = envelope->frame;
  if ((v.reason = Check(h)) != nullptr) return v;
  if (desc->id < 0) {
    v.reason = "ubf_hierarchy_t.hierarchy_id < 0";
    return v;
  }
  if (status == DecodeStatus::kRejected) {
    v.reason = DecoderRejectReason(error->reason);
    v.decoder_rejected = true;
  }
  return v;
}

}  // namespace dbhg::bus

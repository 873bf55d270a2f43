#pragma once

// HierarchyDescription: an arbitrated behavior hierarchy as plain fixed-capacity data: the one
// model of a hierarchy. The sequencer's planner builds it, lcmtypes/bus/hierarchy_codec.h
// encodes it as UBF_HIERARCHY and decodes it back in the controller, which checks and builds it.
// Same meaning as docs/CONTRACTS.md gives the message: node 0 is the root, every other node names
// an earlier node as parent, child order is array order, gates index into `conditions`.

#include <cstdint>

#include "core/capacities.h"
#include "core/fixed_string.h"
#include "core/fixed_vector.h"
#include "core/node.h"
#include "core/params.h"
#include "core/vocabulary.h"

namespace dbhg::core {

struct NodeDescription {
  NodeKind kind = NodeKind::kBehavior;
  int parent = -1;        ///< -1 for the root (node 0)
  ShortName type;         ///< arbiter name, or the behavior implementation
  ShortName name;         ///< library name, or a label for an arbiter
  std::int32_t rank = 0;  ///< larger wins
  int seq = 0;            ///< sequence step served (informational in the controller)
  double vote_min = 0.0;
  double vote_max = 1.0;
  int controls = kAllControls;  ///< Control bits; checked to be within the vocabulary
  Params params;
  FixedVector<GateTerm, kMaxNodeGates> gates;
};

struct ConditionDescription {
  ShortName name;  ///< kebab-case; needs a registered predicate
  Params params;
};

struct HierarchyDescription {
  std::int64_t id = 0;  ///< > 0
  ShortName name;
  DataMask data_mask = 0;  ///< DataSource bits the stale-data watchdog watches
  std::uint64_t seed = 0;  ///< for monte_carlo arbiters
  FixedVector<NodeDescription, kMaxNodes> nodes;
  FixedVector<ConditionDescription, kMaxConditions> conditions;

  void Clear() noexcept {
    id = 0;
    name.Assign("");
    data_mask = 0;
    seed = 0;
    nodes.clear();
    conditions.clear();
  }
};

/// The same parameter: name, kind and value (numbers bit for bit, so NaN and -0 round-trip).
bool SameParam(const Param& a, const Param& b) noexcept;

/// What the encoded message sums over the hierarchy.
struct WireTotals {
  int distinct_params = 0;  ///< distinct (name, value) pairs over nodes and conditions
  int param_refs = 0;       ///< parameters summed over nodes and conditions
  int gates = 0;            ///< gate terms summed over nodes
};
WireTotals CountWireTotals(const HierarchyDescription& desc) noexcept;
/// nullptr when the totals fit UBF_HIERARCHY (kMaxDistinctParams, kMaxParamRefs, kMaxGates),
/// otherwise a static reason.
const char* CheckWireTotals(const HierarchyDescription& desc) noexcept;

inline constexpr DataMask kAllData = (DataMask{1} << kDataSourceCount) - 1U;

}  // namespace dbhg::core

#pragma once

// Arbiter selection (paper 3.3.2) by DESIGN.md section 12's rule:
// - behaviors that share a control (transitively) form one group; a group of two or more gets a
//   `highest_activation` arbiter;
// - the root is `utility_fusion` over the groups when there are two or more, otherwise the one
//   group's `highest_activation` (a lone behavior also sits under `highest_activation`);
// - children are ordered by rank (larger first), then maximum vote (larger first), then sequence
//   step (earlier first), then the planner's description order: a full tie in the controller goes
//   to the earlier child, so this order is the tie-break.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/arbiter.h"
#include "sequencer/model.h"

namespace dbhg::sequencer {

// The runtime's names (core/arbiter.h holds the one table).
inline constexpr std::string_view kHighestActivation =
    core::Name(core::ArbiterKind::kHighestActivation);
inline constexpr std::string_view kUtilityFusion = core::Name(core::ArbiterKind::kUtilityFusion);

/// A behavior of the plan with what the planner decided for it.
struct PlannedBehavior {
  const BehaviorDesc* desc = nullptr;
  int rank = 0;
  int seq = 1;
  bool maintain = false;  ///< serves only maintain tasks: never leaves context
  int order_key = 0;      ///< the planner's description order (last tie-break)
  ParamMap params;        ///< library params merged with the tasks' (task wins)
  std::vector<std::pair<std::string, bool>> gates;  ///< enable_when, by condition name
};

/// Connected components over shared controls, each in child order; groups ordered by their
/// first child. Indices into `behaviors`.
std::vector<std::vector<int>> ControlGroups(const std::vector<PlannedBehavior>& behaviors);

/// Builds the arbitrated hierarchy's nodes (pre-order, root first) and its condition table.
/// `extra_conditions` (completion, monitoring) are appended after the gates' conditions;
/// `condition_params` go with every condition. Returns the root arbiter's type; on a capacity
/// or name that does not fit the description, "" with the reason in `*error`.
std::string BuildHierarchy(const std::vector<PlannedBehavior>& behaviors,
                           const std::vector<std::string>& extra_conditions,
                           const ParamMap& condition_params, core::HierarchyDescription* hierarchy,
                           std::string* error);

/// Appends condition `name` with `params` unless the hierarchy monitors it already.
/// @return its index, or -1 with `*error` when it does not fit.
int MonitorCondition(const std::string& name, const ParamMap& params,
                     core::HierarchyDescription* hierarchy, std::string* error);

/// `params` as the core's fixed set. @return false with `*error` (naming `owner`) when there
/// are more than core::kMaxNodeParams or a name or text is longer than 31 bytes.
bool ToCoreParams(const ParamMap& params, const std::string& owner, core::Params* out,
                  std::string* error);

/// Whether the hierarchy fits UBF_HIERARCHY's wire totals (distinct parameters, parameter
/// references, gate terms; lcmtypes/bus/hierarchy_codec.h). @return false with `*error`.
bool FitsWireTotals(const core::HierarchyDescription& hierarchy, std::string* error);

}  // namespace dbhg::sequencer

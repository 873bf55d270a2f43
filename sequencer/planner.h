#pragma once

// The Behavior Planner and hierarchy generation of DBHG (paper 3.3.1-3.3.2, DESIGN.md section
// 12): a simplified RePOP partial-order planner over behavior descriptions, the arbitration rule,
// the hierarchy to dispatch, and its validation. Plain functions: no bus, no clock.
//
// - Viable behaviors: those whose data the context can supply.
// - Every viable achiever of a task's goal enters; its active initial conditions are open
//   conditions, each linked to the initial state, a step already in the plan, or a new achiever
//   (chosen by description, name last), backtracking when a choice dead-ends.
// - Threats are resolved by ordering constraints; passive conditions are never planned for.
// - Deterministic, and independent of the order of the library.

#include <cstdint>
#include <string>
#include <vector>

#include "sequencer/model.h"

namespace dbhg::sequencer {

/// Limits of one planning call. The hierarchy's capacities are core::HierarchyDescription's
/// (core/capacities.h), which UBF_HIERARCHY carries.
struct PlanOptions {
  int max_free_bits = 16;          ///< validation enumerates at most 2^max_free_bits assignments
  long max_search_nodes = 200000;  ///< planner search budget; exhausting it fails the OP
};

/// Plans one OP: viable behaviors, partial-order plan, arbitration, hierarchy, validation.
/// Never throws for a plan failure: status kFailed, with the reasons in `explanation`.
PlanResult PlanOp(const Library& library, const Op& op, const PlanContext& context,
                  const PlanOptions& options = PlanOptions{});

/// The context `dbhg_plan` uses: every data source except `without`, and the OP's `state`.
PlanContext OfflineContext(const Op& op, const std::vector<core::DataSource>& without);

/// One OP as in `dbhg_plan --json`: {"name":..,"status":..,"arbiter":..,"behaviors":[..],
/// "hierarchy":{..},"ordering":[[a,b],..],"links":[..],"composite":{..},"explanation":[..]}.
std::string PlanResultToJson(const PlanResult& result);

/// `dbhg_plan --json`: {"ops":[...]}.
std::string PlanResultsToJson(const std::vector<PlanResult>& results);

/// Graphviz: one cluster per OP with its arbiters, behaviors, gates and orderings.
std::string PlanResultsToDot(const std::vector<PlanResult>& results);

}  // namespace dbhg::sequencer

#pragma once

// Validation of an arbitrated hierarchy (paper 3.3.2, DESIGN.md section 12): plays the gates and
// arbiters forward over the abstract model, for assignments of the free conditions, and requires
// that for some assignment the OP's sequence steps complete in order and the composite completes.
// - Free conditions: referenced by the hierarchy, added or deleted by none of its behaviors.
// - In context: gate and passive conditions hold, and (unless maintain) its adds do not all hold
//   yet. In context a behavior votes its maximum, otherwise its minimum; a false gate votes 0.
// - The arbiters are the controller's own (core/arbiters/), fed candidates as
//   core::CompositeBehavior feeds them; a winner in context applies its adds and deletes.
// - At most 2^max_free_bits assignments, all-false first; a truncation is stated.

#include <array>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "sequencer/model.h"

namespace dbhg::sequencer {

/// The abstract model of one behavior node.
struct ValidationBehavior {
  int node = 0;  ///< index into the hierarchy's nodes
  std::vector<std::string> passive;
  std::vector<std::string> adds;
  std::vector<std::string> deletes;
  bool maintain = false;
};

/// One sequence step: its non-maintain tasks are complete when all `completion` pairs hold.
struct ValidationStep {
  int seq = 1;
  std::vector<std::string> goals;
  std::vector<std::pair<std::string, bool>> completion;
  std::vector<int> achievers;  ///< node indices that must act for it
};

struct ValidationProblem {
  const core::HierarchyDescription* hierarchy = nullptr;
  std::vector<ValidationBehavior> behaviors;
  std::vector<ValidationStep> steps;                     ///< ascending seq
  std::vector<std::pair<std::string, bool>> completion;  ///< the composite's (net adds, deletes)
  std::vector<std::string> initial_state;                ///< true at the start
  int max_free_bits = 16;
};

/// One round of the abstract model in the state where exactly `true_conditions` hold: per
/// control, the behavior node whose recommendation reaches the root, or -1. Validation plays
/// rounds of this; arbitration is core/arbiters/'s, so a test can hold it to the runtime's.
std::array<int, core::kControlCount> AbstractWinners(const ValidationProblem& problem,
                                                     const std::set<std::string>& true_conditions);

/// Runs validation. On failure appends the counterexample to `explanation`; a truncation is
/// noted there either way.
ValidationReport Validate(const ValidationProblem& problem, std::vector<std::string>* explanation);

}  // namespace dbhg::sequencer

#pragma once

// The representation model of the sequencer (paper section 3.1): behavior descriptions
// {I, P, D, G, C, v}, objectives plans (Table 5, objectives/plan.h), and what planning
// produced. Plain data, shared by the library loader, the planner, the executive and dbhg_plan. The
// hierarchy a plan becomes is core::HierarchyDescription, the model the controller builds from.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/hierarchy_description.h"
#include "core/vocabulary.h"
#include "objectives/plan.h"
#include "objectives/source_mark.h"

namespace dbhg::sequencer {

// The objectives-plan model and the YAML marks are objectives/'s, shared with the deliberator.
using objectives::Op;
using objectives::ParamMap;
using objectives::ParamValue;
using objectives::PowerPolicy;
using objectives::SourceMark;
using objectives::Task;

/// One library entry: the paper's tuple plus the implementation that realises it.
struct BehaviorDesc {
  std::string name;
  std::string implementation;
  ParamMap params;
  std::vector<std::string> initial_active;   ///< pursued: the planner must establish them
  std::vector<std::string> initial_passive;  ///< assumed to occur when needed
  std::vector<std::string> adds;
  std::vector<std::string> deletes;
  std::vector<core::DataSource> data;
  std::vector<std::string> goals;
  std::vector<core::Control> controls;
  double vote_min = 0.0;
  double vote_max = 0.0;
  SourceMark mark;
};

struct Library {
  std::vector<BehaviorDesc> behaviors;  ///< in load order; the planner must not depend on it
  std::vector<std::string> warnings;    ///< e.g. an active condition no behavior can add
  const BehaviorDesc* Find(const std::string& name) const {
    for (const auto& b : behaviors) {
      if (b.name == name) return &b;
    }
    return nullptr;
  }
};

/// The composite behavior's own description (paper 3.3.2).
struct CompositeDesc {
  std::vector<std::string> initial_active;
  std::vector<std::string> initial_passive;
  std::vector<std::string> adds;     ///< net adds: completion requires them all true
  std::vector<std::string> deletes;  ///< net deletes: completion requires them all false
  std::vector<core::DataSource> data;
  std::vector<std::string> goals;
  std::vector<core::Control> controls;
  double vote_min = 0.0;
  double vote_max = 0.0;
};

enum class PlanStatus : std::uint8_t { kOk = 0, kFailed = 1 };

/// A causal link of the partial-order plan: producer's adds establish consumer's active
/// condition. An empty producer is the initial state.
struct CausalLink {
  std::string producer;
  std::string condition;
  std::string consumer;
};

/// A behavior that could have served the OP but was left out, and why.
struct LeftOut {
  std::string name;
  std::vector<core::DataSource> missing_data;  ///< empty when data was not the reason
  std::string reason;
};

/// What validation did (DESIGN.md section 12): the free conditions it enumerated.
struct ValidationReport {
  bool ran = false;
  bool passed = false;
  std::vector<std::string> free_conditions;  ///< enumerated (the environment)
  long assignments_tried = 0;
  bool truncated = false;                             ///< more than 2^max_free_bits assignments
  std::vector<std::pair<std::string, bool>> witness;  ///< a free assignment that reaches the goals
};

/// What planning one OP produced: the answer dbhg_plan prints and the executive dispatches.
struct PlanResult {
  std::string op_name;
  PlanStatus status = PlanStatus::kFailed;
  std::string arbiter;                 ///< the root's
  std::vector<std::string> behaviors;  ///< library names, deterministic order
  std::vector<std::pair<std::string, std::string>> ordering;  ///< (a, b): a's adds before b acts
  std::vector<std::string> explanation;                       ///< why it failed, what was left out
  CompositeDesc composite;
  /// What is dispatched: the core's one hierarchy model (DESIGN.md section 3).
  core::HierarchyDescription hierarchy;
  std::vector<CausalLink> links;  ///< the plan's causal links, deterministic order
  /// Each non-maintain sequence step's completion (the adds true, the deletes false common to its
  /// tasks' achievers), in sequence order: the executive's monitor sees them reached in this
  /// order before the OP is complete (DESIGN.md section 12; docs/SEQUENCER.md).
  std::vector<std::vector<std::pair<std::string, bool>>> step_completion;
  std::vector<LeftOut> left_out;  ///< behaviors of the OP's goals (or links) left out
  ValidationReport validation;
};

/// What the planner may use: the data the Resource Manager says is available now.
struct PlanContext {
  std::set<core::DataSource> available;  ///< data the robot can supply now
  std::set<std::string> state;           ///< conditions true now (offline: the OP's `state`)
};

}  // namespace dbhg::sequencer

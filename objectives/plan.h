#pragma once

// The objectives-plan model (paper Table 5, DESIGN.md section 11) that the deliberator sends and
// the sequencer plans: OPs of tasks with parameters, and the live fields DBHG_OP adds (id, power
// policy, allowed data). One model: plan_file.h reads it from YAML, plan_msg.h converts it to
// and from DBHG_OP.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/vocabulary.h"
#include "objectives/objectives.h"

namespace dbhg::objectives {

/// A parameter value: a number or a symbol (`color: yellow`, `sensor: laser`).
struct ParamValue {
  bool is_text = false;
  double number = 0.0;
  std::string text;
};
using ParamMap = std::map<std::string, ParamValue>;  // ordered: deterministic output

/// One task of an objectives plan.
struct Task {
  std::string goal;
  int seq = 1;
  int rank = 1;
  bool maintain = false;  ///< the paper's passive task: served for the whole OP
  ParamMap params;
};

/// One OP (one dispatch item, one hierarchy).
struct Op {
  std::string name;
  std::vector<Task> tasks;
  std::set<std::string> state;  ///< conditions true when the OP starts (offline planning)
  // Live fields (DBHG_OP); offline defaults.
  std::int64_t op_id = 0;
  PowerPolicy policy = PowerPolicy::kNone;
  std::optional<std::set<core::DataSource>> allowed;  ///< nullopt: every data source allowed
};

}  // namespace dbhg::objectives

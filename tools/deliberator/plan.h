#pragma once

// The deliberator's plan file: DESIGN.md section 11's OP list (the cycle of paper Table 5, sent
// once per target, read by objectives/plan_file.h as dbhg_plan reads it) plus a top-level
// `deliberator:` section (targets, strategy settings, the power MDP's figures) that dbhg_plan
// ignores. Parsed once into typed structs; every error names the
// file, line, column and field, and what would be valid.

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/vocabulary.h"
#include "objectives/plan.h"

namespace dbhg::deliberator {

/// A configure-time error in the plan file or on the command line.
class PlanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One OP of the plan: the shared objectives-plan model (objectives/plan.h, the sequencer's
/// too), with the deliberator's own timeout.
struct OpSpec : objectives::Op {
  double timeout_s = 0.0;  ///< sim time after which the OP counts as stuck
};

/// The op_t POLICY_* values (objectives/, shared with the sequencer).
using objectives::PolicyName;
using objectives::PowerPolicy;

enum class StrategyKind : std::uint8_t { kNone = 0, kStrict, kLenient, kPredictive };

/// One sensor choice: the data an OP may use, and what it costs. The predictive strategy's MDP
/// actions; a fixed strategy has exactly one.
struct SensorOption {
  std::string name;
  PowerPolicy policy = PowerPolicy::kNone;
  std::vector<core::DataSource> allowed;  ///< sorted, unique
  double draw_w = 0.0;                    ///< draw of the range sensors it switches on [W]
  double spudd_cost = 0.0;                ///< the paper's SPUDD cost (objective spudd_costs)
};

/// A target: one pass through the OP cycle, with the MDP's figures for it.
struct TargetSpec {
  std::string name;
  std::map<std::string, double> success;  ///< option name -> probability an attempt succeeds
  double duration_s = 0.0;                ///< a successful attempt (the whole OP cycle) [s]
  double failure_s = 0.0;                 ///< a failed attempt, until it is given up [s]
  /// Parameter overrides: OP name -> goal -> params (the task's own params otherwise).
  std::map<std::string, std::map<std::string, objectives::ParamMap>> overrides;
};

enum class Objective : std::uint8_t {
  kCharge = 0,      ///< maximise the expected charge left when the mission ends (0 if it fails)
  kSpuddCosts = 1,  ///< minimise the paper's per-attempt SPUDD costs, failure costing failure_cost
};

struct MdpSpec {
  Objective objective = Objective::kCharge;
  /// Everything but the range sensors [W]: Table 4's midpoints for controller/PC (16.1), motors
  /// (6.74), blobfinder (12), gripper (10) and bumpers (0.25).
  double base_draw_w = 45.09;
  double capacity_wh = 0.0;      ///< until P2AT_POWER reports the battery's capacity [Wh]
  double charge_step_pct = 0.5;  ///< width of a battery bin [%]
  int max_attempts = 3;          ///< attempts per target before the mission counts as stuck
  double discount = 1.0;
  double failure_value = 0.0;  ///< value of a failed mission (objective charge) [%]
  double failure_cost = 0.0;   ///< cost of a failed mission (objective spudd_costs)
  double epsilon = 1e-9;       ///< value iteration stops when no value moves more than this
  int max_iterations = 10000;
};

struct DeliberatorSpec {
  std::vector<TargetSpec> targets;
  std::map<StrategyKind, SensorOption> fixed;  ///< none, strict, lenient
  std::vector<SensorOption> predictive;        ///< the MDP's actions, in file order
  MdpSpec mdp;
  double ack_timeout_s = 0.5;    ///< wall time before an unacknowledged OP is resent
  int max_resends = 20;          ///< resends before the sequencer counts as unreachable
  double silence_timeout_s = 5;  ///< wall time without DBHG_STATUS before giving up
  double start_timeout_s = 10;   ///< wall time the predictive strategy waits for P2AT_POWER
};

struct Plan {
  std::string path;
  std::vector<OpSpec> ops;  ///< the cycle sent once per target, in order
  DeliberatorSpec deliberator;
};

/// Loads and checks a plan file. @throws PlanError naming file, line, column and field.
Plan LoadPlan(const std::string& path);
/// Same from text (`path` only names it in errors).
Plan ParsePlan(const std::string& text, const std::string& path);

const char* StrategyName(StrategyKind kind);
/// @throws PlanError for anything but none, strict, lenient, predictive.
StrategyKind ParseStrategy(const std::string& name);
const char* ObjectiveName(Objective objective);

/// The OP of `op` for `target`: task params with the target's overrides applied.
OpSpec OpForTarget(const OpSpec& op, const TargetSpec& target);

/// "position,odometry,sonar".
std::string JoinData(const std::vector<core::DataSource>& data);

}  // namespace dbhg::deliberator

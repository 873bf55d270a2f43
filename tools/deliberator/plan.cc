#include "tools/deliberator/plan.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <yaml-cpp/yaml.h>

#include "common/yaml_reader.h"
#include "objectives/plan_file.h"
#include "objectives/yaml_reader.h"

namespace dbhg::deliberator {
namespace {

// Every message reads "FILE:LINE:COLUMN: FIELD: what is wrong; what is valid"
// (common/yaml_reader.h); these are the plan's own values and ranges with their units.
class Reader : public yaml::Reader {
 public:
  using yaml::Reader::Integer;
  using yaml::Reader::Number;
  explicit Reader(std::string path) : yaml::Reader(std::move(path)) {}
  double Number(const YAML::Node& node, const std::string& field, double lo, double hi,
                const char* range_text) const {
    const double v = Number(node, field);
    if (v < lo || v > hi) Fail(node, field, std::string("must be ") + range_text);
    return v;
  }
  double OptionalNumber(const YAML::Node& parent, const char* key, const std::string& field,
                        double fallback, double lo, double hi, const char* range_text) const {
    const YAML::Node node = parent[key];
    if (!node.IsDefined()) return fallback;
    return Number(node, field + "." + key, lo, hi, range_text);
  }
  int Integer(const YAML::Node& node, const std::string& field, int lo, int hi) const {
    return static_cast<int>(Integer(node, field, static_cast<long>(lo), static_cast<long>(hi)));
  }

  std::vector<core::DataSource> DataList(const YAML::Node& node, const std::string& field) const {
    if (!node.IsDefined()) Fail(node, field, "missing (a list of data sources is required)");
    RequireSequence(node, field);
    std::set<core::DataSource> set;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string item_field = field + "[" + std::to_string(i) + "]";
      const std::string name = String(node[i], item_field);
      const auto data = core::ParseDataSource(name);
      if (!data) {
        std::string list;
        for (const auto& n : core::kDataSourceNames) {
          list += (list.empty() ? "" : ", ") + std::string(n);
        }
        Fail(node[i], item_field, "unknown data source '" + name + "'; valid: " + list);
      }
      set.insert(*data);
    }
    if (set.empty()) Fail(node, field, "must name at least one data source");
    return {set.begin(), set.end()};
  }
};

PowerPolicy ParsePolicyName(const Reader& r, const YAML::Node& node, const std::string& field) {
  const std::string name = r.String(node, field);
  if (const auto policy = objectives::ParsePolicy(name)) return *policy;
  r.Fail(node, field, "unknown power policy '" + name + "'; valid: none, strict, lenient");
}

std::vector<core::DataSource> AllData() {
  std::vector<core::DataSource> all;
  for (int i = 0; i < core::kDataSourceCount; ++i) all.push_back(static_cast<core::DataSource>(i));
  return all;
}
std::vector<core::DataSource> AllButLaser() {
  auto data = AllData();
  data.erase(std::remove(data.begin(), data.end(), core::DataSource::kLaser), data.end());
  return data;
}

// Defaults when the plan leaves a strategy out (docs/DELIBERATOR.md, "Strategies").
SensorOption DefaultFixed(StrategyKind kind) {
  SensorOption o;
  o.name = StrategyName(kind);
  switch (kind) {
    case StrategyKind::kStrict:
      o.policy = PowerPolicy::kStrict;
      o.allowed = AllButLaser();
      break;
    case StrategyKind::kLenient:
      o.policy = PowerPolicy::kLenient;
      o.allowed = AllData();
      break;
    case StrategyKind::kNone:
    case StrategyKind::kPredictive:
      o.policy = PowerPolicy::kNone;
      o.allowed = AllData();
      break;
  }
  return o;
}

std::vector<SensorOption> DefaultPredictive() {
  SensorOption sonar{"sonar", PowerPolicy::kNone, AllButLaser(), 0.7, 4.0};
  SensorOption laser{"laser", PowerPolicy::kNone, AllData(), 20.7, 1.0};
  return {sonar, laser};
}

SensorOption ParseFixed(const Reader& r, const YAML::Node& node, const std::string& field,
                        StrategyKind kind) {
  r.RequireMap(node, field);
  r.CheckMap(node, field, {"policy", "allowed"});
  SensorOption o = DefaultFixed(kind);
  if (node["policy"].IsDefined()) o.policy = ParsePolicyName(r, node["policy"], field + ".policy");
  if (node["allowed"].IsDefined()) o.allowed = r.DataList(node["allowed"], field + ".allowed");
  return o;
}

void ParseDeliberator(const Reader& r, const YAML::Node& node, Plan* plan) {
  const std::string f = "deliberator";
  r.RequireMap(node, f);
  r.CheckMap(node, f,
             {"targets", "strategies", "mdp", "op_timeout_s", "ack_timeout_s", "max_resends",
              "silence_timeout_s", "start_timeout_s"});
  DeliberatorSpec& d = plan->deliberator;

  // Strategies first: the targets' success figures are checked against the option names.
  for (StrategyKind k : {StrategyKind::kNone, StrategyKind::kStrict, StrategyKind::kLenient}) {
    d.fixed[k] = DefaultFixed(k);
  }
  d.predictive = DefaultPredictive();
  if (const YAML::Node s = node["strategies"]; s.IsDefined()) {
    r.RequireMap(s, f + ".strategies");
    r.CheckMap(s, f + ".strategies", {"none", "strict", "lenient", "predictive"});
    for (StrategyKind k : {StrategyKind::kNone, StrategyKind::kStrict, StrategyKind::kLenient}) {
      const char* name = StrategyName(k);
      if (s[name].IsDefined()) d.fixed[k] = ParseFixed(r, s[name], f + ".strategies." + name, k);
    }
    if (const YAML::Node p = s["predictive"]; p.IsDefined()) {
      const std::string pf = f + ".strategies.predictive";
      r.RequireMap(p, pf);
      r.CheckMap(p, pf, {"options"});
      const YAML::Node opts = p["options"];
      if (!opts.IsDefined()) r.Fail(p, pf + ".options", "missing (a mapping of sensor options)");
      r.RequireMap(opts, pf + ".options");
      d.predictive.clear();
      for (const auto& kv : opts) {
        SensorOption o;
        o.name = kv.first.as<std::string>();
        const std::string of = pf + ".options." + o.name;
        r.RequireMap(kv.second, of);
        r.CheckMap(kv.second, of, {"allowed", "draw_w", "spudd_cost", "policy"});
        o.allowed = r.DataList(kv.second["allowed"], of + ".allowed");
        o.draw_w = r.Number(kv.second["draw_w"], of + ".draw_w", 0.0, 1e4, "in [0, 10000] W");
        o.spudd_cost = r.Number(kv.second["spudd_cost"], of + ".spudd_cost", 0.0, 1e9, ">= 0");
        if (kv.second["policy"].IsDefined()) {
          o.policy = ParsePolicyName(r, kv.second["policy"], of + ".policy");
        }
        d.predictive.push_back(std::move(o));
      }
      if (d.predictive.empty()) r.Fail(opts, pf + ".options", "must hold at least one option");
    }
  }

  const YAML::Node targets = node["targets"];
  if (!targets.IsDefined()) r.Fail(node, f + ".targets", "missing (a list of targets)");
  r.RequireSequence(targets, f + ".targets");
  if (targets.size() == 0) r.Fail(targets, f + ".targets", "must hold at least one target");
  std::set<std::string> names;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const std::string tf = f + ".targets[" + std::to_string(i) + "]";
    const YAML::Node t = targets[i];
    r.RequireMap(t, tf);
    r.CheckMap(t, tf, {"name", "success", "duration_s", "failure_s", "overrides"});
    TargetSpec target;
    target.name = r.String(t["name"], tf + ".name");
    if (!names.insert(target.name).second) r.Fail(t["name"], tf + ".name", "duplicate target name");
    const YAML::Node success = t["success"];
    if (!success.IsDefined()) r.Fail(t, tf + ".success", "missing (option -> probability)");
    r.RequireMap(success, tf + ".success");
    for (const auto& kv : success) {
      const std::string opt = kv.first.as<std::string>();
      const bool known = std::any_of(d.predictive.begin(), d.predictive.end(),
                                     [&](const SensorOption& o) { return o.name == opt; });
      if (!known) {
        std::string list;
        for (const auto& o : d.predictive) list += (list.empty() ? "" : ", ") + o.name;
        r.Fail(kv.first, tf + ".success." + opt, "not a predictive option; valid: " + list);
      }
      target.success[opt] = r.Number(kv.second, tf + ".success." + opt, 0.0, 1.0, "in [0, 1]");
    }
    for (const auto& o : d.predictive) {
      if (target.success.count(o.name) == 0) {
        r.Fail(success, tf + ".success." + o.name, "missing (every option needs a probability)");
      }
    }
    target.duration_s = r.Number(t["duration_s"], tf + ".duration_s", 0.0, 1e6, "in [0, 1e6] s");
    target.failure_s = r.Number(t["failure_s"], tf + ".failure_s", 0.0, 1e6, "in [0, 1e6] s");
    if (const YAML::Node ov = t["overrides"]; ov.IsDefined()) {
      r.RequireMap(ov, tf + ".overrides");
      for (const auto& op_kv : ov) {
        const std::string op_name = op_kv.first.as<std::string>();
        const std::string of = tf + ".overrides." + op_name;
        const bool known = std::any_of(plan->ops.begin(), plan->ops.end(),
                                       [&](const OpSpec& o) { return o.name == op_name; });
        if (!known) r.Fail(op_kv.first, of, "names no OP of the plan's ops");
        r.RequireMap(op_kv.second, of);
        for (const auto& goal_kv : op_kv.second) {
          const std::string goal = goal_kv.first.as<std::string>();
          target.overrides[op_name][goal] =
              objectives::Reader(r.file()).Params(goal_kv.second, of + "." + goal);
        }
      }
    }
    d.targets.push_back(std::move(target));
  }

  if (const YAML::Node m = node["mdp"]; m.IsDefined()) {
    const std::string mf = f + ".mdp";
    r.RequireMap(m, mf);
    r.CheckMap(m, mf,
               {"objective", "base_draw_w", "capacity_wh", "charge_step_pct", "max_attempts",
                "discount", "failure_value", "failure_cost", "epsilon", "max_iterations"});
    MdpSpec& s = d.mdp;
    if (m["objective"].IsDefined()) {
      const std::string obj = r.String(m["objective"], mf + ".objective");
      if (obj == "charge") {
        s.objective = Objective::kCharge;
      } else if (obj == "spudd_costs") {
        s.objective = Objective::kSpuddCosts;
      } else {
        r.Fail(m["objective"], mf + ".objective",
               "unknown objective '" + obj + "'; valid: charge, spudd_costs");
      }
    }
    s.base_draw_w =
        r.OptionalNumber(m, "base_draw_w", mf, s.base_draw_w, 0.0, 1e4, "in [0, 10000] W");
    s.capacity_wh =
        r.OptionalNumber(m, "capacity_wh", mf, s.capacity_wh, 0.0, 1e6, "in [0, 1e6] Wh");
    s.charge_step_pct = r.OptionalNumber(m, "charge_step_pct", mf, s.charge_step_pct, 0.01, 10.0,
                                         "in [0.01, 10] %");
    if (m["max_attempts"].IsDefined()) {
      s.max_attempts = r.Integer(m["max_attempts"], mf + ".max_attempts", 1, 20);
    }
    s.discount = r.OptionalNumber(m, "discount", mf, s.discount, 0.0, 1.0, "in [0, 1]");
    s.failure_value =
        r.OptionalNumber(m, "failure_value", mf, s.failure_value, -1e6, 100.0, "in [-1e6, 100] %");
    s.failure_cost = r.OptionalNumber(m, "failure_cost", mf, s.failure_cost, 0.0, 1e9, ">= 0");
    s.epsilon = r.OptionalNumber(m, "epsilon", mf, s.epsilon, 1e-15, 1.0, "in [1e-15, 1]");
    if (m["max_iterations"].IsDefined()) {
      s.max_iterations = r.Integer(m["max_iterations"], mf + ".max_iterations", 1, 1000000);
    }
  }

  const YAML::Node timeouts = node["op_timeout_s"];
  if (!timeouts.IsDefined()) {
    r.Fail(node, f + ".op_timeout_s", "missing (seconds, or OP name -> seconds)");
  }
  if (timeouts.IsScalar()) {
    const double t = r.Number(timeouts, f + ".op_timeout_s", 0.001, 1e6, "in (0, 1e6] s");
    for (auto& op : plan->ops) op.timeout_s = t;
  } else {
    r.RequireMap(timeouts, f + ".op_timeout_s");
    for (const auto& kv : timeouts) {
      const std::string name = kv.first.as<std::string>();
      auto it = std::find_if(plan->ops.begin(), plan->ops.end(),
                             [&](const OpSpec& o) { return o.name == name; });
      if (it == plan->ops.end()) {
        r.Fail(kv.first, f + ".op_timeout_s." + name, "names no OP of the plan's ops");
      }
      it->timeout_s = r.Number(kv.second, f + ".op_timeout_s." + name, 0.001, 1e6, "in (0, 1e6] s");
    }
    for (const auto& op : plan->ops) {
      if (op.timeout_s <= 0.0) {
        r.Fail(timeouts, f + ".op_timeout_s." + op.name, "missing (every OP needs a timeout)");
      }
    }
  }
  d.ack_timeout_s =
      r.OptionalNumber(node, "ack_timeout_s", f, d.ack_timeout_s, 0.01, 60.0, "in [0.01, 60] s");
  if (node["max_resends"].IsDefined()) {
    d.max_resends = r.Integer(node["max_resends"], f + ".max_resends", 0, 10000);
  }
  d.silence_timeout_s = r.OptionalNumber(node, "silence_timeout_s", f, d.silence_timeout_s, 0.1,
                                         3600.0, "in [0.1, 3600] s");
  d.start_timeout_s = r.OptionalNumber(node, "start_timeout_s", f, d.start_timeout_s, 0.1, 3600.0,
                                       "in [0.1, 3600] s");
}

Plan ParsePlanOrThrow(const std::string& text, const std::string& path) {
  Reader r(path);
  const YAML::Node root = yaml::Parse(text, path);
  Plan plan;
  plan.path = path;
  if (!root.IsMap()) r.Fail(root, "(top level)", "must be a mapping with keys ops and deliberator");
  // The OPs as every reader of an objectives-plan file reads them (objectives/plan_file.h).
  const YAML::Node ops = root["ops"];
  if (!ops.IsDefined()) r.Fail(root, "ops", "missing (the list of OPs, DESIGN.md section 11)");
  std::set<std::string> names;
  const std::vector<objectives::Op> read = objectives::ReadOps(root, path);
  for (std::size_t i = 0; i < read.size(); ++i) {
    const std::string field = "ops[" + std::to_string(i) + "]";
    OpSpec op;
    static_cast<objectives::Op&>(op) = read[i];
    if (!names.insert(op.name).second) r.Fail(ops[i]["name"], field + ".name", "duplicate OP name");
    plan.ops.push_back(std::move(op));
  }
  const YAML::Node d = root["deliberator"];
  if (!d.IsDefined()) r.Fail(root, "deliberator", "missing (targets, strategies and MDP figures)");
  ParseDeliberator(r, d, &plan);
  return plan;
}

}  // namespace

Plan ParsePlan(const std::string& text, const std::string& path) {
  try {
    return ParsePlanOrThrow(text, path);
  } catch (const yaml::Error& e) {
    throw PlanError(e.what());
  }
}

Plan LoadPlan(const std::string& path) {
  try {
    return ParsePlan(yaml::ReadFile(path), path);
  } catch (const yaml::Error& e) {
    throw PlanError(e.what());
  }
}

const char* StrategyName(StrategyKind kind) {
  switch (kind) {
    case StrategyKind::kNone:
      return "none";
    case StrategyKind::kStrict:
      return "strict";
    case StrategyKind::kLenient:
      return "lenient";
    case StrategyKind::kPredictive:
      return "predictive";
  }
  return "?";
}

StrategyKind ParseStrategy(const std::string& name) {
  for (StrategyKind k : {StrategyKind::kNone, StrategyKind::kStrict, StrategyKind::kLenient,
                         StrategyKind::kPredictive}) {
    if (name == StrategyName(k)) return k;
  }
  throw PlanError("--strategy: unknown strategy '" + name +
                  "'; valid: none, strict, lenient, predictive");
}

const char* ObjectiveName(Objective objective) {
  return objective == Objective::kCharge ? "charge" : "spudd_costs";
}

OpSpec OpForTarget(const OpSpec& op, const TargetSpec& target) {
  OpSpec out = op;
  const auto op_it = target.overrides.find(op.name);
  if (op_it == target.overrides.end()) return out;
  for (auto& task : out.tasks) {
    const auto goal_it = op_it->second.find(task.goal);
    if (goal_it == op_it->second.end()) continue;
    for (const auto& [name, value] : goal_it->second) task.params[name] = value;
  }
  return out;
}

std::string JoinData(const std::vector<core::DataSource>& data) {
  std::string out;
  for (auto d : data) {
    if (!out.empty()) out += ",";
    out += std::string(core::Name(d));
  }
  return out;
}

}  // namespace dbhg::deliberator

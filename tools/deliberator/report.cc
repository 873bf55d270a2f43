#include "tools/deliberator/report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace dbhg::deliberator {
namespace {

using dbhg::json::Json;
using dbhg::json::Rounded;

// Num as text, for the readable policy table.
std::string Num(double v, int digits) { return dbhg::json::Dump(Rounded(v, digits)); }

Json OptionalPct(double v) { return v < 0.0 ? Json(nullptr) : Rounded(v, 3); }

Json DataList(const std::vector<core::DataSource>& data) {
  Json names = Json::array();
  for (auto d : data) names.push_back(std::string(core::Name(d)));
  return names;
}

bool NeedsQuotes(const std::string& v) {
  if (v.empty()) return true;
  for (char c : v) {
    if (c == ' ' || c == '"' || c == '=' || c == '\\' || c == '\t' || c == '\n') return true;
  }
  return false;
}

}  // namespace

std::string JsonString(const std::string& text) { return dbhg::json::Quote(text); }

std::string FormatEvent(const Event& event) {
  char stamp[64];
  std::snprintf(stamp, sizeof stamp, "t_s=%.3f wall_s=%.3f event=", event.time_s, event.wall_s);
  std::string line = stamp + event.name;
  for (const auto& [key, value] : event.fields) {
    line += " " + key + "=";
    if (!NeedsQuotes(value)) {
      line += value;
      continue;
    }
    line += "\"";
    for (char c : value) {
      if (c == '"' || c == '\\') line += '\\';
      line += c == '\n' ? ' ' : c;
    }
    line += "\"";
  }
  return line;
}

Json PolicyJson(const PowerMdp& mdp) {
  Json out = Json::array();
  const int targets = static_cast<int>(mdp.targets().size());
  for (int k = 0; k < targets; ++k) {
    for (int j = 0; j < mdp.spec().max_attempts; ++j) {
      // Runs of bins with the same best option, from empty to full.
      int run_start = 1;
      int run_choice = mdp.Best(k, j, 1 * mdp.spec().charge_step_pct);
      for (int b = 2; b <= mdp.bins() + 1; ++b) {
        const int choice = b <= mdp.bins() ? mdp.Best(k, j, b * mdp.spec().charge_step_pct) : -2;
        if (choice == run_choice) continue;
        out.push_back({{"target", mdp.targets()[static_cast<std::size_t>(k)].name},
                       {"attempt", j + 1},
                       {"charge_from_pct", Rounded(run_start * mdp.spec().charge_step_pct, 3)},
                       {"charge_to_pct", Rounded((b - 1) * mdp.spec().charge_step_pct, 3)},
                       {"choice", mdp.options()[static_cast<std::size_t>(run_choice)].name}});
        run_start = b;
        run_choice = choice;
      }
    }
  }
  return out;
}

std::string PolicyTable(const PowerMdp& mdp) {
  std::ostringstream out;
  out << "power MDP: objective " << ObjectiveName(mdp.spec().objective) << ", capacity "
      << Num(mdp.capacity_wh(), 3) << " Wh, base draw " << Num(mdp.spec().base_draw_w, 3) << " W, "
      << mdp.state_count() << " states, " << mdp.solution().iterations << " sweeps, residual "
      << mdp.solution().residual << (mdp.solution().converged ? " (converged)" : " (NOT converged)")
      << "\n";
  const int targets = static_cast<int>(mdp.targets().size());
  const int options = static_cast<int>(mdp.options().size());
  for (int k = 0; k < targets; ++k) {
    const auto& t = mdp.targets()[static_cast<std::size_t>(k)];
    out << "target " << t.name << ":";
    for (int a = 0; a < options; ++a) {
      out << "  " << mdp.options()[static_cast<std::size_t>(a)].name
          << " p=" << Num(mdp.SuccessProbability(k, a), 3) << " drain "
          << Num(mdp.DrainPct(k, a, true), 2) << " % ok / " << Num(mdp.DrainPct(k, a, false), 2)
          << " % failed";
    }
    out << "\n";
    for (int j = 0; j < mdp.spec().max_attempts; ++j) {
      int run_start = 1;
      int run_choice = mdp.Best(k, j, mdp.spec().charge_step_pct);
      out << "  attempt " << j + 1 << ":";
      for (int b = 2; b <= mdp.bins() + 1; ++b) {
        const int choice = b <= mdp.bins() ? mdp.Best(k, j, b * mdp.spec().charge_step_pct) : -2;
        if (choice == run_choice) continue;
        out << "  [" << Num(run_start * mdp.spec().charge_step_pct, 1) << ", "
            << Num((b - 1) * mdp.spec().charge_step_pct, 1) << "] % -> "
            << mdp.options()[static_cast<std::size_t>(run_choice)].name;
        run_start = b;
        run_choice = choice;
      }
      out << "\n";
    }
  }
  return out.str();
}

std::string SummaryJson(const Mission& m) {
  const Plan& plan = m.plan();
  const char* result = m.phase() == Mission::Phase::kComplete ? "complete"
                       : m.phase() == Mission::Phase::kFailed ? "failed"
                                                              : "running";
  const double start = m.start_time_s().value_or(0.0);
  const double end = m.end_time_s().value_or(m.time_s());
  Json out = {
      {"strategy", StrategyName(m.strategy().kind())},
      {"plan", plan.path},
      {"result", result},
      {"reason", m.reason()},
      {"targets_total", plan.deliberator.targets.size()},
      {"targets_completed", m.targets_completed()},
      {"start_time_s", Rounded(start, 3)},
      {"end_time_s", Rounded(end, 3)},
      {"mission_time_s", Rounded(end - start, 3)},
      {"wall_time_s", Rounded(m.end_wall_s() > 0.0 ? m.end_wall_s() - m.start_wall_s() : 0.0, 3)},
      {"charge_start_pct", OptionalPct(m.start_charge_pct().value_or(-1.0))},
      {"charge_end_pct", OptionalPct(m.charge_pct().value_or(-1.0))}};

  if (const PowerMdp* mdp = m.strategy().mdp()) {
    out["mdp"] = {{"objective", ObjectiveName(mdp->spec().objective)},
                  {"capacity_wh", Rounded(mdp->capacity_wh(), 6)},
                  {"base_draw_w", Rounded(mdp->spec().base_draw_w, 6)},
                  {"charge_step_pct", Rounded(mdp->spec().charge_step_pct, 6)},
                  {"max_attempts", mdp->spec().max_attempts},
                  {"states", mdp->state_count()},
                  {"iterations", mdp->solution().iterations},
                  {"residual", Rounded(mdp->solution().residual, 12)},
                  {"converged", mdp->solution().converged},
                  {"policy", PolicyJson(*mdp)}};
  }

  Json decisions = Json::array();
  for (const DecisionRecord& d : m.decisions()) {
    Json q = Json::object();
    for (const auto& [option, value] : d.decision.q) q[option] = Rounded(value, 6);
    decisions.push_back(
        {{"time_s", Rounded(d.time_s, 3)},
         {"wall_s", Rounded(d.wall_s, 3)},
         {"target", d.target_name},
         {"target_index", d.target},
         {"op", d.op},
         {"attempt", d.attempt},
         {"charge_pct", OptionalPct(d.charge_pct)},
         {"choice", d.decision.status == Decision::Status::kSend ? Json(d.decision.option.name)
                                                                 : Json(nullptr)},
         {"reason", d.decision.reason},
         {"excluded", d.excluded},
         {"q", std::move(q)}});
  }
  out["decisions"] = std::move(decisions);

  Json ops = Json::array();
  for (const OpRecord& r : m.records()) {
    const bool ended = r.outcome != Outcome::kPending;
    ops.push_back({{"op_id", r.op_id},
                   {"name", r.name},
                   {"target", r.target_name},
                   {"target_index", r.target},
                   {"attempt", r.attempt},
                   {"choice", r.option},
                   {"command", r.command == OpMessage::Command::kReset ? "reset" : "enqueue"},
                   {"policy", PolicyName(r.policy)},
                   {"allowed_data", DataList(r.allowed)},
                   {"outcome", OutcomeName(r.outcome)},
                   {"sent_time_s", Rounded(r.sent_time_s, 3)},
                   {"end_time_s", ended ? Rounded(r.end_time_s, 3) : Json(nullptr)},
                   {"duration_s", ended ? Rounded(r.end_time_s - r.sent_time_s, 3) : Json(nullptr)},
                   {"sent_wall_s", Rounded(r.sent_wall_s, 3)},
                   {"end_wall_s", ended ? Rounded(r.end_wall_s, 3) : Json(nullptr)},
                   {"charge_at_send_pct", OptionalPct(r.charge_at_send_pct)},
                   {"charge_at_end_pct", ended ? OptionalPct(r.charge_at_end_pct) : Json(nullptr)},
                   {"hierarchy_id", r.hierarchy_id},
                   {"arbiter", r.arbiter},
                   {"behaviors", r.behaviors},
                   {"explanation", r.explanation},
                   {"available_at_end", r.available_at_end},
                   {"resends", r.resends},
                   {"acknowledged", r.acknowledged}});
  }
  out["ops"] = std::move(ops);
  return dbhg::json::Dump(out);
}

}  // namespace dbhg::deliberator

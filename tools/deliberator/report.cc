#include "tools/deliberator/report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/json.h"

namespace dbhg::deliberator {
namespace {

std::string Num(double v, int digits = 6) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  // Trim trailing zeros for readability; keep one digit after the point.
  std::string s = buf;
  if (s.find('.') != std::string::npos) {
    while (s.size() > 1 && s.back() == '0') s.pop_back();
    if (s.back() == '.') s.push_back('0');
  }
  return s;
}

std::string OptionalPct(double v) { return v < 0.0 ? "null" : Num(v, 3); }

std::string StringList(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += ",";
    out += JsonString(items[i]);
  }
  return out + "]";
}

std::string DataList(const std::vector<core::DataSource>& data) {
  std::vector<std::string> names;
  for (auto d : data) names.emplace_back(core::Name(d));
  return StringList(names);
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

std::string PolicyJson(const PowerMdp& mdp) {
  std::ostringstream out;
  out << "[";
  bool first = true;
  const int targets = static_cast<int>(mdp.targets().size());
  for (int k = 0; k < targets; ++k) {
    for (int j = 0; j < mdp.spec().max_attempts; ++j) {
      // Runs of bins with the same best option, from empty to full.
      int run_start = 1;
      int run_choice = mdp.Best(k, j, 1 * mdp.spec().charge_step_pct);
      for (int b = 2; b <= mdp.bins() + 1; ++b) {
        const int choice = b <= mdp.bins() ? mdp.Best(k, j, b * mdp.spec().charge_step_pct) : -2;
        if (choice == run_choice) continue;
        out << (first ? "" : ",")
            << "{\"target\":" << JsonString(mdp.targets()[static_cast<std::size_t>(k)].name)
            << ",\"attempt\":" << j + 1
            << ",\"charge_from_pct\":" << Num(run_start * mdp.spec().charge_step_pct, 3)
            << ",\"charge_to_pct\":" << Num((b - 1) * mdp.spec().charge_step_pct, 3)
            << ",\"choice\":"
            << JsonString(mdp.options()[static_cast<std::size_t>(run_choice)].name) << "}";
        first = false;
        run_start = b;
        run_choice = choice;
      }
    }
  }
  out << "]";
  return out.str();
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
  std::ostringstream out;
  const Plan& plan = m.plan();
  const char* result = m.phase() == Mission::Phase::kComplete ? "complete"
                       : m.phase() == Mission::Phase::kFailed ? "failed"
                                                              : "running";
  const double start = m.start_time_s().value_or(0.0);
  const double end = m.end_time_s().value_or(m.time_s());
  out << "{\"strategy\":" << JsonString(StrategyName(m.strategy().kind()))
      << ",\"plan\":" << JsonString(plan.path) << ",\"result\":" << JsonString(result)
      << ",\"reason\":" << JsonString(m.reason())
      << ",\"targets_total\":" << plan.deliberator.targets.size()
      << ",\"targets_completed\":" << m.targets_completed() << ",\"start_time_s\":" << Num(start, 3)
      << ",\"end_time_s\":" << Num(end, 3) << ",\"mission_time_s\":" << Num(end - start, 3)
      << ",\"wall_time_s\":"
      << Num(m.end_wall_s() > 0.0 ? m.end_wall_s() - m.start_wall_s() : 0.0, 3)
      << ",\"charge_start_pct\":" << OptionalPct(m.start_charge_pct().value_or(-1.0))
      << ",\"charge_end_pct\":" << OptionalPct(m.charge_pct().value_or(-1.0));

  if (const PowerMdp* mdp = m.strategy().mdp()) {
    out << ",\"mdp\":{\"objective\":" << JsonString(ObjectiveName(mdp->spec().objective))
        << ",\"capacity_wh\":" << Num(mdp->capacity_wh(), 6)
        << ",\"base_draw_w\":" << Num(mdp->spec().base_draw_w, 6)
        << ",\"charge_step_pct\":" << Num(mdp->spec().charge_step_pct, 6)
        << ",\"max_attempts\":" << mdp->spec().max_attempts << ",\"states\":" << mdp->state_count()
        << ",\"iterations\":" << mdp->solution().iterations
        << ",\"residual\":" << Num(mdp->solution().residual, 12)
        << ",\"converged\":" << (mdp->solution().converged ? "true" : "false")
        << ",\"policy\":" << PolicyJson(*mdp) << "}";
  }

  out << ",\"decisions\":[";
  for (std::size_t i = 0; i < m.decisions().size(); ++i) {
    const DecisionRecord& d = m.decisions()[i];
    out << (i ? "," : "") << "{\"time_s\":" << Num(d.time_s, 3)
        << ",\"wall_s\":" << Num(d.wall_s, 3) << ",\"target\":" << JsonString(d.target_name)
        << ",\"target_index\":" << d.target << ",\"op\":" << JsonString(d.op)
        << ",\"attempt\":" << d.attempt << ",\"charge_pct\":" << OptionalPct(d.charge_pct)
        << ",\"choice\":"
        << (d.decision.status == Decision::Status::kSend ? JsonString(d.decision.option.name)
                                                         : "null")
        << ",\"reason\":" << JsonString(d.decision.reason)
        << ",\"excluded\":" << StringList(d.excluded) << ",\"q\":{";
    for (std::size_t q = 0; q < d.decision.q.size(); ++q) {
      out << (q ? "," : "") << JsonString(d.decision.q[q].first) << ":"
          << Num(d.decision.q[q].second, 6);
    }
    out << "}}";
  }
  out << "]";

  out << ",\"ops\":[";
  for (std::size_t i = 0; i < m.records().size(); ++i) {
    const OpRecord& r = m.records()[i];
    const bool ended = r.outcome != Outcome::kPending;
    out << (i ? "," : "") << "{\"op_id\":" << r.op_id << ",\"name\":" << JsonString(r.name)
        << ",\"target\":" << JsonString(r.target_name) << ",\"target_index\":" << r.target
        << ",\"attempt\":" << r.attempt << ",\"choice\":" << JsonString(r.option) << ",\"command\":"
        << JsonString(r.command == OpMessage::Command::kReset ? "reset" : "enqueue")
        << ",\"policy\":" << JsonString(PolicyName(r.policy))
        << ",\"allowed_data\":" << DataList(r.allowed)
        << ",\"outcome\":" << JsonString(OutcomeName(r.outcome))
        << ",\"sent_time_s\":" << Num(r.sent_time_s, 3)
        << ",\"end_time_s\":" << (ended ? Num(r.end_time_s, 3) : "null")
        << ",\"duration_s\":" << (ended ? Num(r.end_time_s - r.sent_time_s, 3) : "null")
        << ",\"sent_wall_s\":" << Num(r.sent_wall_s, 3)
        << ",\"end_wall_s\":" << (ended ? Num(r.end_wall_s, 3) : "null")
        << ",\"charge_at_send_pct\":" << OptionalPct(r.charge_at_send_pct)
        << ",\"charge_at_end_pct\":" << (ended ? OptionalPct(r.charge_at_end_pct) : "null")
        << ",\"hierarchy_id\":" << r.hierarchy_id << ",\"arbiter\":" << JsonString(r.arbiter)
        << ",\"behaviors\":" << StringList(r.behaviors)
        << ",\"explanation\":" << StringList(r.explanation)
        << ",\"available_at_end\":" << StringList(r.available_at_end)
        << ",\"resends\":" << r.resends
        << ",\"acknowledged\":" << (r.acknowledged ? "true" : "false") << "}";
  }
  out << "]}";
  return out.str();
}

}  // namespace dbhg::deliberator

#include "sequencer/validation.h"

#include <algorithm>
#include <array>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "core/arbiters/arbiters.h"
#include "sequencer/arbitration.h"
#include "sequencer/json_writer.h"

namespace dbhg::sequencer {
namespace {

using State = std::vector<char>;
using Terms = std::vector<std::pair<int, bool>>;

struct Model {
  std::vector<std::string> names;  // condition id -> name
  std::map<std::string, int> ids;
  int Id(const std::string& name) {
    const auto it = ids.find(name);
    if (it != ids.end()) return it->second;
    ids.emplace(name, static_cast<int>(names.size()));
    names.push_back(name);
    return static_cast<int>(names.size()) - 1;
  }
  Terms TermsOf(const std::vector<std::pair<std::string, bool>>& pairs) {
    Terms out;
    for (const auto& [name, value] : pairs) out.emplace_back(Id(name), value);
    return out;
  }
  std::vector<int> IdsOf(const std::vector<std::string>& list) {
    std::vector<int> out;
    for (const auto& name : list) out.push_back(Id(name));
    return out;
  }
};

struct NodeModel {
  bool is_behavior = false;
  std::vector<int> children;
  Terms gates;
  std::vector<int> passive, adds, deletes;
  bool maintain = false;
};

struct Eval {
  double vote = 0.0;
  int rank = 0;
  std::array<int, core::kControlCount> winner{};
};

bool Holds(const Terms& terms, const State& state) {
  for (const auto& [id, value] : terms) {
    if ((state[id] != 0) != value) return false;
  }
  return true;
}

bool AllTrue(const std::vector<int>& ids, const State& state) {
  for (int id : ids) {
    if (state[id] == 0) return false;
  }
  return true;
}

class Player {
 public:
  Player(const ValidationProblem& problem, Model* model) : problem_(problem), model_(*model) {
    const core::HierarchyDescription& h = *problem.hierarchy;
    nodes_.resize(h.nodes.size());
    for (std::size_t i = 0; i < h.nodes.size(); ++i) {
      if (h.nodes[i].parent >= 0) nodes_[h.nodes[i].parent].children.push_back(static_cast<int>(i));
      for (const auto& [index, value] : h.nodes[i].gates) {
        nodes_[i].gates.emplace_back(
            model->Id(std::string(h.conditions[static_cast<std::size_t>(index)].name.view())),
            value);
      }
    }
    arbiters_.resize(h.nodes.size());
    candidates_.resize(h.nodes.size());
    for (std::size_t i = 0; i < h.nodes.size(); ++i) {
      candidates_[i].resize(nodes_[i].children.size());
      if (h.nodes[i].kind == core::NodeKind::kArbiter) {
        // The planner emits only known arbiters; an unknown one plays as highest_activation
        // (the controller refuses it anyway).
        const auto kind = core::ParseArbiter(h.nodes[i].type.view());
        arbiters_[i] = std::make_unique<core::OwnedArbiter>(
            kind.value_or(core::ArbiterKind::kHighestActivation), h.seed);
      }
    }
    for (const auto& b : problem.behaviors) {
      auto& n = nodes_[b.node];
      n.is_behavior = true;
      n.passive = model->IdsOf(b.passive);
      n.adds = model->IdsOf(b.adds);
      n.deletes = model->IdsOf(b.deletes);
      n.maintain = b.maintain;
    }
    for (const auto& s : problem.steps) step_terms_.push_back(model->TermsOf(s.completion));
    completion_ = model->TermsOf(problem.completion);
    for (const auto& c : problem.initial_state) model->Id(c);
    const int n = static_cast<int>(model->names.size());
    produced_.assign(n, 0);
    for (const auto& node : nodes_) {
      for (int id : node.adds) produced_[id] = 1;
      for (int id : node.deletes) produced_[id] = 1;
    }
    initial_.assign(n, 0);
    for (const auto& c : problem.initial_state) initial_[model->ids.at(c)] = 1;
  }

  const std::vector<char>& produced() const { return produced_; }
  const State& initial() const { return initial_; }

  bool Done(const NodeModel& n, const State& s) const {
    if (n.maintain) return false;
    if (!n.adds.empty()) return AllTrue(n.adds, s);
    if (!n.deletes.empty()) {
      for (int id : n.deletes) {
        if (s[id] != 0) return false;
      }
      return true;
    }
    return false;
  }
  bool GateOk(int node, const State& s) const { return Holds(nodes_[node].gates, s); }
  bool InContext(int node, const State& s) const {
    const auto& n = nodes_[node];
    return GateOk(node, s) && AllTrue(n.passive, s) && !Done(n, s);
  }
  double Vote(int node, const State& s) const {
    const auto& hn = problem_.hierarchy->nodes[node];
    if (!GateOk(node, s)) return 0.0;
    return InContext(node, s) ? hn.vote_max : hn.vote_min;
  }

  Eval Evaluate(int node, const State& s) const {
    const auto& hn = problem_.hierarchy->nodes[node];
    Eval out;
    out.winner.fill(-1);
    out.rank = hn.rank;
    if (!nodes_[node].is_behavior && !GateOk(node, s)) return out;
    if (nodes_[node].is_behavior) {
      out.vote = Vote(node, s);
      if (out.vote > 0.0) {
        for (int c = 0; c < core::kControlCount; ++c) {
          if ((hn.controls & (1U << c)) != 0) out.winner[c] = node;
        }
      }
      return out;
    }
    // The runtime's own arbiter (core/arbiters/) decides over the children's candidates, as
    // core::CompositeBehavior builds them: rank, vote, the controls the child's action sets.
    std::vector<Eval> children;
    for (int child : nodes_[node].children) children.push_back(Evaluate(child, s));
    std::vector<core::Candidate>& storage = candidates_[static_cast<std::size_t>(node)];
    core::FixedVectorRef<core::Candidate> candidates(storage.data(), storage.size());
    for (const Eval& e : children) {
      core::ControlMask set = 0;
      for (int c = 0; c < core::kControlCount; ++c) {
        if (e.winner[c] >= 0) set |= core::Bit(static_cast<core::Control>(c));
      }
      candidates.push(core::Candidate{e.rank, e.vote, set});
    }
    core::Selection selection;
    arbiters_[static_cast<std::size_t>(node)]->get()->Arbitrate(candidates, &selection);
    out.vote = selection.vote;
    for (int c = 0; c < core::kControlCount; ++c) {
      const int i = selection.child[c];
      out.winner[c] = i < 0 ? -1 : children[static_cast<std::size_t>(i)].winner[c];
    }
    return out;
  }

  // One round: who acts, and the next state.
  State Step(const State& s, Eval* root_eval) const {
    *root_eval = Evaluate(0, s);
    std::vector<char> acts(nodes_.size(), 0);
    for (int c = 0; c < core::kControlCount; ++c) {
      if (root_eval->winner[c] >= 0) acts[root_eval->winner[c]] = 1;
    }
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      const int node = static_cast<int>(i);
      if (nodes_[i].is_behavior && problem_.hierarchy->nodes[i].controls == 0 &&
          InContext(node, s)) {
        acts[i] = 1;  // a behavior that sets no control acts on its own
      }
    }
    State next = s;
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      if (acts[i] == 0 || !InContext(static_cast<int>(i), s)) continue;
      for (int id : nodes_[i].adds) next[id] = 1;
      for (int id : nodes_[i].deletes) next[id] = 0;
    }
    return next;
  }

  struct Outcome {
    bool success = false;
    int steps_in_order = 0;
    std::vector<int> first_round;  // per step, -1 when never
    bool completion_reached = false;
    State final_state;
    int rounds = 0;
  };

  Outcome Play(const State& start) const {
    Outcome out;
    out.first_round.assign(step_terms_.size(), -1);
    std::set<State> seen;
    State s = start;
    const int max_rounds = 4 * static_cast<int>(nodes_.size()) + 16;
    for (int round = 0; round <= max_rounds; ++round) {
      for (std::size_t k = 0; k < step_terms_.size(); ++k) {
        if (out.first_round[k] < 0 && Holds(step_terms_[k], s)) out.first_round[k] = round;
      }
      if (Holds(completion_, s)) out.completion_reached = true;
      out.rounds = round;
      if (!seen.insert(s).second) break;  // fixpoint or cycle
      Eval e;
      s = Step(s, &e);
    }
    out.final_state = s;
    int previous = 0;
    for (std::size_t k = 0; k < out.first_round.size(); ++k) {
      if (out.first_round[k] < 0) break;
      // A step already complete in the initial state (round 0; live replanning) is not out of
      // order: it was reached before this OP.
      if (out.first_round[k] > 0 && out.first_round[k] < previous) break;
      previous = std::max(previous, out.first_round[k]);
      ++out.steps_in_order;
    }
    out.success =
        out.steps_in_order == static_cast<int>(step_terms_.size()) && out.completion_reached;
    return out;
  }

  std::string FormatState(const State& s) const {
    std::vector<std::string> parts;
    for (std::size_t id = 0; id < s.size(); ++id) {
      parts.push_back(model_.names[id] + "=" + (s[id] != 0 ? "true" : "false"));
    }
    std::sort(parts.begin(), parts.end());
    std::string out = "{";
    for (std::size_t i = 0; i < parts.size(); ++i) out += (i > 0 ? ", " : "") + parts[i];
    return out + "}";
  }

  std::string Why(int achiever, const State& s) const {
    const auto& hn = problem_.hierarchy->nodes;
    const auto& n = nodes_[achiever];
    const std::string name(hn[achiever].name.view());
    if (!GateOk(achiever, s)) {
      std::string terms;
      for (const auto& [id, value] : n.gates) {
        if ((s[id] != 0) != value) {
          terms +=
              (terms.empty() ? "" : ", ") + model_.names[id] + "=" + (value ? "true" : "false");
        }
      }
      return name + " cannot act: its gate needs " + terms;
    }
    for (int id : n.passive) {
      if (s[id] == 0) {
        return name + " waits for its passive condition " + model_.names[id] +
               (produced_[id] != 0 ? " (produced, never set)" : " (free, false here)");
      }
    }
    if (Done(n, s)) return name + " is done but its step's completion does not hold";
    Eval e;
    (void)Step(s, &e);
    for (int c = 0; c < core::kControlCount; ++c) {
      if ((hn[achiever].controls & (1U << c)) == 0) continue;
      const int w = e.winner[c];
      if (w >= 0 && w != achiever) {
        return std::string(hn[w].name.view()) + " wins " +
               std::string(core::Name(static_cast<core::Control>(c))) + " (rank " +
               std::to_string(hn[w].rank) + ", vote " + json::NumberText(Vote(w, s)) +
               (InContext(w, s) ? "" : ", out of context") + ") where " + name + " (rank " +
               std::to_string(hn[achiever].rank) + ", vote " + json::NumberText(Vote(achiever, s)) +
               ") must act";
      }
    }
    return name + " is in context but its action is never selected";
  }

 private:
  const ValidationProblem& problem_;
  const Model& model_;
  std::vector<NodeModel> nodes_;
  std::vector<std::unique_ptr<core::OwnedArbiter>> arbiters_;     // per arbiter node, the runtime's
  mutable std::vector<std::vector<core::Candidate>> candidates_;  // per node, its children's
  std::vector<Terms> step_terms_;
  Terms completion_;
  std::vector<char> produced_;
  State initial_;
};

}  // namespace

std::array<int, core::kControlCount> AbstractWinners(const ValidationProblem& problem,
                                                     const std::set<std::string>& true_conditions) {
  Model model;
  const Player player(problem, &model);
  State s(model.names.size(), 0);
  for (const auto& name : true_conditions) {
    const auto it = model.ids.find(name);
    if (it != model.ids.end()) s[static_cast<std::size_t>(it->second)] = 1;
  }
  return player.Evaluate(0, s).winner;
}

ValidationReport Validate(const ValidationProblem& problem, std::vector<std::string>* explanation) {
  ValidationReport report;
  report.ran = true;
  Model model;
  const Player player(problem, &model);

  std::vector<int> free_ids;
  for (std::size_t id = 0; id < model.names.size(); ++id) {
    if (player.produced()[id] == 0) free_ids.push_back(static_cast<int>(id));
  }
  std::sort(free_ids.begin(), free_ids.end(),
            [&](int a, int b) { return model.names[a] < model.names[b]; });
  for (int id : free_ids) report.free_conditions.push_back(model.names[id]);
  int bits = static_cast<int>(free_ids.size());
  const int max_bits = std::clamp(problem.max_free_bits, 0, 24);  // 2^24 plays is already minutes
  if (bits > max_bits) {
    bits = max_bits;
    report.truncated = true;
    explanation->push_back("validation: " + std::to_string(free_ids.size()) +
                           " free conditions; enumerated 2^" + std::to_string(bits) +
                           " assignments of the first " + std::to_string(bits) +
                           " (by name), the rest held false");
  }

  const long total = 1L << bits;
  Player::Outcome best;
  long best_mask = -1;
  for (long mask = 0; mask < total; ++mask) {
    State start = player.initial();
    for (int j = 0; j < bits; ++j) start[free_ids[j]] = ((mask >> j) & 1L) != 0 ? 1 : 0;
    for (std::size_t j = static_cast<std::size_t>(bits); j < free_ids.size(); ++j) {
      start[free_ids[j]] = 0;
    }
    ++report.assignments_tried;
    Player::Outcome outcome = player.Play(start);
    if (outcome.success) {
      report.passed = true;
      for (std::size_t j = 0; j < free_ids.size(); ++j) {
        const bool value = j < static_cast<std::size_t>(bits) && ((mask >> j) & 1L) != 0;
        report.witness.emplace_back(model.names[free_ids[j]], value);
      }
      return report;
    }
    if (best_mask < 0 || outcome.steps_in_order > best.steps_in_order) {
      best = std::move(outcome);
      best_mask = mask;
    }
  }

  // Counterexample: the assignment that got furthest (the first such).
  std::string assignment;
  for (std::size_t j = 0; j < free_ids.size(); ++j) {
    const bool value = j < static_cast<std::size_t>(bits) && ((best_mask >> j) & 1L) != 0;
    assignment += (j > 0 ? ", " : "") + model.names[free_ids[j]] + "=" + (value ? "true" : "false");
  }
  std::string message = "validation failed: no assignment of the free conditions [";
  for (std::size_t j = 0; j < free_ids.size(); ++j) {
    message += (j > 0 ? ", " : "") + model.names[free_ids[j]];
  }
  message += "] reaches the OP's goals in sequence order (" +
             std::to_string(report.assignments_tried) + " tried). Counterexample: with {" +
             assignment + "} the play stops at " + player.FormatState(best.final_state) + ": ";
  const int k = best.steps_in_order;
  if (k < static_cast<int>(problem.steps.size())) {
    const auto& step = problem.steps[k];
    std::string goals;
    for (const auto& g : step.goals) goals += (goals.empty() ? "" : ", ") + g;
    if (best.first_round[k] >= 0) {
      message += "goal " + goals + " (seq " + std::to_string(step.seq) + ") is reached at round " +
                 std::to_string(best.first_round[k]) + ", before an earlier sequence step";
    } else {
      message += "goal " + goals + " (seq " + std::to_string(step.seq) + ") is never reached";
      std::vector<std::string> reasons;
      for (int a : step.achievers) reasons.push_back(player.Why(a, best.final_state));
      if (!reasons.empty()) {
        message += ": ";
        for (std::size_t i = 0; i < reasons.size(); ++i)
          message += (i > 0 ? "; " : "") + reasons[i];
      }
    }
  } else {
    message += "every step is reached, but the composite's completion never holds at once";
  }
  explanation->push_back(message);
  return report;
}

}  // namespace dbhg::sequencer

#include "sequencer/planner.h"

#include <algorithm>
#include <deque>
#include <map>
#include <numeric>
#include <set>
#include <tuple>

#include "sequencer/arbitration.h"
#include "sequencer/validation.h"

namespace dbhg::sequencer {
namespace {

constexpr int kInit = -1;  // the initial state as a causal link's producer

template <typename T>
bool Contains(const std::vector<T>& v, const T& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

std::string JoinNames(const std::vector<std::string>& items, const char* separator = ", ") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i > 0 ? separator : "") + items[i];
  return out;
}

std::vector<std::string> DataNames(const std::vector<core::DataSource>& data) {
  std::vector<std::string> out;
  for (auto d : data) out.emplace_back(core::Name(d));
  return out;
}

// The description order (DESIGN.md section 12: by description, a name only as the last resort):
// fewer active initial conditions (fewer open conditions it brings), fewer deletes (fewer
// threats), fewer data sources (less to power), fewer controls (less contention), a higher
// maximum vote (more decisive), then the name.
bool DescriptionBefore(const BehaviorDesc& a, const BehaviorDesc& b) {
  return std::make_tuple(a.initial_active.size(), a.deletes.size(), a.data.size(),
                         a.controls.size(), -a.vote_max, a.name) <
         std::make_tuple(b.initial_active.size(), b.deletes.size(), b.data.size(),
                         b.controls.size(), -b.vote_max, b.name);
}

// Completion terms of several tasks at once: a condition one task adds and another deletes
// counts as added (the later task re-establishes it), as for the composite's net adds.
std::vector<std::pair<std::string, bool>> MergeTerms(
    const std::vector<std::pair<std::string, bool>>& terms) {
  std::vector<std::pair<std::string, bool>> out;
  for (const auto& t : terms) {
    if (!t.second && Contains(terms, std::make_pair(t.first, true))) continue;
    if (!Contains(out, t)) out.push_back(t);
  }
  return out;
}

// The net effect of several sequence steps: each step's terms merged (MergeTerms), then applied
// in step order, a later step's term on a condition replacing an earlier one's (STRIPS
// progression: Drop's `carrying` false overrides Find/Get's `carrying` true). `steps` maps a
// sequence number to that step's terms.
std::vector<std::pair<std::string, bool>> NetTerms(
    const std::map<int, std::vector<std::pair<std::string, bool>>>& steps) {
  std::map<std::string, bool> net;
  for (const auto& [seq, terms] : steps) {
    for (const auto& [c, v] : MergeTerms(terms)) net[c] = v;
  }
  return {net.begin(), net.end()};
}

struct Link {
  int producer;  // kInit or a viable index
  std::string condition;
  int consumer;
};

struct PlanState {
  std::vector<char> in_plan;  // per viable index
  std::vector<int> steps;     // in the order they entered
  std::vector<Link> links;
  std::vector<std::pair<int, int>> orderings;  // (a, b): a before b

  bool Before(int a, int b) const {  // is a ordered (transitively) before b?
    if (a == b) return false;
    std::vector<int> stack{a};
    std::set<int> seen{a};
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      for (const auto& [from, to] : orderings) {
        if (from != x) continue;
        if (to == b) return true;
        if (seen.insert(to).second) stack.push_back(to);
      }
    }
    return false;
  }
  // Adds a before b unless it would make a cycle.
  bool Order(int a, int b) {
    if (a == b || Before(b, a)) return false;
    if (!Contains(orderings, std::make_pair(a, b))) orderings.emplace_back(a, b);
    return true;
  }
};

struct OpenCondition {
  std::string condition;
  int consumer;
};

class Planner {
 public:
  Planner(const Library& library, const Op& op, const PlanContext& context,
          const PlanOptions& options)
      : op_(op), context_(context), options_(options) {
    std::vector<const BehaviorDesc*> all;
    for (const auto& b : library.behaviors) all.push_back(&b);
    std::sort(all.begin(), all.end(), [](const BehaviorDesc* a, const BehaviorDesc* b) {
      return DescriptionBefore(*a, *b);
    });
    for (const auto* b : all) {
      std::vector<core::DataSource> missing;
      for (auto d : b->data) {
        if (context.available.count(d) == 0) missing.push_back(d);
      }
      if (missing.empty()) {
        viable_.push_back(b);
      } else {
        unviable_.push_back(b);
        missing_[b->name] = missing;
      }
    }
    for (std::size_t i = 0; i < viable_.size(); ++i) {
      for (const auto& c : viable_[i]->adds) adders_[c].push_back(static_cast<int>(i));
      for (const auto& g : viable_[i]->goals) achievers_[g].push_back(static_cast<int>(i));
    }
    // Least fixpoint: conditions some chain of viable behaviors can establish from the state.
    establishable_ = context.state;
    for (bool changed = true; changed;) {
      changed = false;
      for (const auto* b : viable_) {
        if (!Establishable(*b)) continue;
        for (const auto& c : b->adds) changed |= establishable_.insert(c).second;
      }
    }
    // The OP's goal conditions: what non-maintain tasks' viable achievers all add, unless a task
    // of a later sequence step deletes it again (the net effect, NetTerms).
    std::map<int, std::vector<std::pair<std::string, bool>>> goal_steps;
    for (const auto& t : op.tasks) {
      if (t.maintain) continue;
      const auto it = achievers_.find(t.goal);
      if (it == achievers_.end()) continue;
      auto& terms = goal_steps[t.seq];
      for (const auto& c : CommonAdds(it->second)) terms.emplace_back(c, true);
      for (const auto& c : CommonDeletes(it->second)) terms.emplace_back(c, false);
    }
    for (const auto& [c, v] : NetTerms(goal_steps)) {
      if (v) goal_conditions_.insert(c);
    }
  }

  PlanResult Run();

 private:
  // Task completion: the achievers in the plan and the adds (true) and deletes (false) they share.
  struct TaskCompletion {
    std::vector<int> achievers;
    std::vector<std::pair<std::string, bool>> terms;
  };

  // Run's steps, in order.
  std::vector<int> TaskOrder() const;
  bool PlanTask(const Task& task, PlanState* state, PlanResult* result);
  bool EnterAchiever(int a, PlanState* state, std::string* reason);
  std::map<int, std::set<int>> ServedTasks(const PlanState& state) const;
  std::vector<TaskCompletion> TaskCompletions(const PlanState& state,
                                              std::vector<std::string>* explanation) const;
  bool MergeOpParams(ParamMap* op_params, std::vector<std::string>* explanation) const;
  std::vector<PlannedBehavior> PlanBehaviors(const PlanState& state,
                                             const std::map<int, std::set<int>>& served,
                                             std::map<int, int>* planned_of) const;
  void AddGates(const PlanState& state, const std::vector<TaskCompletion>& completion,
                const std::map<int, int>& planned_of, std::vector<PlannedBehavior>* planned) const;
  CompositeDesc Compose(const PlanState& state,
                        const std::vector<TaskCompletion>& completion) const;
  bool BuildAndOrder(const PlanState& state, const std::vector<PlannedBehavior>& planned,
                     const ParamMap& op_params, PlanResult* result);
  ValidationProblem Problem(const std::vector<PlannedBehavior>& planned,
                            const std::vector<TaskCompletion>& completion,
                            PlanResult* result) const;
  // A viable index's node in the built hierarchy.
  int NodeOf(int viable_index) const { return node_of_.at(viable_[viable_index]->name); }

  bool Establishable(const BehaviorDesc& b) const {
    for (const auto& c : b.initial_active) {
      if (establishable_.count(c) == 0) return false;
    }
    return true;
  }

  // The conditions every behavior of `indices` lists in `field` (its adds or its deletes).
  std::set<std::string> Common(const std::vector<int>& indices,
                               std::vector<std::string> BehaviorDesc::*field) const {
    const auto& first = viable_[indices.front()]->*field;
    std::set<std::string> common(first.begin(), first.end());
    for (int i : indices) {
      std::set<std::string> next;
      for (const auto& c : viable_[i]->*field) {
        if (common.count(c) != 0) next.insert(c);
      }
      common = std::move(next);
    }
    return common;
  }
  std::set<std::string> CommonAdds(const std::vector<int>& indices) const {
    return Common(indices, &BehaviorDesc::adds);
  }
  std::set<std::string> CommonDeletes(const std::vector<int>& indices) const {
    return Common(indices, &BehaviorDesc::deletes);
  }

  const std::string& NameOf(int index) const {
    static const std::string kInitial = "(initial state)";
    return index == kInit ? kInitial : viable_[index]->name;
  }

  // Why no viable behavior can establish `condition`, for explanations.
  std::string WhyNotEstablishable(const std::string& condition) const {
    std::vector<std::string> parts;
    for (const auto* b : unviable_) {
      if (Contains(b->adds, condition)) {
        parts.push_back(b->name + " lacks " + JoinNames(DataNames(missing_.at(b->name)), "+"));
      }
    }
    const auto it = adders_.find(condition);
    if (it != adders_.end()) {
      for (int i : it->second) {
        for (const auto& c : viable_[i]->initial_active) {
          if (establishable_.count(c) == 0) {
            parts.push_back(viable_[i]->name + " needs '" + c + "', which cannot be established");
            break;
          }
        }
      }
    }
    std::sort(parts.begin(), parts.end());
    return parts.empty() ? "no behavior in the library adds it" : JoinNames(parts, "; ");
  }

  void Note(const std::string& reason) {
    if (!Contains(failures_, reason) && failures_.size() < 8) failures_.push_back(reason);
  }

  // Adds a step and queues its active initial conditions as open conditions.
  void AddStep(int index, PlanState* state, std::deque<OpenCondition>* agenda) const {
    state->in_plan[index] = 1;
    state->steps.push_back(index);
    for (const auto& c : viable_[index]->initial_active) agenda->push_back({c, index});
  }

  // The first threat no ordering resolves yet: (link index, threatening step).
  bool FindThreat(const PlanState& state, std::size_t* link, int* threat) const {
    for (std::size_t l = 0; l < state.links.size(); ++l) {
      const auto& k = state.links[l];
      for (int t : state.steps) {
        if (t == k.producer || t == k.consumer) continue;
        if (!Contains(viable_[t]->deletes, k.condition)) continue;
        if (k.producer != kInit && state.Before(t, k.producer)) continue;
        if (state.Before(k.consumer, t)) continue;
        *link = l;
        *threat = t;
        return true;
      }
    }
    return false;
  }

  bool Solve(PlanState* state, std::deque<OpenCondition> agenda);
  bool ResolveThreats(PlanState* state, const std::deque<OpenCondition>& agenda);

  const Op& op_;
  const PlanContext& context_;
  const PlanOptions& options_;
  std::vector<const BehaviorDesc*> viable_;    // description order
  std::vector<const BehaviorDesc*> unviable_;  // description order
  std::map<std::string, std::vector<core::DataSource>> missing_;
  std::map<std::string, std::vector<int>> adders_;
  std::map<std::string, std::vector<int>> achievers_;
  std::set<std::string> establishable_;
  std::set<std::string> goal_conditions_;
  std::vector<std::string> failures_;  // reasons found while searching one achiever's subplan
  long search_nodes_ = 0;
  bool budget_exhausted_ = false;
  std::map<std::string, int> node_of_;  // behavior name -> node, once the hierarchy is built
};

bool Planner::ResolveThreats(PlanState* state, const std::deque<OpenCondition>& agenda) {
  std::size_t l = 0;
  int t = 0;
  if (!FindThreat(*state, &l, &t)) return Solve(state, agenda);
  const Link link = state->links[l];
  // Preference: keep the OP's goals true at the end (the threat before the producer, which
  // re-adds the condition), otherwise after the consumer.
  std::vector<std::pair<int, int>> options;
  const bool goal = goal_conditions_.count(link.condition) != 0;
  if (link.producer != kInit && goal) options.emplace_back(t, link.producer);
  options.emplace_back(link.consumer, t);
  if (link.producer != kInit && !goal) options.emplace_back(t, link.producer);
  for (const auto& [a, b] : options) {
    PlanState next = *state;
    if (!next.Order(a, b)) continue;
    if (ResolveThreats(&next, agenda)) {
      *state = std::move(next);
      return true;
    }
  }
  Note("unresolvable threat: " + viable_[t]->name + " deletes '" + link.condition + "', which " +
       NameOf(link.producer) + " establishes for " + NameOf(link.consumer) +
       ", and it can be ordered neither before " + NameOf(link.producer) + " nor after " +
       NameOf(link.consumer));
  return false;
}

bool Planner::Solve(PlanState* state, std::deque<OpenCondition> agenda) {
  if (++search_nodes_ > options_.max_search_nodes) {
    budget_exhausted_ = true;
    return false;
  }
  if (agenda.empty()) return true;
  const OpenCondition open = agenda.front();
  agenda.pop_front();

  // Candidates: the initial state, steps already in the plan, then new achievers; new ones by
  // how many open conditions they would bring, then description order.
  std::vector<int> existing;
  std::vector<int> fresh;
  const auto it = adders_.find(open.condition);
  if (it != adders_.end()) {
    for (int p : it->second) {
      if (p == open.consumer) continue;
      if (state->in_plan[p] != 0) {
        existing.push_back(p);
      } else if (Establishable(*viable_[p])) {
        fresh.push_back(p);
      }
    }
  }
  auto brings = [&](int p) {
    int count = 0;
    for (const auto& c : viable_[p]->initial_active) {
      bool met = context_.state.count(c) != 0;
      for (int s : state->steps) met = met || Contains(viable_[s]->adds, c);
      count += met ? 0 : 1;
    }
    return count;
  };
  std::stable_sort(fresh.begin(), fresh.end(), [&](int a, int b) { return brings(a) < brings(b); });

  std::vector<int> candidates;
  if (context_.state.count(open.condition) != 0) candidates.push_back(kInit);
  candidates.insert(candidates.end(), existing.begin(), existing.end());
  candidates.insert(candidates.end(), fresh.begin(), fresh.end());
  if (candidates.empty()) {
    Note("condition '" + open.condition + "' (active for " + NameOf(open.consumer) +
         ") has no viable achiever: " + WhyNotEstablishable(open.condition));
    return false;
  }
  for (int p : candidates) {
    PlanState next = *state;
    std::deque<OpenCondition> next_agenda = agenda;
    if (p != kInit) {
      if (next.in_plan[p] == 0) AddStep(p, &next, &next_agenda);
      if (!next.Order(p, open.consumer)) {
        Note("ordering cycle: " + viable_[p]->name + " would have to come both before and after " +
             NameOf(open.consumer));
        continue;
      }
    }
    next.links.push_back({p, open.condition, open.consumer});
    if (ResolveThreats(&next, next_agenda)) {
      *state = std::move(next);
      return true;
    }
    if (budget_exhausted_) return false;
  }
  return false;
}

// Planner::Run, step by step: each task's achievers into the plan, which tasks each step serves,
// each task's completion, the OP's parameters, the planned behaviors and their gates, the
// composite's description, then (when nothing failed) the hierarchy and its validation.
PlanResult Planner::Run() {
  PlanResult result;
  result.op_name = op_.name;
  result.status = PlanStatus::kFailed;

  PlanState state;
  state.in_plan.assign(viable_.size(), 0);
  bool failed = false;
  for (int ti : TaskOrder()) failed |= !PlanTask(op_.tasks[ti], &state, &result);

  const auto served = ServedTasks(state);
  const auto completion = TaskCompletions(state, &result.explanation);
  ParamMap op_params;
  failed |= !MergeOpParams(&op_params, &result.explanation);
  std::map<int, int> planned_of;  // viable index -> index into planned
  std::vector<PlannedBehavior> planned = PlanBehaviors(state, served, &planned_of);
  AddGates(state, completion, planned_of, &planned);
  result.composite = Compose(state, completion);

  if (failed) return result;
  if (state.steps.empty()) {
    if (result.explanation.empty()) result.explanation.emplace_back("the OP has no tasks");
    return result;
  }
  if (!BuildAndOrder(state, planned, op_params, &result)) return result;
  const ValidationProblem problem = Problem(planned, completion, &result);
  result.validation = Validate(problem, &result.explanation);
  if (result.validation.passed) result.status = PlanStatus::kOk;
  return result;
}

// The tasks in sequence order (stable: equal sequence numbers keep the OP's order).
std::vector<int> Planner::TaskOrder() const {
  std::vector<int> order(op_.tasks.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return op_.tasks[a].seq < op_.tasks[b].seq; });
  return order;
}

// Every viable achiever of the task's goal that a subplan can support enters the plan; those left
// out and the unviable ones are explained. @return false when no achiever entered.
bool Planner::PlanTask(const Task& task, PlanState* state, PlanResult* result) {
  std::vector<std::string>& explanation = result->explanation;
  const std::string task_label = "goal " + task.goal + " (seq " + std::to_string(task.seq) +
                                 ", rank " + std::to_string(task.rank) +
                                 (task.maintain ? ", maintain" : "") + ")";
  std::vector<std::string> lacking;
  for (const auto* b : unviable_) {
    if (Contains(b->goals, task.goal)) {
      const std::string missing = JoinNames(DataNames(missing_.at(b->name)), "+");
      lacking.push_back(b->name + " lacks " + missing);
      result->left_out.push_back({b->name, missing_.at(b->name), "lacks " + missing});
    }
  }
  int entered = 0;
  std::vector<std::string> dropped;
  const auto it = achievers_.find(task.goal);
  if (it != achievers_.end()) {
    for (int a : it->second) {
      if (state->in_plan[a] != 0) {
        ++entered;
        continue;
      }
      std::string reason;
      if (EnterAchiever(a, state, &reason)) {
        ++entered;
        continue;
      }
      dropped.push_back(viable_[a]->name + " left out: " + reason);
      result->left_out.push_back({viable_[a]->name, {}, reason});
    }
  }
  if (entered == 0) {
    std::string message = task_label + " has no viable achiever";
    std::vector<std::string> parts = lacking;
    parts.insert(parts.end(), dropped.begin(), dropped.end());
    if (parts.empty()) parts.emplace_back("no behavior in the library has this goal");
    explanation.push_back(message + ": " + JoinNames(parts, "; "));
    return false;
  }
  for (const auto& d : dropped) explanation.push_back(task_label + ": " + d);
  for (const auto& l : lacking) explanation.push_back(task_label + ": " + l + " (left out)");
  return true;
}

// Plans achiever `a` with its subplan into `state`. @return false with `*reason` when it cannot.
bool Planner::EnterAchiever(int a, PlanState* state, std::string* reason) {
  failures_.clear();
  if (!Establishable(*viable_[a])) {
    for (const auto& c : viable_[a]->initial_active) {
      if (establishable_.count(c) == 0) {
        *reason =
            "its active condition '" + c + "' cannot be established: " + WhyNotEstablishable(c);
        break;
      }
    }
    return false;
  }
  PlanState next = *state;
  std::deque<OpenCondition> agenda;
  AddStep(a, &next, &agenda);
  if (ResolveThreats(&next, agenda)) {
    *state = std::move(next);
    return true;
  }
  *reason = budget_exhausted_ ? "the search budget of " +
                                    std::to_string(options_.max_search_nodes) + " nodes ran out"
                              : JoinNames(failures_, "; ");
  return false;
}

// Which tasks each step serves: its own goals, and through causal links its consumers' tasks.
std::map<int, std::set<int>> Planner::ServedTasks(const PlanState& state) const {
  std::map<int, std::set<int>> served;  // viable index -> task indices
  for (int s : state.steps) {
    for (std::size_t ti = 0; ti < op_.tasks.size(); ++ti) {
      if (Contains(viable_[s]->goals, op_.tasks[ti].goal)) served[s].insert(static_cast<int>(ti));
    }
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (const auto& k : state.links) {
      if (k.producer == kInit) continue;
      for (int ti : served[k.consumer]) changed |= served[k.producer].insert(ti).second;
    }
  }
  return served;
}

// Task completion: the adds (true) and deletes (false) common to the task's achievers in the plan.
std::vector<Planner::TaskCompletion> Planner::TaskCompletions(
    const PlanState& state, std::vector<std::string>* explanation) const {
  std::vector<TaskCompletion> completion(op_.tasks.size());
  for (std::size_t ti = 0; ti < op_.tasks.size(); ++ti) {
    auto& tc = completion[ti];
    for (int s : state.steps) {
      if (Contains(viable_[s]->goals, op_.tasks[ti].goal)) tc.achievers.push_back(s);
    }
    std::sort(tc.achievers.begin(), tc.achievers.end());
    if (tc.achievers.empty()) continue;
    for (const auto& c : viable_[tc.achievers.front()]->adds) {
      bool common = true;
      for (int a : tc.achievers) common = common && Contains(viable_[a]->adds, c);
      if (common) tc.terms.emplace_back(c, true);
    }
    for (const auto& c : viable_[tc.achievers.front()]->deletes) {
      bool common = true;
      for (int a : tc.achievers) common = common && Contains(viable_[a]->deletes, c);
      if (common) tc.terms.emplace_back(c, false);
    }
    std::sort(tc.terms.begin(), tc.terms.end());
    if (tc.terms.empty() && !op_.tasks[ti].maintain) {
      explanation->push_back("goal " + op_.tasks[ti].goal +
                             ": its achievers share no add or delete, so the task has no "
                             "completion condition and counts as complete at once");
    }
  }
  return completion;
}

// One hierarchy carries one value per parameter: its behaviors get the params of every task
// they serve, and its monitored conditions the OP's. Two tasks giving one key different values
// cannot both be honoured (a behavior serving both, or a condition such as desired-x-location,
// would get only one of them), so the OP fails and says so rather than pick by task order.
// @return false when two tasks disagree.
bool Planner::MergeOpParams(ParamMap* op_params, std::vector<std::string>* explanation) const {
  bool ok = true;
  std::map<std::string, std::string> param_goal;  // key -> goal of the task that gave it first
  for (const auto& t : op_.tasks) {
    for (const auto& [k, v] : t.params) {
      const auto it = op_params->find(k);
      if (it != op_params->end() && (it->second.is_text != v.is_text ||
                                     it->second.number != v.number || it->second.text != v.text)) {
        ok = false;
        explanation->push_back("tasks " + param_goal[k] + " and " + t.goal + " give parameter '" +
                               k +
                               "' different values: one hierarchy carries one value per "
                               "parameter (the behaviors serving both tasks and the monitored "
                               "conditions share it); give them in separate OPs");
        continue;
      }
      (*op_params)[k] = v;
      param_goal.emplace(k, t.goal);
    }
  }
  return ok;
}

// The planned behaviors: rank, sequence step and params from the tasks each serves.
std::vector<PlannedBehavior> Planner::PlanBehaviors(const PlanState& state,
                                                    const std::map<int, std::set<int>>& served,
                                                    std::map<int, int>* planned_of) const {
  std::vector<PlannedBehavior> planned;
  for (int s : state.steps) {
    PlannedBehavior p;
    p.desc = viable_[s];
    p.order_key = s;
    p.params = viable_[s]->params;
    bool first = true;
    bool all_maintain = true;
    const auto it = served.find(s);
    for (int ti : it == served.end() ? std::set<int>{} : it->second) {
      const Task& t = op_.tasks[ti];
      p.rank = first ? t.rank : std::max(p.rank, t.rank);
      p.seq = first ? t.seq : std::min(p.seq, t.seq);
      first = false;
      all_maintain = all_maintain && t.maintain;
      for (const auto& [k, v] : t.params) p.params[k] = v;
    }
    p.maintain = !first && all_maintain;
    (*planned_of)[s] = static_cast<int>(planned.size());
    planned.push_back(std::move(p));
  }
  return planned;
}

// Gates: a conjunction, evaluated live and not latched (DESIGN.md section 12), so two rules
// keep a gate from closing on the behavior's own progress:
// - no term on a condition the behavior itself adds or deletes: its own action would close
//   its gate half-way (Release, linked to Grab's `carrying`, deletes `carrying`; gated on it
//   it would stop as soon as the paddles open);
// - an ordering predecessor that is a maintain behavior gives no term: it serves its task for
//   the whole OP and has no completion (an explorer ordered before Grab, as Grab deletes the
//   `not-carrying` it needs, must not gate Grab on `moving`).
void Planner::AddGates(const PlanState& state, const std::vector<TaskCompletion>& completion,
                       const std::map<int, int>& planned_of,
                       std::vector<PlannedBehavior>* planned) const {
  for (int s : state.steps) {
    auto& gates = (*planned)[planned_of.at(s)].gates;
    const BehaviorDesc* self = viable_[s];
    auto add_gate = [&gates, self](const std::string& c, bool v) {
      if (Contains(self->adds, c) || Contains(self->deletes, c)) return;
      if (!Contains(gates, std::make_pair(c, v))) gates.emplace_back(c, v);
    };
    for (const auto& c : viable_[s]->initial_active) add_gate(c, true);
    for (const auto& [a, b] : state.orderings) {
      if (b != s || (*planned)[planned_of.at(a)].maintain) continue;
      for (const auto& c : viable_[a]->adds) add_gate(c, true);
    }
    // The completion of the step before (the non-maintain tasks of the largest earlier seq).
    // Not of every earlier step: those were the gates of the step before, and once it is done
    // what they required may be gone (Find/Get's `target-visible` when Drop's release puts the
    // target in the bin), which would close a live gate half-way.
    const int seq = (*planned)[planned_of.at(s)].seq;
    int before = 0;
    for (const auto& t : op_.tasks) {
      if (!t.maintain && t.seq < seq) before = std::max(before, t.seq);
    }
    std::vector<std::pair<std::string, bool>> earlier;
    for (std::size_t ti = 0; ti < op_.tasks.size(); ++ti) {
      if (op_.tasks[ti].maintain || op_.tasks[ti].seq != before) continue;
      earlier.insert(earlier.end(), completion[ti].terms.begin(), completion[ti].terms.end());
    }
    for (const auto& [c, v] : MergeTerms(earlier)) add_gate(c, v);
  }
}

// The composite's own description {I, P, D, G, C, v}.
CompositeDesc Planner::Compose(const PlanState& state,
                               const std::vector<TaskCompletion>& completion) const {
  CompositeDesc composite;
  std::set<std::string> net_adds, net_deletes, active, passive;
  std::set<core::DataSource> data;
  std::set<core::Control> controls;
  std::map<int, std::vector<std::pair<std::string, bool>>> step_terms;
  for (std::size_t ti = 0; ti < op_.tasks.size(); ++ti) {
    if (!Contains(composite.goals, op_.tasks[ti].goal)) {
      composite.goals.push_back(op_.tasks[ti].goal);
    }
    if (op_.tasks[ti].maintain) continue;
    auto& terms = step_terms[op_.tasks[ti].seq];
    terms.insert(terms.end(), completion[ti].terms.begin(), completion[ti].terms.end());
  }
  for (const auto& [c, v] : NetTerms(step_terms)) (v ? net_adds : net_deletes).insert(c);
  for (const auto& k : state.links) {
    if (k.producer == kInit) active.insert(k.condition);
  }
  bool first_vote = true;
  for (int s : state.steps) {
    const auto* b = viable_[s];
    passive.insert(b->initial_passive.begin(), b->initial_passive.end());
    data.insert(b->data.begin(), b->data.end());
    controls.insert(b->controls.begin(), b->controls.end());
    composite.vote_min = first_vote ? b->vote_min : std::min(composite.vote_min, b->vote_min);
    composite.vote_max = first_vote ? b->vote_max : std::max(composite.vote_max, b->vote_max);
    first_vote = false;
  }
  composite.initial_active.assign(active.begin(), active.end());
  composite.initial_passive.assign(passive.begin(), passive.end());
  composite.adds.assign(net_adds.begin(), net_adds.end());
  composite.deletes.assign(net_deletes.begin(), net_deletes.end());
  composite.data.assign(data.begin(), data.end());
  composite.controls.assign(controls.begin(), controls.end());
  return composite;
}

// Arbitration and the hierarchy (monitored conditions: gates, then completion), then the
// result's behaviors, orderings and links in hierarchy order. @return false when the hierarchy
// exceeds UBF_HIERARCHY's capacity (explained).
bool Planner::BuildAndOrder(const PlanState& state, const std::vector<PlannedBehavior>& planned,
                            const ParamMap& op_params, PlanResult* result) {
  const CompositeDesc& composite = result->composite;
  std::vector<std::string> extra(composite.adds.begin(), composite.adds.end());
  extra.insert(extra.end(), composite.deletes.begin(), composite.deletes.end());
  std::string capacity;
  result->arbiter = BuildHierarchy(planned, extra, op_params, &result->hierarchy, &capacity);
  if (result->arbiter.empty() || !FitsWireTotals(result->hierarchy, &capacity)) {
    result->explanation.push_back("the hierarchy exceeds UBF_HIERARCHY's capacity: " + capacity);
    result->arbiter.clear();
    return false;
  }
  node_of_.clear();
  for (std::size_t i = 0; i < result->hierarchy.nodes.size(); ++i) {
    const auto& node = result->hierarchy.nodes[i];
    if (node.kind == core::NodeKind::kBehavior) {
      const std::string name(node.name.view());
      result->behaviors.push_back(name);
      node_of_[name] = static_cast<int>(i);
    }
  }
  std::vector<std::pair<int, int>> orderings = state.orderings;
  std::sort(orderings.begin(), orderings.end(), [&](const auto& x, const auto& y) {
    return std::make_pair(NodeOf(x.first), NodeOf(x.second)) <
           std::make_pair(NodeOf(y.first), NodeOf(y.second));
  });
  for (const auto& [a, b] : orderings) {
    result->ordering.emplace_back(viable_[a]->name, viable_[b]->name);
  }
  std::vector<Link> links = state.links;
  std::sort(links.begin(), links.end(), [&](const Link& x, const Link& y) {
    return std::make_tuple(NodeOf(x.consumer), x.condition,
                           x.producer == kInit ? -1 : NodeOf(x.producer)) <
           std::make_tuple(NodeOf(y.consumer), y.condition,
                           y.producer == kInit ? -1 : NodeOf(y.producer));
  });
  for (const auto& k : links) {
    result->links.push_back({k.producer == kInit ? "" : viable_[k.producer]->name, k.condition,
                             viable_[k.consumer]->name});
  }
  return true;
}

// Validation over the abstract model; fills the result's per-step completion on the way.
ValidationProblem Planner::Problem(const std::vector<PlannedBehavior>& planned,
                                   const std::vector<TaskCompletion>& completion,
                                   PlanResult* result) const {
  ValidationProblem problem;
  problem.hierarchy = &result->hierarchy;
  problem.max_free_bits = options_.max_free_bits;
  for (const auto& p : planned) {
    problem.behaviors.push_back({node_of_.at(p.desc->name), p.desc->initial_passive, p.desc->adds,
                                 p.desc->deletes, p.maintain});
  }
  std::map<int, ValidationStep> steps;
  for (std::size_t ti = 0; ti < op_.tasks.size(); ++ti) {
    const Task& t = op_.tasks[ti];
    if (t.maintain) continue;
    auto& step = steps[t.seq];
    step.seq = t.seq;
    step.goals.push_back(t.goal);
    for (const auto& term : completion[ti].terms) {
      if (!Contains(step.completion, term)) step.completion.push_back(term);
    }
    for (int a : completion[ti].achievers) {
      if (!Contains(step.achievers, NodeOf(a))) step.achievers.push_back(NodeOf(a));
    }
  }
  for (auto& [seq, step] : steps) {
    step.completion = MergeTerms(step.completion);
    problem.steps.push_back(step);
    result->step_completion.push_back(step.completion);
  }
  for (const auto& c : result->composite.adds) problem.completion.emplace_back(c, true);
  for (const auto& c : result->composite.deletes) problem.completion.emplace_back(c, false);
  problem.initial_state.assign(context_.state.begin(), context_.state.end());
  return problem;
}

}  // namespace

PlanResult PlanOp(const Library& library, const Op& op, const PlanContext& context,
                  const PlanOptions& options) {
  Planner planner(library, op, context, options);
  return planner.Run();
}

PlanContext OfflineContext(const Op& op, const std::vector<core::DataSource>& without) {
  PlanContext context;
  for (int i = 0; i < core::kDataSourceCount; ++i) {
    const auto d = static_cast<core::DataSource>(i);
    // A derived source (pose-estimate, map) goes with what it is made from (core::DerivedFrom).
    const auto from = core::DerivedFrom(d);
    if (!Contains(without, d) && !(from && Contains(without, *from))) context.available.insert(d);
  }
  context.state = op.state;
  return context;
}

}  // namespace dbhg::sequencer

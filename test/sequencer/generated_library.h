#pragma once

// Generated behavior libraries with realistic plan structure, for the planning benchmark and the
// large-hierarchy tests. Every entry's implementation is "generated"; its conditions are named
// pre-G-L (chain links), done-G, side-GV, env-K, never-K and misc-K.

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "core/vocabulary.h"
#include "sequencer/model.h"

namespace dbhg::test {

namespace seq = dbhg::sequencer;
using dbhg::core::Control;
using dbhg::core::DataSource;

struct GeneratedLibrary {
  seq::Library library;
  seq::Op op;
};

// A library of `n_behaviors` with `n_goals` OP goals. Per goal: a laser and a sonar achiever
// whose active condition starts a helper chain of depth 1-3 (each link with a laser and a sonar
// helper); sometimes the laser achiever consumes (deletes) its precondition, a threat to its
// sonar twin. The rest are distractors: alternative achievers of chain conditions, some of
// which need a condition nothing can establish (dead ends the planner must prune).
inline GeneratedLibrary GenerateLibrary(int n_behaviors, int n_goals, unsigned seed) {
  std::mt19937 rng(seed);
  auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
  GeneratedLibrary g;
  auto& behaviors = g.library.behaviors;
  const std::vector<std::vector<Control>> control_sets = {
      {Control::kVelocity, Control::kRotationVelocity}, {Control::kGripper}, {Control::kCamera}};
  const DataSource variants[2] = {DataSource::kLaser, DataSource::kSonar};
  const char* variant_names[2] = {"L", "S"};
  std::vector<std::string> chain_conditions;
  g.op.name = "Generated";
  for (int goal = 0; goal < n_goals; ++goal) {
    const std::string gs = std::to_string(goal);
    const int depth = 1 + pick(3);
    const auto& controls = control_sets[pick(3)];
    for (int v = 0; v < 2; ++v) {
      seq::BehaviorDesc a;
      a.name = std::string("Ach") + variant_names[v] + gs;
      a.implementation = "generated";
      a.initial_active = {"pre-" + gs + "-1"};
      if (pick(10) < 3) a.initial_passive = {"env-" + std::to_string(pick(4))};
      a.adds = {"done-" + gs, "side-" + gs + variant_names[v]};
      if (v == 0 && pick(10) < 2) a.deletes = {"pre-" + gs + "-1"};
      a.data = {variants[v], DataSource::kOdometry};
      a.goals = {"GOAL_" + gs};
      a.controls = controls;
      a.vote_min = 0;
      a.vote_max = 3 + pick(5);
      behaviors.push_back(a);
      for (int level = 1; level <= depth; ++level) {
        seq::BehaviorDesc h;
        h.name = std::string("Help") + variant_names[v] + gs + "_" + std::to_string(level);
        h.implementation = "generated";
        if (level < depth) h.initial_active = {"pre-" + gs + "-" + std::to_string(level + 1)};
        h.adds = {"pre-" + gs + "-" + std::to_string(level)};
        h.data = {variants[v]};
        h.goals = {"HELP_" + gs + "_" + std::to_string(level)};
        h.controls = controls;
        h.vote_min = 0;
        h.vote_max = 2 + pick(4);
        behaviors.push_back(h);
        if (v == 0) chain_conditions.push_back(h.adds.front());
      }
    }
    seq::Task task;
    task.goal = "GOAL_" + gs;
    task.seq = 1 + goal * 5 / std::max(1, n_goals);
    task.rank = 1 + pick(3);
    g.op.tasks.push_back(task);
  }
  for (int d = 0; static_cast<int>(behaviors.size()) < n_behaviors; ++d) {
    seq::BehaviorDesc x;
    x.name = "Distract" + std::to_string(d);
    x.implementation = "generated";
    const int kind = pick(3);
    if (kind == 0) x.initial_active = {"never-" + std::to_string(pick(50))};  // dead end
    if (kind == 1)
      x.initial_active = {chain_conditions[pick(static_cast<int>(chain_conditions.size()))]};
    x.adds = {pick(2) == 0 ? chain_conditions[pick(static_cast<int>(chain_conditions.size()))]
                           : "misc-" + std::to_string(pick(200))};
    x.data = {variants[pick(2)]};
    if (pick(2) == 0) x.data.push_back(DataSource::kBlobfinder);
    x.goals = {"OTHER_" + std::to_string(pick(100))};
    x.controls = control_sets[pick(3)];
    x.vote_min = 0;
    x.vote_max = 1 + pick(6);
    behaviors.push_back(x);
  }
  // The file order must not matter: shuffle it.
  std::shuffle(behaviors.begin(), behaviors.end(), rng);
  return g;
}

}  // namespace dbhg::test

#include "sequencer/arbitration.h"

#include <algorithm>
#include <numeric>

namespace dbhg::sequencer {
namespace {

core::ControlMask MaskOf(const BehaviorDesc& desc) {
  core::ControlMask mask = 0;
  for (auto c : desc.controls) mask = static_cast<core::ControlMask>(mask | core::Bit(c));
  return mask;
}

bool ChildBefore(const PlannedBehavior& a, const PlannedBehavior& b) {
  if (a.rank != b.rank) return a.rank > b.rank;
  if (a.desc->vote_max != b.desc->vote_max) return a.desc->vote_max > b.desc->vote_max;
  // A later sequence step first: its behaviors are gated on the steps before it, so when one of
  // them votes those steps are done and it is its turn (one OP for a whole collection: Release,
  // step 3, over Grab, step 1, which would lift the target again as Release lowers it).
  if (a.seq != b.seq) return a.seq > b.seq;
  return a.order_key < b.order_key;
}

bool Assign(core::ShortName* out, const std::string& text, const std::string& what,
            std::string* error) {
  if (text.find('\0') == std::string::npos && out->Assign(text)) return true;
  *error = what + " '" + text + "' does not fit a 31-byte name";
  return false;
}

bool ArbiterNode(std::string_view type, const std::string& label, int parent,
                 const std::vector<PlannedBehavior>& behaviors, const std::vector<int>& members,
                 core::HierarchyDescription* hierarchy, std::string* error) {
  core::NodeDescription* node = hierarchy->nodes.emplace();
  if (node == nullptr) {
    *error = "more than " + std::to_string(core::kMaxNodes) + " nodes";
    return false;
  }
  node->kind = core::NodeKind::kArbiter;
  node->parent = parent;
  node->type.Assign(type);
  node->name.Assign(label);
  node->rank = behaviors[members.front()].rank;
  node->seq = behaviors[members.front()].seq;
  node->vote_min = behaviors[members.front()].desc->vote_min;
  node->vote_max = behaviors[members.front()].desc->vote_max;
  node->controls = 0;
  for (int m : members) {
    const auto& b = behaviors[m];
    node->rank = std::max(node->rank, b.rank);
    node->seq = std::min(node->seq, b.seq);
    node->vote_min = std::min(node->vote_min, b.desc->vote_min);
    node->vote_max = std::max(node->vote_max, b.desc->vote_max);
    node->controls |= MaskOf(*b.desc);
  }
  return true;
}

}  // namespace

std::vector<std::vector<int>> ControlGroups(const std::vector<PlannedBehavior>& behaviors) {
  const int n = static_cast<int>(behaviors.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return ChildBefore(behaviors[a], behaviors[b]); });
  // Union-find over shared controls.
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if ((MaskOf(*behaviors[i].desc) & MaskOf(*behaviors[j].desc)) != 0) {
        parent[find(i)] = find(j);
      }
    }
  }
  std::vector<std::vector<int>> groups;
  std::vector<int> group_of_root(n, -1);
  for (int i : order) {
    const int root = find(i);
    if (group_of_root[root] < 0) {
      group_of_root[root] = static_cast<int>(groups.size());
      groups.emplace_back();
    }
    groups[group_of_root[root]].push_back(i);
  }
  return groups;
}

bool ToCoreParams(const ParamMap& params, const std::string& owner, core::Params* out,
                  std::string* error) {
  out->Clear();
  if (params.size() > static_cast<std::size_t>(core::Params::kCapacity)) {
    *error = owner + " has " + std::to_string(params.size()) + " parameters; at most " +
             std::to_string(core::Params::kCapacity) + " fit";
    return false;
  }
  for (const auto& [name, value] : params) {
    const bool added = name.size() <= core::ShortName::kMaxLength &&
                       name.find('\0') == std::string::npos &&
                       (value.is_text ? value.text.size() <= core::ShortName::kMaxLength &&
                                            value.text.find('\0') == std::string::npos &&
                                            out->AddText(name, value.text)
                                      : out->AddNumber(name, value.number));
    if (!added) {
      *error = owner + " parameter '" + name + "' (or its text) does not fit a 31-byte name";
      return false;
    }
  }
  return true;
}

int MonitorCondition(const std::string& name, const ParamMap& params,
                     core::HierarchyDescription* hierarchy, std::string* error) {
  for (std::size_t i = 0; i < hierarchy->conditions.size(); ++i) {
    if (hierarchy->conditions[i].name == name) return static_cast<int>(i);
  }
  core::ConditionDescription* c = hierarchy->conditions.emplace();
  if (c == nullptr) {
    *error = "more than " + std::to_string(core::kMaxConditions) + " monitored conditions";
    return -1;
  }
  if (!Assign(&c->name, name, "condition", error) ||
      !ToCoreParams(params, "condition " + name, &c->params, error)) {
    hierarchy->conditions.pop();
    return -1;
  }
  return static_cast<int>(hierarchy->conditions.size()) - 1;
}

bool FitsWireTotals(const core::HierarchyDescription& hierarchy, std::string* error) {
  const char* why = core::CheckWireTotals(hierarchy);
  if (why == nullptr) return true;
  *error = why;
  return false;
}

std::string BuildHierarchy(const std::vector<PlannedBehavior>& behaviors,
                           const std::vector<std::string>& extra_conditions,
                           const ParamMap& condition_params, core::HierarchyDescription* hierarchy,
                           std::string* error) {
  hierarchy->nodes.clear();
  hierarchy->conditions.clear();
  hierarchy->data_mask = 0;
  if (behaviors.empty()) return "";
  const auto groups = ControlGroups(behaviors);

  auto add_behavior = [&](int index, int parent) {
    const auto& b = behaviors[index];
    core::NodeDescription* node = hierarchy->nodes.emplace();
    if (node == nullptr) {
      *error = "more than " + std::to_string(core::kMaxNodes) + " nodes";
      return false;
    }
    node->kind = core::NodeKind::kBehavior;
    node->parent = parent;
    if (!Assign(&node->type, b.desc->implementation, "implementation", error) ||
        !Assign(&node->name, b.desc->name, "behavior name", error) ||
        !ToCoreParams(b.params, b.desc->name, &node->params, error)) {
      return false;
    }
    node->rank = b.rank;
    node->seq = b.seq;
    node->vote_min = b.desc->vote_min;
    node->vote_max = b.desc->vote_max;
    node->controls = MaskOf(*b.desc);
    for (const auto& [condition, value] : b.gates) {
      const int c = MonitorCondition(condition, condition_params, hierarchy, error);
      if (c < 0) return false;
      if (!node->gates.push(core::GateTerm{static_cast<std::int16_t>(c), value})) {
        *error =
            b.desc->name + " has more than " + std::to_string(core::kMaxNodeGates) + " gate terms";
        return false;
      }
    }
    for (auto d : b.desc->data) hierarchy->data_mask |= core::Bit(d);
    return true;
  };

  std::string root_type;
  if (groups.size() >= 2) {
    root_type = std::string(kUtilityFusion);
    std::vector<int> all(behaviors.size());
    std::iota(all.begin(), all.end(), 0);
    if (!ArbiterNode(root_type, "root", -1, behaviors, all, hierarchy, error)) return "";
    for (std::size_t g = 0; g < groups.size(); ++g) {
      if (groups[g].size() == 1) {
        if (!add_behavior(groups[g].front(), 0)) return "";
        continue;
      }
      const int arbiter = static_cast<int>(hierarchy->nodes.size());
      if (!ArbiterNode(kHighestActivation, "group-" + std::to_string(g + 1), 0, behaviors,
                       groups[g], hierarchy, error)) {
        return "";
      }
      for (int m : groups[g]) {
        if (!add_behavior(m, arbiter)) return "";
      }
    }
  } else {
    root_type = std::string(kHighestActivation);
    if (!ArbiterNode(root_type, "root", -1, behaviors, groups.front(), hierarchy, error)) return "";
    for (int m : groups.front()) {
      if (!add_behavior(m, 0)) return "";
    }
  }
  for (const auto& c : extra_conditions) {
    if (MonitorCondition(c, condition_params, hierarchy, error) < 0) return "";
  }
  return root_type;
}

}  // namespace dbhg::sequencer

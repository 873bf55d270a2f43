#include "core/hierarchy.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <new>

#include "core/arbiters/arbiters.h"
#include "core/assert.h"
#include "core/composite.h"

namespace dbhg::core {
namespace {

constexpr int kNoParent = -1;

int ChildCount(const HierarchyDescription& desc, int index) {
  int n = 0;
  for (const NodeDescription& node : desc.nodes) {
    if (node.parent == index) ++n;
  }
  return n;
}

const char* NodeLabel(const NodeDescription& node) {
  return node.name.empty() ? node.type.c_str() : node.name.c_str();
}

bool CheckParams(const Params& params, const char* where, int index, const char* label,
                 BuildError* error) {
  for (int p = 0; p < params.size(); ++p) {
    if (!params[p].is_text && !std::isfinite(params[p].value)) {
      return error->Set(RejectReason::kParameter, "%s %d (%s): parameter '%s' is not finite", where,
                        index, label, params[p].name.c_str());
    }
  }
  return true;
}

std::uint64_t MixSeed(std::uint64_t seed, int index) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(index + 1);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

Arbiter* CreateArbiter(ArbiterKind kind, std::uint64_t seed, Arena* arena) {
  void* memory = arena->Allocate(kArbiterBytes, kArbiterAlign);
  return memory == nullptr ? nullptr : ConstructArbiter(kind, seed, memory);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Hierarchy

const Node& Hierarchy::node(int i) const noexcept {
  DBHG_ASSERT(i >= 0 && i < node_count_, "node index out of range");
  return nodes_[static_cast<std::size_t>(i)];
}

const Node::Winners& Hierarchy::winners() const noexcept {
  DBHG_ASSERT(node_count_ > 0, "an empty hierarchy has no winners");
  return nodes_[0].winners();
}

std::uint64_t Hierarchy::out_of_range_votes() const noexcept {
  std::uint64_t n = 0;
  for (int i = 0; i < node_count_; ++i) {
    n += nodes_[static_cast<std::size_t>(i)].out_of_range_votes();
  }
  return n;
}

void Hierarchy::Tick(const State& state, Action* action) noexcept {
  DBHG_ASSERT(node_count_ > 0, "ticking an empty hierarchy");
  conditions_.Evaluate(state);
  // Nodes under a closed gate are not ticked: record them idle first, so every record is of
  // this tick.
  for (int i = 0; i < node_count_; ++i) nodes_[static_cast<std::size_t>(i)].MarkIdle();
  Node& root = nodes_[0];
  root.Tick(state);
  *action = root.action();
}

void Hierarchy::Reset() noexcept {
  conditions_.ResetValues();
  if (node_count_ == 0) return;
  nodes_[0].behavior()->Reset();
  for (int i = 0; i < node_count_; ++i) nodes_[static_cast<std::size_t>(i)].MarkIdle();
}

void Hierarchy::Destroy() noexcept {
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    Node& node = nodes_[i];
    if (node.behavior() != nullptr) node.behavior()->~Behavior();
    if (arbiters_[i] != nullptr) arbiters_[i]->~Arbiter();
    arbiters_[i] = nullptr;
    node.Clear();
  }
  conditions_.Clear();
  node_count_ = 0;
  id_ = 0;
  name_.Assign("");
  data_mask_ = 0;
  arena_->Reset();
}

// ---------------------------------------------------------------------------------------------
// Checks

bool CheckShape(const HierarchyDescription& desc, BuildError* error) noexcept {
  error->Clear();
  const int n = static_cast<int>(desc.nodes.size());
  if (desc.id <= 0) {
    return error->Set(RejectReason::kParameter, "hierarchy_id %lld must be > 0",
                      static_cast<long long>(desc.id));
  }
  if (n == 0) return error->Set(RejectReason::kShape, "no nodes (node 0 must be the root)");
  if ((desc.data_mask & ~kAllData) != 0) {
    return error->Set(RejectReason::kParameter,
                      "data_mask 0x%llx has bits outside the %d data sources",
                      static_cast<unsigned long long>(desc.data_mask), kDataSourceCount);
  }
  // Parents: in range first, then cycles, then pre-order, so each message names its own fault.
  for (int i = 0; i < n; ++i) {
    const int p = desc.nodes[static_cast<std::size_t>(i)].parent;
    if (i == 0 && p != kNoParent) {
      return error->Set(RejectReason::kShape, "node 0 is the root: parent must be -1, not %d", p);
    }
    if (i > 0 && p == kNoParent) {
      return error->Set(RejectReason::kShape, "node %d: a second root", i);
    }
    if (i > 0 && (p < 0 || p >= n)) {
      return error->Set(RejectReason::kShape, "node %d: parent %d out of range 0..%d", i, p, n - 1);
    }
  }
  for (int i = 1; i < n; ++i) {
    int at = i;
    int steps = 0;
    while (at != kNoParent && steps <= n) {
      at = desc.nodes[static_cast<std::size_t>(at)].parent;
      ++steps;
    }
    if (at != kNoParent) return error->Set(RejectReason::kShape, "node %d: parent cycle", i);
  }
  for (int i = 1; i < n; ++i) {
    const int p = desc.nodes[static_cast<std::size_t>(i)].parent;
    if (p >= i) {
      return error->Set(RejectReason::kShape,
                        "node %d: parent %d is not an earlier node (pre-order)", i, p);
    }
  }
  for (int i = 0; i < n; ++i) {
    const NodeDescription& node = desc.nodes[static_cast<std::size_t>(i)];
    const char* label = NodeLabel(node);
    const int children = ChildCount(desc, i);
    if (node.kind == NodeKind::kArbiter && children == 0) {
      return error->Set(RejectReason::kShape, "node %d (%s): an arbiter needs children", i, label);
    }
    if (node.kind == NodeKind::kBehavior && children > 0) {
      return error->Set(RejectReason::kShape, "node %d (%s): a behavior cannot have children", i,
                        label);
    }
    if (node.kind != NodeKind::kArbiter && node.kind != NodeKind::kBehavior) {
      return error->Set(RejectReason::kShape,
                        "node %d: kind %d is neither arbiter (0) nor behavior (1)", i,
                        static_cast<int>(node.kind));
    }
    if (node.type.empty()) return error->Set(RejectReason::kName, "node %d: empty type", i);
    if (!std::isfinite(node.vote_min) || !std::isfinite(node.vote_max) || node.vote_min < 0.0 ||
        node.vote_max < node.vote_min) {
      return error->Set(RejectReason::kParameter,
                        "node %d (%s): vote range must be finite with 0 <= vote_min <= vote_max", i,
                        label);
    }
    if (node.controls < 0 || (node.controls & ~static_cast<int>(kAllControls)) != 0) {
      return error->Set(RejectReason::kParameter, "node %d (%s): controls 0x%x outside 0x%x", i,
                        label, static_cast<unsigned>(node.controls),
                        static_cast<unsigned>(kAllControls));
    }
    if (!CheckParams(node.params, "node", i, label, error)) return false;
    for (const GateTerm& g : node.gates) {
      if (g.condition < 0 || g.condition >= static_cast<int>(desc.conditions.size())) {
        return error->Set(RejectReason::kGate, "node %d (%s): gate names condition %d of %d", i,
                          label, g.condition, static_cast<int>(desc.conditions.size()));
      }
    }
  }
  for (int i = 0; i < static_cast<int>(desc.conditions.size()); ++i) {
    const ConditionDescription& c = desc.conditions[static_cast<std::size_t>(i)];
    if (c.name.empty()) return error->Set(RejectReason::kName, "condition %d: empty name", i);
    if (!CheckParams(c.params, "condition", i, c.name.c_str(), error)) return false;
  }
  return true;
}

bool HierarchyBuilder::Check(const HierarchyDescription& desc, BuildError* error) const noexcept {
  if (!CheckShape(desc, error)) return false;
  for (int i = 0; i < static_cast<int>(desc.nodes.size()); ++i) {
    const NodeDescription& node = desc.nodes[static_cast<std::size_t>(i)];
    if (node.kind == NodeKind::kArbiter) {
      if (!ParseArbiter(node.type.view())) {
        // The known names, from core/arbiter.h's one table.
        char known[96] = "";
        std::size_t used = 0;
        for (const std::string_view name : kArbiterNames) {
          const int n =
              std::snprintf(known + used, sizeof(known) - used, "%s%.*s", used == 0 ? "" : " ",
                            static_cast<int>(name.size()), name.data());
          if (n > 0) used = std::min(sizeof(known) - 1, used + static_cast<std::size_t>(n));
        }
        return error->Set(RejectReason::kUnknownArbiter, "node %d: arbiter '%s' (known: %s)", i,
                          node.type.c_str(), known);
      }
    } else if (registry_->behaviors.Find(node.type.view()) == nullptr) {
      return error->Set(RejectReason::kUnknownBehavior,
                        "node %d (%s): no behavior implementation '%s'", i, node.name.c_str(),
                        node.type.c_str());
    }
  }
  for (int i = 0; i < static_cast<int>(desc.conditions.size()); ++i) {
    const ConditionDescription& c = desc.conditions[static_cast<std::size_t>(i)];
    const PredicateType* predicate = registry_->predicates.Find(c.name.view());
    if (predicate == nullptr) {
      return error->Set(RejectReason::kUnknownPredicate, "condition %d: no predicate for '%s'", i,
                        c.name.c_str());
    }
    PredicateArgs scratch{};
    const char* why = predicate->configure(c.params, &scratch);
    if (why != nullptr) {
      return error->Set(RejectReason::kParameter, "condition %d (%s): %s", i, c.name.c_str(), why);
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Build

bool HierarchyBuilder::Build(const HierarchyDescription& desc, Hierarchy* out,
                             BuildError* error) const noexcept {
  out->Destroy();
  if (!Check(desc, error)) return false;
  if (!BuildChecked(desc, out, error)) {
    out->Destroy();
    return false;
  }
  return true;
}

bool HierarchyBuilder::BuildChecked(const HierarchyDescription& desc, Hierarchy* out,
                                    BuildError* error) const noexcept {
  Arena* arena = out->arena_;
  const int n = static_cast<int>(desc.nodes.size());
  auto full = [&](int i, const char* what) {
    return error->Set(RejectReason::kCapacity,
                      "node %d: arena full placing its %s (%zu of %zu bytes used)", i, what,
                      arena->used(), arena->capacity());
  };

  for (const ConditionDescription& c : desc.conditions) {
    const PredicateType* predicate = registry_->predicates.Find(c.name.view());
    DBHG_ASSERT(predicate != nullptr, "checked: every condition has a predicate");
    if (const char* why = out->conditions_.Add(c.name.view(), *predicate, c.params)) {
      return error->Set(RejectReason::kCapacity, "condition %s: %s", c.name.c_str(), why);
    }
  }
  out->id_ = desc.id;
  out->name_ = desc.name;
  out->data_mask_ = desc.data_mask;
  out->node_count_ = n;

  // Pre-order means a parent exists before its children: create in order, attach as we go.
  for (int i = 0; i < n; ++i) {
    const NodeDescription& d = desc.nodes[static_cast<std::size_t>(i)];
    Node& node = out->nodes_[static_cast<std::size_t>(i)];
    Node::Config config;
    config.index = i;
    config.kind = d.kind;
    config.rank = d.rank;
    config.controls = static_cast<ControlMask>(d.controls);
    config.vote_min = d.vote_min;
    config.vote_max = d.vote_max;
    if (d.kind == NodeKind::kArbiter) {
      const auto children = static_cast<std::size_t>(ChildCount(desc, i));
      Arbiter* arbiter = CreateArbiter(*ParseArbiter(d.type.view()), MixSeed(desc.seed, i), arena);
      if (arbiter == nullptr) return full(i, "arbiter");
      out->arbiters_[static_cast<std::size_t>(i)] = arbiter;
      Node** child_storage = arena->CreateArray<Node*>(children);
      auto* candidate_storage = arena->CreateArray<Candidate>(children);
      auto* child_vector = child_storage == nullptr
                               ? nullptr
                               : arena->Create<FixedVectorRef<Node*>>(child_storage, children);
      auto* candidate_vector =
          candidate_storage == nullptr
              ? nullptr
              : arena->Create<FixedVectorRef<Candidate>>(candidate_storage, children);
      if (child_vector == nullptr || candidate_vector == nullptr) return full(i, "children");
      // FixedVectorRef is trivially destructible in effect (no owned resources); the arena drops
      // it.
      auto* composite = arena->Create<CompositeBehavior>(arbiter, child_vector, candidate_vector);
      if (composite == nullptr) return full(i, "composite");
      node.Configure(config, composite, composite);
    } else {
      const BehaviorType* type = registry_->behaviors.Find(d.type.view());
      DBHG_ASSERT(type != nullptr && type->create != nullptr, "checked: the implementation exists");
      void* memory = arena->Allocate(type->size, type->align);
      if (memory == nullptr) return full(i, "behavior");
      Behavior* behavior = type->create(memory);
      DBHG_ASSERT(behavior != nullptr, "a behavior factory returned null");
      node.Configure(config, behavior, nullptr);
      const ConfigureResult configured = behavior->Configure(d.params);
      if (!configured.ok()) {
        return error->Set(RejectReason::kParameter, "node %d (%s): %s%s", i, d.name.c_str(),
                          configured.status == ConfigureStatus::kMissingParameter ? "missing " : "",
                          configured.detail == nullptr ? "parameter refused" : configured.detail);
      }
    }
    node.SetConditions(&out->conditions_);
    for (const GateTerm& g : d.gates) {
      if (!node.AddGate(g)) {
        return error->Set(RejectReason::kCapacity, "node %d: more than %d gate terms", i,
                          kMaxNodeGates);
      }
    }
    if (i > 0) {
      Node& parent = out->nodes_[static_cast<std::size_t>(d.parent)];
      DBHG_ASSERT(parent.composite() != nullptr, "checked: a parent is an arbiter");
      if (!parent.composite()->AddChild(&node)) {
        return error->Set(RejectReason::kCapacity, "node %d: parent %d has no room", i, d.parent);
      }
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Runner

HierarchyRunner::HierarchyRunner(const Registry* registry) noexcept : builder_(registry) {}

const Hierarchy* HierarchyRunner::staged() noexcept {
  return (pending_ == Pending::kSwap && staged_ >= 0) ? slots_[staged_].hierarchy() : nullptr;
}

std::int64_t HierarchyRunner::active_id() noexcept {
  const Hierarchy* h = active();
  return h == nullptr ? 0 : h->id();
}

bool HierarchyRunner::Seen(std::int64_t id) const noexcept {
  for (int i = 0; i < seen_count_; ++i) {
    if (seen_ids_[static_cast<std::size_t>(i)] == id) return true;
  }
  return false;
}

void HierarchyRunner::Remember(std::int64_t id) noexcept {
  seen_ids_[static_cast<std::size_t>(seen_next_)] = id;
  seen_next_ = (seen_next_ + 1) % kIdHistory;
  if (seen_count_ < kIdHistory) ++seen_count_;
}

HierarchyRunner::StageStatus HierarchyRunner::Stage(const HierarchyDescription& desc,
                                                    BuildError* error,
                                                    std::int64_t due_frame) noexcept {
  error->Clear();
  if (desc.id > 0 && desc.id == active_id() && pending_ != Pending::kClear) {
    return StageStatus::kIgnored;
  }
  const Hierarchy* waiting = staged();
  if (waiting != nullptr && desc.id == waiting->id()) return StageStatus::kIgnored;
  if (desc.id > 0 && Seen(desc.id)) {
    error->Set(RejectReason::kDuplicateId, "hierarchy_id %lld was already used",
               static_cast<long long>(desc.id));
    return StageStatus::kRejected;
  }
  // Check first: a message refused by the check leaves a staged hierarchy in place. A build
  // that fails later (arena full, a behavior refusing its parameters) empties the inactive
  // slot, dropping what was staged there, while the active hierarchy runs on.
  if (!builder_.Check(desc, error)) return StageStatus::kRejected;
  const int target = active_ == 0 ? 1 : 0;
  if (!builder_.Build(desc, slots_[target].hierarchy(), error)) {
    if (staged_ == target && pending_ == Pending::kSwap) pending_ = Pending::kNone;
    return StageStatus::kRejected;
  }
  staged_ = target;
  pending_ = Pending::kSwap;
  due_frame_ = due_frame;
  return StageStatus::kStaged;
}

void HierarchyRunner::StageClear(std::int64_t due_frame) noexcept {
  pending_ = Pending::kClear;
  due_frame_ = due_frame;
}

bool HierarchyRunner::BeginTick(std::int64_t frame) noexcept {
  if (pending_ != Pending::kNone && frame < due_frame_) return false;  // not its frame yet
  switch (pending_) {
    case Pending::kNone:
      return false;
    case Pending::kClear:
      pending_ = Pending::kNone;
      if (active_ < 0) return false;
      active_ = -1;
      ++swaps_;
      return true;
    case Pending::kSwap:
      pending_ = Pending::kNone;
      active_ = staged_;
      staged_ = -1;
      slots_[active_].hierarchy()->Reset();
      Remember(slots_[active_].hierarchy()->id());
      ++swaps_;
      return true;
  }
  return false;
}

}  // namespace dbhg::core

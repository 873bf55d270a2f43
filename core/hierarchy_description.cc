#include "core/hierarchy_description.h"

#include <array>
#include <cstring>

namespace dbhg::core {

bool SameParam(const Param& a, const Param& b) noexcept {
  if (a.name.view() != b.name.view() || a.is_text != b.is_text) return false;
  if (a.is_text) return a.text.view() == b.text.view();
  // The same bits: a NaN equals itself and 0.0 differs from -0.0, as the wire's copy would.
  // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison)
  return std::memcmp(&a.value, &b.value, sizeof(double)) == 0;
}

WireTotals CountWireTotals(const HierarchyDescription& desc) noexcept {
  WireTotals t;
  std::array<const Param*, kMaxDistinctParams> seen{};
  auto count = [&](const Params& params) {
    t.param_refs += params.size();
    for (int i = 0; i < params.size(); ++i) {
      bool known = false;
      const int n = t.distinct_params < kMaxDistinctParams ? t.distinct_params : kMaxDistinctParams;
      for (int k = 0; k < n && !known; ++k) {
        known = SameParam(*seen[static_cast<std::size_t>(k)], params[i]);
      }
      if (known) continue;
      if (t.distinct_params < kMaxDistinctParams) {
        seen[static_cast<std::size_t>(t.distinct_params)] = &params[i];
      }
      ++t.distinct_params;  // past the table: counted, no longer remembered
    }
  };
  for (const NodeDescription& n : desc.nodes) {
    count(n.params);
    t.gates += static_cast<int>(n.gates.size());
  }
  for (const ConditionDescription& c : desc.conditions) count(c.params);
  return t;
}

const char* CheckWireTotals(const HierarchyDescription& desc) noexcept {
  const WireTotals t = CountWireTotals(desc);
  if (t.distinct_params > kMaxDistinctParams) {
    return "more than 128 distinct parameters (ubf_hierarchy_t.MAX_PARAMS)";
  }
  if (t.param_refs > kMaxParamRefs) {
    return "more than 2048 parameter references (ubf_hierarchy_t.MAX_PARAM_REFS)";
  }
  if (t.gates > kMaxGates) return "more than 6144 gate terms (ubf_hierarchy_t.MAX_GATES)";
  return nullptr;
}

}  // namespace dbhg::core

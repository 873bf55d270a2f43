#pragma once

// Hierarchies as the stack runs them, for tests and benchmarks: the sequencer's planner plans an
// OP of a plan file against behavior libraries (behaviors/lib.yaml, vfh.yaml), and the plan
// travels as it does live (the sequencer's EncodeDispatch, the controller's DecodeHierarchy), so
// what a test runs is what the controller would receive. Only tests link this; the controller
// process never plans (a layering check in the top-level CMakeLists.txt).

#include <cstdint>
#include <string>
#include <vector>

#include "core/hierarchy_description.h"
#include "core/vocabulary.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "sequencer/model.h"

namespace dbhg::test {

struct PlannedHierarchy {
  sequencer::PlanResult plan;              ///< what the planner said (composite, behaviors)
  core::HierarchyDescription description;  ///< decoded from the UBF_HIERARCHY bytes
  std::vector<std::uint8_t> bytes;         ///< the UBF_HIERARCHY datagram
  bus::HierarchyEnvelope envelope;
};

/// Plans OP `op_name` of `op_file` with `libraries` in the offline context (every data source
/// but `without`), as dbhg_plan does, and encodes it as hierarchy `id`. Throws
/// std::runtime_error with the planner's explanation when the OP does not plan or validate.
PlannedHierarchy PlanHierarchy(const std::vector<std::string>& libraries,
                               const std::string& op_file, const std::string& op_name,
                               std::int64_t id, const std::vector<core::DataSource>& without = {});

/// The shipped libraries and plans (compile definitions of the helper's target).
std::string ShippedLibrary();                      ///< behaviors/lib.yaml
std::string ShippedVfhLibrary();                   ///< behaviors/vfh.yaml
std::string ShippedPlan(const std::string& name);  ///< tools/plans/<name>

}  // namespace dbhg::test

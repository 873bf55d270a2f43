#include "test/common/planned_hierarchy.h"

#include <stdexcept>

#include "sequencer/hierarchy_msg.h"
#include "sequencer/library_loader.h"
#include "sequencer/planner.h"

namespace dbhg::test {

PlannedHierarchy PlanHierarchy(const std::vector<std::string>& libraries,
                               const std::string& op_file, const std::string& op_name,
                               std::int64_t id, const std::vector<core::DataSource>& without) {
  const sequencer::Library library = sequencer::LoadLibrary(libraries);
  const std::vector<sequencer::Op> ops = sequencer::LoadOps(op_file);
  const sequencer::Op* op = nullptr;
  for (const auto& o : ops) {
    if (o.name == op_name) op = &o;
  }
  if (op == nullptr) throw std::runtime_error(op_file + " has no OP named " + op_name);
  PlannedHierarchy p;
  p.plan = sequencer::PlanOp(library, *op, sequencer::OfflineContext(*op, without));
  if (p.plan.status != sequencer::PlanStatus::kOk || !p.plan.validation.passed) {
    throw std::runtime_error(op_name + " did not plan: " + sequencer::PlanResultToJson(p.plan));
  }
  sequencer::HierarchyDispatch dispatch;
  dispatch.hierarchy_id = id;
  dispatch.name = op_name;
  dispatch.hierarchy = p.plan.hierarchy;
  std::string error;
  if (!sequencer::EncodeDispatch(dispatch, 0, 1, &p.bytes, &error)) {
    throw std::runtime_error(op_name + " does not fit UBF_HIERARCHY: " + error);
  }
  core::BuildError build_error;
  if (bus::DecodeHierarchy(p.bytes.data(), p.bytes.size(), &p.envelope, &p.description,
                           &build_error) != bus::DecodeStatus::kOk) {
    throw std::runtime_error(
        op_name + ": the controller's decoder refuses it: " + build_error.detail.c_str());
  }
  return p;
}

std::string ShippedLibrary() { return std::string(DBHG_BEHAVIORS_DIR) + "/lib.yaml"; }
std::string ShippedVfhLibrary() { return std::string(DBHG_BEHAVIORS_DIR) + "/vfh.yaml"; }
std::string ShippedPlan(const std::string& name) {
  return std::string(DBHG_PLANS_DIR) + "/" + name;
}

}  // namespace dbhg::test

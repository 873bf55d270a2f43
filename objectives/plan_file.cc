#include "objectives/plan_file.h"

#include "objectives/yaml_reader.h"

namespace dbhg::objectives {
namespace {

Op ReadOp(const Reader& reader, const YAML::Node& node, const std::string& field) {
  reader.CheckMap(node, field, {"name", "tasks", "state", "policy", "allowed"}, {"name", "tasks"});
  Op op;
  op.name = reader.Name(node["name"], field + ".name");
  const YAML::Node tasks = node["tasks"];
  if (!tasks.IsSequence() || tasks.size() == 0) {
    reader.Fail(tasks, field + ".tasks", "expected a non-empty list of tasks");
  }
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const std::string task_field = field + ".tasks[" + std::to_string(i) + "]";
    const YAML::Node t = tasks[i];
    reader.CheckMap(t, task_field, {"goal", "seq", "rank", "maintain", "params"}, {"goal"});
    Task task;
    task.goal = reader.Name(t["goal"], task_field + ".goal");
    if (t["seq"]) task.seq = reader.Integer(t["seq"], task_field + ".seq", 1);
    if (t["rank"]) task.rank = reader.Integer(t["rank"], task_field + ".rank", 0);
    if (t["maintain"]) task.maintain = reader.Bool(t["maintain"], task_field + ".maintain");
    task.params = reader.Params(t["params"], task_field + ".params");
    for (const auto& other : op.tasks) {
      if (other.goal == task.goal) {
        reader.Fail(t["goal"], task_field + ".goal",
                    "goal '" + task.goal + "' appears twice in one OP; valid: one task per goal");
      }
    }
    op.tasks.push_back(std::move(task));
  }
  for (const auto& c : reader.NameList(node["state"], field + ".state")) op.state.insert(c);
  if (node["policy"]) {
    const std::string policy = reader.Name(node["policy"], field + ".policy");
    const auto parsed = ParsePolicy(policy);
    if (!parsed) {
      reader.Fail(node["policy"], field + ".policy",
                  "'" + policy + "' is not a policy; valid: none, strict, lenient");
    }
    op.policy = *parsed;
  }
  if (node["allowed"]) {
    const auto data = reader.DataList(node["allowed"], field + ".allowed");
    op.allowed = std::set<core::DataSource>(data.begin(), data.end());
  }
  return op;
}

}  // namespace

std::vector<Op> LoadOpsFromString(const std::string& yaml_text, const std::string& file_label) {
  return ReadOps(ParseYaml(yaml_text, file_label), file_label);
}

std::vector<Op> ReadOps(const YAML::Node& root, const std::string& file_label) {
  const Reader reader(file_label);
  if (!root.IsDefined() || !root.IsMap() || !root["ops"]) {
    throw LoadError(SourceMark{file_label, 1, 1}, "ops",
                    "missing key 'ops'; valid: a map with key 'ops' holding a list of OPs");
  }
  const YAML::Node list = root["ops"];
  if (!list.IsSequence() || list.size() == 0) {
    reader.Fail(list, "ops", "expected a non-empty list of OPs");
  }
  std::vector<Op> ops;
  for (std::size_t i = 0; i < list.size(); ++i) {
    ops.push_back(ReadOp(reader, list[i], "ops[" + std::to_string(i) + "]"));
  }
  return ops;
}

std::vector<Op> LoadOps(const std::string& path) { return LoadOpsFromString(ReadFile(path), path); }

}  // namespace dbhg::objectives

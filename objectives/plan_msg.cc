#include "objectives/plan_msg.h"

namespace dbhg::objectives {

bool FromMessage(const dbhg::op_t& m, Op* op, OpCommand* command, std::string* error) {
  *op = Op{};
  op->op_id = m.op_id;
  op->name = m.name;
  if (m.command != dbhg::op_t::COMMAND_ENQUEUE && m.command != dbhg::op_t::COMMAND_RESET) {
    *error = "command " + std::to_string(m.command) + " unknown; valid: 0 (enqueue), 1 (reset)";
    return false;
  }
  *command = static_cast<OpCommand>(m.command);
  if (m.policy < dbhg::op_t::POLICY_NONE || m.policy > dbhg::op_t::POLICY_LENIENT) {
    *error = "policy " + std::to_string(m.policy) + " unknown; valid: 0 none, 1 strict, 2 lenient";
    return false;
  }
  op->policy = static_cast<PowerPolicy>(m.policy);
  if (!m.allowed_data.empty()) {
    std::set<core::DataSource> allowed;
    for (const auto& name : m.allowed_data) {
      const auto data = core::ParseDataSource(name);
      if (!data) {
        *error = "allowed_data '" + name + "' unknown; valid: " + core::DataSourceNameList();
        return false;
      }
      allowed.insert(*data);
    }
    op->allowed = allowed;
  }
  if (m.tasks.empty() && *command == OpCommand::kEnqueue) {
    *error = "an enqueued OP needs at least one task";
    return false;
  }
  if (op->name.empty() && !m.tasks.empty()) {
    *error = "the OP has no name";
    return false;
  }
  for (const auto& t : m.tasks) {
    if (t.goal.empty()) {
      *error = "a task of OP '" + op->name + "' has an empty goal";
      return false;
    }
    Task task;
    task.goal = t.goal;
    task.seq = t.seq;
    task.rank = t.rank;
    task.maintain = t.maintain;
    for (const auto& p : t.params) {
      if (p.name.empty()) {
        *error = "task " + t.goal + " has a parameter without a name";
        return false;
      }
      ParamValue value;
      value.is_text = p.is_text;
      value.number = p.is_text ? 0.0 : p.value;
      value.text = p.is_text ? p.text : "";
      task.params[p.name] = value;
    }
    op->tasks.push_back(std::move(task));
  }
  for (const auto& s : m.state) op->state.insert(s);
  return true;
}

void ToMessage(const Op& op, OpCommand command, std::int64_t utime, std::int64_t seq,
               dbhg::op_t* m) {
  *m = dbhg::op_t{};
  m->header.utime = utime;
  m->header.seq = seq;
  m->header.frame = 0;
  m->op_id = op.op_id;
  m->name = op.tasks.empty() ? "clear" : op.name;
  m->command = static_cast<std::int8_t>(command);
  m->policy = static_cast<std::int8_t>(op.policy);
  if (op.allowed) {
    for (auto d : *op.allowed) m->allowed_data.emplace_back(core::Name(d));
  }
  m->allowed_count = static_cast<std::int16_t>(m->allowed_data.size());
  for (const auto& t : op.tasks) {
    dbhg::op_task_t task;
    task.goal = t.goal;
    task.seq = t.seq;
    task.rank = t.rank;
    task.maintain = t.maintain;
    for (const auto& [name, value] : t.params) {
      dbhg::op_param_t param;
      param.name = name;
      param.is_text = value.is_text;
      param.value = value.number;
      param.text = value.text;
      task.params.push_back(param);
    }
    task.param_count = static_cast<std::int16_t>(task.params.size());
    m->tasks.push_back(std::move(task));
  }
  m->task_count = static_cast<std::int16_t>(m->tasks.size());
  m->state.assign(op.state.begin(), op.state.end());
  m->state_count = static_cast<std::int16_t>(m->state.size());
}

std::optional<ItemStatus> ItemStatusFromWire(std::int8_t value) noexcept {
  if (value < dbhg::dbhg_item_t::QUEUED || value > dbhg::dbhg_item_t::CANCELLED) {
    return std::nullopt;
  }
  return static_cast<ItemStatus>(value);
}

std::optional<ExecState> ExecStateFromWire(std::int8_t value) noexcept {
  if (value < dbhg::dbhg_status_t::EXEC_IDLE || value > dbhg::dbhg_status_t::EXEC_ALL_STOP) {
    return std::nullopt;
  }
  return static_cast<ExecState>(value);
}

}  // namespace dbhg::objectives

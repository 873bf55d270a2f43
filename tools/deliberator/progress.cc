#include "tools/deliberator/progress.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

namespace dbhg::deliberator {
namespace {

std::optional<long long> Integer(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (*end != '\0' || errno != 0) return std::nullopt;
  return v;
}

}  // namespace

std::string FormatProgress(const Progress& p) {
  std::ostringstream out;
  out << "target=" << p.target << "\n"
      << "op_index=" << p.op_index << "\n"
      << "targets_completed=" << p.targets_completed << "\n"
      << "failures_at_target=" << p.failures_at_target << "\n"
      << "op_id=" << p.op_id << "\n"
      << "command=" << (p.command == OpMessage::Command::kReset ? "reset" : "enqueue") << "\n"
      << "option=" << p.option.name << "\n"
      << "policy=" << PolicyName(p.option.policy) << "\n"
      << "allowed=" << JoinData(p.option.allowed) << "\n"
      << "start_time_us=" << p.start_time_us << "\n"
      << "sent_time_us=" << p.sent_time_us << "\n"
      << "timeout_from_us=" << p.timeout_from_us << "\n";
  return out.str();
}

std::optional<Progress> ParseProgress(const std::string& text, std::string* error) {
  std::map<std::string, std::string> kv;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) {
      *error = "line without '=': '" + line + "'";
      return std::nullopt;
    }
    kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  Progress p;
  const std::pair<const char*, int*> ints[] = {{"target", &p.target},
                                               {"op_index", &p.op_index},
                                               {"targets_completed", &p.targets_completed},
                                               {"failures_at_target", &p.failures_at_target}};
  for (const auto& [key, field] : ints) {
    const auto v = Integer(kv[key]);
    if (!v || *v < 0 || *v > 1000000) {
      *error = std::string(key) + ": expected a count, got '" + kv[key] + "'";
      return std::nullopt;
    }
    *field = static_cast<int>(*v);
  }
  const auto op_id = Integer(kv["op_id"]);
  if (!op_id || *op_id < 0) {
    *error = "op_id: expected a non-negative integer, got '" + kv["op_id"] + "'";
    return std::nullopt;
  }
  p.op_id = *op_id;
  if (kv["command"] != "reset" && kv["command"] != "enqueue") {
    *error = "command: expected reset or enqueue, got '" + kv["command"] + "'";
    return std::nullopt;
  }
  p.command = kv["command"] == "reset" ? OpMessage::Command::kReset : OpMessage::Command::kEnqueue;
  p.option.name = kv["option"];
  bool policy_ok = false;
  for (auto policy : {PowerPolicy::kNone, PowerPolicy::kStrict, PowerPolicy::kLenient}) {
    if (kv["policy"] == PolicyName(policy)) {
      p.option.policy = policy;
      policy_ok = true;
    }
  }
  if (!policy_ok) {
    *error = "policy: expected none, strict or lenient, got '" + kv["policy"] + "'";
    return std::nullopt;
  }
  std::istringstream names(kv["allowed"]);
  std::string name;
  while (std::getline(names, name, ',')) {
    const auto d = core::ParseDataSource(name);
    if (!d) {
      *error = "allowed: unknown data source '" + name + "'";
      return std::nullopt;
    }
    p.option.allowed.push_back(*d);
  }
  // Sim times, absent from the files of before 18 Dec 2026 (then -1: unknown).
  const std::pair<const char*, std::int64_t*> times[] = {{"start_time_us", &p.start_time_us},
                                                         {"sent_time_us", &p.sent_time_us},
                                                         {"timeout_from_us", &p.timeout_from_us}};
  for (const auto& [key, field] : times) {
    const auto it = kv.find(key);
    if (it == kv.end()) continue;
    const auto v = Integer(it->second);
    if (!v || *v < -1) {
      *error = std::string(key) + ": expected a time in us or -1, got '" + it->second + "'";
      return std::nullopt;
    }
    *field = *v;
  }
  return p;
}

bool WriteProgressFile(const std::string& path, const Progress& progress) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << FormatProgress(progress);
    out.flush();
    if (!out) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

std::optional<Progress> ReadProgressFile(const std::string& path, std::string* error) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  auto p = ParseProgress(text.str(), error);
  if (!p) *error = path + ": " + *error;
  return p;
}

}  // namespace dbhg::deliberator

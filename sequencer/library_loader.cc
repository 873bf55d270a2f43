#include "sequencer/library_loader.h"

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "objectives/yaml_reader.h"
#include "sequencer/json_writer.h"

namespace dbhg::sequencer {
namespace {

using objectives::FormatMark;
using objectives::Join;
using objectives::MarkOf;
using objectives::ParseYaml;
using objectives::Reader;
using objectives::ReadFile;

BehaviorDesc ReadBehavior(const Reader& reader, const YAML::Node& node, const std::string& field) {
  reader.CheckMap(
      node, field,
      {"name", "implementation", "params", "initial", "post", "data", "goals", "controls", "vote"},
      {"name", "implementation", "initial", "post", "data", "goals", "controls", "vote"});
  BehaviorDesc b;
  b.mark = MarkOf(reader.file(), node);
  b.name = reader.Name(node["name"], field + ".name");
  b.implementation = reader.Name(node["implementation"], field + ".implementation");
  b.params = reader.Params(node["params"], field + ".params");

  const YAML::Node initial = node["initial"];
  if (!initial.IsNull()) {
    reader.CheckMap(initial, field + ".initial", {"active", "passive"}, {});
    b.initial_active = reader.NameList(initial["active"], field + ".initial.active");
    b.initial_passive = reader.NameList(initial["passive"], field + ".initial.passive");
  }
  for (std::size_t i = 0; i < b.initial_passive.size(); ++i) {
    const auto& c = b.initial_passive[i];
    if (std::find(b.initial_active.begin(), b.initial_active.end(), c) != b.initial_active.end()) {
      reader.Fail(initial["passive"][i], field + ".initial.passive[" + std::to_string(i) + "]",
                  "'" + c + "' is both active and passive; valid: one of the two");
    }
  }

  const YAML::Node post = node["post"];
  if (!post.IsNull()) {
    reader.CheckMap(post, field + ".post", {"add", "delete"}, {});
    b.adds = reader.NameList(post["add"], field + ".post.add");
    b.deletes = reader.NameList(post["delete"], field + ".post.delete");
  }
  for (std::size_t i = 0; i < b.deletes.size(); ++i) {
    if (std::find(b.adds.begin(), b.adds.end(), b.deletes[i]) != b.adds.end()) {
      reader.Fail(post["delete"][i], field + ".post.delete[" + std::to_string(i) + "]",
                  "'" + b.deletes[i] + "' is both added and deleted; valid: one of the two");
    }
  }

  b.data = reader.DataList(node["data"], field + ".data");
  b.goals = reader.NameList(node["goals"], field + ".goals");
  if (b.goals.empty()) {
    reader.Fail(node["goals"], field + ".goals",
                "a behavior must achieve at least one goal; valid: a non-empty list such as "
                "[AVOID_OBSTACLE_TARGET]");
  }
  b.controls = reader.ControlList(node["controls"], field + ".controls");

  const YAML::Node vote = node["vote"];
  reader.CheckMap(vote, field + ".vote", {"min", "max"}, {"min", "max"});
  b.vote_min = reader.Number(vote["min"], field + ".vote.min");
  b.vote_max = reader.Number(vote["max"], field + ".vote.max");
  if (b.vote_min < 0.0 || b.vote_max < b.vote_min) {
    reader.Fail(vote, field + ".vote",
                "min " + json::NumberText(b.vote_min) + ", max " + json::NumberText(b.vote_max) +
                    " is not a vote range; valid: 0 <= min <= max");
  }
  return b;
}

void ReadLibraryInto(const std::string& text, const std::string& file, Library* library,
                     std::map<std::string, SourceMark>* seen) {
  const Reader reader(file);
  const YAML::Node root = ParseYaml(text, file);
  if (!root.IsDefined() || root.IsNull()) {
    throw LoadError(SourceMark{file, 1, 1}, "behaviors",
                    "the file is empty; valid: a map with key 'behaviors'");
  }
  reader.CheckMap(root, "(top level)", {"behaviors"}, {"behaviors"});
  const YAML::Node list = root["behaviors"];
  if (!list.IsSequence()) reader.Fail(list, "behaviors", "expected a list of behaviors");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string field = "behaviors[" + std::to_string(i) + "]";
    BehaviorDesc b = ReadBehavior(reader, list[i], field);
    const auto previous = seen->find(b.name);
    if (previous != seen->end()) {
      reader.Fail(list[i]["name"], field + ".name",
                  "duplicate behavior name '" + b.name + "' (first defined at " +
                      FormatMark(previous->second) + "); valid: a name not used before");
    }
    seen->emplace(b.name, b.mark);
    library->behaviors.push_back(std::move(b));
  }
}

template <typename T>
std::vector<std::string> Names(const std::vector<T>& items) {
  std::vector<std::string> out;
  for (const auto& item : items) out.emplace_back(core::Name(item));
  return out;
}

}  // namespace

std::vector<std::string> LibraryWarnings(const Library& library) {
  std::vector<std::string> warnings;
  std::set<std::string> addable;
  for (const auto& b : library.behaviors) addable.insert(b.adds.begin(), b.adds.end());
  for (const auto& b : library.behaviors) {
    for (const auto& c : b.initial_active) {
      if (addable.count(c) == 0) {
        warnings.push_back(FormatMark(b.mark) + ": behaviors '" + b.name +
                           "': active initial condition '" + c +
                           "' is added by no behavior: it can only come from the initial state");
      }
    }
  }
  // A task is complete when the adds common to all its achievers hold (DESIGN.md section 12).
  std::map<std::string, std::vector<const BehaviorDesc*>> achievers;
  for (const auto& b : library.behaviors) {
    for (const auto& g : b.goals) achievers[g].push_back(&b);
  }
  for (const auto& [goal, list] : achievers) {
    std::set<std::string> common(list.front()->adds.begin(), list.front()->adds.end());
    for (const auto* b : list) {
      std::set<std::string> next;
      for (const auto& c : b->adds) {
        if (common.count(c) != 0) next.insert(c);
      }
      common = std::move(next);
    }
    if (common.empty()) {
      std::vector<std::string> names;
      for (const auto* b : list) names.push_back(b->name);
      std::sort(names.begin(), names.end());
      warnings.push_back("goal '" + goal + "': its achievers (" + Join(names) +
                         ") share no add, so a task for it has no completion condition");
    }
  }
  return warnings;
}

Library LoadLibrary(const std::vector<std::string>& paths) {
  if (paths.empty()) {
    throw LoadError(SourceMark{"(command line)", 0, 0}, "--behaviors",
                    "no library file given; valid: one or more YAML library files");
  }
  Library library;
  std::map<std::string, SourceMark> seen;
  for (const auto& path : paths) ReadLibraryInto(ReadFile(path), path, &library, &seen);
  library.warnings = LibraryWarnings(library);
  return library;
}

Library LoadLibraryFromString(const std::string& yaml_text, const std::string& file_label) {
  Library library;
  std::map<std::string, SourceMark> seen;
  ReadLibraryInto(yaml_text, file_label, &library, &seen);
  library.warnings = LibraryWarnings(library);
  return library;
}

std::string LibraryToJson(const Library& library) {
  json::Json behaviors = json::Json::array();
  for (const auto& b : library.behaviors) {
    behaviors.push_back(
        {{"name", b.name},
         {"implementation", b.implementation},
         {"params", json::Params(b.params)},
         {"initial",
          {{"active", json::StringArray(b.initial_active)},
           {"passive", json::StringArray(b.initial_passive)}}},
         {"post", {{"add", json::StringArray(b.adds)}, {"delete", json::StringArray(b.deletes)}}},
         {"data", json::StringArray(Names(b.data))},
         {"goals", json::StringArray(b.goals)},
         {"controls", json::StringArray(Names(b.controls))},
         {"vote", {{"min", json::Number(b.vote_min)}, {"max", json::Number(b.vote_max)}}},
         {"source", FormatMark(b.mark)}});
  }
  return json::Dump(
      {{"behaviors", std::move(behaviors)}, {"warnings", json::StringArray(library.warnings)}});
}

}  // namespace dbhg::sequencer

#pragma once

// Reading the project's YAML files (behavior libraries, objectives plans, event scripts) with a
// field path and a mark for every error: "FILE:LINE:COLUMN: FIELD: problem; valid: ...".

#include <algorithm>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "common/yaml_reader.h"
#include "core/vocabulary.h"
#include "objectives/plan.h"
#include "objectives/source_mark.h"

namespace dbhg::objectives {

using yaml::Join;
using yaml::MarkOf;

template <typename Array>
std::string JoinNames(const Array& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += ", ";
    out += std::string(names[i]);
  }
  return out;
}

// The values of the plan format and the behavior library on top of the common reader: names
// that travel in 32-byte fields, parameters, data sources and controls.
class Reader : public yaml::Reader {
 public:
  using yaml::Reader::Integer;
  explicit Reader(std::string file) : yaml::Reader(std::move(file)) {}

  std::string Name(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar() || node.Scalar().empty()) Fail(node, field, "expected a non-empty name");
    const std::string& text = node.Scalar();
    if (static_cast<int>(text.size()) > core::kMaxNameLength) {
      Fail(node, field,
           "'" + text + "' is " + std::to_string(text.size()) +
               " bytes; names travel in 32-byte "
               "fields, so at most " +
               std::to_string(core::kMaxNameLength) + " bytes are valid");
    }
    for (char c : text) {
      if (static_cast<unsigned char>(c) < 0x21 || static_cast<unsigned char>(c) > 0x7e) {
        Fail(node, field,
             "'" + text +
                 "' contains a space or a non-ASCII character; valid: "
                 "printable ASCII without spaces");
      }
    }
    return text;
  }

  std::vector<std::string> NameList(const YAML::Node& node, const std::string& field) const {
    std::vector<std::string> out;
    if (!node || node.IsNull()) return out;
    if (!node.IsSequence()) Fail(node, field, "expected a list of names, e.g. [a, b]");
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string item_field = field + "[" + std::to_string(i) + "]";
      std::string name = Name(node[i], item_field);
      if (std::find(out.begin(), out.end(), name) != out.end()) {
        Fail(node[i], item_field, "'" + name + "' is listed twice");
      }
      out.push_back(std::move(name));
    }
    return out;
  }

  ParamMap Params(const YAML::Node& node, const std::string& field) const {
    ParamMap out;
    if (!node || node.IsNull()) return out;
    if (!node.IsMap()) Fail(node, field, "expected a map of name: value");
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string name = Name(it->first, field);
      const std::string item_field = field + "." + name;
      if (out.count(name) != 0) Fail(it->first, item_field, "parameter given twice");
      if (!it->second.IsScalar()) {
        Fail(it->second, item_field, "expected a number or a symbol");
      }
      ParamValue value;
      try {
        value.number = it->second.as<double>();
      } catch (const YAML::Exception&) {
        value.is_text = true;
        value.text = Name(it->second, item_field);
      }
      out.emplace(name, std::move(value));
    }
    return out;
  }

  std::vector<core::DataSource> DataList(const YAML::Node& node, const std::string& field) const {
    std::vector<core::DataSource> out;
    const auto names = NameList(node, field);
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto data = core::ParseDataSource(names[i]);
      if (!data) {
        Fail(
            node[i], field + "[" + std::to_string(i) + "]",
            "'" + names[i] + "' is not a data source; valid: " + JoinNames(core::kDataSourceNames));
      }
      out.push_back(*data);
    }
    return out;
  }

  std::vector<core::Control> ControlList(const YAML::Node& node, const std::string& field) const {
    std::vector<core::Control> out;
    const auto names = NameList(node, field);
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto control = core::ParseControl(names[i]);
      if (!control) {
        Fail(node[i], field + "[" + std::to_string(i) + "]",
             "'" + names[i] + "' is not a control; valid: " + JoinNames(core::kControlNames));
      }
      out.push_back(*control);
    }
    return out;
  }

  /// An integer >= min_value.
  int Integer(const YAML::Node& node, const std::string& field, int min_value) const {
    const long value =
        Integer(node, field, std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
    if (value < min_value) {
      Fail(node, field,
           std::to_string(value) +
               " is out of range; valid: integers >= " + std::to_string(min_value));
    }
    return static_cast<int>(value);
  }
};

using yaml::ReadFile;
/// The document in `text`; a syntax error is a LoadError at its mark.
inline YAML::Node ParseYaml(const std::string& text, const std::string& file) {
  return yaml::Parse(text, file);
}

}  // namespace dbhg::objectives

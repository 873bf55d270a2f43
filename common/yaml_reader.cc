#include "common/yaml_reader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace dbhg::yaml {

std::string FormatMark(const Mark& mark) {
  if (mark.line <= 0) return mark.file;
  return mark.file + ":" + std::to_string(mark.line) + ":" + std::to_string(mark.column);
}

Mark MarkOf(const std::string& file, const YAML::Node& node) {
  Mark mark;
  mark.file = file;
  if (!node.IsDefined()) return mark;  // a missing key has no place of its own
  const YAML::Mark m = node.Mark();
  if (m.line >= 0) {
    mark.line = m.line + 1;
    mark.column = m.column + 1;
  }
  return mark;
}

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += ", ";
    out += items[i];
  }
  return out;
}

Error::Error(Mark mark, std::string field, const std::string& message)
    : std::runtime_error(FormatMark(mark) + ": " + field + ": " + message),
      mark_(std::move(mark)),
      field_(std::move(field)) {}

YAML::Node Parse(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw Error(Mark{file, e.mark.line + 1, e.mark.column + 1}, "(document)",
                "YAML syntax error: " + e.msg);
  }
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(Mark{path, 0, 0}, "(file)", "cannot open file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

YAML::Node LoadFile(const std::string& path) { return Parse(ReadFile(path), path); }

void Reader::Fail(const YAML::Node& node, const std::string& field,
                  const std::string& message) const {
  throw Error(MarkOf(file_, node), field.empty() ? "(document)" : field, message);
}

std::string Reader::Field(const std::string& field, const std::string& key) {
  return field.empty() ? key : field + "." + key;
}

std::string Reader::Item(const std::string& field, std::size_t i) {
  return field + "[" + std::to_string(i) + "]";
}

void Reader::CheckMap(const YAML::Node& node, const std::string& field,
                      const std::vector<std::string>& allowed,
                      const std::vector<std::string>& required) const {
  if (!node.IsMap()) Fail(node, field, "expected a map with keys " + Join(allowed));
  std::set<std::string> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (!it->first.IsScalar()) Fail(it->first, field, "keys must be plain names");
    const std::string key = it->first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      Fail(it->first, Field(field, key), "unknown key '" + key + "'; valid: " + Join(allowed));
    }
    if (!seen.insert(key).second) {
      Fail(it->first, Field(field, key), "key '" + key + "' given twice");
    }
  }
  for (const auto& key : required) {
    if (seen.count(key) == 0) Fail(node, Field(field, key), "missing required key '" + key + "'");
  }
}

void Reader::RequireMap(const YAML::Node& node, const std::string& field) const {
  if (!node.IsDefined()) Fail(node, field, "missing (a map is required)");
  if (!node.IsMap()) Fail(node, field, "expected a map");
}

void Reader::RequireSequence(const YAML::Node& node, const std::string& field) const {
  if (!node.IsDefined()) Fail(node, field, "missing (a list is required)");
  if (!node.IsSequence()) Fail(node, field, "expected a list");
}

std::string Reader::String(const YAML::Node& node, const std::string& field) const {
  if (!node.IsDefined()) Fail(node, field, "missing (a string is required)");
  if (!node.IsScalar() || node.Scalar().empty()) Fail(node, field, "expected a non-empty string");
  return node.Scalar();
}

double Reader::Number(const YAML::Node& node, const std::string& field) const {
  if (!node.IsDefined()) Fail(node, field, "missing (a number is required)");
  if (!node.IsScalar()) Fail(node, field, "expected a number");
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value)) {
    Fail(node, field, "'" + node.Scalar() + "' is not a number");
  }
  if (!std::isfinite(value)) Fail(node, field, "'" + node.Scalar() + "' is not a finite number");
  return value;
}

double Reader::Number(const YAML::Node& node, const std::string& field, double min,
                      double max) const {
  const double value = Number(node, field);
  if (value < min || value > max) {
    std::ostringstream valid;
    valid << "a number in [" << min << ", " << max << "]";
    Fail(node, field, "'" + node.Scalar() + "' is out of range; valid: " + valid.str());
  }
  return value;
}

double Reader::OptionalNumber(const YAML::Node& parent, const std::string& key,
                              const std::string& field, double fallback, double min,
                              double max) const {
  const YAML::Node node = parent[key];
  if (!node.IsDefined()) return fallback;
  return Number(node, Field(field, key), min, max);
}

long Reader::Integer(const YAML::Node& node, const std::string& field, long min, long max) const {
  if (!node.IsDefined()) Fail(node, field, "missing (an integer is required)");
  if (!node.IsScalar()) Fail(node, field, "expected an integer");
  long value = 0;
  if (!YAML::convert<long>::decode(node, value)) {
    Fail(node, field, "'" + node.Scalar() + "' is not an integer");
  }
  if (value < min || value > max) {
    Fail(node, field,
         "'" + node.Scalar() + "' is out of range; valid: integers in [" + std::to_string(min) +
             ", " + std::to_string(max) + "]");
  }
  return value;
}

bool Reader::Bool(const YAML::Node& node, const std::string& field) const {
  if (node.IsScalar()) {
    if (node.Scalar() == "true") return true;
    if (node.Scalar() == "false") return false;
  }
  Fail(node, field, "expected true or false");
}

}  // namespace dbhg::yaml

#pragma once

// Reading the project's YAML files (behavior libraries, plans, worlds, event scripts) on
// yaml-cpp, with one error format for all of them:
//   FILE:LINE:COLUMN: FIELD: problem; valid: ...
// FIELD is the path from the document's root ("ops[2].tasks[0].seq"). Each loader derives its
// own reader from yaml::Reader for the values only it has (a point, a device, a data source).

#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace dbhg::yaml {

/// Where something came from in a YAML file.
struct Mark {
  std::string file;
  int line = 0;    ///< 1-based, 0 when unknown
  int column = 0;  ///< 1-based
};

/// "FILE:LINE:COLUMN", or "FILE" when the place is unknown.
std::string FormatMark(const Mark& mark);
/// The mark of `node` in `file` (line 0 for a node yaml-cpp has no place for).
Mark MarkOf(const std::string& file, const YAML::Node& node);
/// "a, b, c".
std::string Join(const std::vector<std::string>& items);

/// A configure-time error in a YAML file: what() is "FILE:LINE:COLUMN: FIELD: message".
class Error : public std::runtime_error {
 public:
  Error(Mark mark, std::string field, const std::string& message);
  const Mark& mark() const { return mark_; }
  const std::string& field() const { return field_; }

 private:
  Mark mark_;
  std::string field_;
};

/// The document in `text`; a syntax error is an Error at its place.
YAML::Node Parse(const std::string& text, const std::string& file);
/// The whole file as text; an Error when it cannot be read.
std::string ReadFile(const std::string& path);
/// Parse(ReadFile(path), path).
YAML::Node LoadFile(const std::string& path);

/// Checked access to the values of one document; every failure throws Error at the node's place.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  const std::string& file() const { return file_; }

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& field,
                         const std::string& message) const;

  /// "field.key", or "key" at the root.
  static std::string Field(const std::string& field, const std::string& key);
  /// "field[i]".
  static std::string Item(const std::string& field, std::size_t i);

  /// A map whose keys are all in `allowed`, each at most once; the `required` ones present.
  void CheckMap(const YAML::Node& node, const std::string& field,
                const std::vector<std::string>& allowed,
                const std::vector<std::string>& required = {}) const;
  void RequireMap(const YAML::Node& node, const std::string& field) const;
  void RequireSequence(const YAML::Node& node, const std::string& field) const;

  /// A non-empty scalar.
  std::string String(const YAML::Node& node, const std::string& field) const;
  /// A finite number.
  double Number(const YAML::Node& node, const std::string& field) const;
  /// A finite number in [min, max].
  double Number(const YAML::Node& node, const std::string& field, double min, double max) const;
  /// `parent[key]` as Number(min, max), or `fallback` when the key is absent.
  double OptionalNumber(const YAML::Node& parent, const std::string& key, const std::string& field,
                        double fallback, double min, double max) const;
  /// A whole number in [min, max].
  long Integer(const YAML::Node& node, const std::string& field, long min, long max) const;
  /// `true` or `false`.
  bool Bool(const YAML::Node& node, const std::string& field) const;

 private:
  std::string file_;
};

}  // namespace dbhg::yaml

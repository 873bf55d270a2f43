#pragma once

// Where something came from in one of the project's files, and the configure-time error that
// names it: "FILE:LINE:COLUMN: FIELD: problem; valid: ...".

#include <stdexcept>
#include <string>

namespace dbhg::objectives {

/// Where something came from in a YAML file, for error messages.
struct SourceMark {
  std::string file;
  int line = 0;    ///< 1-based, 0 when unknown
  int column = 0;  ///< 1-based
};

/// A configure-time error in a YAML file: what() is "FILE:LINE:COLUMN: FIELD: problem; valid: ...".
class LoadError : public std::runtime_error {
 public:
  LoadError(SourceMark mark, std::string field, const std::string& message);
  const SourceMark& mark() const { return mark_; }
  const std::string& field() const { return field_; }

 private:
  SourceMark mark_;
  std::string field_;
};

std::string FormatMark(const SourceMark& mark);

}  // namespace dbhg::objectives

#pragma once

// Where something came from in one of the project's files, and the configure-time error that
// names it: "FILE:LINE:COLUMN: FIELD: problem; valid: ..." (common/yaml_reader.h, the one format
// of every YAML loader).

#include "common/yaml_reader.h"

namespace dbhg::objectives {

using SourceMark = yaml::Mark;
using LoadError = yaml::Error;
using yaml::FormatMark;

}  // namespace dbhg::objectives

#pragma once

// Objectives-plan files (DESIGN.md section 11): the `ops` list, read the same way by dbhg_plan,
// the sequencer's --script runner and the deliberator (whose other top-level keys are its own).
// Errors are LoadError: "FILE:LINE:COLUMN: FIELD: problem; valid: ...".

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "objectives/plan.h"

namespace dbhg::objectives {

/// The OPs of an objectives-plan file (top-level keys other than `ops` are ignored).
/// @throws LoadError
std::vector<Op> LoadOps(const std::string& path);

/// As LoadOps, from YAML text already in memory; `file_label` names it in errors.
std::vector<Op> LoadOpsFromString(const std::string& yaml_text, const std::string& file_label);

/// As LoadOps, from a document already parsed (a file with other sections of its own).
std::vector<Op> ReadOps(const YAML::Node& root, const std::string& file_label);

}  // namespace dbhg::objectives

#pragma once

// The Behavior Library (paper 3.2): loads DESIGN.md section 11 library files (a base library plus
// add-ons) into typed descriptions, and objectives-plan files into OPs. Every error names the
// file, line, column and field, and says what would be valid.

#include <string>
#include <vector>

#include "objectives/plan_file.h"
#include "sequencer/model.h"

namespace dbhg::sequencer {

/// A configure-time error in a library or OP file: what() is
/// "FILE:LINE:COLUMN: FIELD: problem; valid: ...".
using objectives::LoadError;

/// Loads and merges library files in order (names must be unique across all of them).
/// Warnings (an active condition nothing can add, a goal whose achievers share no add) go to
/// Library::warnings. Throws LoadError.
Library LoadLibrary(const std::vector<std::string>& paths);

/// As LoadLibrary, from YAML text already in memory; `file_label` names it in errors.
Library LoadLibraryFromString(const std::string& yaml_text, const std::string& file_label);

/// Objectives-plan files: objectives/plan_file.h.
using objectives::LoadOps;
using objectives::LoadOpsFromString;

/// Recomputes Library::warnings for a merged library (LoadLibrary calls it).
std::vector<std::string> LibraryWarnings(const Library& library);

/// `dbhg_plan --list`: {"behaviors":[{"name":..,"implementation":..,"data":[..],..}]}.
std::string LibraryToJson(const Library& library);

}  // namespace dbhg::sequencer

// dbhg_plan: plans objectives plans offline against a behavior library (no bus).
//   dbhg_plan --behaviors LIB.yaml [--behaviors ADDON.yaml] --op OP.yaml
//             [--without laser,sonar,...] [--json | --dot | --table]
//   dbhg_plan --behaviors LIB.yaml --list
// Exit 0 when every OP planned, 1 when one failed, 2 on bad input. --table (the paper's Table 6:
// every OP under Both, Laser, Neither, Sonar) exits 0 once the table is printed.

#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "common/cli.h"
#include "sequencer/json_writer.h"
#include "sequencer/library_loader.h"
#include "sequencer/planner.h"

namespace {

using dbhg::core::DataSource;
namespace seq = dbhg::sequencer;

constexpr char kAbout[] =
    "usage: dbhg_plan --behaviors LIB.yaml [--behaviors ADDON.yaml ...] --op OP.yaml\n"
    "                 [--without DATA[,DATA...]] [--json | --dot | --table]\n"
    "       dbhg_plan --behaviors LIB.yaml [...] --list\n"
    "\n"
    "Plans each OP of OP.yaml offline (no bus) with DBHG: viable behaviors, partial-order plan,\n"
    "arbitration, hierarchy and validation.\n"
    "Exit status: 0 every OP planned, 1 an OP failed, 2 bad input.";

// One item of --without (the option splits its values at commas).
std::string CheckDataSource(const std::string& item) {
  if (item.empty() || dbhg::core::ParseDataSource(item)) return "";
  return "'" + item + "' is not a data source; valid: " + dbhg::core::DataSourceNameList();
}

std::vector<seq::PlanResult> PlanAll(const seq::Library& library, const std::vector<seq::Op>& ops,
                                     const std::vector<DataSource>& without) {
  std::vector<seq::PlanResult> results;
  for (const auto& op : ops) {
    const auto start = std::chrono::steady_clock::now();
    results.push_back(seq::PlanOp(library, op, seq::OfflineContext(op, without)));
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "dbhg_plan: planned %s in %.3f ms\n", op.name.c_str(), ms);
  }
  return results;
}

std::string Join(const std::vector<std::string>& items, const char* separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i > 0 ? separator : "") + items[i];
  return out;
}

void PrintText(const std::vector<seq::PlanResult>& results) {
  for (const auto& r : results) {
    std::cout << r.op_name << ": " << (r.status == seq::PlanStatus::kOk ? "ok" : "FAILED") << "\n";
    if (!r.arbiter.empty()) std::cout << "  arbiter:   " << r.arbiter << "\n";
    if (!r.behaviors.empty()) std::cout << "  behaviors: " << Join(r.behaviors, ", ") << "\n";
    for (const auto& [a, b] : r.ordering) std::cout << "  ordering:  " << a << " < " << b << "\n";
    for (const auto& k : r.links) {
      std::cout << "  link:      " << (k.producer.empty() ? "(initial state)" : k.producer) << " --"
                << k.condition << "--> " << k.consumer << "\n";
    }
    for (const auto& e : r.explanation) std::cout << "  note:      " << e << "\n";
  }
}

struct Column {
  const char* label;
  std::vector<DataSource> without;
};

int PrintTable(const seq::Library& library, const std::vector<seq::Op>& ops, bool as_json) {
  const std::vector<Column> columns = {{"Both", {}},
                                       {"Laser", {DataSource::kSonar}},
                                       {"Neither", {DataSource::kLaser, DataSource::kSonar}},
                                       {"Sonar", {DataSource::kLaser}}};
  seq::json::Json table = seq::json::Json::array();
  for (const auto& op : ops) {
    std::vector<seq::PlanResult> row;
    for (const auto& column : columns) {
      row.push_back(seq::PlanOp(library, op, seq::OfflineContext(op, column.without)));
    }
    if (as_json) {
      for (std::size_t c = 0; c < columns.size(); ++c) {
        const auto& r = row[c];
        const bool ok = r.status == seq::PlanStatus::kOk;
        table.push_back(
            {{"op", op.name},
             {"sensors", columns[c].label},
             {"status", ok ? "ok" : "failed"},
             {"arbiter", ok ? seq::json::Json(r.arbiter) : seq::json::Json(nullptr)},
             {"behaviors", seq::json::StringArray(ok ? r.behaviors : std::vector<std::string>{})},
             {"explanation", seq::json::StringArray(r.explanation)}});
      }
      continue;
    }
    std::printf("%s\n", op.name.c_str());
    std::printf("  %-9s %-20s %s\n", "Sensors", "Arbiter", "Behaviors");
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const auto& r = row[c];
      const bool ok = r.status == seq::PlanStatus::kOk;
      std::printf("  %-9s %-20s %s\n", columns[c].label, ok ? r.arbiter.c_str() : "N/A",
                  ok ? Join(r.behaviors, ", ").c_str() : "Failed");
      if (!ok) {
        for (const auto& e : r.explanation) std::printf("  %-9s %-20s   %s\n", "", "", e.c_str());
      }
    }
    std::printf("\n");
  }
  if (as_json) std::cout << seq::json::Dump({{"table", std::move(table)}}) << "\n";
  return 0;
}

}  // namespace

namespace {

int Main(int argc, char** argv) {
  std::vector<std::string> library_paths;
  std::string op_path;
  std::vector<std::string> without_lists;
  bool json = false, dot = false, list = false, table = false;
  dbhg::cli::Program program("dbhg_plan", kAbout);
  CLI::App& app = program.app();
  app.add_option("--behaviors", library_paths,
                 "a library file (DESIGN.md section 11); repeat for add-ons")
      ->allow_extra_args(false);
  app.add_option("--op", op_path, "an objectives-plan file (top-level key 'ops')");
  app.add_option("--without", without_lists,
                 "data sources not available: position, odometry, sonar, laser, blobfinder, "
                 "gripper, bumpers (comma separated; repeatable)")
      ->allow_extra_args(false)
      ->delimiter(',')
      ->check(CLI::Validator(CheckDataSource, "DATA[,DATA...]"));
  app.add_flag(
      "--json", json,
      "{\"ops\":[{\"name\",\"status\",\"arbiter\",\"behaviors\",\"hierarchy\",\"ordering\","
      "\"links\",\"composite\",\"explanation\",...}]}");
  app.add_flag("--dot", dot, "Graphviz of the hierarchies (render with: dot -Tpng)");
  app.add_flag("--table", table,
               "the paper's Table 6: every OP under Both, Laser, Neither, Sonar (with --json: "
               "{\"table\":[{\"op\",\"sensors\",\"status\",...}]})");
  app.add_flag("--list", list, "print the library as loaded, as JSON");
  if (auto rc = program.Parse(argc, argv)) return *rc;
  std::vector<DataSource> without;
  for (const auto& item : without_lists) {
    if (!item.empty()) without.push_back(*dbhg::core::ParseDataSource(item));
  }
  if (library_paths.empty()) program.Fail("--behaviors LIB.yaml is required");
  if (json && dot) program.Fail("--json and --dot cannot be combined");
  if (table && dot) program.Fail("--table and --dot cannot be combined");
  if (table && !without.empty()) program.Fail("--table chooses the sensors itself; drop --without");
  if (!list && op_path.empty()) program.Fail("--op OP.yaml is required (or --list)");

  seq::Library library;
  std::vector<seq::Op> ops;
  try {
    library = seq::LoadLibrary(library_paths);
    if (!op_path.empty() && !list) ops = seq::LoadOps(op_path);
  } catch (const seq::LoadError& e) {
    std::cerr << "dbhg_plan: " << e.what() << "\n";
    return 2;
  }
  for (const auto& w : library.warnings) std::cerr << "dbhg_plan: warning: " << w << "\n";

  if (list) {
    std::cout << seq::LibraryToJson(library) << "\n";
    return 0;
  }
  if (table) return PrintTable(library, ops, json);

  const auto results = PlanAll(library, ops, without);
  if (json) {
    std::cout << seq::PlanResultsToJson(results) << "\n";
  } else if (dot) {
    std::cout << seq::PlanResultsToDot(results);
  } else {
    PrintText(results);
  }
  for (const auto& r : results) {
    if (r.status != seq::PlanStatus::kOk) return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return dbhg::cli::Guarded("dbhg_plan", Main, argc, argv); }

// bench_plan: DBHG planning time (planning + arbitration + hierarchy + validation).
//   plan_table5_ms: the paper's library and Table 5 OPs, all data available; the slowest OP's
//                   median time per plan (budget <= 1 ms per OP, DESIGN.md section 9).
//   plan_scaling:   generated libraries up to 1,000 behaviors and 50 goals with realistic chains
//                   (sensor variants, helper chains of depth 1-3, threats, distractors that are
//                   alternative achievers or dead ends); median ms per plan (budget <= 100 ms).
// Last stdout line: {"plan_table5_ms":..,"plan_scaling":[{"behaviors":..,"goals":..,"ms":..},..]}.
// --plot PATH writes the growth curve (PNG, through python3-matplotlib).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "common/cli.h"
#include "common/json.h"
#include "sequencer/library_loader.h"
#include "sequencer/planner.h"
#include "test/sequencer/generated_library.h"

namespace {

namespace seq = dbhg::sequencer;
using Clock = std::chrono::steady_clock;

// Median ms of `fn` over repetitions (at least `min_reps`, until about `budget_s` seconds).
template <typename Fn>
double MedianMs(Fn&& fn, int min_reps, double budget_s) {
  std::vector<double> samples;
  const auto start = Clock::now();
  while (static_cast<int>(samples.size()) < min_reps ||
         (std::chrono::duration<double>(Clock::now() - start).count() < budget_s &&
          samples.size() < 10000)) {
    const auto t0 = Clock::now();
    fn();
    samples.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(samples.begin(), samples.end());
  return samples[samples.size() / 2];
}

void WritePlot(const std::string& path, const std::vector<std::vector<double>>& rows) {
  const std::string script = path + ".py";
  std::ofstream py(script);
  py << "import matplotlib\nmatplotlib.use('Agg')\nimport matplotlib.pyplot as plt\n";
  py << "rows = [";
  for (const auto& r : rows) py << "(" << r[0] << "," << r[1] << "," << r[2] << "),";
  py << "]\n";
  py << "fig, ax = plt.subplots(figsize=(6.4, 4.2))\n"
        "ax.plot([r[0] for r in rows], [r[2] for r in rows], 'o-', label='plan + validate')\n"
        "for b, g, ms in rows:\n"
        "    ax.annotate('%d goals' % g, (b, ms), textcoords='offset points', xytext=(4, 4),"
        " fontsize=8)\n"
        "ax.axhline(100, color='r', ls='--', label='budget 100 ms')\n"
        "ax.set_xlabel('behaviors in the library')\nax.set_ylabel('ms per plan (median)')\n"
        "ax.set_title('DBHG planning time vs. library size')\nax.set_yscale('log')\n"
        "ax.grid(True, which='both', alpha=0.3)\nax.legend()\nfig.tight_layout()\n"
        "fig.savefig('"
     << path << "', dpi=110)\n";
  py.close();
  // Debian's python3-matplotlib lives with /usr/bin/python3 (a pyenv shim may shadow it).
  const char* python = std::system("/usr/bin/python3 -c 'import matplotlib' 2>/dev/null") == 0
                           ? "/usr/bin/python3"
                           : "python3";
  const int rc = std::system((std::string(python) + " '" + script + "'").c_str());
  std::remove(script.c_str());
  if (rc != 0) std::cerr << "bench_plan: plotting failed (python3-matplotlib?)\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::string library_path = std::string(DBHG_SEQ_FIXTURES) + "/paper_lib.yaml";
  std::string ops_path = std::string(DBHG_SEQ_FIXTURES) + "/table5.yaml";
  std::string plot_path;
  dbhg::cli::Program program("bench_plan",
                             "usage: bench_plan [--behaviors LIB.yaml] [--op OPS.yaml] "
                             "[--plot PATH.png]\n"
                             "Prints the plan figures as JSON on the last line.");
  CLI::App& app = program.app();
  app.add_option("--behaviors", library_path, "the library (default: the paper's)");
  app.add_option("--op", ops_path, "the OPs (default: Table 5)");
  app.add_option("--plot", plot_path, "draw the scaling curve there");
  if (auto rc = program.Parse(argc, argv)) return *rc;

  seq::Library library;
  std::vector<seq::Op> ops;
  try {
    library = seq::LoadLibrary({library_path});
    ops = seq::LoadOps(ops_path);
  } catch (const seq::LoadError& e) {
    std::cerr << "bench_plan: " << e.what() << "\n";
    return 2;
  }
  double table5_ms = 0.0;
  for (const auto& op : ops) {
    const auto context = seq::OfflineContext(op, {});
    seq::PlanStatus status = seq::PlanStatus::kFailed;
    const double ms = MedianMs([&] { status = seq::PlanOp(library, op, context).status; }, 50, 0.3);
    std::cerr << "bench_plan: Table 5 " << op.name << ": " << ms << " ms ("
              << (status == seq::PlanStatus::kOk ? "ok" : "failed") << ")\n";
    table5_ms = std::max(table5_ms, ms);
  }

  const std::vector<std::pair<int, int>> sizes = {{12, 3},   {50, 5},   {100, 10}, {250, 20},
                                                  {500, 30}, {750, 40}, {1000, 50}};
  std::vector<std::vector<double>> rows;
  dbhg::json::Json scaling = dbhg::json::Json::array();
  for (const auto& [n, goals] : sizes) {
    const auto gen = dbhg::test::GenerateLibrary(n, goals, 20110701U + static_cast<unsigned>(n));
    const auto context = seq::OfflineContext(gen.op, {});
    seq::PlanResult last;
    const double ms = MedianMs([&] { last = seq::PlanOp(gen.library, gen.op, context); }, 5, 1.0);
    std::cerr << "bench_plan: " << n << " behaviors, " << goals << " goals: " << ms << " ms, "
              << (last.status == seq::PlanStatus::kOk ? "ok" : "failed") << ", "
              << last.behaviors.size() << " behaviors planned, " << last.links.size() << " links, "
              << last.ordering.size() << " orderings, " << last.left_out.size() << " left out, "
              << last.validation.assignments_tried << " assignments\n";
    if (last.status != seq::PlanStatus::kOk) {
      for (const auto& e : last.explanation) std::cerr << "  " << e.substr(0, 300) << "\n";
    }
    rows.push_back({static_cast<double>(n), static_cast<double>(goals), ms});
    scaling.push_back({{"behaviors", n}, {"goals", goals}, {"ms", dbhg::json::Rounded(ms, 4)}});
  }
  if (!plot_path.empty()) WritePlot(plot_path, rows);
  const dbhg::json::Json figures = {{"plan_table5_ms", dbhg::json::Rounded(table5_ms, 4)},
                                    {"plan_scaling", std::move(scaling)}};
  std::printf("%s\n", dbhg::json::Dump(figures).c_str());
  return 0;
}

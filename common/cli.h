#pragma once

// The command line of every DBHG program, on CLI11 (DESIGN.md section 5): `--help` prints the
// generated usage and exits 0; bad input prints "PROGRAM: what\n(see PROGRAM --help)" on stderr
// and exits 2. A program declares its options on `app()`, then calls Parse():
//
//   dbhg::cli::Program program("p2at_sim", "usage: p2at_sim --world WORLD.yaml [options]\n...");
//   program.AddLcmUrl(&url);
//   program.app().add_option("--world", world, "the world file")->required();
//   if (auto rc = program.Parse(argc, argv)) return *rc;
//   if (bad) program.Fail("--world: ...");

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace dbhg::cli {

class Program {
 public:
  /// `about` opens the help: the usage lines and what the program does.
  Program(std::string name, std::string about);

  CLI::App& app() { return app_; }
  const std::string& name() const { return name_; }

  /// `--lcm-url URL` into `*url` (set to bus::kDefaultLcmUrl first); an empty URL is bad input.
  CLI::Option* AddLcmUrl(std::string* url);

  /// `--key FILE` into `*key` (docs/SECURITY.md): empty when not given.
  CLI::Option* AddKey(std::string* key);

  /// `--robot NAME`, for the help only: bus::TakeRobotOption has taken it out of argv before
  /// the parser runs (docs/CONTRACTS.md, "A fleet on one bus").
  CLI::Option* AddRobot();

  /// Parses the command line. Returns 0 after printing the help, 2 after reporting bad input,
  /// nothing when the program goes on.
  std::optional<int> Parse(int argc, const char* const* argv);

  /// Reports bad input found after parsing (a missing combination, a file that fails to load).
  [[noreturn]] void Fail(const std::string& message) const;

 private:
  std::string name_;
  CLI::App app_;
  std::string robot_;  ///< never set: TakeRobotOption consumed --robot already
};

/// Reports bad input as PROGRAM does and exits 2 (for code outside main that has no Program).
[[noreturn]] void Fail(const std::string& program, const std::string& message);

/// Every program's main: `return dbhg::cli::Guarded("p2at_sim", Main, argc, argv);`. Runs
/// `body`; an exception that escapes it ends the program with "PROGRAM: what" and exit 1.
int Guarded(const char* program, int (*body)(int, char**), int argc, char** argv) noexcept;

/// A finite number with lo <= x <= hi (lo < x when `lo_open`, x < hi when `hi_open`); rejects
/// nan and inf, which CLI::Range lets through.
CLI::Validator Number(double lo, double hi, bool lo_open = false, bool hi_open = false);

/// An integer (written without a fraction) with lo <= x <= hi.
CLI::Validator Integer(long long lo, long long hi);

}  // namespace dbhg::cli

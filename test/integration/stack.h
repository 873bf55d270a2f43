#pragma once

// The whole stack as child processes over the real bus, for the integration tests and
// bench_stack: started by tools/launch/stack.h (the one start order, the one readiness
// handshake, what dbhg_launch runs for the experiments), with a listener (BusLog) that records
// what crosses the bus (DBHG_STATUS items, hierarchies, controller status, power, ground truth).
// Run inside tools/netns-run: everything uses the default loopback URL.
//
// Children die with the process that started them (PR_SET_PDEATHSIG, common/process.h), so a
// test killed by ctest's TIMEOUT leaves nothing behind; Stack's destructor ends them all
// (SIGTERM, then SIGKILL).

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <sys/types.h>

#include "common/process.h"
#include "dbhg/dbhg_status_t.hpp"
#include "dbhg/op_t.hpp"
#include "dbhg/power_t.hpp"
#include "dbhg/truth_t.hpp"
#include "dbhg/ubf_hierarchy_t.hpp"
#include "dbhg/ubf_status_t.hpp"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/lockstep.h"
#include "tools/launch/stack.h"

namespace dbhg::integration {

/// Seconds on the monotonic clock.
inline double WallNowS() { return process::MonotonicS(); }

/// A child process with stdout and stderr in a log file; killed and reaped on destruction.
using Process = process::Child;
/// Paths of the stack's executables (FromBuild(): this build's, or DBHG_BUILD_DIR's).
using Executables = launch::Executables;

/// One run of the stack.
struct StackOptions {
  std::string out_dir;  ///< logs (one per process) and the recorder's files
  std::string world;    ///< p2at_sim --world
  std::string plan;     ///< dbhg_deliberator --plan
  std::string strategy = "none";
  int seed = 1;
  std::vector<std::string> behaviors;  ///< dbhg_sequencer --behaviors, in order (>= 1)
  std::vector<std::string> sim_args;   ///< extra p2at_sim arguments (--fail laser@20, ...)
  bool with_recorder = false;
  std::vector<std::string> recorder_args;  ///< --until-sim-s 150, ...
  double start_timeout_s = 15.0;           ///< wall time for the stack's bus handshake
  /// The test's BusLog takes part in the lockstep as `listener`: the simulator waits for it at
  /// every frame, so it hears every message (a benchmark turns it off to weigh nothing).
  bool listener_participates = true;
  std::vector<std::string> controller_args;  ///< extra ubf_controller arguments
  /// Lockstep CPU placement (docs/RUNTIME.md, "The lockstep stack"): `FIRST:REST`, two lists
  /// of sim, controller, sequencer, deliberator, recorder: FIRST on the first CPU this process
  /// may use, REST on the others (a process in neither: anywhere); `split` (the simulator alone
  /// on the first CPU, every other on the rest, as every lockstep trial),
  /// `controller` (the controller alone on the first), `none`. With one CPU nothing is pinned.
  std::string placement = "split";
};

/// What the listener saw of one OP's dispatch item: one entry per change of status, hierarchy
/// id or behaviors.
struct ItemChange {
  double sim_s = 0.0;  ///< the DBHG_STATUS stamp (the robot's time)
  std::int8_t status = 0;
  std::int64_t hierarchy_id = 0;
  std::vector<std::string> behaviors;
  std::vector<std::string> explanation;
};

struct OpHistory {
  std::int64_t op_id = 0;
  std::string name;
  std::vector<ItemChange> changes;
  const ItemChange& last() const { return changes.back(); }
  /// @return true when some change had this status.
  bool Saw(std::int8_t status) const;
};

/// Per hierarchy id: what the controller reported while running it.
struct RunStats {
  std::int64_t statuses = 0;
  std::vector<int> velocity_winners;  ///< distinct node indices that won the velocity
};

/// Records the bus. Not thread-safe: call Handle() from one thread.
class BusLog {
 public:
  explicit BusLog(bus::Bus* bus);

  /// Keeps only SIM_TRUTH and DBHG_OP (after start-up, so that a benchmark's listener weighs
  /// little). Call outside Handle().
  void Narrow();
  /// Takes part in the lockstep as `listener` (acknowledges every frame; see StackOptions).
  void JoinLockstep();
  /// The bus it listens on.
  bus::Bus* bus() const { return bus_; }
  /// Handles messages for up to `timeout_ms`.
  void Handle(int timeout_ms);
  /// Handles messages until `done()` holds or `timeout_s` of wall time passed.
  /// @return whether `done()` held.
  bool HandleUntil(const std::function<bool()>& done, double timeout_s);

  /// OPs in the order their items first appeared.
  std::vector<const OpHistory*> Ops() const;
  /// The last OP of that name, or nullptr.
  const OpHistory* LastOp(const std::string& name) const;
  /// The hierarchy sent under `id`, or nullptr.
  const ubf_hierarchy_t* Hierarchy(std::int64_t id) const;
  const RunStats* Run(std::int64_t id) const;
  /// The behavior names of a hierarchy (its behavior nodes, in order).
  static std::vector<std::string> BehaviorNames(const ubf_hierarchy_t& h);

  bool seen_dbhg_status() const { return dbhg_status_count_ > 0; }
  bool seen_ubf_status() const { return ubf_status_count_ > 0; }
  bool seen_power() const { return power_count_ > 0; }
  bool seen_op() const { return op_count_ > 0; }
  double first_op_wall_s() const { return first_op_wall_s_; }
  const truth_t& truth() const { return truth_; }
  double sim_s() const { return static_cast<double>(truth_.header.utime) * 1e-6; }
  std::int64_t truth_count() const { return truth_count_; }
  /// Device state (device_t STATE_*) from the last P2AT_POWER, -1 before any.
  int DeviceState(int device) const;
  /// Sim time at which P2AT_POWER first showed `device` failed, -1 if never.
  double FailedSinceS(int device) const;
  /// Sim time at which SIM_TRUTH first showed target `i` in `state`, -1 if never.
  double TargetStateSinceS(int i, std::int8_t state) const;

 private:
  void OnDbhgStatus(const dbhg_status_t& m);
  void OnHierarchy(const ubf_hierarchy_t& m);
  void OnUbfStatus(const ubf_status_t& m);
  void OnPower(const power_t& m);
  void OnTruth(const truth_t& m);

  bus::Bus* bus_;
  std::map<std::int64_t, OpHistory> ops_;
  std::vector<std::int64_t> op_order_;
  std::map<std::int64_t, std::unique_ptr<ubf_hierarchy_t>> hierarchies_;
  std::map<std::int64_t, RunStats> runs_;
  truth_t truth_{};
  int device_state_[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
  double failed_since_s_[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
  std::map<std::pair<int, int>, double> target_state_since_s_;
  std::int64_t dbhg_status_count_ = 0;
  std::int64_t ubf_status_count_ = 0;
  std::int64_t power_count_ = 0;
  std::int64_t truth_count_ = 0;
  std::int64_t op_count_ = 0;
  double first_op_wall_s_ = -1.0;
  // Declared last: destroyed first, so no callback runs on a half-destroyed log.
  std::unique_ptr<bus::Subscriber<dbhg_status_t>> dbhg_status_sub_;
  std::unique_ptr<bus::Subscriber<ubf_hierarchy_t>> hierarchy_sub_;
  std::unique_ptr<bus::Subscriber<ubf_status_t>> ubf_status_sub_;
  std::unique_ptr<bus::Subscriber<power_t>> power_sub_;
  std::unique_ptr<bus::Subscriber<truth_t>> truth_sub_;
  std::unique_ptr<bus::Subscriber<op_t>> op_sub_;
  std::unique_ptr<bus::LockstepParticipant> lockstep_;
};

/// The stack in lockstep, every process that decides a participant (launch::StartOrder): all
/// start at once, the simulator's roll call (frame 0) waits for each, and the stack is up when
/// `log` has heard frame 1 and its first DBHG_STATUS (everyone has joined).
class Stack {
 public:
  /// Throws std::runtime_error naming who is not up within start_timeout_s (or who exited).
  Stack(const StackOptions& options, const Executables& exe, BusLog* log);
  ~Stack();
  Stack(const Stack&) = delete;
  Stack& operator=(const Stack&) = delete;

  Process& deliberator() { return *stack_.Get("deliberator"); }
  Process* recorder() { return stack_.Get("recorder"); }
  /// Every process of the stack (the recorder when there is one), in start order.
  std::vector<Process*> Processes() { return stack_.Processes(); }
  /// Stops every process (deliberator first, simulator last).
  void StopAll() { stack_.StopAll(1.0); }
  /// After StopAll(): each process's name and exit status (0: a clean stop on SIGTERM).
  std::vector<std::pair<std::string, int>> ExitStatuses() const { return stack_.ExitStatuses(); }
  /// The last `lines` lines of every process's log, for a failure message.
  std::string LogTails(int lines = 15) const { return stack_.LogTails(lines); }
  const StackOptions& options() const { return options_; }

 private:
  StackOptions options_;
  launch::Stack stack_;
};

/// `status` of dbhg_item_t as a word ("running", "complete", ...).
const char* ItemStatusName(int status);
/// A history as text, one change a line, for failure messages.
std::string Describe(const BusLog& log);

}  // namespace dbhg::integration

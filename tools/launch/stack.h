#pragma once

// The one start order of the stack (docs/ARCHITECTURE.md, "Starting a multi-process run"):
// p2at_sim, ubf_controller, dbhg_sequencer, dbhg_deliberator and dbhg_recorder with their
// arguments, started as process::Child, made ready by a bus handshake, stopped together. The
// launcher program dbhg_launch (what tools/lib/run_trial.sh runs for the experiments, the demo
// and the fault trials) and the integration tests' Stack (test/integration/stack.h, also
// bench_stack) both start the stack through here; nothing else spells the order out.
//
// Readiness, never a sleep:
//  - lockstep: every process starts at once; the simulator's roll call (frame 0) waits for
//    every participant, so the stack is up when P2AT_FRAME 1 is heard. Until then the
//    handshake knows who answered frame 0 (the controller's P2AT_CMD, each participant's
//    LOCKSTEP_ACK) and names the others when the wall-clock limit passes.
//  - real time: the controller, the sequencer and the recorder first; the simulator once the
//    controller's UBF_STATUS and the sequencer's DBHG_STATUS are heard; the deliberator once
//    the simulator's P2AT_POWER is heard.
// A process that exits before the stack is ready fails the start at once, with its name, exit
// status and the end of its log; a missing executable fails before anything starts.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/process.h"
#include "lcmtypes/bus/bus.h"

namespace dbhg::launch {

/// Paths of the stack's executables.
struct Executables {
  std::string sim, controller, sequencer, deliberator, recorder, bridge;
  /// The paths this build was configured with; rebased under `build_dir` when that is not
  /// empty and differs from the configured build directory (tools/bench's DBHG_BUILD_DIR,
  /// run_trial.sh's build_dir).
  static Executables FromBuild(const std::string& build_dir = "");
};

/// One run of the stack.
struct StackConfig {
  std::string out_dir;  ///< every process's log (ROLE.log) and the recorder's files
  std::string world;    ///< p2at_sim --world
  std::string plan;     ///< dbhg_deliberator --plan
  std::string strategy = "none";
  int seed = 1;
  std::vector<std::string> behaviors;  ///< dbhg_sequencer --behaviors, in order (>= 1)
  bool realtime = false;               ///< the wall clock instead of lockstep
  std::string url;                     ///< empty: bus::kDefaultLcmUrl
  std::string robot;                   ///< --robot NAME for every process ("" none)
  std::string key;                     ///< --key FILE for every process ("" none)
  std::vector<std::string> sim_args, controller_args, sequencer_args, recorder_args;
  bool with_recorder = true;
  /// dbhg_recorder --bus-log OUT/bus.lcmlog and, in lockstep, --until-left deliberator.
  bool recorder_trial_mode = true;
  double recorder_wall_timeout_s = 0.0;  ///< > 0: dbhg_recorder --wall-timeout-s
  /// Further lockstep participants in the caller (a test's listener): p2at_sim waits for them.
  std::vector<std::string> extra_participants;
  /// For restarts (--kill): the controller's --state-file, the sequencer's --journal (unless
  /// keyed) and the deliberator's --state-file, all in out_dir.
  bool keep_state = false;
  /// Lockstep CPU placement (docs/RUNTIME.md, "The lockstep stack"): `FIRST:REST`, two lists of
  /// sim, controller, sequencer, deliberator, recorder: FIRST on the first CPU this process may
  /// use, REST on the others; `split` (the simulator alone on the first CPU), `controller`,
  /// `none`. With one CPU nothing is pinned; real time and two hosts pin nothing.
  std::string placement = "split";
  int rt_priority = 0;  ///< real time: the controller's --rt-priority, p2at_sim at SCHED_FIFO
  /// Two hosts (tools/twohost-run): the robot's side (sim, controller, recorder) in network
  /// namespace host_b, the sequencer and the deliberator in host_a.
  std::string host_a, host_b;
  bool bridge = false;    ///< real time: p2at_sim --serial-pty behind p2at_bridge
  bool bus_logs = false;  ///< two hosts: lcm-logger of the stamped channels on each host
};

/// One process of the start order.
struct ProcessPlan {
  std::string role;     ///< sim, controller, sequencer, deliberator, recorder, bridge, logger_a ...
  std::string program;  ///< the executable that is the process (argv may prefix ip netns exec)
  process::Spec spec;
  bool before_sim = true;  ///< real time: started, and ready, before the simulator
};

/// The start order for `config`: every process with its arguments, in the order they start.
/// The bridge's --start-pose and port paths are filled in by Stack (they exist only once the
/// simulator runs). Throws std::invalid_argument on a configuration that cannot run.
std::vector<ProcessPlan> StartOrder(const StackConfig& config, const Executables& exe);

/// The lockstep participants p2at_sim waits for under `config` (--lockstep-with).
std::vector<std::string> Participants(const StackConfig& config);

/// Who has shown itself on the bus (see the file comment). Subscribes on `bus`; whoever
/// handles that bus (Stack::WaitReady, or a test's own loop) feeds it.
class Readiness {
 public:
  Readiness(bus::Bus* bus, const StackConfig& config);
  ~Readiness();
  Readiness(const Readiness&) = delete;
  Readiness& operator=(const Readiness&) = delete;

  /// Lockstep: P2AT_FRAME 1 (or later) heard. Real time: see `RobotSideReady`, `SimReady`.
  bool LockstepUp() const { return frame_ >= 1; }
  bool ControllerReady() const { return ubf_status_ > 0; }
  bool SequencerReady() const { return dbhg_status_ > 0; }
  bool SimReady() const { return power_ > 0; }
  /// The last P2AT_FRAME heard (number, sim time), -1 before any.
  std::int64_t frame() const { return frame_; }
  /// The last P2AT_FRAME message heard (a republication too): number, stamp [us], and how many
  /// were heard so far.
  std::int64_t last_frame() const { return last_frame_; }
  std::int64_t last_frame_utime() const { return last_frame_utime_; }
  std::int64_t frames_heard() const { return frames_heard_; }
  /// Who has not shown itself yet, as "NAME (what is missing)", for an error message.
  std::vector<std::string> NotReady() const;

 private:
  struct Subscriptions;
  StackConfig config_;
  std::vector<std::string> participants_;
  std::map<std::string, bool> acked_roll_call_;
  bool controller_answered_ = false;
  std::int64_t frame_ = -1;
  std::int64_t last_frame_ = -1, last_frame_utime_ = -1, frames_heard_ = 0;
  std::int64_t ubf_status_ = 0, dbhg_status_ = 0, power_ = 0;
  std::unique_ptr<Subscriptions> subs_;  // last: unsubscribed first
};

/// A running stack: the processes of StartOrder(), up once Start() returns.
class Stack {
 public:
  /// Checks that every executable exists (process::StartError naming the first missing one,
  /// nothing started). Starts nothing yet.
  Stack(StackConfig config, Executables exe);
  /// Stops every process (StopAll).
  ~Stack();
  Stack(const Stack&) = delete;
  Stack& operator=(const Stack&) = delete;

  /// Starts the processes in order and waits, handling `bus` (on which `readiness` listens)
  /// through `pump(timeout_ms)`, until the stack is up or `timeout_s` of wall time passed.
  /// Throws std::runtime_error naming who is not ready (or who exited, with the end of its
  /// log); then every process started has been stopped.
  using Pump = std::function<void(int timeout_ms)>;
  void Start(const Readiness& readiness, const Pump& pump, double timeout_s);

  /// The process of `role` (sim, controller, ...), or nullptr.
  process::Child* Get(const std::string& role);
  /// Every process, in start order.
  std::vector<process::Child*> Processes();
  /// Kills `role` with SIGKILL, reaps it and starts it again with the same arguments, its log
  /// appended. @return the new process.
  process::Child* KillAndRestart(const std::string& role);
  /// Stops every process: the deliberator first, the simulator last (SIGTERM, then SIGKILL).
  void StopAll(double grace_s = 1.0);
  /// After StopAll(): each process's role and exit status (0: a clean stop on SIGTERM).
  std::vector<std::pair<std::string, int>> ExitStatuses() const;
  /// The last `lines` lines of every process's log, for a failure message.
  std::string LogTails(int lines = 15) const;
  const StackConfig& config() const { return config_; }

 private:
  void StartOne(const ProcessPlan& plan);
  void FailStart(const std::string& why);
  void StartBridge(ProcessPlan plan);
  std::string ExitedBeforeReady();
  StackConfig config_;
  Executables exe_;
  std::vector<ProcessPlan> order_;
  std::vector<std::pair<std::string, std::unique_ptr<process::Child>>> children_;
};

}  // namespace dbhg::launch

#include "test/integration/stack.h"

#include <sched.h>

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "dbhg/device_t.hpp"
#include "dbhg/dbhg_item_t.hpp"
#include "dbhg/ubf_node_t.hpp"

namespace dbhg::integration {

std::int64_t ProcCpuUs(pid_t pid) {
  // Each thread's time on a CPU [ns], the first field of /proc/PID/task/TID/schedstat.
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return -1;
  std::int64_t ns = 0;
  while (const dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    std::ifstream in(dir + "/" + e->d_name + "/schedstat");
    long long on_cpu_ns = 0;
    if (in >> on_cpu_ns) ns += on_cpu_ns;
  }
  closedir(d);
  return ns / 1000;
}

double WallNowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// ---------------------------------------------------------------------------------------------
// Process

Process::Process(const std::vector<std::string>& args, const std::string& log_path,
                 const std::vector<int>& cpus)
    : log_path_(log_path) {
  if (args.empty()) throw std::runtime_error("Process: no command");
  name_ = args[0].substr(args[0].find_last_of('/') + 1);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed for " + args[0] + ": " + std::strerror(errno));
  if (pid_ == 0) {
    // The child dies with its parent (a test killed by ctest's TIMEOUT leaves no orphan).
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    if (!cpus.empty()) {
      cpu_set_t set;
      CPU_ZERO(&set);
      for (int c : cpus) CPU_SET(c, &set);
      sched_setaffinity(0, sizeof set, &set);
    }
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    const int null_fd = open("/dev/null", O_RDONLY);
    if (null_fd >= 0) {
      dup2(null_fd, 0);
      close(null_fd);
    }
    execv(argv[0], argv.data());
    std::fprintf(stderr, "exec %s failed: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
}

Process::~Process() { Stop(0.5); }

bool Process::Reap(int options) {
  if (pid_ <= 0) return true;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, options);
  if (r == pid_) {
    exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    pid_ = -1;
    return true;
  }
  return false;
}

bool Process::Running() { return !Reap(WNOHANG); }

std::int64_t Process::CpuUs() const {
  if (pid_ <= 0 || exit_status_ >= 0) return -1;
  return ProcCpuUs(pid_);
}

int Process::Wait(double timeout_s) {
  const double end = WallNowS() + timeout_s;
  while (!Reap(WNOHANG)) {
    if (WallNowS() >= end) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return exit_status_;
}

int Process::Stop(double grace_s) {
  if (pid_ <= 0) return exit_status_;
  kill(pid_, SIGTERM);
  if (Wait(grace_s) >= 0 || pid_ <= 0) return exit_status_;
  kill(pid_, SIGKILL);
  Reap(0);
  return exit_status_;
}

// ---------------------------------------------------------------------------------------------
// Executables

Executables Executables::FromBuild() {
  Executables e{DBHG_EXE_SIM, DBHG_EXE_CONTROLLER, DBHG_EXE_SEQUENCER, DBHG_EXE_DELIBERATOR,
                DBHG_EXE_RECORDER};
  const char* dir = std::getenv("DBHG_BUILD_DIR");
  const std::string configured = DBHG_CONFIGURED_BUILD_DIR;
  if (dir != nullptr && *dir != '\0' && configured != dir) {
    for (std::string* p : {&e.sim, &e.controller, &e.sequencer, &e.deliberator, &e.recorder}) {
      if (p->compare(0, configured.size(), configured) == 0) {
        *p = std::string(dir) + p->substr(configured.size());
      }
    }
  }
  return e;
}

// ---------------------------------------------------------------------------------------------
// BusLog

bool OpHistory::Saw(std::int8_t status) const {
  return std::any_of(changes.begin(), changes.end(),
                     [status](const ItemChange& c) { return c.status == status; });
}

BusLog::BusLog(bus::Bus* bus) : bus_(bus) {
  dbhg_status_sub_ = std::make_unique<bus::Subscriber<dbhg_status_t>>(
      bus, bus::kChannelDbhgStatus, [this](const dbhg_status_t& m) { OnDbhgStatus(m); });
  hierarchy_sub_ = std::make_unique<bus::Subscriber<ubf_hierarchy_t>>(
      bus, bus::kChannelHierarchy, [this](const ubf_hierarchy_t& m) { OnHierarchy(m); });
  ubf_status_sub_ = std::make_unique<bus::Subscriber<ubf_status_t>>(
      bus, bus::kChannelUbfStatus, [this](const ubf_status_t& m) { OnUbfStatus(m); });
  power_sub_ = std::make_unique<bus::Subscriber<power_t>>(
      bus, bus::kChannelPower, [this](const power_t& m) { OnPower(m); });
  truth_sub_ = std::make_unique<bus::Subscriber<truth_t>>(
      bus, bus::kChannelTruth, [this](const truth_t& m) { OnTruth(m); });
  op_sub_ = std::make_unique<bus::Subscriber<op_t>>(bus, bus::kChannelOp, [this](const op_t&) {
    if (op_count_++ == 0) first_op_wall_s_ = WallNowS();
  });
}

void BusLog::Narrow() {
  dbhg_status_sub_.reset();
  hierarchy_sub_.reset();
  ubf_status_sub_.reset();
  power_sub_.reset();
}

void BusLog::JoinLockstep() {
  lockstep_ = std::make_unique<bus::LockstepParticipant>(bus_, "listener", nullptr);
}

void BusLog::Handle(int timeout_ms) { bus_->Handle(timeout_ms); }

bool BusLog::HandleUntil(const std::function<bool()>& done, double timeout_s) {
  const double end = WallNowS() + timeout_s;
  while (!done()) {
    if (WallNowS() >= end) return false;
    bus_->Handle(20);
  }
  return true;
}

void BusLog::OnDbhgStatus(const dbhg_status_t& m) {
  ++dbhg_status_count_;
  const double sim_s = static_cast<double>(m.header.utime) * 1e-6;
  for (const dbhg_item_t& item : m.items) {
    auto [it, inserted] = ops_.try_emplace(item.op_id);
    OpHistory& op = it->second;
    if (inserted) {
      op.op_id = item.op_id;
      op.name = item.name;
      op_order_.push_back(item.op_id);
    }
    const bool changed = op.changes.empty() || op.last().status != item.status ||
                         op.last().hierarchy_id != item.hierarchy_id ||
                         op.last().behaviors != item.behaviors;
    if (changed) {
      op.changes.push_back(
          ItemChange{sim_s, item.status, item.hierarchy_id, item.behaviors, item.explanation});
    }
  }
}

void BusLog::OnHierarchy(const ubf_hierarchy_t& m) {
  auto& slot = hierarchies_[m.hierarchy_id];
  if (!slot) slot = std::make_unique<ubf_hierarchy_t>();
  *slot = m;
}

void BusLog::OnUbfStatus(const ubf_status_t& m) {
  ++ubf_status_count_;
  RunStats& run = runs_[m.hierarchy_id];
  ++run.statuses;
  const int w = m.winner[0];
  if (w >= 0 && std::find(run.velocity_winners.begin(), run.velocity_winners.end(), w) ==
                    run.velocity_winners.end()) {
    run.velocity_winners.push_back(w);
  }
}

void BusLog::OnPower(const power_t& m) {
  ++power_count_;
  for (int i = 0; i < m.count && i < 8; ++i) {
    const int d = m.device[i];
    if (d < 0 || d >= 8) continue;
    device_state_[d] = m.state[i];
    if (m.state[i] == device_t::STATE_FAILED && failed_since_s_[d] < 0) {
      failed_since_s_[d] = static_cast<double>(m.header.utime) * 1e-6;
    }
  }
}

void BusLog::OnTruth(const truth_t& m) {
  ++truth_count_;
  truth_ = m;
  for (int i = 0; i < m.target_count && i < 16; ++i) {
    target_state_since_s_.try_emplace({i, m.target_state[i]},
                                      static_cast<double>(m.header.utime) * 1e-6);
  }
}

std::vector<const OpHistory*> BusLog::Ops() const {
  std::vector<const OpHistory*> r;
  for (std::int64_t id : op_order_) r.push_back(&ops_.at(id));
  return r;
}

const OpHistory* BusLog::LastOp(const std::string& name) const {
  const OpHistory* found = nullptr;
  for (std::int64_t id : op_order_) {
    const OpHistory& op = ops_.at(id);
    if (op.name == name) found = &op;
  }
  return found;
}

const ubf_hierarchy_t* BusLog::Hierarchy(std::int64_t id) const {
  auto it = hierarchies_.find(id);
  return it == hierarchies_.end() ? nullptr : it->second.get();
}

const RunStats* BusLog::Run(std::int64_t id) const {
  auto it = runs_.find(id);
  return it == runs_.end() ? nullptr : &it->second;
}

std::vector<std::string> BusLog::BehaviorNames(const ubf_hierarchy_t& h) {
  std::vector<std::string> names;
  for (int i = 0; i < h.node_count && i < ubf_hierarchy_t::MAX_NODES; ++i) {
    if (h.nodes[i].kind == ubf_node_t::KIND_BEHAVIOR) {
      names.emplace_back(bus::GetName(h.nodes[i].name));
    }
  }
  return names;
}

int BusLog::DeviceState(int device) const {
  return device >= 0 && device < 8 ? device_state_[device] : -1;
}

double BusLog::FailedSinceS(int device) const {
  return device >= 0 && device < 8 ? failed_since_s_[device] : -1.0;
}

double BusLog::TargetStateSinceS(int i, std::int8_t state) const {
  auto it = target_state_since_s_.find({i, state});
  return it == target_state_since_s_.end() ? -1.0 : it->second;
}

// ---------------------------------------------------------------------------------------------
// Stack

namespace {

std::vector<std::string> Concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::string Tail(const std::string& path, int lines) {
  std::ifstream in(path);
  std::deque<std::string> last;
  for (std::string line; std::getline(in, line);) {
    if (line.size() > 400) line = line.substr(0, 400) + " ...";
    last.push_back(line);
    if (static_cast<int>(last.size()) > lines) last.pop_front();
  }
  std::string r;
  for (const std::string& l : last) r += "    " + l + "\n";
  return r;
}

}  // namespace

namespace {

// Lockstep CPU placement (StackOptions::placement): per process, the CPUs it may run on.
struct Placement {
  std::map<std::string, std::vector<int>> cpus;  // by short name: sim, controller, ...
  const std::vector<int>& Of(const std::string& name) const {
    static const std::vector<int> anywhere;
    const auto it = cpus.find(name);
    return it == cpus.end() ? anywhere : it->second;
  }
};

Placement PlaceOnCpus(std::string placement) {
  if (placement == "split") placement = "sim:controller,sequencer,deliberator,recorder";
  if (placement == "controller") placement = "controller:sim,sequencer,deliberator,recorder";
  Placement p;
  if (placement == "none") return p;
  const std::size_t colon = placement.find(':');
  if (colon == std::string::npos) {
    throw std::runtime_error("Stack: placement '" + placement +
                             "' is none of split, controller, none, FIRST:REST");
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return p;
  std::vector<int> cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  }
  if (cpus.size() < 2) return p;
  const std::vector<int> first(cpus.begin(), cpus.begin() + 1);
  const std::vector<int> others(cpus.begin() + 1, cpus.end());
  auto assign = [&p](const std::string& names, const std::vector<int>& on) {
    std::stringstream in(names);
    std::string name;
    while (std::getline(in, name, ',')) p.cpus[name] = on;
  };
  assign(placement.substr(0, colon), first);
  assign(placement.substr(colon + 1), others);
  return p;
}

}  // namespace

Stack::Stack(const StackOptions& o, const Executables& exe, BusLog* log) : options_(o) {
  const Placement cpus = PlaceOnCpus(o.placement);
  if (o.behaviors.empty()) throw std::runtime_error("Stack: no --behaviors library");
  const std::string url = bus::kDefaultLcmUrl;
  const std::string& out = o.out_dir;
  std::string participants = "controller,sequencer,deliberator";
  if (o.with_recorder) {
    participants += ",recorder";
    recorder_ = std::make_unique<Process>(
        Concat({exe.recorder, "--lcm-url", url, "--out", out, "--lockstep"}, o.recorder_args),
        out + "/recorder.log", cpus.Of("recorder"));
  }
  if (o.listener_participates) {
    participants += ",listener";
    log->JoinLockstep();
  }
  // Ids from the seed, as run_trial.sh derives them: one seed, the same messages.
  const std::string id_base = std::to_string(static_cast<std::int64_t>(o.seed) * 1'000'000'000 + 1);
  controller_ = std::make_unique<Process>(
      Concat({exe.controller, "--lcm-url", url, "--lockstep"}, o.controller_args),
      out + "/controller.log", cpus.Of("controller"));
  std::vector<std::string> seq{exe.sequencer, "--lcm-url", url, "--lockstep", "--id-base", id_base};
  for (const std::string& b : o.behaviors) seq.insert(seq.end(), {"--behaviors", b});
  sequencer_ = std::make_unique<Process>(seq, out + "/sequencer.log", cpus.Of("sequencer"));
  deliberator_ = std::make_unique<Process>(
      std::vector<std::string>{exe.deliberator, "--lcm-url", url, "--plan", o.plan, "--strategy",
                               o.strategy, "--json-summary", out + "/deliberator.json",
                               "--lockstep", "--op-id-base", id_base},
      out + "/deliberator.log", cpus.Of("deliberator"));
  sim_ = std::make_unique<Process>(
      Concat({exe.sim, "--lcm-url", url, "--world", o.world, "--seed", std::to_string(o.seed),
              "--lockstep", "--lockstep-with", participants},
             o.sim_args),
      out + "/sim.log", cpus.Of("sim"));
  // Frame 1 follows the roll call: its DBHG_STATUS says every participant has joined.
  const bool up = log->HandleUntil(
      [&] {
        return log->seen_dbhg_status() || !controller_->Running() || !sequencer_->Running() ||
               !sim_->Running() || !deliberator_->Running();
      },
      o.start_timeout_s);
  if (!up || !log->seen_dbhg_status()) {
    const std::string tails = LogTails();
    StopAll();
    throw std::runtime_error("the stack did not come up within " +
                             std::to_string(o.start_timeout_s) +
                             " s (no DBHG_STATUS after the roll call; p2at_sim's log names "
                             "whom it waited for)\n" +
                             tails);
  }
}

Stack::~Stack() { StopAll(); }

std::vector<Process*> Stack::Processes() {
  std::vector<Process*> all{sim_.get(), controller_.get(), sequencer_.get(), deliberator_.get()};
  if (recorder_ != nullptr) all.push_back(recorder_.get());
  return all;
}

void Stack::StopAll() {
  for (std::unique_ptr<Process>* p :
       {&deliberator_, &recorder_, &sequencer_, &controller_, &sim_}) {
    if (*p) (*p)->Stop(1.0);
  }
}

std::vector<std::pair<std::string, int>> Stack::ExitStatuses() const {
  std::vector<std::pair<std::string, int>> r;
  for (const std::unique_ptr<Process>* p :
       {&sim_, &controller_, &sequencer_, &deliberator_, &recorder_}) {
    if (*p) r.emplace_back((*p)->name(), (*p)->exit_status());
  }
  return r;
}

std::string Stack::LogTails(int lines) const {
  std::ostringstream s;
  for (const std::unique_ptr<Process>* p :
       {&sim_, &controller_, &sequencer_, &deliberator_, &recorder_}) {
    if (!*p) continue;
    s << "  --- " << (*p)->name() << " (" << (*p)->log_path() << "), exit "
      << (*p)->exit_status() << ":\n"
      << Tail((*p)->log_path(), lines);
  }
  return s.str();
}

// ---------------------------------------------------------------------------------------------

const char* ItemStatusName(int status) {
  switch (status) {
    case dbhg_item_t::QUEUED: return "queued";
    case dbhg_item_t::PLANNED: return "planned";
    case dbhg_item_t::PLAN_FAILED: return "plan_failed";
    case dbhg_item_t::DISPATCHED: return "dispatched";
    case dbhg_item_t::RUNNING: return "running";
    case dbhg_item_t::COMPLETE: return "complete";
    case dbhg_item_t::FAILED: return "failed";
    case dbhg_item_t::CANCELLED: return "cancelled";
    default: return "unknown";
  }
}

std::string Describe(const BusLog& log) {
  std::ostringstream s;
  s << "sim time " << log.sim_s() << " s, delivered " << log.truth().delivered << "\n";
  for (const OpHistory* op : log.Ops()) {
    s << "  OP " << op->op_id << " " << op->name << ":\n";
    for (const ItemChange& c : op->changes) {
      s << "    t=" << c.sim_s << " " << ItemStatusName(c.status) << " hierarchy "
        << c.hierarchy_id << " [";
      for (std::size_t i = 0; i < c.behaviors.size(); ++i) s << (i ? " " : "") << c.behaviors[i];
      s << "]";
      for (const std::string& e : c.explanation) s << " | " << e;
      s << "\n";
    }
  }
  return s.str();
}

}  // namespace dbhg::integration

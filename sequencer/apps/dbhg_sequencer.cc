// dbhg_sequencer: the DBHG Sequencer's Behavior Executive on the bus, or over a script.
//   dbhg_sequencer --behaviors LIB.yaml [--behaviors ADDON.yaml] [--lcm-url URL]
//   dbhg_sequencer --behaviors LIB.yaml --script EVENTS.yaml
// Live, it reads DBHG_OP, P2AT_POWER and UBF_STATUS, and sends UBF_HIERARCHY, P2AT_DEVICE_CMD and
// DBHG_STATUS (docs/CONTRACTS.md, docs/EXECUTIVE.md). With --script it runs the same executive
// over a timeline with no bus and prints the dispatch log as JSON, one object per line.

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "lcmtypes/bus/bus.h"
#include "sequencer/executive.h"
#include "sequencer/hierarchy_msg.h"
#include "sequencer/library_loader.h"
#include "sequencer/planner.h"
#include "sequencer/robot_clock.h"
#include "sequencer/script.h"

namespace {

using dbhg::sequencer::DeviceCommand;
using dbhg::sequencer::Executive;
using dbhg::sequencer::ExecutiveOptions;
using dbhg::sequencer::HierarchyDispatch;
using dbhg::sequencer::LogEntry;

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int /*signal*/) { g_stop = 1; }

constexpr char kUsage[] =
    "usage: dbhg_sequencer --behaviors LIB.yaml [--behaviors ADDON.yaml ...]\n"
    "                      [--script EVENTS.yaml] [--lcm-url URL] [--resend-ms N]\n"
    "                      [--switch-on-timeout-s S] [--status-period-ms N]\n"
    "                      [--keep-on DEVICE ...] [--quiet]\n"
    "\n"
    "The DBHG Behavior Executive. Live (no --script): reads DBHG_OP, P2AT_POWER, UBF_STATUS;\n"
    "sends UBF_HIERARCHY, P2AT_DEVICE_CMD, DBHG_STATUS; logs its decisions as JSON lines on\n"
    "stdout. With --script: runs the same executive over the script's timeline, no bus, and\n"
    "prints the dispatch log (format: docs/EXECUTIVE.md).\n"
    "  --behaviors FILE        behavior library; repeat for add-ons (required)\n"
    "  --script FILE           run a script instead of the bus\n"
    "  --lcm-url URL           default udpm://239.255.76.67:7667?ttl=0\n"
    "  --resend-ms N           resend a hierarchy or device command until echoed (default 250)\n"
    "  --switch-on-timeout-s S a device switched on must publish within S (default 5)\n"
    "  --status-period-ms N    DBHG_STATUS at least this often (default 1000)\n"
    "  --keep-on DEVICE        never switch DEVICE off (sonar, laser, camera, gripper, bumpers)\n"
    "  --quiet                 no log lines on stdout (live only)\n";

[[noreturn]] void BadInput(const std::string& message) {
  std::cerr << "dbhg_sequencer: " << message << "\n(see dbhg_sequencer --help)\n";
  std::exit(2);
}

long ParseLong(const std::string& flag, const std::string& text, long min, long max) {
  try {
    std::size_t used = 0;
    const long value = std::stol(text, &used);
    if (used == text.size() && value >= min && value <= max) return value;
  } catch (const std::exception&) {
  }
  BadInput(flag + " '" + text + "': expected an integer in [" + std::to_string(min) + ", " +
           std::to_string(max) + "]");
}

std::int64_t MonotonicMicros() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

std::int64_t RealtimeMicros() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

// The bus side of the executive's decisions.
class BusOutput : public dbhg::sequencer::ExecutiveOutput {
 public:
  BusOutput(dbhg::bus::Bus* bus, const dbhg::sequencer::RobotClock* clock, bool quiet)
      : clock_(clock),
        hierarchy_(bus, dbhg::bus::kChannelHierarchy),
        devices_(bus, dbhg::bus::kChannelDeviceCmd),
        quiet_(quiet),
        msg_(std::make_unique<dbhg::ubf_hierarchy_t>()) {}

  void SendHierarchy(const HierarchyDispatch& dispatch) override {
    std::string error;
    if (!dbhg::sequencer::ToMessage(dispatch, clock_->stamp(), hierarchy_seq_++, msg_.get(),
                                    &error)) {
      // CheckFits ran when the item was planned; reaching here is a programming error.
      std::cerr << "dbhg_sequencer: hierarchy " << dispatch.hierarchy_id << " not sent: " << error
                << "\n";
      return;
    }
    if (!hierarchy_.Publish(*msg_)) {
      std::cerr << "dbhg_sequencer: publishing UBF_HIERARCHY failed\n";
    }
  }

  void SendDevices(const DeviceCommand& command) override {
    dbhg::device_cmd_t msg;
    dbhg::sequencer::ToMessage(command, clock_->stamp(), devices_seq_++, &msg);
    if (!devices_.Publish(msg)) std::cerr << "dbhg_sequencer: publishing P2AT_DEVICE_CMD failed\n";
  }

  void Log(const LogEntry& entry) override {
    if (quiet_) return;
    // Live lines carry the robot's time (sim time in lockstep), as every stamp sent does.
    LogEntry stamped = entry;
    stamped.time_us = clock_->stamp();
    std::cout << dbhg::sequencer::LogEntryToJson(stamped) << std::endl;
  }

 private:
  const dbhg::sequencer::RobotClock* clock_;
  dbhg::bus::Publisher<dbhg::ubf_hierarchy_t> hierarchy_;
  dbhg::bus::Publisher<dbhg::device_cmd_t> devices_;
  bool quiet_;
  std::unique_ptr<dbhg::ubf_hierarchy_t> msg_;
  std::int64_t hierarchy_seq_ = 0;
  std::int64_t devices_seq_ = 0;
};

int RunLive(const dbhg::sequencer::Library& library, const std::string& url,
            ExecutiveOptions options, std::int64_t status_period_us, bool quiet) {
  std::string error;
  auto bus = dbhg::bus::Bus::Open(url, &error);
  if (!bus) BadInput(error);
  // Ids stay unique across restarts: they start at the start time in microseconds, and a run
  // sends far fewer than one hierarchy per microsecond.
  const std::int64_t start_id = RealtimeMicros();
  options.first_hierarchy_id = start_id;
  options.first_request_id = start_id;
  // Resends and switch-on timeouts count sim time in lockstep, wall time otherwise.
  dbhg::sequencer::RobotClock clock;
  BusOutput output(bus.get(), &clock, quiet);
  auto now = [&clock] { return clock.Now(MonotonicMicros()); };
  Executive executive(
      &library,
      [](const dbhg::sequencer::Library& lib, const dbhg::sequencer::Op& op,
         const dbhg::sequencer::PlanContext& context) {
        return dbhg::sequencer::PlanOp(lib, op, context);
      },
      &output, options);

  dbhg::bus::Subscriber<dbhg::op_t> ops(
      bus.get(), dbhg::bus::kChannelOp,
      [&](const dbhg::op_t& msg) {
        dbhg::sequencer::Op op;
        dbhg::sequencer::OpCommand command{};
        std::string why;
        if (dbhg::sequencer::FromMessage(msg, &op, &command, &why)) {
          executive.OnOp(now(), op, command);
        } else {
          executive.OnBadOp(now(), msg.op_id, msg.name, why);
        }
      },
      [&](const dbhg::op_t& msg, const char* reason) {
        executive.OnBadOp(now(), msg.op_id, msg.name, reason);
      });
  dbhg::bus::Subscriber<dbhg::power_t> power(
      bus.get(), dbhg::bus::kChannelPower, [&](const dbhg::power_t& msg) {
        clock.OnStamp(msg.header.utime, std::nullopt, MonotonicMicros());
        executive.OnPower(now(), dbhg::sequencer::FromMessage(msg));
      });
  dbhg::bus::Subscriber<dbhg::ubf_status_t> status(
      bus.get(), dbhg::bus::kChannelUbfStatus, [&](const dbhg::ubf_status_t& msg) {
        clock.OnStamp(msg.header.utime, msg.mode == dbhg::ubf_status_t::MODE_LOCKSTEP,
                      MonotonicMicros());
        executive.OnStatus(now(), dbhg::sequencer::FromMessage(msg));
      });
  dbhg::bus::Publisher<dbhg::dbhg_status_t> status_out(bus.get(), dbhg::bus::kChannelDbhgStatus);

  std::cerr << "dbhg_sequencer: " << library.behaviors.size() << " behaviors, on " << url
            << ", first hierarchy id " << start_id << "\n";
  std::int64_t last_status_us = -status_period_us;
  std::int64_t status_seq = 0;
  dbhg::dbhg_status_t status_msg;
  while (g_stop == 0) {
    if (bus->Handle(20) < 0) {
      if (g_stop != 0 || errno == EINTR) continue;  // a signal interrupted the wait
      std::cerr << "dbhg_sequencer: LCM handle failed\n";
      return 1;
    }
    executive.Tick(now());
    // The heartbeat is on the wall clock: the deliberator watches it even before a frame.
    const std::int64_t wall_us = MonotonicMicros();
    if (executive.TakeChanged() || wall_us - last_status_us >= status_period_us) {
      dbhg::sequencer::ToStatusMessage(executive, clock.stamp(), status_seq++, &status_msg);
      dbhg::bus::FillInputRejects({&ops.rejects(), &power.rejects(), &status.rejects()},
                                  &status_msg);
      status_out.Publish(status_msg);
      last_status_us = wall_us;
    }
  }
  std::cerr << "dbhg_sequencer: stopping\n";
  return 0;
}

}  // namespace

int Main(int argc, char** argv) {
  std::vector<std::string> libraries;
  std::string script_path;
  std::string url = dbhg::bus::kDefaultLcmUrl;
  ExecutiveOptions options;
  std::int64_t status_period_us = 1'000'000;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) BadInput(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "-h" || arg == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (arg == "--behaviors") {
      libraries.push_back(value());
    } else if (arg == "--script") {
      script_path = value();
    } else if (arg == "--lcm-url") {
      url = value();
    } else if (arg == "--resend-ms") {
      options.resend_period_us = ParseLong(arg, value(), 1, 60'000) * 1000;
    } else if (arg == "--switch-on-timeout-s") {
      options.switch_on_timeout_us = ParseLong(arg, value(), 1, 600) * 1'000'000;
    } else if (arg == "--status-period-ms") {
      status_period_us = ParseLong(arg, value(), 10, 60'000) * 1000;
    } else if (arg == "--keep-on") {
      const std::string name = value();
      const auto device = dbhg::sequencer::ParseDevice(name);
      if (!device || !dbhg::sequencer::Switchable(*device)) {
        BadInput("--keep-on '" + name +
                 "': valid devices are sonar, laser, camera, gripper, bumpers");
      }
      options.keep_on.insert(*device);
    } else if (arg == "--quiet") {
      quiet = true;
    } else {
      BadInput("unknown argument '" + arg + "'");
    }
  }
  if (libraries.empty()) BadInput("--behaviors LIB.yaml is required");

  dbhg::sequencer::Library library;
  try {
    library = dbhg::sequencer::LoadLibrary(libraries);
  } catch (const dbhg::sequencer::LoadError& e) {
    std::cerr << "dbhg_sequencer: " << e.what() << "\n";
    return 2;
  }
  for (const auto& warning : library.warnings) {
    std::cerr << "dbhg_sequencer: warning: " << warning << "\n";
  }

  if (!script_path.empty()) {
    dbhg::sequencer::Script script;
    try {
      script = dbhg::sequencer::LoadScript(script_path);
    } catch (const dbhg::sequencer::LoadError& e) {
      std::cerr << "dbhg_sequencer: " << e.what() << "\n";
      return 2;
    }
    dbhg::sequencer::RunScript(
        library, script,
        [](const dbhg::sequencer::Library& lib, const dbhg::sequencer::Op& op,
           const dbhg::sequencer::PlanContext& context) {
          return dbhg::sequencer::PlanOp(lib, op, context);
        },
        &std::cout);
    return 0;
  }

  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  return RunLive(library, url, options, status_period_us, quiet);
}

int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "dbhg_sequencer: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "dbhg_sequencer: unknown error\n";
  }
  return 1;
}

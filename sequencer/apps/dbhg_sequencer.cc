// dbhg_sequencer: the DBHG Sequencer's Behavior Executive on the bus, or over a script.
//   dbhg_sequencer --behaviors LIB.yaml [--behaviors ADDON.yaml] [--lcm-url URL]
//   dbhg_sequencer --behaviors LIB.yaml --script EVENTS.yaml
// Live, it reads DBHG_OP, P2AT_POWER and UBF_STATUS, and sends UBF_HIERARCHY (UBF_CHUNK for one
// larger than a fragment), P2AT_DEVICE_CMD and DBHG_STATUS (docs/CONTRACTS.md,
// docs/EXECUTIVE.md). With --script it runs the same executive over a timeline with no bus and
// prints the dispatch log as JSON, one object per line.

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "common/cli.h"
#include "lcmtypes/bus/auth.h"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/chunks.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "lcmtypes/bus/lcm_log.h"
#include "lcmtypes/bus/lockstep.h"
#include "lcmtypes/bus/replay.h"
#include "sequencer/apps/journal.h"
#include "sequencer/apps/sequencer_node.h"
#include "sequencer/executive.h"
#include "sequencer/hierarchy_msg.h"
#include "sequencer/library_loader.h"
#include "sequencer/planner.h"
#include "sequencer/script.h"

namespace {

using dbhg::sequencer::ExecutiveOptions;

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int /*signal*/) { g_stop = 1; }

constexpr char kAbout[] =
    "usage: dbhg_sequencer --behaviors LIB.yaml [--behaviors ADDON.yaml ...]\n"
    "                      [--script EVENTS.yaml | --replay BUS.lcmlog] [--lcm-url URL]\n"
    "                      [--resend-ms N] [--chunk-above N]\n"
    "                      [--switch-on-timeout-s S] [--status-period-ms N]\n"
    "                      [--keep-on DEVICE ...] [--lockstep [--journal PATH]] [--id-base N]\n"
    "                      [--quiet]\n"
    "\n"
    "The DBHG Behavior Executive. Live (no --script): reads DBHG_OP, P2AT_POWER, UBF_STATUS;\n"
    "sends UBF_HIERARCHY, P2AT_DEVICE_CMD, DBHG_STATUS; logs its decisions as JSON lines on\n"
    "stdout. With --script: runs the same executive over the script's timeline, no bus, and\n"
    "prints the dispatch log (format: docs/EXECUTIVE.md).";

[[noreturn]] void BadInput(const std::string& message) {
  dbhg::cli::Fail("dbhg_sequencer", message);
}

std::int64_t MonotonicMicros() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

// The node's messages onto the bus.
class BusOutputs : public dbhg::sequencer::NodeOutputs {
 public:
  explicit BusOutputs(dbhg::bus::Bus* bus)
      : hierarchy_(bus, dbhg::bus::kChannelHierarchy, dbhg::bus::kMaxHierarchyBytes),
        chunks_(bus, dbhg::bus::kChannelHierarchyChunk, dbhg::bus::kMaxChunkBytes),
        devices_(bus, dbhg::bus::kChannelDeviceCmd),
        status_(bus, dbhg::bus::kChannelDbhgStatus) {}
  /// UBF_HIERARCHY and P2AT_DEVICE_CMD carry `session`'s trailer (DBHG_STATUS stays plain).
  void Authenticate(dbhg::bus::auth::Session* session) {
    hierarchy_signer_ = session->MakeSigner();
    hierarchy_.Authenticate(hierarchy_signer_);
    devices_.Authenticate(session->MakeSigner());
  }
  void Hierarchy(const std::vector<std::uint8_t>& bytes) override {
    Count(hierarchy_.Publish(bytes.data(), bytes.size()), "UBF_HIERARCHY");
  }
  // The chunks carry the signed hierarchy's bytes; the controller verifies the whole datagram.
  void HierarchyChunk(const std::uint8_t* data, std::size_t size) override {
    Count(chunks_.Publish(data, size), "UBF_CHUNK");
  }
  dbhg::bus::auth::Signer* HierarchySigner() override { return hierarchy_signer_; }
  void Devices(const dbhg::device_cmd_t& msg) override {
    Count(devices_.Publish(msg), "P2AT_DEVICE_CMD");
  }
  void Status(const dbhg::dbhg_status_t& msg) override {
    Count(status_.Publish(msg), "DBHG_STATUS");
  }
  int TakePublished() {
    const int n = published_;
    published_ = 0;
    return n;
  }

 private:
  void Count(bool ok, const char* channel) {
    if (ok) {
      ++published_;
    } else {
      std::cerr << "dbhg_sequencer: publishing " << channel << " failed\n";
    }
  }
  dbhg::bus::RawPublisher hierarchy_;
  dbhg::bus::RawPublisher chunks_;
  dbhg::bus::auth::Signer* hierarchy_signer_ = nullptr;
  dbhg::bus::Publisher<dbhg::device_cmd_t> devices_;
  dbhg::bus::Publisher<dbhg::dbhg_status_t> status_;
  int published_ = 0;
};

// The node's outputs, silenced while a journal is replayed.
class GatedOutputs : public dbhg::sequencer::NodeOutputs {
 public:
  explicit GatedOutputs(dbhg::sequencer::NodeOutputs* live) : live_(live) {}
  void Open() { open_ = true; }
  void Hierarchy(const std::vector<std::uint8_t>& bytes) override {
    if (open_) live_->Hierarchy(bytes);
  }
  void HierarchyChunk(const std::uint8_t* data, std::size_t size) override {
    if (open_) live_->HierarchyChunk(data, size);
  }
  dbhg::bus::auth::Signer* HierarchySigner() override { return live_->HierarchySigner(); }
  void Devices(const dbhg::device_cmd_t& msg) override {
    if (open_) live_->Devices(msg);
  }
  void Status(const dbhg::dbhg_status_t& msg) override {
    if (open_) live_->Status(msg);
  }

 private:
  dbhg::sequencer::NodeOutputs* live_;
  bool open_ = false;
};

int RunLive(const dbhg::sequencer::Library& library, const std::string& url,
            const dbhg::sequencer::NodeOptions& options, bool quiet, const std::string& key,
            const std::string& journal_path) {
  namespace auth = dbhg::bus::auth;
  std::unique_ptr<auth::Session> session;
  if (!key.empty()) {
    session = auth::OpenOrExit(
        key, "dbhg_sequencer",
        options.lockstep ? auth::CounterMode::kSequence : auth::CounterMode::kClock);
  }
  std::string error;
  auto bus = dbhg::bus::Bus::Open(url, &error);
  if (!bus) BadInput(error);
  BusOutputs outputs(bus.get());
  if (session) outputs.Authenticate(session.get());
  GatedOutputs gated(&outputs);
  std::ostream* log = quiet ? nullptr : &std::cout;
  dbhg::sequencer::SequencerNode node(&library, options, &gated, log);

  // The journal subscribes first, so that a datagram is in it before the node acts on it.
  dbhg::sequencer::SequencerJournal journal;
  if (!journal_path.empty()) {
    if (!journal.Open(journal_path, &error)) BadInput(error);
    journal.Subscribe(bus.get());
  }
  std::int64_t replayed_to = -1;  // frames up to it were acted on by the process before
  std::unique_ptr<dbhg::bus::LockstepParticipant> lockstep;
  if (options.lockstep) {
    lockstep = std::make_unique<dbhg::bus::LockstepParticipant>(
        bus.get(), "sequencer", [&](const dbhg::frame_t& frame) {
          // Acted on before the restart, its acknowledgement lost with the process: answer it,
          // do not act again.
          if (frame.header.frame <= replayed_to) return;
          node.ActOnFrame(frame);
          if (!journal_path.empty()) journal.MarkActed(frame.header.frame);
          lockstep->CountPublished(outputs.TakePublished());
        });
    lockstep->Require(dbhg::frame_t::HAS_POWER);
  }
  dbhg::sequencer::NodeSubscriptions subscriptions(bus.get(), &node, options.lockstep,
                                                   lockstep.get());
  node.SetStatusFill([&](dbhg::dbhg_status_t* m) { subscriptions.FillInputRejects(m); });
  if (session) subscriptions.Authenticate(session.get());
  if (!journal.previous().empty()) {
    node.SetLog(nullptr);
    replayed_to = dbhg::sequencer::ReplayJournal(journal.previous(), &node, &subscriptions);
    node.SetLog(log);
    std::cerr << "dbhg_sequencer: --journal " << journal_path << ": took up frames 1 to "
              << replayed_to << " of the process before (first hierarchy id "
              << node.first_hierarchy_id() << ")\n";
  }
  dbhg::bus::ConfigureReceive(bus.get(), "dbhg_sequencer", dbhg::bus::ReceiveMode::kDirect);
  gated.Open();

  std::cerr << "dbhg_sequencer: " << library.behaviors.size() << " behaviors, on " << url << ", "
            << (options.lockstep ? "lockstep" : "real time");
  if (!options.lockstep) std::cerr << ", first hierarchy id " << node.first_hierarchy_id();
  std::cerr << "\n";
  while (g_stop == 0) {
    if (bus->Handle(20) < 0) {
      if (g_stop != 0 || errno == EINTR) continue;  // a signal interrupted the wait
      std::cerr << "dbhg_sequencer: LCM handle failed\n";
      return 1;
    }
    if (!options.lockstep) node.TickRealtime(MonotonicMicros());
  }
  std::cerr << "dbhg_sequencer: stopping";
  if (node.executive() != nullptr) {
    std::cerr << " (" << node.executive()->total_resends() << " hierarchy resends)";
  }
  if (lockstep) {
    std::cerr << " after " << lockstep->frames_acted() << " lockstep frames (first hierarchy id "
              << node.first_hierarchy_id() << ")";
  }
  std::cerr << "\n";
  if (session) std::cerr << session->Report();
  return 0;
}

// A replay's outputs: checked against the recorded ones.
class ReplayOutputs : public dbhg::sequencer::NodeOutputs {
 public:
  explicit ReplayOutputs(dbhg::bus::OutputCheck* check) : check_(check) {}
  void Hierarchy(const std::vector<std::uint8_t>& bytes) override {
    check_->CheckBytes<dbhg::ubf_hierarchy_t>(dbhg::bus::kChannelHierarchy.name(), bytes);
  }
  void HierarchyChunk(const std::uint8_t* data, std::size_t size) override {
    check_->CheckBytes<dbhg::ubf_chunk_t>(dbhg::bus::kChannelHierarchyChunk.name(),
                                          std::vector<std::uint8_t>(data, data + size));
  }
  void Devices(const dbhg::device_cmd_t& msg) override {
    check_->Check(dbhg::bus::kChannelDeviceCmd.name(), msg);
  }
  void Status(const dbhg::dbhg_status_t& msg) override {
    check_->Check(dbhg::bus::kChannelDbhgStatus.name(), msg);
  }

 private:
  dbhg::bus::OutputCheck* check_;
};

// The first id the recorded sequencer used: its hierarchy and request counters both start there.
std::int64_t FirstRecordedId(const std::vector<dbhg::bus::LogEvent>& events) {
  std::int64_t first = -1;
  auto take = [&first](std::int64_t id) {
    if (id > 0 && (first < 0 || id < first)) first = id;
  };
  for (const auto& e : events) {
    if (e.channel == dbhg::bus::kChannelHierarchy) {
      dbhg::ubf_hierarchy_t m;
      if (m.decode(e.data.data(), 0, static_cast<int>(e.data.size())) > 0) take(m.hierarchy_id);
    } else if (e.channel == dbhg::bus::kChannelHierarchyChunk) {
      dbhg::bus::ChunkView c;
      if (dbhg::bus::DecodeChunk(e.data.data(), e.data.size(), &c)) take(c.hierarchy_id);
    } else if (e.channel == dbhg::bus::kChannelDeviceCmd) {
      dbhg::device_cmd_t m{};
      if (m.decode(e.data.data(), 0, static_cast<int>(e.data.size())) > 0) take(m.request_id);
    }
  }
  return first;
}

// dbhg_sequencer --replay: the recorded inputs into a fresh executive, its outputs checked
// (docs/CONTRACTS.md, "Replay").
int RunReplay(const dbhg::sequencer::Library& library, const std::string& path,
              dbhg::sequencer::NodeOptions options, bool id_base_given) {
  using dbhg::bus::kChannelDbhgStatus;
  using dbhg::bus::kChannelDeviceCmd;
  using dbhg::bus::kChannelHierarchy;
  using dbhg::bus::kChannelHierarchyChunk;
  std::vector<dbhg::bus::LogEvent> events;
  std::string error;
  if (!dbhg::bus::ReadLog(path, &events, &error)) BadInput("--replay: " + error);
  const std::vector<std::string> inputs{dbhg::bus::kChannelPower.name(),
                                        dbhg::bus::kChannelUbfStatus.name(),
                                        dbhg::bus::kChannelOp.name()};
  const dbhg::bus::FramedLog framed = dbhg::bus::FrameInputs(events, inputs);
  auto bus = dbhg::bus::Bus::Open("memq://", &error);  // subscribers only: nothing is sent
  if (!bus) BadInput(error);
  const bool lockstep = framed.lockstep;
  std::int64_t first_frame = 1;
  for (const auto& f : framed.frames) {
    if (f.number >= 1) {
      first_frame = f.number;
      break;
    }
  }
  const std::int64_t first_id = FirstRecordedId(events);
  if (!id_base_given && first_id > 0) {
    options.id_base = lockstep ? first_id - 1000 * first_frame : first_id;
  }
  // The log ends while the last frame's outputs are under way: those are not compared.
  const std::int64_t last_frame = lockstep && !framed.frames.empty()
                                      ? framed.frames.back().number - 1
                                      : std::numeric_limits<std::int64_t>::max();
  const std::int64_t first_compared = lockstep ? 1 : std::numeric_limits<std::int64_t>::min();
  dbhg::bus::OutputCheck check(events,
                               {kChannelHierarchy.name(), kChannelHierarchyChunk.name(),
                                kChannelDeviceCmd.name(), kChannelDbhgStatus.name()},
                               first_compared, last_frame);
  ReplayOutputs outputs(&check);
  std::int64_t replay_clock_us = 0;
  options.lockstep = lockstep;
  options.monotonic_us = [&replay_clock_us] { return replay_clock_us; };
  dbhg::sequencer::SequencerNode node(&library, options, &outputs, nullptr);
  // The live process's subscriptions, handed the recorded datagrams.
  dbhg::sequencer::NodeSubscriptions subscriptions(bus.get(), &node, lockstep);
  node.SetStatusFill([&](dbhg::dbhg_status_t* m) { subscriptions.FillInputRejects(m); });
  auto feed = [&](const dbhg::bus::LogEvent& e) {
    subscriptions.Inject(e.channel, e.data.data(), e.data.size());
  };
  std::int64_t frames = 0;
  if (lockstep) {
    for (const auto& f : framed.frames) {
      if (f.number < 1 || f.number > last_frame) continue;  // the roll call; the cut last frame
      for (const std::string& channel : inputs) {
        const auto it = f.inputs.find(channel);
        if (it == f.inputs.end()) continue;
        for (const auto* e : it->second) feed(*e);
      }
      dbhg::frame_t frame{};
      frame.decode(f.frame->data.data(), 0, static_cast<int>(f.frame->data.size()));
      node.ActOnFrame(frame);
      ++frames;
    }
  } else {
    // Real time: the inputs in recorded order at their receive times, the executive ticked after
    // each and every 20 ms between (as the live loop does). The interleaving with the process's
    // own timers is not in the log, so some outputs may differ (docs/CONTRACTS.md).
    for (const auto& e : events) {
      if (std::find(inputs.begin(), inputs.end(), e.channel) == inputs.end()) continue;
      while (replay_clock_us > 0 && e.timestamp - replay_clock_us > 20'000) {
        replay_clock_us += 20'000;
        node.TickRealtime(replay_clock_us);
      }
      replay_clock_us = e.timestamp;
      feed(e);
      node.TickRealtime(replay_clock_us);
    }
  }
  check.Finish();
  if (check.diverged() == 0) {
    std::cout << check.reproduced() << " outputs reproduced ("
              << (lockstep ? std::to_string(frames) + " lockstep frames" : "real time")
              << ", first id " << node.first_hierarchy_id() << ")\n";
    return 0;
  }
  std::cout << check.diverged() << " outputs diverge, " << check.reproduced()
            << " reproduced; first divergence: "
            << dbhg::bus::OutputCheck::Describe(check.divergences().front()) << "\n";
  if (!lockstep) {
    std::cout << "(a real-time log does not record when the sequencer's own timers fired, so a "
                 "replay of one reproduces only part of its outputs)\n";
  }
  return 1;
}

}  // namespace

int Main(int argc, char** argv) {
  dbhg::bus::TakeRobotOption(&argc, argv, "dbhg_sequencer");  // --robot NAME (channels.h)
  std::vector<std::string> libraries;
  std::string script_path;
  std::string replay_path;
  std::string url;
  dbhg::sequencer::NodeOptions node_options;
  ExecutiveOptions& options = node_options.executive;
  bool quiet = false;
  std::int64_t resend_ms = options.resend_period_us / 1000;
  std::int64_t switch_on_timeout_s = options.switch_on_timeout_us / 1'000'000;
  std::int64_t status_period_ms = node_options.status_period_us / 1000;
  std::vector<std::string> keep_on;
  std::int64_t id_base = 0;
  std::string key;
  std::string journal_path;

  dbhg::cli::Program program("dbhg_sequencer", kAbout);
  CLI::App& app = program.app();
  app.add_option("--behaviors", libraries, "behavior library; repeat for add-ons (required)")
      ->allow_extra_args(false);
  app.add_option("--script", script_path, "run a script instead of the bus");
  app.add_option("--replay", replay_path,
                 "feed a recorded run's inputs (DBHG_OP, UBF_STATUS, P2AT_POWER, by frame in "
                 "lockstep) into a fresh executive and check every output against the recorded "
                 "one: exit 0 \"N outputs reproduced\", 1 naming the first divergence (give the "
                 "run's options, --id-base included, or it is taken from the first recorded id)");
  program.AddLcmUrl(&url);
  app.add_option("--resend-ms", resend_ms,
                 "resend a hierarchy or device command until echoed (default 250)")
      ->check(dbhg::cli::Integer(1, 60'000));
  app.add_option("--switch-on-timeout-s", switch_on_timeout_s,
                 "a device switched on must publish within S (default 5)")
      ->check(dbhg::cli::Integer(1, 600));
  app.add_option("--status-period-ms", status_period_ms,
                 "DBHG_STATUS at least this often (default 1000)")
      ->check(dbhg::cli::Integer(10, 60'000));
  app.add_option("--keep-on", keep_on,
                 "never switch DEVICE off (sonar, laser, camera, gripper, bumpers); repeatable")
      ->allow_extra_args(false)
      ->check(CLI::Validator(
          [](const std::string& name) -> std::string {
            const auto device = dbhg::sequencer::ParseDevice(name);
            if (device && dbhg::sequencer::Switchable(*device)) return "";
            return "'" + name + "': valid devices are sonar, laser, camera, gripper, bumpers";
          },
          "DEVICE"));
  app.add_flag("--lockstep", node_options.lockstep,
               "take part in the simulator's lockstep as `sequencer`: act once per P2AT_FRAME "
               "on what arrived since the last, on sim time, and acknowledge on LOCKSTEP_ACK "
               "(docs/CONTRACTS.md)");
  CLI::Option* id_base_option =
      app.add_option("--id-base", id_base,
                     "hierarchy and request ids start at N (+1000 x the first lockstep frame); "
                     "default: the start time in microseconds (real time), 1 (lockstep)")
          ->check(dbhg::cli::Integer(1, 4'000'000'000'000'000'000LL));
  std::int64_t chunk_above = 0;
  app.add_option("--chunk-above", chunk_above,
                 "send every hierarchy datagram above N bytes in UBF_CHUNKs of at most N bytes "
                 "(default: those above one 1,500-byte fragment, in chunks of 1,392; for tests)")
      ->check(dbhg::cli::Integer(1, static_cast<std::int64_t>(dbhg::bus::kChunkData)));
  app.add_flag("--quiet", quiet, "no log lines on stdout (live only)");
  app.add_option("--journal", journal_path,
                 "lockstep: keep every input and each frame acted on in PATH; started again "
                 "with the same PATH after a crash, take up where the process before stood "
                 "(docs/RELIABILITY.md)");
  program.AddKey(&key);
  program.AddRobot();
  if (auto rc = program.Parse(argc, argv)) return *rc;
  node_options.chunk_above = static_cast<std::size_t>(chunk_above);
  options.resend_period_us = resend_ms * 1000;
  options.switch_on_timeout_us = switch_on_timeout_s * 1'000'000;
  node_options.status_period_us = status_period_ms * 1000;
  for (const auto& name : keep_on) options.keep_on.insert(*dbhg::sequencer::ParseDevice(name));
  if (*id_base_option) node_options.id_base = id_base;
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

  if (!journal_path.empty() && (!replay_path.empty() || !script_path.empty())) {
    BadInput("--journal is for the live process, not with --replay or --script");
  }
  if (!replay_path.empty()) {
    if (!script_path.empty()) BadInput("--replay and --script exclude each other");
    return RunReplay(library, replay_path, node_options, node_options.id_base.has_value());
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
  if (!journal_path.empty() && !node_options.lockstep) BadInput("--journal needs --lockstep");
  if (!journal_path.empty() && !key.empty()) {
    // A restarted process would sign with counters its receivers have seen already.
    BadInput("--journal and --key exclude each other");
  }
  return RunLive(library, url, node_options, quiet, key, journal_path);
}

int main(int argc, char** argv) { return dbhg::cli::Guarded("dbhg_sequencer", Main, argc, argv); }

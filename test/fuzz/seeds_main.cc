// fuzz_seeds OUT_DIR [TARGET=FILE]...: writes the seed corpora of the fuzz targets into
// OUT_DIR/<target>/. LCM targets get the tests' samples (test/lcmtypes/samples.h, full capacity),
// the same with every count at its smallest, and real traffic: the simulator's frames over the
// shipped power world, and the hierarchies and device commands the executive sends running the
// tests' scripts. Each TARGET=FILE copies a shipped or test file into the target's corpus.
// Generated at build time because a seed of an LCM type carries the type's fingerprint.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lcmtypes/bus/channels.h"
#include "lcmtypes/bus/chunks.h"
#include "sequencer/hierarchy_msg.h"
#include "sequencer/library_loader.h"
#include "sequencer/planner.h"
#include "sequencer/script.h"
#include "sim_ode/simulator.h"
#include "sim_ode/world.h"
#include "test/lcmtypes/samples.h"

namespace fs = std::filesystem;

namespace {

// The fuzz target of each channel's type (test/fuzz/targets.cc).
const std::map<std::string, std::string> kTargetOfChannel = {
    {dbhg::bus::kChannelOdometry.name(), "lcm_odometry_t"},
    {dbhg::bus::kChannelSonar.name(), "lcm_sonar_t"},
    {dbhg::bus::kChannelLaser.name(), "lcm_laser_t"},
    {dbhg::bus::kChannelBlobs.name(), "lcm_blobs_t"},
    {dbhg::bus::kChannelGripper.name(), "lcm_gripper_t"},
    {dbhg::bus::kChannelBumpers.name(), "lcm_bumpers_t"},
    {dbhg::bus::kChannelFrame.name(), "lcm_frame_t"},
    {dbhg::bus::kChannelCmd.name(), "lcm_cmd_t"},
    {dbhg::bus::kChannelDeviceCmd.name(), "lcm_device_cmd_t"},
    {dbhg::bus::kChannelPower.name(), "lcm_power_t"},
    {dbhg::bus::kChannelTruth.name(), "lcm_truth_t"},
    {dbhg::bus::kChannelHierarchy.name(), "lcm_ubf_hierarchy_t"},
    {dbhg::bus::kChannelHierarchyChunk.name(), "lcm_ubf_chunk_t"},
    {dbhg::bus::kChannelUbfStatus.name(), "lcm_ubf_status_t"},
    {dbhg::bus::kChannelOp.name(), "lcm_op_t"},
    {dbhg::bus::kChannelDbhgStatus.name(), "lcm_dbhg_status_t"},
};

fs::path g_out;
std::map<std::string, int> g_count;

void Write(const std::string& target, const std::string& bytes) {
  const fs::path dir = g_out / target;
  fs::create_directories(dir);
  const int n = g_count[target]++;
  std::ofstream out(dir / ("seed-" + std::to_string(n)), std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + (dir / std::to_string(n)).string());
}

template <class T>
void WriteMessage(const std::string& target, const T& m) {
  std::string bytes(static_cast<std::size_t>(m.getEncodedSize()), '\0');
  if (m.encode(bytes.data(), 0, static_cast<int>(bytes.size())) != static_cast<int>(bytes.size())) {
    throw std::runtime_error("encoding a seed for " + target + " failed");
  }
  Write(target, bytes);
}

// Every count at its smallest: a second shape for the fuzzer to start from.
template <class T>
void Shrink(T*) {}
void Shrink(dbhg::sonar_t* m) { m->count = 0; }
void Shrink(dbhg::laser_t* m) {
  m->count = 181;
  m->angle_increment_rad = 0.0174533F;
}
void Shrink(dbhg::blobs_t* m) { m->count = 1; }
void Shrink(dbhg::bumpers_t* m) { m->count = 0; }
void Shrink(dbhg::device_cmd_t* m) { m->count = 1; }
void Shrink(dbhg::power_t* m) { m->count = 0; }
void Shrink(dbhg::truth_t* m) {
  m->target_count = 0;
  m->delivered = 0;
}
void Shrink(dbhg::ubf_hierarchy_t* m) {
  m->node_count = 1;
  m->condition_count = 0;
  m->nodes[0].gate_count = 0;
}
void Shrink(dbhg::ubf_status_t* m) {
  m->node_count = 0;
  m->condition_count = 0;
  m->input_reject_count = 0;
  for (auto& w : m->winner) w = -1;
}

void Samples() {
  dbhg::samples::ForEachChannel([](const char* channel, auto msg) {
    const auto it = kTargetOfChannel.find(channel);
    if (it == kTargetOfChannel.end()) return;  // LOCKSTEP_ACK: no fuzz target yet
    const std::string& target = it->second;
    WriteMessage(target, msg);
    Shrink(&msg);
    WriteMessage(target, msg);
  });
  // Every chunk of the full-capacity hierarchy, last first: replayed in order they complete it.
  const std::vector<std::uint8_t> full = dbhg::samples::HierarchyBytes();
  dbhg::bus::ChunkSender sender;
  if (!sender.Start(1'700'000'000'007LL, 7, full.data(), full.size())) {
    throw std::runtime_error("the full hierarchy does not fit the chunks");
  }
  for (int i = sender.count() - 1; i >= 0; --i) {
    const std::size_t n = sender.Encode(i, 1'000'000, i, 7);
    Write("lcm_ubf_chunk_t", std::string(reinterpret_cast<const char*>(sender.chunk()), n));
  }
}

void SimulatorFrames(const std::string& world_path) {
  const dbhg::sim::WorldSpec world = dbhg::sim::LoadWorld(world_path);
  dbhg::sim::Simulator sim(world, dbhg::sim::SimOptions{});
  auto frame = std::make_unique<dbhg::sim::FrameMessages>();
  dbhg::cmd_t cmd{};
  cmd.velocity_m_s = 0.3;
  cmd.rotation_velocity_rad_s = 0.2;
  for (int i = 0; i < 3; ++i) {
    sim.SetCommand(cmd);
    sim.Step();
    sim.BuildFrame(true, frame.get());
    WriteMessage("lcm_odometry_t", frame->odometry);
    WriteMessage("lcm_sonar_t", frame->sonar);
    WriteMessage("lcm_power_t", frame->power);
    WriteMessage("lcm_truth_t", frame->truth);
    WriteMessage("lcm_frame_t", frame->frame);
    if ((frame->channels & dbhg::frame_t::HAS_LASER) != 0)
      WriteMessage("lcm_laser_t", frame->laser);
    if ((frame->channels & dbhg::frame_t::HAS_BLOBS) != 0)
      WriteMessage("lcm_blobs_t", frame->blobs);
    if ((frame->channels & dbhg::frame_t::HAS_GRIPPER) != 0) {
      WriteMessage("lcm_gripper_t", frame->gripper);
    }
    if ((frame->channels & dbhg::frame_t::HAS_BUMPERS) != 0) {
      WriteMessage("lcm_bumpers_t", frame->bumpers);
    }
    WriteMessage("lcm_cmd_t", cmd);
  }
}

void ExecutiveTraffic(const std::string& library_path, const std::string& script_path) {
  namespace seq = dbhg::sequencer;
  const seq::Library library = seq::LoadLibrary({library_path});
  const seq::Script script = seq::LoadScript(script_path);
  const seq::ScriptRun run = seq::RunScript(
      library, script,
      [](const seq::Library& lib, const seq::Op& op, const seq::PlanContext& context) {
        return seq::PlanOp(lib, op, context);
      },
      nullptr);
  std::int64_t seq_no = 0;
  for (const auto& dispatch : run.hierarchies) {
    // The codec's bytes, as the live sequencer sends them; lcm-gen's decoder reads them back.
    std::vector<std::uint8_t> bytes;
    std::string error;
    dbhg::ubf_hierarchy_t msg{};
    if (seq::EncodeDispatch(dispatch, 1'000'000 + seq_no, seq_no, &bytes, &error) &&
        msg.decode(bytes.data(), 0, static_cast<int>(bytes.size())) ==
            static_cast<int>(bytes.size())) {
      WriteMessage("lcm_ubf_hierarchy_t", msg);
    }
    ++seq_no;
  }
  for (const auto& command : run.device_commands) {
    dbhg::device_cmd_t msg{};
    seq::ToMessage(command, 1'000'000 + seq_no, seq_no, &msg);
    WriteMessage("lcm_device_cmd_t", msg);
    ++seq_no;
  }
}

void Copy(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos)
    throw std::invalid_argument("expected TARGET=FILE, got '" + spec + "'");
  std::ifstream in(spec.substr(eq + 1), std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + spec.substr(eq + 1));
  std::ostringstream text;
  text << in.rdbuf();
  Write(spec.substr(0, eq), text.str());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help") {
    std::fprintf(stderr,
                 "usage: fuzz_seeds OUT_DIR [--world W.yaml] [--traffic LIB.yaml SCRIPT.yaml]... "
                 "[TARGET=FILE]...\n");
    return argc < 2 ? 2 : 0;
  }
  try {
    g_out = argv[1];
    fs::remove_all(g_out);
    Samples();
    for (int i = 2; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg == "--world" && i + 1 < argc) {
        SimulatorFrames(argv[++i]);
      } else if (arg == "--traffic" && i + 2 < argc) {
        ExecutiveTraffic(argv[i + 1], argv[i + 2]);
        i += 2;
      } else {
        Copy(arg);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_seeds: %s\n", e.what());
    return 2;
  }
  for (const auto& [target, n] : g_count)
    std::printf("fuzz_seeds: %s: %d seeds\n", target.c_str(), n);
  return 0;
}

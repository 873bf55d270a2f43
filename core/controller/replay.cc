#include "core/controller/replay.h"

#include <limits>
#include <memory>
#include <vector>

#include "core/controller/controller_node.h"
#include "lcmtypes/bus/lcm_log.h"
#include "lcmtypes/bus/replay.h"

namespace dbhg::controller {
namespace {

std::int64_t g_replay_us = 0;  // the recorded time the replayed node reads
std::int64_t ReplayClock() noexcept { return g_replay_us; }

// What the live controller receives within a frame, in the order it arrives: the sequencer's
// hierarchies and their chunks (sent while acting on the frame before), then the frame's sensor
// messages in the simulator's publishing order (docs/CONTRACTS.md).
const std::vector<std::string>& InputOrder() {
  static const std::vector<std::string> order{
      bus::kChannelHierarchy.name(), bus::kChannelHierarchyChunk.name(),
      bus::kChannelOdometry.name(),  bus::kChannelSonar.name(),
      bus::kChannelLaser.name(),     bus::kChannelBlobs.name(),
      bus::kChannelGripper.name(),   bus::kChannelBumpers.name(),
      bus::kChannelPower.name()};
  return order;
}

bool IsInput(const std::string& channel) {
  for (const auto& c : InputOrder()) {
    if (c == channel) return true;
  }
  return channel == bus::kChannelFrame;
}

}  // namespace

int ReplayLog(const std::string& path, const core::Registry* registry,
              const ControllerConfig& base_config, std::ostream& out) {
  std::vector<bus::LogEvent> events;
  std::string error;
  if (!bus::ReadLog(path, &events, &error)) {
    out << "ubf_controller: --replay: " << error << "\n";
    return 2;
  }
  const std::vector<std::string>& channels = InputOrder();
  const bus::FramedLog framed = bus::FrameInputs(events, channels);
  ControllerConfig config = base_config;
  config.mode = framed.lockstep ? Mode::kLockstep : Mode::kRealtime;
  auto node = ControllerNode::Create("memq://", registry, config, &error);
  if (node == nullptr) {
    out << "ubf_controller: --replay: " << error << "\n";
    return 2;
  }
  node->SetClocks(ReplayClock, ReplayClock);
  // The log ends while the last frame's outputs are under way: those are not compared.
  const std::int64_t last_frame = framed.lockstep && !framed.frames.empty()
                                      ? framed.frames.back().number - 1
                                      : std::numeric_limits<std::int64_t>::max();
  const std::int64_t first_compared =
      framed.lockstep ? 1 : std::numeric_limits<std::int64_t>::min();
  bus::OutputCheck check(events, {bus::kChannelCmd.name(), bus::kChannelUbfStatus.name()},
                         first_compared, last_frame);
  if (!framed.lockstep) {
    for (const char* f :
         {"tick_us_last", "tick_us_p50", "tick_us_p99", "tick_us_max", "deadline_misses"}) {
      check.Ignore(std::string("ubf_status_t.") + f);
    }
    for (int i = 0; i < dbhg::ubf_status_t::PHASE_COUNT; ++i) {
      for (const char* f : {"phase_us_p50", "phase_us_p99"}) {
        check.Ignore(std::string("ubf_status_t.") + f + "[" + std::to_string(i) + "]");
      }
    }
  }
  std::int64_t ticks = node->controller().ticks();
  auto check_tick = [&] {
    if (node->controller().ticks() == ticks) return;
    ticks = node->controller().ticks();
    check.Check(bus::kChannelUbfStatus.name(), node->last_status());
    check.Check(bus::kChannelCmd.name(), node->last_cmd());
  };
  if (framed.lockstep) {
    for (const auto& f : framed.frames) {
      if (f.number > last_frame) break;
      for (const std::string& channel : InputOrder()) {
        const auto it = f.inputs.find(channel);
        if (it == f.inputs.end()) continue;
        for (const bus::LogEvent* e : it->second) {
          node->Inject(channel.c_str(), e->data.data(), e->data.size());
        }
      }
      node->Inject(bus::kChannelFrame, f.frame->data.data(), f.frame->data.size());
      check_tick();
    }
  } else {
    for (const bus::LogEvent& e : events) {
      if (e.channel == bus::kChannelCmd) {
        // A live tick published this: tick at its own stamp (the live CLOCK_REALTIME).
        bus::RawHeader h;
        if (!bus::ReadHeader(e.data, &h)) continue;
        g_replay_us = h.utime;
        node->TickNow();
        ++ticks;
        check.Check(bus::kChannelUbfStatus.name(), node->last_status());
        check.Check(bus::kChannelCmd.name(), node->last_cmd());
      } else if (IsInput(e.channel)) {
        g_replay_us = e.timestamp;
        node->Inject(e.channel.c_str(), e.data.data(), e.data.size());
      }
    }
  }
  check.Finish();
  if (check.diverged() == 0) {
    out << check.reproduced() << " outputs reproduced ("
        << (framed.lockstep ? std::to_string(ticks) + " lockstep ticks" : "real time") << ")\n";
    return 0;
  }
  out << check.diverged() << " outputs diverge, " << check.reproduced()
      << " reproduced; first divergence: "
      << bus::OutputCheck::Describe(check.divergences().front()) << "\n";
  if (!framed.lockstep) {
    out << "(a real-time log does not record when the live ticks fell between the inputs, so a "
           "replay of one reproduces only part of its outputs)\n";
  }
  return 1;
}

}  // namespace dbhg::controller

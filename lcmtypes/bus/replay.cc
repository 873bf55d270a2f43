#include "lcmtypes/bus/replay.h"

#include <algorithm>
#include <set>

#include "dbhg/frame_t.hpp"
#include "lcmtypes/bus/channels.h"
#include "lcmtypes/bus/lockstep.h"

namespace dbhg::bus {
namespace {
constexpr std::size_t kKeptDivergences = 20;
}  // namespace

FramedLog FrameInputs(const std::vector<LogEvent>& events,
                      const std::vector<std::string>& channels) {
  FramedLog log;
  std::map<std::int64_t, std::size_t> index;  // frame number -> position in log.frames
  for (const LogEvent& e : events) {
    if (e.channel != kChannelFrame) continue;
    dbhg::frame_t f{};
    if (f.decode(e.data.data(), 0, static_cast<int>(e.data.size())) < 0) continue;
    if (index.count(f.header.frame) != 0) continue;  // a republication
    log.lockstep = log.lockstep || f.lockstep;
    index[f.header.frame] = log.frames.size();
    FramedLog::Frame fr;
    fr.frame = &e;
    fr.number = f.header.frame;
    log.frames.push_back(std::move(fr));
  }
  const std::set<std::string> wanted(channels.begin(), channels.end());
  for (const LogEvent& e : events) {
    if (wanted.count(e.channel) == 0 || e.channel == kChannelFrame) continue;
    RawHeader h;
    if (!ReadHeader(e.data, &h)) continue;
    const auto it = index.find(ActedOnAt(e.channel.c_str(), h.frame));
    if (it == index.end()) continue;  // acted on after the log ends
    log.frames[it->second].inputs[e.channel].push_back(&e);
  }
  return log;
}

OutputCheck::OutputCheck(const std::vector<LogEvent>& events,
                         const std::vector<std::string>& channels, std::int64_t first_frame,
                         std::int64_t last_frame)
    : first_frame_(first_frame), last_frame_(last_frame) {
  const std::set<std::string> wanted(channels.begin(), channels.end());
  for (const LogEvent& e : events) {
    if (wanted.count(e.channel) == 0) continue;
    RawHeader h;
    if (!ReadHeader(e.data, &h) || h.frame < first_frame_ || h.frame > last_frame_) continue;
    auto& list = recorded_[e.channel];
    // The same bytes again: the answer to a republished frame (every output carries its own
    // seq), which the replay, fed each frame once, does not repeat.
    if (!list.empty() && list.back()->data == e.data) continue;
    list.push_back(&e);
  }
}

const LogEvent* OutputCheck::Next(const std::string& channel, std::int64_t frame) {
  if (frame < first_frame_ || frame > last_frame_) return nullptr;  // not compared
  auto& list = recorded_[channel];
  std::size_t& i = cursor_[channel];
  if (i >= list.size()) {
    Divergence d;
    d.channel = channel;
    d.frame = frame;
    d.index = static_cast<std::int64_t>(i);
    d.field = "(no such output was recorded)";
    d.recorded = "none";
    d.replayed = "a message";
    Diverged(std::move(d));
    return nullptr;
  }
  return list[i++];
}

void OutputCheck::Diverged(Divergence d) {
  ++diverged_;
  if (divergences_.size() < kKeptDivergences) divergences_.push_back(std::move(d));
}

void OutputCheck::Finish() {
  for (auto& [channel, list] : recorded_) {
    const std::size_t done = cursor_[channel];
    for (std::size_t i = done; i < list.size(); ++i) {
      RawHeader h;
      ReadHeader(list[i]->data, &h);
      Divergence d;
      d.channel = channel;
      d.frame = h.frame;
      d.index = static_cast<std::int64_t>(i);
      d.field = "(recorded, never replayed)";
      d.recorded = "a message";
      d.replayed = "none";
      Diverged(std::move(d));
    }
    cursor_[channel] = list.size();
  }
}

std::string OutputCheck::Describe(const Divergence& d) {
  return d.channel + " at frame " + std::to_string(d.frame) + " (output " +
         std::to_string(d.index) + "): " + d.field + ": recorded " + d.recorded + ", replayed " +
         d.replayed;
}

}  // namespace dbhg::bus

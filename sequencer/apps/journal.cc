#include "sequencer/apps/journal.h"

#include <cstdio>
#include <cstdlib>
#include <set>

#include <sys/stat.h>

#include "dbhg/frame_t.hpp"
#include "lcmtypes/bus/channels.h"
#include "lcmtypes/bus/lockstep.h"
#include "lcmtypes/bus/replay.h"
#include "sequencer/apps/sequencer_node.h"

namespace dbhg::sequencer {
namespace {

const bus::Channel* const kInputs[] = {&bus::kChannelPower, &bus::kChannelUbfStatus,
                                       &bus::kChannelOp};

bool IsInput(const std::string& channel) {
  for (const bus::Channel* c : kInputs) {
    if (channel == *c) return true;
  }
  return false;
}

}  // namespace

SequencerJournal::~SequencerJournal() {
  for (lcm_subscription_t* s : subscriptions_) bus_->Unsubscribe(s);
}

bool SequencerJournal::Open(const std::string& path, std::string* error) {
  struct stat st {};
  if (stat(path.c_str(), &st) == 0 && st.st_size > 0 && !bus::ReadLog(path, &previous_, error)) {
    *error = "--journal " + path + ": " + *error;
    return false;
  }
  // Written again whole beside PATH and renamed over it: a kill meanwhile leaves PATH as it was
  // (the writer's file goes on under its new name).
  const std::string tmp = path + ".tmp";
  if (!writer_.Open(tmp)) {
    *error = "--journal " + path + ": cannot write " + tmp;
    return false;
  }
  for (const bus::LogEvent& e : previous_) {
    writer_.WriteRaw(e.channel.c_str(), e.data.data(), e.data.size(), e.timestamp);
  }
  writer_.Flush();
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    *error = "--journal " + path + ": cannot replace it with " + tmp;
    return false;
  }
  return true;
}

void SequencerJournal::Subscribe(bus::Bus* bus) {
  bus_ = bus;
  for (const bus::Channel* c :
       {&bus::kChannelOp, &bus::kChannelPower, &bus::kChannelUbfStatus, &bus::kChannelFrame}) {
    subscriptions_.push_back(bus->Subscribe(c->name(), &SequencerJournal::OnDatagram, this));
    lcm_subscription_set_queue_capacity(subscriptions_.back(), bus::kQueueCapacity);
  }
}

void SequencerJournal::OnDatagram(const lcm_recv_buf_t* rbuf, const char* channel, void* self) {
  auto* journal = static_cast<SequencerJournal*>(self);
  journal->writer_.WriteRaw(channel, rbuf->data, rbuf->data_size, rbuf->recv_utime);
  // A frame is acted on right after this handler: what it acts on is in the file by then.
  if (channel == bus::kChannelFrame) journal->writer_.Flush();
}

void SequencerJournal::MarkActed(std::int64_t frame) {
  const std::string text = std::to_string(frame);
  writer_.WriteRaw(kJournalActed, text.data(), text.size(), 0);
  writer_.Flush();
}

std::int64_t ReplayJournal(const std::vector<bus::LogEvent>& events, SequencerNode* node,
                           NodeSubscriptions* subscriptions) {
  std::set<std::int64_t> acted;
  for (const bus::LogEvent& e : events) {
    if (e.channel != kJournalActed) continue;
    const std::string text(e.data.begin(), e.data.end());
    char* end = nullptr;
    const long long k = std::strtoll(text.c_str(), &end, 10);
    if (end != nullptr && *end == '\0' && !text.empty()) acted.insert(k);
  }
  std::vector<std::string> inputs;
  for (const bus::Channel* c : kInputs) inputs.emplace_back(c->name());
  const bus::FramedLog framed = bus::FrameInputs(events, inputs);
  std::int64_t last = -1;
  for (const auto& f : framed.frames) {
    if (f.number < 1 || acted.count(f.number) == 0) continue;  // the roll call; not acted on
    for (const std::string& channel : inputs) {
      const auto it = f.inputs.find(channel);
      if (it == f.inputs.end()) continue;
      for (const bus::LogEvent* e : it->second) {
        subscriptions->Inject(e->channel, e->data.data(), e->data.size());
      }
    }
    dbhg::frame_t frame{};
    if (frame.decode(f.frame->data.data(), 0, static_cast<int>(f.frame->data.size())) < 0) break;
    node->ActOnFrame(frame);
    last = f.number;
  }
  // What the killed process had received for the frames after: the node keeps it for its frame.
  for (const bus::LogEvent& e : events) {
    if (!IsInput(e.channel)) continue;
    bus::RawHeader h;
    if (!bus::ReadHeader(e.data, &h) || bus::ActedOnAt(e.channel.c_str(), h.frame) <= last) {
      continue;
    }
    subscriptions->Inject(e.channel, e.data.data(), e.data.size());
  }
  return last;
}

}  // namespace dbhg::sequencer

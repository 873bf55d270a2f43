#include "lcmtypes/bus/lcm_log.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <set>

#include "lcmtypes/bus/channels.h"

namespace dbhg::bus {
namespace {

std::int64_t BigEndian64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return static_cast<std::int64_t>(v);
}

}  // namespace

bool ReadLog(const std::string& path, std::vector<LogEvent>* events, std::string* error) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  if (log == nullptr) {
    *error = "cannot open the LCM log '" + path + "'";
    return false;
  }
  events->clear();
  while (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(log)) {
    LogEvent e;
    e.timestamp = ev->timestamp;
    e.channel.assign(ev->channel, static_cast<std::size_t>(ev->channellen));
    const auto* bytes = static_cast<const std::uint8_t*>(ev->data);
    e.data.assign(bytes, bytes + ev->datalen);
    events->push_back(std::move(e));
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  return true;
}

bool ReadHeader(const std::vector<std::uint8_t>& data, RawHeader* header) {
  if (data.size() < 8 + 24) return false;
  header->utime = BigEndian64(data.data() + 8);
  header->seq = BigEndian64(data.data() + 16);
  header->frame = BigEndian64(data.data() + 24);
  return true;
}

Traffic CanonicalTraffic(const std::vector<LogEvent>& events) {
  std::map<std::string, std::vector<const LogEvent*>> per_channel;
  std::set<std::int64_t> frames_seen;
  for (const LogEvent& e : events) {
    RawHeader h;
    if (!ReadHeader(e.data, &h) || h.frame < 1) continue;
    if (e.channel == kChannelFrame) {
      if (!frames_seen.insert(h.frame).second) continue;  // a republication of the frame
    }
    // LOCKSTEP_ACK has one sender per participant: each is a stream of its own (the senders'
    // interleaving, like the channels', is not part of the traffic).
    std::string stream = e.channel;
    if (e.channel == kChannelAck && e.data.size() >= 64) {
      const char* name = reinterpret_cast<const char*>(e.data.data() + 32);
      stream += "/" + std::string(name, strnlen(name, 32));
    }
    auto& list = per_channel[stream];
    if (!list.empty() && list.back()->data == e.data) continue;  // a republication
    list.push_back(&e);
  }
  Traffic t;
  for (auto& [channel, list] : per_channel) {
    t.channels.push_back(channel);
    t.messages.push_back(std::move(list));
  }
  return t;
}

}  // namespace dbhg::bus

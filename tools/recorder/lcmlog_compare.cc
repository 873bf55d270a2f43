// dbhg_lcmlog_compare: are two LCM logs of lockstep runs the same traffic? Per channel, the same
// sequence of messages byte for byte, republications and the roll call (frame 0) aside, the
// receive times and the interleaving of channels not compared (docs/CONTRACTS.md, "Determinism").
//   dbhg_lcmlog_compare A.lcmlog B.lcmlog [--ignore CHANNEL]...
// Exit 0: the same ("N channels, M messages identical"); 1: the first difference per channel;
// 2: bad input.

#include <cstdio>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "lcmtypes/bus/lcm_log.h"

namespace {

int Usage(std::FILE* f, int rc) {
  std::fprintf(f,
               "usage: dbhg_lcmlog_compare A.lcmlog B.lcmlog [--ignore CHANNEL]...\n"
               "Compares two logs of lockstep runs channel by channel: the same messages in the\n"
               "same order, byte for byte (republications and frame 0 dropped; receive times and\n"
               "the interleaving of channels are not compared).\n"
               "Exit: 0 identical, 1 different (each differing channel named), 2 bad input.\n");
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths;
  std::set<std::string> ignore;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") return Usage(stdout, 0);
    if (a == "--ignore" && i + 1 < argc) {
      ignore.insert(argv[++i]);
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "dbhg_lcmlog_compare: unknown argument '%s'\n", a.c_str());
      return Usage(stderr, 2);
    } else {
      paths.push_back(a);
    }
  }
  if (paths.size() != 2) return Usage(stderr, 2);
  std::vector<dbhg::bus::LogEvent> events[2];
  for (int i = 0; i < 2; ++i) {
    std::string error;
    if (!dbhg::bus::ReadLog(paths[static_cast<std::size_t>(i)], &events[i], &error)) {
      std::fprintf(stderr, "dbhg_lcmlog_compare: %s\n", error.c_str());
      return 2;
    }
  }
  const dbhg::bus::Traffic a = dbhg::bus::CanonicalTraffic(events[0]);
  const dbhg::bus::Traffic b = dbhg::bus::CanonicalTraffic(events[1]);
  std::set<std::string> channels(a.channels.begin(), a.channels.end());
  channels.insert(b.channels.begin(), b.channels.end());
  auto find = [](const dbhg::bus::Traffic& t, const std::string& c) {
    static const std::vector<const dbhg::bus::LogEvent*> kNone;
    for (std::size_t i = 0; i < t.channels.size(); ++i) {
      if (t.channels[i] == c) return &t.messages[i];
    }
    return &kNone;
  };
  int differing = 0;
  std::size_t total = 0;
  for (const std::string& c : channels) {
    if (ignore.count(c) != 0) continue;
    const auto& ma = *find(a, c);
    const auto& mb = *find(b, c);
    std::size_t i = 0;
    while (i < ma.size() && i < mb.size() && ma[i]->data == mb[i]->data) ++i;
    total += i;
    if (i == ma.size() && i == mb.size()) continue;
    ++differing;
    dbhg::bus::RawHeader ha;
    dbhg::bus::RawHeader hb;
    const bool in_a = i < ma.size() && dbhg::bus::ReadHeader(ma[i]->data, &ha);
    const bool in_b = i < mb.size() && dbhg::bus::ReadHeader(mb[i]->data, &hb);
    std::printf("%s: message %zu differs (%zu and %zu messages): A %s, B %s\n", c.c_str(), i,
                ma.size(), mb.size(),
                in_a ? ("frame " + std::to_string(ha.frame) + " seq " + std::to_string(ha.seq)).c_str()
                     : "none",
                in_b ? ("frame " + std::to_string(hb.frame) + " seq " + std::to_string(hb.seq)).c_str()
                     : "none");
  }
  if (differing > 0) {
    std::printf("%d of %zu channels differ\n", differing, channels.size() - ignore.size());
    return 1;
  }
  std::printf("%zu channels, %zu messages identical\n", channels.size(), total);
  return 0;
}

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

#include "common/cli.h"
#include "lcmtypes/bus/lcm_log.h"

namespace {

constexpr char kAbout[] =
    "usage: dbhg_lcmlog_compare A.lcmlog B.lcmlog [--ignore CHANNEL]...\n"
    "Compares two logs of lockstep runs channel by channel: the same messages in the\n"
    "same order, byte for byte (republications and frame 0 dropped; receive times and\n"
    "the interleaving of channels are not compared).\n"
    "Exit: 0 identical, 1 different (each differing channel named), 2 bad input.";

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths;
  std::vector<std::string> ignored;
  dbhg::cli::Program program("dbhg_lcmlog_compare", kAbout);
  CLI::App& app = program.app();
  app.add_option("logs", paths, "the two logs")->expected(2)->required();
  app.add_option("--ignore", ignored, "leave CHANNEL out of the comparison (repeatable)")
      ->allow_extra_args(false);
  if (auto rc = program.Parse(argc, argv)) return *rc;
  const std::set<std::string> ignore(ignored.begin(), ignored.end());
  std::vector<dbhg::bus::LogEvent> events[2];
  for (int i = 0; i < 2; ++i) {
    std::string error;
    if (!dbhg::bus::ReadLog(paths[static_cast<std::size_t>(i)], &events[i], &error)) {
      program.Fail(error);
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
    std::printf(
        "%s: message %zu differs (%zu and %zu messages): A %s, B %s\n", c.c_str(), i, ma.size(),
        mb.size(),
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

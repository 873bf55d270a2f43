// dbhg_fuzz_bus: floods every channel of the bus with mutated messages at a fixed rate, keeps
// the account of what it sent (per channel: by kind, and by the reason every receiver must drop
// it for), listens to what the real senders publish meanwhile, and after the flood reads the
// processes' reject counters from their last UBF_STATUS and DBHG_STATUS. tools/fuzz-bus runs it
// against the stack and checks the accounting (docs/RELIABILITY.md, "Flood").

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <unordered_set>
#include <vector>

#include <lcm/lcm.h>
#include <poll.h>

#include "common/json.h"
#include "dbhg/dbhg_status_t.hpp"
#include "dbhg/ubf_status_t.hpp"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/channels.h"
#include "lcmtypes/bus/validate.h"
#include "tools/fuzz_bus/flood.h"

namespace {

using dbhg::flood::Channel;
using dbhg::flood::Datagram;
using dbhg::flood::Fate;
using dbhg::flood::Kind;

constexpr char kUsage[] =
    "usage: dbhg_fuzz_bus [--count N] [--rate R] [--seed S] [--channels A,B,...]\n"
    "                     [--base live|samples] [--warmup-s W] [--settle-s T] [--out FILE]\n"
    "                     [--lcm-url URL]\n"
    "\n"
    "Sends N mutated messages (default 1000000) at R per second (default 6500; 0: as fast as\n"
    "it can) spread evenly over the channels (default: every channel of the bus), each a kind\n"
    "drawn from the seeded generator (default seed 1): random bytes, the type's fingerprint\n"
    "and garbage, truncated, trailing bytes, flipped bits, extreme counts, NaN and infinities,\n"
    "extreme field values, bad strings, negative, stale, ancient and future stamps, replays\n"
    "and replayed sequence numbers. Mutations start from the last message heard from the real\n"
    "sender (--base live, default) or from the tests' samples (--base samples). A mutation\n"
    "that would pass every check with content no sender measured is withheld and counted;\n"
    "one that keeps a real message's content under another stamp or sequence number is sent.\n"
    "Listens W s before (default 1) and T s after (default 2) the flood, then writes the\n"
    "account as JSON to FILE (default stdout): per channel what was sent, by kind and by the\n"
    "reason its receivers must drop it, what the real senders published before, during and\n"
    "after, and the reject counters of the last UBF_STATUS and DBHG_STATUS heard after it.\n"
    "Exit: 0 sent, 1 bus failure, 2 bad input.\n";

[[noreturn]] void Bad(const std::string& what) {
  std::cerr << "dbhg_fuzz_bus: " << what << "\n(--help for usage)\n";
  std::exit(2);
}

double Number(const std::string& flag, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(v >= lo && v <= hi)) {
    Bad(flag + ": expected a number in " + std::to_string(lo) + ".." + std::to_string(hi) +
        ", got '" + text + "'");
  }
  return v;
}

std::int64_t ClockUs(clockid_t id) {
  timespec t{};
  clock_gettime(id, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000 + t.tv_nsec / 1000;
}

/// The share of each kind in the flood, in parts.
constexpr std::array<int, static_cast<int>(Kind::kKindCount)> kKindWeights = {
    8,   // random bytes
    8,   // fingerprint and garbage
    8,   // truncated
    6,   // trailing bytes
    10,  // bit flips
    10,  // extreme counts
    10,  // NaN and infinities
    12,  // extreme field values
    2,   // bad strings (the string-bearing types; others get bit flips)
    4,   // negative stamp
    8,   // stale stamp
    2,   // ancient stamp
    6,   // future stamp
    3,   // replay
    3,   // replayed sequence number
};

Kind DrawKind(dbhg::flood::Rng* rng) {
  int total = 0;
  for (int w : kKindWeights) total += w;
  int r = static_cast<int>(rng->Below(static_cast<std::uint64_t>(total)));
  for (int k = 0; k < static_cast<int>(kKindWeights.size()); ++k) {
    if (r < kKindWeights[static_cast<std::size_t>(k)]) return static_cast<Kind>(k);
    r -= kKindWeights[static_cast<std::size_t>(k)];
  }
  return Kind::kRandomBytes;
}

enum Phase { kWarmup = 0, kFlood = 1, kSettle = 2 };

struct ChannelAccount {
  Channel* channel = nullptr;
  std::uint64_t sent = 0;
  std::uint64_t stamp_rule = 0;  // sent, passing shape and meaning: accepted or stamp-dropped
  std::uint64_t withheld = 0;
  std::array<std::uint64_t, static_cast<int>(Kind::kKindCount)> by_kind{};
  std::array<std::uint64_t, static_cast<int>(Kind::kKindCount)> stamp_rule_by_kind{};
  std::array<std::uint64_t, static_cast<int>(Kind::kKindCount)> withheld_by_kind{};
  std::map<std::string, std::uint64_t> by_reason;
  std::map<std::string, std::uint64_t> by_controller_reason;  // differs on UBF_HIERARCHY
  std::array<std::uint64_t, 3> real_heard{};                  // per phase
  std::uint64_t heard = 0;  // every datagram heard during the flood
  std::uint64_t send_failures = 0;
};

class Flood {
 public:
  Flood(dbhg::bus::Bus* bus, std::vector<std::unique_ptr<Channel>> channels, std::uint64_t seed)
      : bus_(bus), channels_(std::move(channels)), schedule_(seed) {
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      accounts_.emplace_back();
      accounts_.back().channel = channels_[i].get();
      content_.emplace_back(seed * 1000003ULL + i + 1);
      by_name_[channels_[i]->name()] = i;
    }
    subscription_ = lcm_subscribe(bus_->lcm(), ".*", &Flood::OnRaw, this);
    if (subscription_ == nullptr) throw std::runtime_error("cannot subscribe to the bus");
    lcm_subscription_set_queue_capacity(subscription_, 1 << 16);
  }

  void Listen(Phase phase, double seconds) {
    phase_ = phase;
    const std::int64_t end = ClockUs(CLOCK_MONOTONIC) + static_cast<std::int64_t>(seconds * 1e6);
    for (std::int64_t now = ClockUs(CLOCK_MONOTONIC); now < end; now = ClockUs(CLOCK_MONOTONIC)) {
      bus_->Handle(static_cast<int>(std::min<std::int64_t>((end - now) / 1000 + 1, 50)));
    }
  }

  /// Sends `count` datagrams at `rate` per second (0: unpaced).
  void Run(std::uint64_t count, double rate) {
    phase_ = kFlood;
    const std::int64_t t0 = ClockUs(CLOCK_MONOTONIC);
    std::uint64_t sent = 0;
    Datagram d;
    while (sent < count) {
      const std::int64_t now = ClockUs(CLOCK_MONOTONIC);
      std::uint64_t due = count;
      if (rate > 0) {
        due = std::min<std::uint64_t>(
            count, static_cast<std::uint64_t>(static_cast<double>(now - t0) * rate / 1e6) + 1);
      }
      for (int batch = 0; sent < due && batch < 256; ++batch, ++sent) SendOne(&d);
      bus_->Drain();
      if (sent >= due && rate > 0) {
        const double next_us =
            static_cast<double>(sent) / rate * 1e6 - static_cast<double>(now - t0);
        pollfd p{bus_->fileno(), POLLIN, 0};
        if (next_us > 1000) poll(&p, 1, static_cast<int>(next_us / 1000));
      }
    }
    flood_s_ = static_cast<double>(ClockUs(CLOCK_MONOTONIC) - t0) / 1e6;
  }

  void Write(std::ostream& o, const std::string& command, std::uint64_t seed, double rate) const;

 private:
  static void OnRaw(const lcm_recv_buf_t* rbuf, const char* channel, void* self) {
    static_cast<Flood*>(self)->Heard(channel, rbuf->data, rbuf->data_size);
  }

  void Heard(const char* channel, const void* data, std::size_t size) {
    const auto it = by_name_.find(channel);
    if (it == by_name_.end()) return;
    ChannelAccount& a = accounts_[it->second];
    if (phase_ == kFlood) ++a.heard;
    if (own_.count(dbhg::flood::Fingerprint(channel, data, size)) != 0) return;
    // A datagram that fails the checks is the flood's (the real senders pass them, which the
    // fuzz targets and the integration runs hold them to).
    if (!a.channel->Observe(data, size)) return;
    ++a.real_heard[phase_];
    if (phase_ != kSettle) return;
    if (std::strcmp(channel, dbhg::bus::kChannelUbfStatus) == 0) {
      ubf_status_.decode(data, 0, static_cast<int>(size));
      have_ubf_status_ = true;
    } else if (std::strcmp(channel, dbhg::bus::kChannelDbhgStatus) == 0) {
      dbhg_status_ = dbhg::dbhg_status_t{};
      dbhg_status_.decode(data, 0, static_cast<int>(size));
      have_dbhg_status_ = true;
    }
  }

  void SendOne(Datagram* d) {
    const std::size_t ci = static_cast<std::size_t>(schedule_.Below(channels_.size()));
    Kind kind = DrawKind(&schedule_);
    ChannelAccount& a = accounts_[ci];
    Channel* c = channels_[ci].get();
    dbhg::flood::Rng* rng = &content_[ci];
    for (int attempt = 0;; ++attempt) {
      c->Make(kind, rng, ClockUs(CLOCK_REALTIME), d);
      if (d->fate != Fate::kWithheld) break;
      ++a.withheld;
      ++a.withheld_by_kind[static_cast<std::size_t>(d->kind)];
      kind = attempt < 16 ? DrawKind(rng) : Kind::kRandomBytes;
    }
    if (d->fate == Fate::kStampRule || d->reason == dbhg::bus::kReasonStampFuture) {
      own_.insert(dbhg::flood::Fingerprint(c->name(), d->bytes.data(), d->bytes.size()));
    }
    if (lcm_publish(bus_->lcm(), c->name(), d->bytes.data(),
                    static_cast<unsigned>(d->bytes.size())) != 0) {
      ++a.send_failures;
    }
    ++a.sent;
    ++a.by_kind[static_cast<std::size_t>(d->kind)];
    if (d->fate == Fate::kStampRule) {
      ++a.stamp_rule;
      ++a.stamp_rule_by_kind[static_cast<std::size_t>(d->kind)];
    } else {
      ++a.by_reason[d->reason];
      ++a.by_controller_reason[d->controller_reason];
    }
  }

  dbhg::bus::Bus* bus_;
  std::vector<std::unique_ptr<Channel>> channels_;
  std::vector<ChannelAccount> accounts_;
  std::vector<dbhg::flood::Rng> content_;
  std::map<std::string, std::size_t> by_name_;
  dbhg::flood::Rng schedule_;
  lcm_subscription_t* subscription_ = nullptr;
  std::unordered_set<std::uint64_t> own_;
  Phase phase_ = kWarmup;
  double flood_s_ = 0;
  dbhg::ubf_status_t ubf_status_{};
  dbhg::dbhg_status_t dbhg_status_{};
  bool have_ubf_status_ = false;
  bool have_dbhg_status_ = false;
};

using dbhg::json::Json;

// The nonzero counts by kind name, in name order.
template <class Array>
Json KindsJson(const Array& a) {
  std::map<std::string, std::uint64_t> m;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k] != 0) m[dbhg::flood::KindName(static_cast<Kind>(k))] = a[k];
  }
  return m;
}

void Flood::Write(std::ostream& o, const std::string& command, std::uint64_t seed,
                  double rate) const {
  std::uint64_t sent = 0;
  std::uint64_t withheld = 0;
  Json channels = Json::object();
  for (const ChannelAccount& a : accounts_) {
    sent += a.sent;
    withheld += a.withheld;
    Json c = {{"sent", a.sent},
              {"send_failures", a.send_failures},
              {"live_base", a.channel->live()},
              {"rejected_by_reason", a.by_reason}};
    if (a.by_controller_reason != a.by_reason) {
      c["controller_rejected_by_reason"] = a.by_controller_reason;
    }
    c["stamp_rule"] = a.stamp_rule;
    c["stamp_rule_by_kind"] = KindsJson(a.stamp_rule_by_kind);
    c["withheld"] = a.withheld;
    c["withheld_by_kind"] = KindsJson(a.withheld_by_kind);
    c["by_kind"] = KindsJson(a.by_kind);
    c["heard_during_flood"] = a.heard;
    c["real_before"] = a.real_heard[kWarmup];
    c["real_during"] = a.real_heard[kFlood];
    c["real_after"] = a.real_heard[kSettle];
    channels[a.channel->name()] = std::move(c);
  }
  Json ubf_status = nullptr;
  if (have_ubf_status_) {
    const auto& s = ubf_status_;
    std::map<std::string, std::int64_t> keys;
    const auto n = static_cast<std::size_t>(std::max(0, static_cast<int>(s.input_reject_count)));
    for (std::size_t i = 0; i < n && i < s.input_reject_key.size(); ++i) {
      keys[s.input_reject_key[i]] = s.input_reject_total[i];
    }
    ubf_status = {{"tick", s.tick},
                  {"hierarchy_id", s.hierarchy_id},
                  {"hierarchies_rejected", s.hierarchies_rejected},
                  {"deadline_misses", s.deadline_misses},
                  {"input_reject_other", s.input_reject_other},
                  {"input_rejects", keys}};
  }
  Json dbhg_status = nullptr;
  if (have_dbhg_status_) {
    const auto& s = dbhg_status_;
    std::map<std::string, std::int64_t> keys;
    for (std::size_t i = 0; i < s.input_reject_key.size() && i < s.input_reject_total.size(); ++i) {
      keys[s.input_reject_key[i]] = s.input_reject_total[i];
    }
    dbhg_status = {{"utime", s.header.utime}, {"input_rejects", keys}};
  }
  const Json summary = {{"command", command},
                        {"seed", seed},
                        {"rate", rate},
                        {"sent", sent},
                        {"withheld", withheld},
                        {"flood_s", flood_s_},
                        {"channels", std::move(channels)},
                        {"ubf_status", std::move(ubf_status)},
                        {"dbhg_status", std::move(dbhg_status)}};
  o << dbhg::json::Dump(summary, 1) << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t count = 1'000'000;
  double rate = 6500;
  std::uint64_t seed = 1;
  double warmup_s = 1.0;
  double settle_s = 2.0;
  std::string base = "live";
  std::string out_path;
  std::string url = dbhg::bus::kDefaultLcmUrl;
  std::vector<std::string> only;
  std::string command = "dbhg_fuzz_bus";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    }
    static const char* const kFlags[] = {"--count",    "--rate", "--seed",
                                         "--channels", "--base", "--warmup-s",
                                         "--settle-s", "--out",  "--lcm-url"};
    if (std::find_if(std::begin(kFlags), std::end(kFlags),
                     [&](const char* f) { return arg == f; }) == std::end(kFlags)) {
      Bad("unknown argument '" + arg + "'");
    }
    if (i + 1 >= argc) Bad(arg + ": missing value");
    const std::string v = argv[++i];
    if (arg == "--count") {
      count = static_cast<std::uint64_t>(Number(arg, v, 1, 1e10));
    } else if (arg == "--rate") {
      rate = Number(arg, v, 0, 1e7);
    } else if (arg == "--seed") {
      seed = static_cast<std::uint64_t>(Number(arg, v, 0, 9e15));
    } else if (arg == "--warmup-s") {
      warmup_s = Number(arg, v, 0, 3600);
    } else if (arg == "--settle-s") {
      settle_s = Number(arg, v, 0, 3600);
    } else if (arg == "--base") {
      if (v != "live" && v != "samples") Bad("--base: expected live or samples, got '" + v + "'");
      base = v;
    } else if (arg == "--out") {
      out_path = v;
    } else if (arg == "--lcm-url") {
      url = v;
    } else {
      std::stringstream ss(v);
      for (std::string c; std::getline(ss, c, ',');) only.push_back(c);
    }
  }
  std::vector<std::unique_ptr<Channel>> channels;
  for (auto& c : dbhg::flood::AllChannels()) {
    const bool wanted =
        only.empty() || std::find(only.begin(), only.end(), c->name()) != only.end();
    if (wanted) channels.push_back(std::move(c));
  }
  if (channels.size() != (only.empty() ? channels.size() : only.size())) {
    Bad("--channels: unknown channel among '" + std::string(argv[0]) + "' arguments");
  }
  if (base == "samples") {
    for (auto& c : channels) c->FixBase();
  }
  std::string error;
  auto bus = dbhg::bus::Bus::Open(url, &error);
  if (bus == nullptr) {
    std::cerr << "dbhg_fuzz_bus: " << error << "\n";
    return 1;
  }
  try {
    Flood flood(bus.get(), std::move(channels), seed);
    flood.Listen(kWarmup, warmup_s);
    std::cerr << "dbhg_fuzz_bus: sending " << count << " messages\n";
    flood.Run(count, rate);
    std::cerr << "dbhg_fuzz_bus: sent; listening " << settle_s << " s\n";
    flood.Listen(kSettle, settle_s);
    if (out_path.empty()) {
      flood.Write(std::cout, command, seed, rate);
    } else {
      std::ofstream f(out_path);
      flood.Write(f, command, seed, rate);
      if (!f) {
        std::cerr << "dbhg_fuzz_bus: cannot write " << out_path << "\n";
        return 1;
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "dbhg_fuzz_bus: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

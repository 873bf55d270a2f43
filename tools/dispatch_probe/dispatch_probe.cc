// dbhg_dispatch_probe: sends large hierarchies to a running ubf_controller as the sequencer does
// and measures each one's dispatch latency, sent to echoed in UBF_STATUS (docs/LINKS.md, "Large
// hierarchies"). The hierarchy has --nodes nodes of the shipped behaviors (a highest_activation
// root over all_stop leaves with 31-byte names, each gated on --gates parameterless predicates),
// so the real controller accepts and runs it.
//   dbhg_dispatch_probe [--nodes N] [--gates G] [--dispatches N] [--mode chunked|whole]
//                       [--resend-ms N] [--first-id N] [--timeout-s S] [--csv FILE]
//                       [--lcm-url URL]
// --mode chunked: the sequencer's transport (UBF_CHUNK, the missing chunks resent, lcmtypes/bus/
// chunks.h); whole: the hierarchy as one UBF_HIERARCHY datagram, resent whole (before chunks).
// Prints one line per dispatch and the p50/p99; exit 0, 1 when a dispatch timed out, 2 on bad
// input.

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common/cli.h"
#include "core/hierarchy_description.h"
#include "dbhg/ubf_status_t.hpp"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/chunks.h"
#include "lcmtypes/bus/hierarchy_codec.h"

namespace {

namespace bus = dbhg::bus;
namespace core = dbhg::core;

constexpr char kAbout[] =
    "usage: dbhg_dispatch_probe [--nodes N] [--gates G] [--dispatches N] [--mode chunked|whole]\n"
    "                           [--resend-ms N] [--first-id N] [--timeout-s S] [--csv FILE]\n"
    "                           [--lcm-url URL]\n"
    "\n"
    "Sends --dispatches hierarchies of --nodes nodes to a running ubf_controller, each resent\n"
    "every --resend-ms until UBF_STATUS echoes it, and reports each one's dispatch latency (sent\n"
    "to echoed) and their p50/p99. chunked: in UBF_CHUNKs, resending the chunks the status names\n"
    "missing; whole: one UBF_HIERARCHY datagram, resent whole. Exit 1 when one timed out.";

// The clocks every receiver's stamp rule reads (input_guard.h).
std::int64_t NowUs() { return bus::SystemInputClocks().monotonic_us(); }
std::int64_t WallUs() { return bus::SystemInputClocks().realtime_us(); }

// Predicates of behaviors/predicates.cc that take no parameters.
constexpr const char* kConditions[] = {
    "carrying",  "not-carrying", "gripper-open", "gripper-closed", "lift-up",
    "lift-down", "moving",       "stalled",      "not-stalled",    "all-stop"};
constexpr int kMaxGatesEach = static_cast<int>(sizeof(kConditions) / sizeof(kConditions[0]));

std::unique_ptr<core::HierarchyDescription> MakeHierarchy(int nodes, int gates) {
  auto d = std::make_unique<core::HierarchyDescription>();
  d->name.Assign("Probe");
  for (int c = 0; c < gates; ++c) d->conditions.emplace()->name.Assign(kConditions[c]);
  core::NodeDescription* root = d->nodes.emplace();
  root->kind = core::NodeKind::kArbiter;
  root->parent = -1;
  root->type.Assign("highest_activation");
  root->name.Assign("root");
  root->vote_max = 1.0;
  for (int i = 1; i < nodes; ++i) {
    core::NodeDescription* n = d->nodes.emplace();
    n->kind = core::NodeKind::kBehavior;
    n->parent = 0;
    n->type.Assign("all_stop");
    std::string name = "all-stop-leaf-of-the-probe-" + std::to_string(i);
    n->name.Assign(name.substr(0, core::ShortName::kMaxLength));
    n->vote_max = 1.0;
    n->controls = core::kAllControls;
    for (int g = 0; g < gates; ++g) {
      n->gates.push(core::GateTerm{static_cast<std::int16_t>((i + g) % gates), (i + g) % 2 == 0});
    }
  }
  return d;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  bus::TakeRobotOption(&argc, argv, "dbhg_dispatch_probe");
  int nodes = 256;
  int dispatches = 30;
  int gates = 0;
  std::string mode = "chunked";
  std::int64_t resend_ms = 250;
  std::int64_t first_id = 0;
  std::int64_t timeout_s = 120;
  std::string csv;
  std::string url;
  dbhg::cli::Program program("dbhg_dispatch_probe", kAbout);
  CLI::App& app = program.app();
  app.add_option("--nodes", nodes, "nodes of each hierarchy (default 256)")
      ->check(dbhg::cli::Integer(2, core::kMaxNodes));
  app.add_option("--gates", gates,
                 "gate terms on every leaf, over as many monitored conditions (0..10, default 0)")
      ->check(dbhg::cli::Integer(0, kMaxGatesEach));
  app.add_option("--dispatches", dispatches, "hierarchies sent one after the other (default 30)")
      ->check(dbhg::cli::Integer(1, 100'000));
  app.add_option("--mode", mode, "chunked (default) or whole")
      ->check(CLI::IsMember({"chunked", "whole"}));
  app.add_option("--resend-ms", resend_ms, "resend period until echoed (default 250)")
      ->check(dbhg::cli::Integer(1, 60'000));
  app.add_option("--first-id", first_id, "id of the first hierarchy (default: the wall clock)")
      ->check(dbhg::cli::Integer(1, 4'000'000'000'000'000'000LL));
  app.add_option("--timeout-s", timeout_s, "give a dispatch up after S (default 120)")
      ->check(dbhg::cli::Integer(1, 3600));
  app.add_option("--csv", csv, "write id,latency_s,sends,datagrams per dispatch");
  program.AddLcmUrl(&url);
  program.AddRobot();
  if (auto rc = program.Parse(argc, argv)) return *rc;

  std::string error;
  auto b = bus::Bus::Open(url, &error);
  if (!b) program.Fail(error);
  const bool chunked = mode == "chunked";
  bus::RawPublisher whole_pub(b.get(), bus::kChannelHierarchy, bus::kMaxHierarchyBytes);
  bus::RawPublisher chunk_pub(b.get(), bus::kChannelHierarchyChunk, bus::kMaxChunkBytes);
  bus::ChunkSender sender;
  bus::ChunkAck ack;
  std::int64_t echoed = 0;
  bus::Subscriber<dbhg::ubf_status_t> status(b.get(), bus::kChannelUbfStatus,
                                             [&](const dbhg::ubf_status_t& m) {
                                               ack = bus::ReadChunkAck(m);
                                               echoed = m.hierarchy_id;
                                             });
  auto desc = MakeHierarchy(nodes, gates);
  if (first_id == 0) first_id = WallUs();
  std::ofstream out;
  if (!csv.empty()) {
    out.open(csv);
    if (!out) program.Fail("--csv: cannot write " + csv);
    out << "id,latency_s,sends,datagrams\n";
  }
  std::int64_t seq = 0;
  std::int64_t chunk_seq = 0;
  std::vector<double> latencies;
  int failed = 0;
  std::vector<std::uint8_t> bytes;
  for (int d = 0; d < dispatches; ++d) {
    const std::int64_t id = first_id + d;
    desc->id = id;
    desc->seed = static_cast<std::uint64_t>(id);
    int sends = 0;
    int datagrams = 0;
    // One send as SequencerNode::SendHierarchy does it: the missing chunks of the transfer
    // under way, else a fresh encoding, whole when it fits one fragment or in chunks.
    auto send = [&] {
      ++sends;
      if (chunked && sender.hierarchy_id() == id) {
        if (const std::uint64_t missing = sender.Missing(ack)) {
          for (int i = 0; i < sender.count(); ++i) {
            if (((missing >> i) & 1U) == 0) continue;
            chunk_pub.Publish(sender.chunk(), sender.Encode(i, WallUs(), chunk_seq++, 0));
            ++datagrams;
          }
          return;
        }
      }
      bus::HierarchyEnvelope e;
      e.utime = WallUs();
      e.seq = seq++;
      std::string why;
      bytes = bus::EncodeHierarchy(e, *desc, &why);
      if (bytes.empty()) program.Fail("the probe's hierarchy does not encode: " + why);
      if (!chunked || sender.Prepare(id, e.seq, bytes.data(), bytes.size(), nullptr) ==
                          bus::ChunkSender::Route::kWhole) {
        whole_pub.Publish(bytes.data(), bytes.size());
        ++datagrams;
        return;
      }
      for (int i = 0; i < sender.count(); ++i) {
        chunk_pub.Publish(sender.chunk(), sender.Encode(i, WallUs(), chunk_seq++, 0));
        ++datagrams;
      }
    };
    const std::int64_t start = NowUs();
    std::int64_t last_send = start;
    send();
    while (echoed != id) {
      const std::int64_t now = NowUs();
      if (now - start > timeout_s * 1'000'000) break;
      if (now - last_send >= resend_ms * 1000) {
        last_send = now;
        send();
      }
      b->Handle(5);
    }
    const double latency = static_cast<double>(NowUs() - start) / 1e6;
    const bool ok = echoed == id;
    if (ok) {
      latencies.push_back(latency);
    } else {
      ++failed;
    }
    std::cout << "dispatch " << d + 1 << " id " << id << ": " << (ok ? "" : "NOT ECHOED after ")
              << latency << " s, " << sends << " sends, " << datagrams << " datagrams\n";
    if (out)
      out << id << "," << (ok ? std::to_string(latency) : "") << "," << sends << "," << datagrams
          << "\n";
    // The status of the next tick shows the new hierarchy running; then the next dispatch.
    const std::int64_t pause = NowUs();
    while (NowUs() - pause < 200'000) b->Handle(10);
  }
  std::cout << mode << ": " << bytes.size() << " bytes, " << bus::ChunkCount(bytes.size())
            << " chunks, " << bus::Fragments(bytes.size(), bus::kChannelHierarchy.name())
            << " fragments whole; " << latencies.size() << " of " << dispatches
            << " echoed, latency p50 " << Percentile(latencies, 0.5) << " s, p99 "
            << Percentile(latencies, 0.99) << " s, max "
            << (latencies.empty() ? 0.0 : *std::max_element(latencies.begin(), latencies.end()))
            << " s\n";
  return failed == 0 ? 0 : 1;
}

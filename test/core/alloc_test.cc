// Zero heap allocations after ready, proven for what ships, over real LCM UDP multicast (run
// inside tools/netns-run): a ControllerNode with behaviors::RegisterAll's behaviors and
// predicates in lockstep in one thread, a scripted frame publisher (a stand-in simulator) in
// another, over 10,000+ frames carrying every sensor channel at full capacity, P2AT_POWER,
// repeated frames, and hierarchy traffic: the hierarchies the sequencer's planner builds from
// behaviors/lib.yaml and vfh.yaml for tools/plans/ (Find/Get, Deliver, Drop, the hallway's
// Traverse, with and without VFH), each configured and swapped in, rejections (unknown behavior,
// reused id, a parameter the behavior refuses at configure, over capacity) and clears. malloc,
// calloc, realloc and every operator new are counted in every thread of this process after a
// warm-up that received every channel once (test/common/alloc_counter.h).

#include <catch2/catch.hpp>

#include <array>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <sys/stat.h>

#include "behaviors/registry.h"
#include "core/controller/controller_node.h"
#include "lcmtypes/bus/auth.h"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/chunks.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "test/common/alloc_counter.h"
#include "test/common/hierarchy_wire.h"
#include "test/common/planned_hierarchy.h"
#include "test/core/sensor_script.h"

namespace dbhg::test {
namespace {

constexpr char kUrl[] = "udpm://239.255.76.67:7667?ttl=0";
constexpr int kWarmupFrames = 300;  // 6 hierarchy messages: every kind at least once
constexpr int kCountedFrames = 10'000;
constexpr int kHierarchyEvery = 50;  // 200 hierarchy messages while counting

// What ships: the hierarchies the sequencer's planner builds from behaviors/lib.yaml and vfh.yaml
// for the plans the experiments run (tools/plans/collect.yaml and hallway.yaml), with the real
// behaviors and predicates of behaviors::RegisterAll. Hierarchy ids encode the plan (kind).
struct Shipped {
  const char* plan;
  const char* op;
  bool vfh;
};
constexpr Shipped kShipped[] = {
    {"collect.yaml", "Find/Get", false}, {"collect.yaml", "Deliver", false},
    {"collect.yaml", "Drop", false},     {"collect.yaml", "Deliver", true},
    {"hallway.yaml", "Traverse", false}, {"hallway.yaml", "Traverse", true},
    {"collect.yaml", "Find/Get", true},
};
constexpr int kKinds = static_cast<int>(sizeof(kShipped) / sizeof(kShipped[0]));
constexpr std::int64_t kIdsPerKind = 100'000;
constexpr std::int64_t IdOf(int kind, int j) { return kIdsPerKind * (kind + 1) + j; }
constexpr int KindOf(std::int64_t id) { return static_cast<int>(id / kIdsPerKind) - 1; }
// Ids of the enlarged hierarchies, larger than one fragment: they go in UBF_CHUNKs.
constexpr int kChunkedJ = 80'000;
constexpr bool IsChunked(std::int64_t id) {
  return id % kIdsPerKind >= kChunkedJ && id % kIdsPerKind < kChunkedJ + 10'000;
}

struct Sim {
  explicit Sim(bus::Bus* b)
      : odometry(b, bus::kChannelOdometry),
        sonar(b, bus::kChannelSonar),
        laser(b, bus::kChannelLaser),
        blobs(b, bus::kChannelBlobs),
        gripper(b, bus::kChannelGripper),
        bumpers(b, bus::kChannelBumpers),
        power(b, bus::kChannelPower),
        frame(b, bus::kChannelFrame),
        hierarchy(b, bus::kChannelHierarchy, bus::kMaxHierarchyBytes),
        chunks(b, bus::kChannelHierarchyChunk, bus::kMaxChunkBytes),
        cmd(b, bus::kChannelCmd,
            [this](const dbhg::cmd_t& m) {
              last_cmd_frame = m.header.frame;
              ++cmds;
              if (m.stale_stop) ++stale_cmds;
            }),
        status(b, bus::kChannelUbfStatus, [this](const dbhg::ubf_status_t& m) {
          if (m.hierarchy_id != last_hierarchy_id) ++hierarchy_changes;
          const int kind = KindOf(m.hierarchy_id);
          if (m.state == dbhg::ubf_status_t::STATE_RUNNING && kind >= 0 && kind < kKinds) {
            ++ran[static_cast<std::size_t>(kind)];
            if (IsChunked(m.hierarchy_id)) ++chunked_ran;
          }
          if (m.chunk_hierarchy_id != 0) ++statuses_assembling;
          last_hierarchy_id = m.hierarchy_id;
          if (IsChunked(m.last_rejected_id) && m.last_rejected_id != last_rejected_id) {
            ++chunked_rejects;
            std::memcpy(chunked_reject_detail.data(), m.reject_detail, sizeof(m.reject_detail));
          }
          last_rejected_id = m.last_rejected_id;
          last_reject_reason = m.reject_reason;
          rejected = m.hierarchies_rejected;
          running_ticks += m.state == dbhg::ubf_status_t::STATE_RUNNING ? 1 : 0;
        }) {}

  void PublishFrame(std::int64_t k, int republished) {
    if (republished == 0) {
      data.Make(k);
      odometry.Publish(data.odometry);
      sonar.Publish(data.sonar);
      laser.Publish(data.laser);
      blobs.Publish(data.blobs);
      gripper.Publish(data.gripper);
      bumpers.Publish(data.bumpers);
      power.Publish(data.power);
    }
    data.frame.republished = republished;
    frame.Publish(data.frame);
  }
  /// Publishes a hierarchy datagram as the sequencer does: whole when it fits one fragment (with
  /// the trailer), otherwise signed and in UBF_CHUNKs. @return whether it went in chunks.
  bool PublishHierarchy(const std::vector<std::uint8_t>& bytes, std::int64_t id, std::int64_t k) {
    if (chunk_sender.Prepare(id, k, bytes.data(), bytes.size(), signer) ==
        bus::ChunkSender::Route::kWhole) {
      hierarchy.Publish(bytes.data(), bytes.size());
      return false;
    }
    for (int i = 0; i < chunk_sender.count(); ++i) {
      chunks.Publish(chunk_sender.chunk(), chunk_sender.Encode(i, k * 100'000, chunk_seq++, k));
    }
    return true;
  }
  /// Publishes frame k and handles until its command came back (republishing every 200 ms).
  bool Step(bus::Bus* b, std::int64_t k) {
    int republished = 0;
    PublishFrame(k, republished);
    for (int waits = 0; last_cmd_frame != k; ++waits) {
      if (waits > 0 && waits % 10 == 0) {
        PublishFrame(k, ++republished);
        ++retransmissions;
      }
      if (waits > 100) return false;
      b->Handle(20);
    }
    return true;
  }

  SensorFrame data;
  bus::Publisher<dbhg::odometry_t> odometry;
  bus::Publisher<dbhg::sonar_t> sonar;
  bus::Publisher<dbhg::laser_t> laser;
  bus::Publisher<dbhg::blobs_t> blobs;
  bus::Publisher<dbhg::gripper_t> gripper;
  bus::Publisher<dbhg::bumpers_t> bumpers;
  bus::Publisher<dbhg::power_t> power;
  bus::Publisher<dbhg::frame_t> frame;
  bus::RawPublisher hierarchy;
  bus::RawPublisher chunks;
  bus::ChunkSender chunk_sender;
  bus::auth::Signer* signer = nullptr;  // the hierarchies' (with --key)
  std::int64_t chunk_seq = 0;
  bus::Subscriber<dbhg::cmd_t> cmd;
  bus::Subscriber<dbhg::ubf_status_t> status;
  std::int64_t last_cmd_frame = -1;
  std::uint64_t cmds = 0, stale_cmds = 0, retransmissions = 0, hierarchy_changes = 0,
                running_ticks = 0, chunked_ran = 0, statuses_assembling = 0;
  std::int64_t last_hierarchy_id = -1, last_rejected_id = 0, rejected = 0;
  std::int8_t last_reject_reason = 0;
  std::array<std::uint64_t, kKinds> ran{};  ///< statuses with a shipped hierarchy running
  std::uint64_t chunked_rejects = 0;        ///< enlarged ones rejected (none), and why the last one
  std::array<std::int8_t, 96> chunked_reject_detail{};
};

std::vector<core::HierarchyDescription> PlanShipped() {
  std::vector<core::HierarchyDescription> out;
  for (const Shipped& s : kShipped) {
    std::vector<std::string> libraries{ShippedLibrary()};
    if (s.vfh) libraries.push_back(ShippedVfhLibrary());
    out.push_back(PlanHierarchy(libraries, ShippedPlan(s.plan), s.op, 1).description);
  }
  return out;
}

core::HierarchyDescription WithId(core::HierarchyDescription d, std::int64_t id) {
  d.id = id;
  d.seed = static_cast<std::uint64_t>(id);
  return d;
}

// `params` with `name` set to `value` (added or replaced).
core::Params WithNumber(const core::Params& params, const char* name, double value) {
  core::Params out;
  for (int i = 0; i < params.size(); ++i) {
    const core::Param& p = params[i];
    if (p.name.view() == name) continue;
    if (p.is_text) {
      out.AddText(p.name.view(), p.text.view());
    } else {
      out.AddNumber(p.name.view(), p.value);
    }
  }
  out.AddNumber(name, value);
  return out;
}

// `d` with its behavior leaves repeated (each copy named apart) until it encodes to more than
// two fragments' worth, within 36 nodes (the behaviors' arena holds about that many): a planned
// hierarchy that goes in 2 or 3 chunks.
core::HierarchyDescription Enlarged(core::HierarchyDescription d) {
  const int planned = static_cast<int>(d.nodes.size());
  auto small = [&d] {
    return d.nodes.size() < 36 &&
           Encode(d).size() <= 2 * bus::OneFragmentPayload(bus::kChannelHierarchy.name());
  };
  for (int copy = 1; small(); ++copy) {
    for (int i = 0; i < planned && small(); ++i) {
      if (d.nodes[static_cast<std::size_t>(i)].kind != core::NodeKind::kBehavior) continue;
      core::NodeDescription n = d.nodes[static_cast<std::size_t>(i)];
      const std::string name =
          std::string(n.name.view()).substr(0, 24) + "#" + std::to_string(copy);
      n.name.Assign(name);
      d.nodes.push(n);
    }
  }
  return d;
}

// The hierarchy traffic, prepared before counting: datagram j of the script.
struct Script {
  std::vector<std::vector<std::uint8_t>> messages;
  std::vector<std::int64_t> ids;  ///< the message's hierarchy id (0: not one to chunk)
  Script(const std::vector<core::HierarchyDescription>& shipped, int count) {
    const core::HierarchyDescription& find_get = shipped[0];
    for (int j = 0; j < count; ++j) {
      const int kind = (j / 5 * 2 + (j % 5 == 2 ? 1 : 0)) % kKinds;
      switch (j % 5) {
        case 0:
          if ((j / 5) % 2 == 1) {  // enlarged beyond one fragment: in chunks
            messages.push_back(Encode(
                Enlarged(WithId(shipped[static_cast<std::size_t>(kind)], IdOf(0, kChunkedJ + j)))));
            ids.push_back(IdOf(0, kChunkedJ + j));  // growing, as the sequencer's
            continue;
          }
          [[fallthrough]];
        case 2:  // a new planned hierarchy: configured, then swapped in
          messages.push_back(
              Encode(WithId(shipped[static_cast<std::size_t>(kind)], IdOf(kind, j))));
          break;
        case 1: {  // unknown behavior: rejected, the running one stays
          core::HierarchyDescription d = WithId(find_get, IdOf(0, 50'000 + j));
          for (auto& n : d.nodes) {
            if (n.kind == core::NodeKind::kBehavior) {
              n.type.Assign("no_such_behavior");
              break;
            }
          }
          messages.push_back(Encode(d));
          break;
        }
        case 3: {  // a reused id, a parameter the behavior refuses, or over capacity
          switch ((j / 5) % 3) {
            case 0:
              messages.push_back(Encode(WithId(find_get, IdOf(0, 0))));
              break;
            case 1: {  // around_obstacle refuses threshold_m outside [0.05, 4] m when configured
              core::HierarchyDescription d = WithId(shipped[1], IdOf(1, 60'000 + j));
              bool changed = false;
              for (auto& n : d.nodes) {
                if (n.type.view() == "around_obstacle") {
                  n.params = WithNumber(n.params, "threshold_m", 99.0);
                  changed = true;
                }
              }
              if (!changed) throw std::runtime_error("Deliver has no around_obstacle");
              messages.push_back(Encode(d));
              break;
            }
            default: {
              dbhg::ubf_hierarchy_t m = ToLcm(WithId(find_get, IdOf(0, 70'000 + j)));
              m.node_count = core::kMaxNodes + 1;
              m.nodes.resize(static_cast<std::size_t>(m.node_count), m.nodes.back());
              messages.push_back(Encode(m));
              break;
            }
          }
          break;
        }
        case 4: {  // clear: AllStop
          core::HierarchyDescription none;
          none.id = 90'000 + j;
          messages.push_back(Encode(none, /*clear=*/true));
          break;
        }
      }
      ids.resize(messages.size(), 0);
    }
  }
};

// With --key: the controller verifies every hierarchy (and keeps its replay floor in a state
// file) and signs every command, the stand-in simulator signs its hierarchies and verifies the
// commands; beside each genuine hierarchy come a replay of the last one, one under a key the
// controller does not hold and one without a trailer, all refused.
struct Authenticated {
  std::string dir;
  std::unique_ptr<bus::auth::Session> node_session, sim_session, stranger;
  std::unique_ptr<bus::RawPublisher> strange;
  std::array<std::uint8_t, 65536> last{};  // the last hierarchy datagram seen, replayed
  std::size_t last_size = 0;
  bool want = false;

  Authenticated(controller::ControllerNode* node, Sim* sim, bus::Bus* sim_bus) {
    char name[] = "/tmp/dbhg_alloc_auth_XXXXXX";
    REQUIRE(mkdtemp(name) != nullptr);
    dir = name;
    const std::string secret(64, 'a');
    auto write = [&](const std::string& file, const std::string& text) {
      std::ofstream(dir + "/" + file) << text;
      chmod((dir + "/" + file).c_str(), 0600);
      return dir + "/" + file;
    };
    const std::string key = write("key", "key 7 " + secret + "\n");
    const std::string other = write("other", "key 9 " + std::string(64, 'b') + "\n");
    std::string error;
    // The clock counters and a state file: the heavier of the two counter modes.
    node_session =
        bus::auth::Session::Open(key, "ubf_controller", bus::auth::CounterMode::kClock, &error);
    sim_session = bus::auth::Session::Open(key, "p2at_sim", bus::auth::CounterMode::kClock, &error);
    stranger = bus::auth::Session::Open(other, "x", bus::auth::CounterMode::kClock, &error);
    REQUIRE((node_session && sim_session && stranger));
    node->Authenticate(node_session.get());
    sim->signer = sim_session->MakeSigner();
    sim->hierarchy.Authenticate(sim->signer);
    sim->cmd.Authenticate(sim_session->MakeVerifier(bus::kChannelCmd));
    strange = std::make_unique<bus::RawPublisher>(sim_bus, bus::kChannelHierarchy,
                                                  bus::kMaxHierarchyBytes);
    strange->Authenticate(stranger->MakeSigner());
    REQUIRE(lcm_subscribe(
                sim_bus->lcm(), bus::kChannelHierarchy,
                [](const lcm_recv_buf_t* rbuf, const char*, void* self) {
                  auto* a = static_cast<Authenticated*>(self);
                  // Only the genuine one: the first hierarchy after each Publish.
                  if (!a->want || rbuf->data_size > a->last.size()) return;
                  a->want = false;
                  std::memcpy(a->last.data(), rbuf->data, rbuf->data_size);
                  a->last_size = rbuf->data_size;
                },
                this) != nullptr);
  }
  ~Authenticated() { (void)std::system(("rm -rf " + dir).c_str()); }

  /// Sends the refused ones beside the genuine `bytes` just published.
  void Attack(bus::Bus* sim_bus, const std::vector<std::uint8_t>& bytes) {
    if (last_size > 0) bus::PublishRaw(sim_bus, bus::kChannelHierarchy, last.data(), last_size);
    strange->Publish(bytes.data(), bytes.size());
    bus::PublishRaw(sim_bus, bus::kChannelHierarchy, bytes.data(), bytes.size());
  }
};

void RunAllocationProof(bool authenticated) {
  {
    // The counter sees malloc and operator new, in this thread and in others.
    AllocationGuard probe;
    void* (*volatile allocate)(std::size_t) = std::malloc;
    std::free(allocate(64));
    std::thread([] { delete new int(3); }).join();
    REQUIRE(probe.mallocs() >= 1);
    REQUIRE(probe.news() >= 1);
  }

  const std::vector<core::HierarchyDescription> shipped = PlanShipped();
  auto registry = std::make_unique<core::Registry>();
  REQUIRE(behaviors::RegisterAll(registry.get()));
  std::string error;
  auto node = controller::ControllerNode::Create(
      kUrl, registry.get(),
      // As ubf_controller runs lockstep: the perception after the command (docs/RUNTIME.md).
      controller::ControllerConfig{controller::Mode::kLockstep, 100'000, 500'000, {}, true},
      &error);
  REQUIRE(node != nullptr);
  auto sim_bus = bus::Bus::Open(kUrl, &error);
  REQUIRE(sim_bus != nullptr);
  auto sim = std::make_unique<Sim>(sim_bus.get());
  const int hierarchy_messages = (kWarmupFrames + kCountedFrames) / kHierarchyEvery + 2;
  Script script(shipped, hierarchy_messages);
  std::unique_ptr<Authenticated> auth;
  if (authenticated) auth = std::make_unique<Authenticated>(node.get(), sim.get(), sim_bus.get());

  std::atomic<bool> stop{false};
  std::thread controller_thread([&] { node->Run(stop); });
  // Stops and joins the controller however this test ends (a failed REQUIRE throws).
  struct Joiner {
    std::atomic<bool>* stop;
    std::thread* thread;
    ~Joiner() {
      stop->store(true);
      if (thread->joinable()) thread->join();
    }
  } joiner{&stop, &controller_thread};

  int next_message = 0;
  int chunked_sent = 0;
  auto step = [&](std::int64_t k) {
    if (k % kHierarchyEvery == 1 && next_message < hierarchy_messages) {
      const auto j = static_cast<std::size_t>(next_message++);
      const auto& bytes = script.messages[j];
      const bool chunked = script.ids[j] != 0;
      if (auth) auth->want = !chunked;
      if (chunked) {
        REQUIRE(sim->PublishHierarchy(bytes, script.ids[j], k));
        ++chunked_sent;
      } else {
        sim->hierarchy.Publish(bytes.data(), bytes.size());
      }
      if (auth) {
        if (!chunked) sim_bus->Handle(0);  // the genuine one seen, to be replayed next time
        auth->Attack(sim_bus.get(), bytes);
      }
    }
    if (!sim->Step(sim_bus.get(), k)) return false;
    if (k % 97 == 0) {
      // A repeated frame: answered with the same command, without a tick.
      sim->PublishFrame(k, 1);
    }
    return true;
  };

  // Warm-up: every channel received once (LCM allocates a handler list per new channel name),
  // every kind of hierarchy message handled once.
  bool ok = true;
  std::int64_t k = 0;
  for (; k < kWarmupFrames && ok; ++k) ok = step(k);
  REQUIRE(ok);
  REQUIRE(next_message >= 5);
  const std::int64_t ticks_before = node->controller().ticks();
  const std::uint64_t swaps_before = node->controller().swaps();
  const std::uint64_t repeated_before = node->repeated_frames();
  const std::int64_t rejected_before = sim->rejected;
  const std::array<std::uint64_t, kKinds> ran_before = sim->ran;
  const std::uint64_t chunked_ran_before = sim->chunked_ran;
  const int chunked_sent_before = chunked_sent;

  AllocationGuard guard;
  for (; k < kWarmupFrames + kCountedFrames && ok; ++k) ok = step(k);
  const std::uint64_t mallocs = guard.mallocs();
  const std::uint64_t news = guard.news();

  // Let the last republications drain, then stop the controller.
  sim_bus->Handle(50);
  stop.store(true);
  controller_thread.join();

  REQUIRE(ok);
  const std::int64_t ticks = node->controller().ticks() - ticks_before;
  INFO("ticks " << ticks << ", swaps " << node->controller().swaps() - swaps_before
                << ", repeated frames " << node->repeated_frames() - repeated_before
                << ", retransmissions " << sim->retransmissions << ", rejected "
                << sim->rejected - rejected_before);
  CHECK(ticks >= kCountedFrames);
  // 200 messages while counting: 80 new planned hierarchies and 40 clears (swaps), 80 rejections
  // (unknown behavior; reused id, refused parameter or over capacity).
  CHECK(node->controller().swaps() - swaps_before >= 110);
  CHECK(node->repeated_frames() - repeated_before >= 100);
  CHECK(sim->rejected - rejected_before >= 75);
  CHECK(sim->hierarchy_changes >= 110);
  CHECK(sim->running_ticks > 0);
  for (int kind = 0; kind < kKinds; ++kind) {
    INFO(kShipped[kind].plan << " " << kShipped[kind].op
                             << (kShipped[kind].vfh ? " with VFH" : ""));
    CHECK(sim->ran[static_cast<std::size_t>(kind)] > ran_before[static_cast<std::size_t>(kind)]);
  }
  // A fifth of the new planned hierarchies were enlarged beyond one fragment and went in chunks:
  // reassembled without allocating, and run.
  INFO("chunked hierarchies sent " << chunked_sent - chunked_sent_before);
  CHECK(chunked_sent - chunked_sent_before >= 15);
  CHECK(sim->chunked_ran - chunked_ran_before >= 15 * 40);
  INFO("last enlarged hierarchy rejected: "
       << reinterpret_cast<const char*>(sim->chunked_reject_detail.data()));
  CHECK(sim->chunked_rejects == 0);
  CHECK(mallocs == 0);
  CHECK(news == 0);
  if (auth) {
    INFO(auth->node_session->Report() << auth->sim_session->Report());
    const auto& c = auth->node_session->FindVerifier(bus::kChannelHierarchy)->counters();
    const auto n = static_cast<std::uint64_t>(next_message);
    // Every genuine hierarchy accepted, every forgery refused for its reason (a replay is of the
    // last hierarchy captured: the last accepted again, dropped as a duplicate, or an older one,
    // stale).
    CHECK(c.accepted == n);
    CHECK(c.wrong_key_id == n);
    CHECK(c.unauthenticated == n);
    CHECK(c.duplicates + c.replay + c.stale >= n - 2);
    CHECK(c.bad_mac == 0);
    CHECK(c.state_write_failures == 0);
    const auto& cmds = auth->sim_session->FindVerifier(bus::kChannelCmd)->counters();
    CHECK(cmds.accepted >= static_cast<std::uint64_t>(kCountedFrames));
    CHECK(cmds.rejected() == 0);
  }
}

TEST_CASE("zero heap allocations after ready over 10,000 lockstep ticks with LCM traffic",
          "[core][alloc]") {
  RunAllocationProof(false);
}

TEST_CASE("zero heap allocations with authenticated hierarchies and commands (--key)",
          "[core][alloc][auth]") {
  RunAllocationProof(true);
}

}  // namespace
}  // namespace dbhg::test

// Zero heap allocations per publish and per receive of the fixed-array types over UDP multicast
// (run inside tools/netns-run), after a warm-up that saw every channel once: LCM 1.3.1 allocates
// a handler list the first time it sees a channel name.

#include <catch2/catch.hpp>

#include <cstdlib>
#include <thread>
#include <vector>

#include "lcmtypes/bus/bus.h"
#include "test/common/alloc_counter.h"
#include "test/lcmtypes/samples.h"

namespace {

constexpr int kRounds = 2000;

struct Counts {
  int received = 0;
};

template <class T>
struct Loop {
  Loop(dbhg::bus::Bus* bus, const char* channel, Counts* counts)
      : pub(bus, channel), sub(bus, channel, [counts](const T&) { ++counts->received; }) {
    dbhg::samples::Fill(&msg);
  }
  dbhg::bus::Publisher<T> pub;
  dbhg::bus::Subscriber<T> sub;
  T msg{};
};

// Publishes once and handles until that message came back through the receive path.
template <class T>
bool RoundTrip(dbhg::bus::Bus* bus, Loop<T>* loop, Counts* counts) {
  const int before = counts->received;
  ++loop->msg.header.seq;
  if (!loop->pub.Publish(loop->msg)) return false;
  for (int tries = 0; tries < 100 && counts->received == before; ++tries) bus->Handle(50);
  return counts->received == before + 1;
}

// UBF_HIERARCHY through its own codec: the full-capacity hierarchy, encoded from a preallocated
// buffer and decoded into a preallocated description.
struct HierarchyLoop {
  HierarchyLoop(dbhg::bus::Bus* bus, const char* channel, Counts* counts)
      : pub(bus, channel),
        sub(bus, channel,
            [counts](const dbhg::bus::HierarchyEnvelope&, const dbhg::core::HierarchyDescription&) {
              ++counts->received;
            }),
        desc(dbhg::samples::FullHierarchy()) {}
  dbhg::bus::HierarchyPublisher pub;
  dbhg::bus::HierarchySubscriber sub;
  std::unique_ptr<dbhg::core::HierarchyDescription> desc;
  dbhg::bus::HierarchyEnvelope envelope;
};

bool RoundTrip(dbhg::bus::Bus* bus, HierarchyLoop* loop, Counts* counts) {
  const int before = counts->received;
  ++loop->envelope.seq;
  if (!loop->pub.Publish(loop->envelope, *loop->desc)) return false;
  for (int tries = 0; tries < 100 && counts->received == before; ++tries) bus->Handle(50);
  return counts->received == before + 1;
}

}  // namespace

TEST_CASE("publish and receive of the fixed-array types do not allocate", "[lcmtypes][alloc]") {
  std::string error;
  auto bus = dbhg::bus::Bus::Open("udpm://239.255.76.67:7667?ttl=0", &error);
  REQUIRE(bus != nullptr);
  Counts counts;
  // Every type the controller receives or publishes.
  Loop<dbhg::odometry_t> odometry(bus.get(), dbhg::bus::kChannelOdometry, &counts);
  Loop<dbhg::sonar_t> sonar(bus.get(), dbhg::bus::kChannelSonar, &counts);
  Loop<dbhg::laser_t> laser(bus.get(), dbhg::bus::kChannelLaser, &counts);
  Loop<dbhg::blobs_t> blobs(bus.get(), dbhg::bus::kChannelBlobs, &counts);
  Loop<dbhg::gripper_t> gripper(bus.get(), dbhg::bus::kChannelGripper, &counts);
  Loop<dbhg::bumpers_t> bumpers(bus.get(), dbhg::bus::kChannelBumpers, &counts);
  Loop<dbhg::frame_t> frame(bus.get(), dbhg::bus::kChannelFrame, &counts);
  Loop<dbhg::power_t> power(bus.get(), dbhg::bus::kChannelPower, &counts);
  Loop<dbhg::cmd_t> cmd(bus.get(), dbhg::bus::kChannelCmd, &counts);
  HierarchyLoop hierarchy(bus.get(), dbhg::bus::kChannelHierarchy, &counts);
  Loop<dbhg::ubf_status_t> status(bus.get(), dbhg::bus::kChannelUbfStatus, &counts);

  auto round = [&]() {
    return RoundTrip(bus.get(), &odometry, &counts) && RoundTrip(bus.get(), &sonar, &counts) &&
           RoundTrip(bus.get(), &laser, &counts) && RoundTrip(bus.get(), &blobs, &counts) &&
           RoundTrip(bus.get(), &gripper, &counts) && RoundTrip(bus.get(), &bumpers, &counts) &&
           RoundTrip(bus.get(), &frame, &counts) && RoundTrip(bus.get(), &power, &counts) &&
           RoundTrip(bus.get(), &cmd, &counts) && RoundTrip(bus.get(), &hierarchy, &counts) &&
           RoundTrip(bus.get(), &status, &counts);
  };

  {
    // The counter sees allocations, from this thread and from others.
    dbhg::test::AllocationGuard probe;
    void* (*volatile allocate)(std::size_t) = std::malloc;
    std::free(allocate(64));
    std::thread([] { std::free(std::malloc(32)); }).join();
    REQUIRE(probe.total() >= 2);
  }
  REQUIRE(round());  // warm-up: every channel seen once
  const int warm = counts.received;

  dbhg::test::AllocationGuard guard;
  bool ok = true;
  for (int i = 0; i < kRounds && ok; ++i) ok = round();
  const std::uint64_t allocations = guard.total();

  REQUIRE(ok);
  CHECK(counts.received == warm + kRounds * 11);
  CHECK(allocations == 0);
  CHECK(hierarchy.sub.counters().undecodable == 0);
}

namespace {
std::int64_t g_fake_mono_us = 0;
std::int64_t FakeMono() noexcept { return g_fake_mono_us; }
std::int64_t FakeWall() noexcept { return 1'800'000'000'000'000LL; }

template <class T>
std::vector<std::uint8_t> Bytes(const T& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}
}  // namespace

TEST_CASE("dropping, counting, logging and reporting bad input do not allocate",
          "[lcmtypes][alloc]") {
  std::string error;
  auto bus = dbhg::bus::Bus::Open("udpm://239.255.76.67:7667?ttl=0", &error);
  REQUIRE(bus != nullptr);
  int delivered = 0;
  dbhg::bus::Subscriber<dbhg::sonar_t> sonar(bus.get(), dbhg::bus::kChannelSonar,
                                             [&](const dbhg::sonar_t&) { ++delivered; });
  dbhg::bus::Subscriber<dbhg::power_t> power(bus.get(), dbhg::bus::kChannelPower,
                                             [&](const dbhg::power_t&) { ++delivered; });
  sonar.SetClocks({&FakeWall, &FakeMono});
  power.SetClocks({&FakeWall, &FakeMono});
  dbhg::sonar_t s{};
  dbhg::samples::Fill(&s);
  const auto good = Bytes(s);
  s.range_m[3] = 99.0F;
  const auto range = Bytes(s);
  dbhg::samples::Fill(&s);
  s.header.utime = FakeWall() + 10'000'000;
  const auto future = Bytes(s);
  s.header.utime = 0;
  const auto stale = Bytes(s);
  dbhg::power_t p{};
  dbhg::samples::Fill(&p);
  p.charge_pct = 54861.0;
  const auto charge = Bytes(p);
  auto status = dbhg::bus::MakeUbfStatus();  // reserved as the controller's is

  auto round = [&](int i) {
    g_fake_mono_us += 400'000;  // a log line per reason every few rounds
    sonar.Receive(good.data(), good.size());
    sonar.Receive(range.data(), range.size());
    sonar.Receive(future.data(), future.size());
    // A stale stamp between valid ones: never a restarted sender.
    if (i % 2 == 0) sonar.Receive(stale.data(), stale.size());
    sonar.Receive(good.data(), good.size() - 3);  // truncated
    power.Receive(charge.data(), charge.size());
    dbhg::bus::FillInputRejects({&sonar.rejects(), &power.rejects()}, status.get());
  };
  round(0);  // warm-up
  dbhg::test::AllocationGuard guard;
  for (int i = 1; i <= kRounds; ++i) round(i);
  const std::uint64_t allocations = guard.total();
  CHECK(allocations == 0);
  CHECK(delivered == kRounds + 1);
  CHECK(status->input_reject_count == 5);
  CHECK(sonar.rejects().CountOf(dbhg::bus::kReasonStampFuture) == kRounds + 1);
}

TEST_CASE("a receiver of UBF_STATUS decodes statuses of any size without allocating",
          "[lcmtypes][alloc]") {
  // The compact status (only the nodes, conditions and keys in use) goes into storage sized at
  // construction (bus::ReserveDecoded), as the fixed arrays did before (docs/LINKS.md).
  std::string error;
  auto bus = dbhg::bus::Bus::Open("udpm://239.255.76.67:7667?ttl=0", &error);
  REQUIRE(bus != nullptr);
  std::vector<int> nodes_seen;
  nodes_seen.reserve(64);
  dbhg::bus::Subscriber<dbhg::ubf_status_t> sub(
      bus.get(), dbhg::bus::kChannelUbfStatus,
      [&](const dbhg::ubf_status_t& m) { nodes_seen.push_back(m.node_count); });
  sub.SetClocks({&FakeWall, &FakeMono});
  // The sample at every capacity (16 keys of 95 bytes), then with fewer in use.
  auto status = [](int nodes, int conditions, int rejects, std::int16_t winner) {
    auto m = dbhg::bus::MakeUbfStatus();
    dbhg::samples::Fill(m.get());
    m->header.utime = FakeWall() - 1'000'000;
    m->node_count = static_cast<std::int16_t>(nodes);
    m->condition_count = static_cast<std::int16_t>(conditions);
    m->input_reject_count = static_cast<std::int8_t>(rejects);
    for (auto& w : m->winner) w = winner;
    return m;
  };
  const auto full = status(256, 256, 16, 3), small = status(3, 2, 1, 2), none = status(0, 0, 0, -1);
  const auto a = Bytes(*full), b = Bytes(*small), c = Bytes(*none);
  dbhg::test::AllocationGuard guard;
  for (int i = 0; i < 10; ++i) {
    sub.Receive(c.data(), c.size());
    sub.Receive(a.data(), a.size());
    sub.Receive(b.data(), b.size());
  }
  CHECK(guard.total() == 0);
  REQUIRE(nodes_seen.size() == 30);
  CHECK(nodes_seen[0] == 0);
  CHECK(nodes_seen[1] == 256);
  CHECK(nodes_seen[2] == 3);
  CHECK(sub.counters().rejected == 0);
}

// The controller's UBF_HIERARCHY input (HierarchySubscriber, bus/hierarchy_input.h): like every
// other channel's subscriber it drops a message whose header or id cannot be, that the decoder
// rejects or that fails the stamp rule, and counts each drop per reason. Before, it checked
// neither the header nor the stamps and kept no per-reason count; the bus flood found it
// (docs/RELIABILITY.md, "Flood").

#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "core/hierarchy_description.h"
#include "dbhg/ubf_hierarchy_t.hpp"
#include "lcmtypes/bus/channels.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "lcmtypes/bus/hierarchy_input.h"
#include "lcmtypes/bus/input_guard.h"
#include "test/lcmtypes/samples.h"

namespace {

namespace core = dbhg::core;
namespace bus = dbhg::bus;

std::int64_t g_wall_us = 1'000'000'000'000'000;  // a CLOCK_REALTIME of 2001
std::int64_t TestWall() noexcept { return g_wall_us; }
std::int64_t TestMono() noexcept { return 0; }
void Quiet(const char*) noexcept {}

std::vector<std::uint8_t> Bytes(std::int64_t id, std::int64_t utime, std::int64_t seq,
                                std::int64_t frame, bool with_param = false) {
  auto d = dbhg::samples::SmallHierarchy(id);
  if (with_param) d->nodes[1].params.AddText("color", "yellow");
  bus::HierarchyEnvelope e;
  e.utime = utime;
  e.seq = seq;
  e.frame = frame;
  std::string error;
  return bus::EncodeHierarchy(e, *d, &error);
}

/// One node more than the controller holds, written by lcm-gen's encoder.
std::vector<std::uint8_t> OverCapacity(std::int64_t id, std::int64_t utime) {
  const auto good = Bytes(id, utime, 7, 3);
  dbhg::ubf_hierarchy_t m;
  m.decode(good.data(), 0, static_cast<int>(good.size()));
  while (m.node_count <= core::kMaxNodes) {
    m.nodes.push_back(m.nodes.back());
    ++m.node_count;
  }
  std::vector<std::uint8_t> out(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(out.data(), 0, static_cast<int>(out.size()));
  return out;
}

}  // namespace

TEST_CASE("UBF_HIERARCHY at the controller: header, id, decoder and stamps, counted per reason",
          "[lcmtypes][input]") {
  const bus::RejectLogSink previous = bus::SetRejectLogSink(&Quiet);
  std::string error;
  auto b = bus::Bus::Open("memq://", &error);
  REQUIRE(b != nullptr);
  std::vector<std::int64_t> delivered;
  std::vector<std::int64_t> rejected;
  {
    bus::HierarchySubscriber sub(
        b.get(), bus::kChannelHierarchy,
        [&](const bus::HierarchyEnvelope&, const core::HierarchyDescription& d) {
          delivered.push_back(d.id);
        },
        [&](std::int64_t id, const core::BuildError&) { rejected.push_back(id); });
    sub.SetClocks({&TestWall, &TestMono});
    const std::int64_t t = g_wall_us - 1'000'000;
    auto receive = [&](const std::vector<std::uint8_t>& bytes) {
      sub.Receive(bytes.data(), bytes.size());
    };
    receive(Bytes(7, t, 1, 3));
    receive(Bytes(8, -5, 2, 3));                       // a stamp before 1970
    receive(Bytes(9, t, -1, 3));                       // a negative sequence number
    receive(Bytes(10, t, 3, -2));                      // a frame below "no frame yet"
    receive(Bytes(-11, t, 4, 3));                      // a negative id
    receive(Bytes(12, t - 2'000'000, 5, 3));           // 2 s older than the last accepted
    receive(Bytes(13, g_wall_us + 10'000'000, 6, 3));  // 10 s ahead of the clock
    receive(OverCapacity(14, t));                      // beyond the node capacity
    const auto good = Bytes(15, t + 100'000, 8, 4);
    sub.Receive(good.data(), good.size() - 1);  // truncated
    receive(good);

    CHECK(delivered == std::vector<std::int64_t>{7, 15});
    // Only the decoder's rejection is reported as a rejected hierarchy (UBF_STATUS's
    // last_rejected_id); a header, id or stamp failure is a drop like on every other channel.
    CHECK(rejected == std::vector<std::int64_t>{14});
    const bus::RejectTable& r = sub.rejects();
    CHECK(r.CountOf("header.utime < 0") == 1);
    CHECK(r.CountOf("header.seq < 0") == 1);
    CHECK(r.CountOf("header.frame < -1") == 1);
    CHECK(r.CountOf("ubf_hierarchy_t.hierarchy_id < 0") == 1);
    CHECK(r.CountOf(bus::kReasonStampStale) == 1);
    CHECK(r.CountOf(bus::kReasonStampFuture) == 1);
    CHECK(r.CountOf(bus::DecoderRejectReason(core::RejectReason::kCapacity)) == 1);
    CHECK(r.CountOf(bus::kReasonUndecodable) == 1);
    CHECK(r.total() == 8);
    CHECK(sub.counters().accepted == 2);
    CHECK(sub.counters().undecodable == 1);
    CHECK(sub.counters().rejected == 7);
  }
  bus::SetRejectLogSink(previous);
}

TEST_CASE("UBF_HIERARCHY through bus::Subscriber: no entry of the message before survives",
          "[lcmtypes][input]") {
  // lcm-gen's decoder leaves a variable-length array of a reused message untouched when its
  // count is 0: the recorder dropped a good hierarchy for the parameter indexes of the one
  // before ("ubf_node_t.params: too many or out of range"). The bus flood found it.
  const bus::RejectLogSink previous = bus::SetRejectLogSink(&Quiet);
  std::string error;
  auto b = bus::Bus::Open("memq://", &error);
  REQUIRE(b != nullptr);
  int delivered = 0;
  {
    bus::Subscriber<dbhg::ubf_hierarchy_t> sub(b.get(), bus::kChannelHierarchy,
                                               [&](const dbhg::ubf_hierarchy_t&) { ++delivered; });
    sub.SetClocks({&TestWall, &TestMono});
    const std::int64_t t = g_wall_us - 1'000'000;
    const auto first = Bytes(21, t, 1, 3, true);
    const auto second = Bytes(22, t, 2, 3, false);
    sub.Receive(first.data(), first.size());
    sub.Receive(second.data(), second.size());
    CHECK(delivered == 2);
    CHECK(sub.rejects().total() == 0);
  }
  bus::SetRejectLogSink(previous);
}

// Round trips for every channel's type: encode/decode equality, wrong fingerprint, truncation,
// counts above capacity (or, for types without counts, out-of-range values), and the delivery
// path of bus::Subscriber over memq.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "lcmtypes/bus/bus.h"
#include "test/lcmtypes/samples.h"

namespace {

using dbhg::samples::Fill;

template <class T>
std::vector<std::uint8_t> Encode(const T& msg) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  REQUIRE(msg.encode(bytes.data(), 0, static_cast<int>(bytes.size())) ==
          static_cast<int>(bytes.size()));
  return bytes;
}

// Makes a decodable message invalid: a count one above capacity where the type has counts,
// otherwise a value outside its enumeration or a NaN.
void Corrupt(dbhg::odometry_t* m) { m->x_m = std::numeric_limits<double>::quiet_NaN(); }
void Corrupt(dbhg::sonar_t* m) { m->count = dbhg::sonar_t::MAX_SONARS + 1; }
void Corrupt(dbhg::laser_t* m) { m->count = dbhg::laser_t::MAX_RANGES + 1; }
void Corrupt(dbhg::blobs_t* m) { m->count = dbhg::blobs_t::MAX_BLOBS + 1; }
void Corrupt(dbhg::gripper_t* m) { m->paddles = 7; }
void Corrupt(dbhg::bumpers_t* m) { m->count = dbhg::bumpers_t::MAX_BUMPERS + 1; }
void Corrupt(dbhg::frame_t* m) { m->period_us = 0; }
void Corrupt(dbhg::cmd_t* m) { m->gripper = 9; }
void Corrupt(dbhg::device_cmd_t* m) { m->count = dbhg::device_t::COUNT + 1; }
void Corrupt(dbhg::power_t* m) { m->count = dbhg::device_t::COUNT + 1; }
void Corrupt(dbhg::truth_t* m) { m->target_count = 17; }
void Corrupt(dbhg::ubf_hierarchy_t* m) {
  m->node_count = dbhg::ubf_hierarchy_t::MAX_NODES + 1;
  m->nodes.resize(static_cast<std::size_t>(m->node_count), m->nodes.back());
}
void Corrupt(dbhg::ubf_status_t* m) {
  m->condition_count = dbhg::ubf_hierarchy_t::MAX_CONDITIONS + 1;
  m->condition_value.resize(dbhg::ubf_hierarchy_t::MAX_CONDITIONS + 1);  // the encoder reads them
}
void Corrupt(dbhg::op_t* m) { m->policy = 9; }
void Corrupt(dbhg::dbhg_status_t* m) { m->items.at(0).status = 99; }

// Counts below zero are rejected too, where a type has fixed-array counts.
template <class T>
bool CorruptNegative(T*) {
  return false;
}
bool CorruptNegative(dbhg::sonar_t* m) {
  m->count = -1;
  return true;
}
bool CorruptNegative(dbhg::laser_t* m) {
  m->count = -1;
  return true;
}
bool CorruptNegative(dbhg::blobs_t* m) {
  m->count = -1;
  return true;
}
bool CorruptNegative(dbhg::bumpers_t* m) {
  m->count = -1;
  return true;
}
bool CorruptNegative(dbhg::ubf_hierarchy_t* m) {
  m->condition_count = -1;
  m->conditions.clear();
  return true;
}

std::unique_ptr<dbhg::bus::Bus> MemqBus() {
  std::string error;
  auto bus = dbhg::bus::Bus::Open("memq://", &error);
  REQUIRE(bus != nullptr);
  return bus;
}

}  // namespace

#define DBHG_ALL_TYPES                                                                             \
  dbhg::odometry_t, dbhg::sonar_t, dbhg::laser_t, dbhg::blobs_t, dbhg::gripper_t, dbhg::bumpers_t, \
      dbhg::frame_t, dbhg::cmd_t, dbhg::device_cmd_t, dbhg::power_t, dbhg::truth_t,                \
      dbhg::ubf_hierarchy_t, dbhg::ubf_status_t, dbhg::op_t, dbhg::dbhg_status_t

TEMPLATE_TEST_CASE("a filled message survives encode and decode unchanged", "[lcmtypes]",
                   DBHG_ALL_TYPES) {
  TestType sent{};
  Fill(&sent);
  REQUIRE(dbhg::bus::Check(sent) == nullptr);
  const auto bytes = Encode(sent);
  TestType got{};
  REQUIRE(got.decode(bytes.data(), 0, static_cast<int>(bytes.size())) ==
          static_cast<int>(bytes.size()));
  CHECK(Encode(got) == bytes);
  CHECK(got.header.seq == sent.header.seq);
  CHECK(got.header.utime == sent.header.utime);
  // Datagrams above 65,499 bytes are fragmented, and LCM reassembles them with malloc.
  CHECK(bytes.size() < 65499U);
}

TEMPLATE_TEST_CASE("a wrong fingerprint is rejected", "[lcmtypes]", DBHG_ALL_TYPES) {
  TestType sent{};
  Fill(&sent);
  auto bytes = Encode(sent);
  bytes[3] ^= 0x5A;  // inside the 8-byte fingerprint
  TestType got{};
  CHECK(got.decode(bytes.data(), 0, static_cast<int>(bytes.size())) < 0);

  auto bus = MemqBus();
  int delivered = 0;
  dbhg::bus::Subscriber<TestType> sub(bus.get(), "X", [&](const TestType&) { ++delivered; });
  sub.Receive(bytes.data(), bytes.size());
  CHECK(delivered == 0);
  CHECK(sub.counters().undecodable == 1);
  CHECK(sub.counters().accepted == 0);
}

TEMPLATE_TEST_CASE("a truncated buffer is rejected", "[lcmtypes]", DBHG_ALL_TYPES) {
  TestType sent{};
  Fill(&sent);
  const auto bytes = Encode(sent);
  auto bus = MemqBus();
  int delivered = 0;
  dbhg::bus::Subscriber<TestType> sub(bus.get(), "X", [&](const TestType&) { ++delivered; });
  for (std::size_t cut : {std::size_t{1}, std::size_t{9}, bytes.size() / 2, bytes.size() - 1}) {
    TestType got{};
    CHECK(got.decode(bytes.data(), 0, static_cast<int>(cut)) < 0);
    sub.Receive(bytes.data(), cut);
  }
  // Trailing bytes are not a valid message either.
  auto longer = bytes;
  longer.push_back(0);
  sub.Receive(longer.data(), longer.size());
  CHECK(delivered == 0);
  CHECK(sub.counters().undecodable == 5);
  // And the intact buffer still goes through.
  sub.Receive(bytes.data(), bytes.size());
  CHECK(delivered == 1);
}

TEMPLATE_TEST_CASE("counts above capacity and out-of-range values are rejected", "[lcmtypes]",
                   DBHG_ALL_TYPES) {
  TestType bad{};
  Fill(&bad);
  Corrupt(&bad);
  const char* reason = dbhg::bus::Check(bad);
  REQUIRE(reason != nullptr);
  const auto bytes = Encode(bad);

  auto bus = MemqBus();
  int delivered = 0;
  std::string rejected_reason;
  dbhg::bus::Subscriber<TestType> sub(
      bus.get(), "X", [&](const TestType&) { ++delivered; },
      [&](const TestType&, const char* why) { rejected_reason = why; });
  sub.Receive(bytes.data(), bytes.size());
  CHECK(delivered == 0);
  CHECK(sub.counters().rejected == 1);
  CHECK(rejected_reason == reason);

  TestType negative{};
  Fill(&negative);
  if (CorruptNegative(&negative)) CHECK(dbhg::bus::Check(negative) != nullptr);
}

TEST_CASE("a publisher and a subscriber meet over memq", "[lcmtypes]") {
  auto bus = MemqBus();
  int got_sonar = 0;
  float first_range = 0.0F;
  dbhg::bus::Subscriber<dbhg::sonar_t> sub(bus.get(), dbhg::bus::kChannelSonar,
                                           [&](const dbhg::sonar_t& m) {
                                             ++got_sonar;
                                             first_range = m.range_m[0];
                                           });
  dbhg::bus::Publisher<dbhg::sonar_t> pub(bus.get(), dbhg::bus::kChannelSonar);
  dbhg::sonar_t msg{};
  Fill(&msg);
  REQUIRE(pub.Publish(msg));
  REQUIRE(bus->Handle(100) > 0);
  CHECK(got_sonar == 1);
  CHECK(first_range == msg.range_m[0]);
  CHECK(pub.regrows() == 0);
}

TEST_CASE("an exception in a callback is caught and counted", "[lcmtypes]") {
  auto bus = MemqBus();
  dbhg::bus::Subscriber<dbhg::cmd_t> sub(
      bus.get(), "X", [](const dbhg::cmd_t&) { throw std::runtime_error("boom"); });
  dbhg::cmd_t msg{};
  Fill(&msg);
  const auto bytes = Encode(msg);
  sub.Receive(bytes.data(), bytes.size());
  sub.Receive(bytes.data(), bytes.size());
  CHECK(sub.counters().errors == 2);
}

TEST_CASE("names travel NUL-terminated in fixed arrays", "[lcmtypes]") {
  std::int8_t name[32];
  dbhg::bus::SetName(name, "LaserAroundObstacle");
  CHECK(dbhg::bus::GetName(name) == "LaserAroundObstacle");
  dbhg::bus::SetName(name, "a name that is far too long to fit in thirty-two bytes");
  CHECK(dbhg::bus::GetName(name).size() == 31);
  for (auto& c : name) c = 'x';
  CHECK(dbhg::bus::GetName(name).empty());
}

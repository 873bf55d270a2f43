// The kernel-side receive filter (lcmtypes/bus/receive_filter.h) and direct reception
// (direct_receive.h) over real udpm sockets: run inside tools/netns-run (ctest does). A filtered
// bus gets exactly the messages of its channels, short and fragmented, in order; the kernel drops
// the others on its socket; another bus of the same process is not affected; a pattern
// subscription keeps everything. Direct reception hands the handlers what LCM would.

#include <catch2/catch.hpp>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/receive_filter.h"

namespace {

using dbhg::bus::Bus;

constexpr const char* kUrl = "udpm://239.255.76.67:7671?ttl=0";  // a port of this test's own

struct Received {
  std::string channel;
  std::vector<std::uint8_t> data;
  std::int64_t utime = 0;
};

void Collect(const lcm_recv_buf_t* rbuf, const char* channel, void* user) {
  const auto* bytes = static_cast<const std::uint8_t*>(rbuf->data);
  static_cast<std::vector<Received>*>(user)->push_back(
      {channel, std::vector<std::uint8_t>(bytes, bytes + rbuf->data_size), rbuf->recv_utime});
}

std::unique_ptr<Bus> OpenBus() {
  std::string error;
  auto bus = Bus::Open(kUrl, &error);
  REQUIRE(bus != nullptr);
  return bus;
}

std::vector<std::uint8_t> Payload(std::size_t size, std::uint8_t seed) {
  std::vector<std::uint8_t> v(size);
  for (std::size_t i = 0; i < size; ++i) v[i] = static_cast<std::uint8_t>(seed + i * 7);
  return v;
}

void Publish(Bus* bus, const char* channel, const std::vector<std::uint8_t>& data) {
  REQUIRE(dbhg::bus::PublishRaw(bus, channel, data.data(), data.size()));
}

// Handles `bus` until `got` holds `count` messages or 5 s have passed.
void HandleUntil(Bus* bus, const std::vector<Received>& got, std::size_t count) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (got.size() < count && std::chrono::steady_clock::now() < end) bus->Handle(50);
}

}  // namespace

TEST_CASE("receive filter: the program of no channel accepts everything", "[receive_filter]") {
  const auto program = dbhg::bus::BuildChannelFilter({});
  REQUIRE(program.size() == 1);
  CHECK(program[0].code == (BPF_RET | BPF_K));
  CHECK(program[0].k == 0xffffffffu);
  // A name the program cannot hold (too long) gives the accept-all program too.
  CHECK(dbhg::bus::BuildChannelFilter({std::string(64, 'A')}).size() == 1);
}

TEST_CASE("receive filter: the URL's port", "[receive_filter]") {
  CHECK(dbhg::bus::UdpmPort("udpm://239.255.76.67:7667?ttl=0") == 7667);
  CHECK(dbhg::bus::UdpmPort("udpm://239.255.76.67:7000") == 7000);
  CHECK(dbhg::bus::UdpmPort("udpm://239.255.76.67?ttl=1") == 7667);
  CHECK(dbhg::bus::UdpmPort("memq://") == 0);
}

TEST_CASE("receive filter: a filtered bus gets its channels only, the kernel drops the rest",
          "[receive_filter]") {
  const bool direct = GENERATE(false, true);
  CAPTURE(direct);
  auto receiver = OpenBus();
  std::vector<Received> got;
  REQUIRE(receiver->Subscribe("WANTED", &Collect, &got) != nullptr);
  REQUIRE(receiver->Subscribe("ROBO/ALSO", &Collect, &got) != nullptr);
  std::string error;
  REQUIRE((direct ? receiver->ReceiveDirect(&error) : receiver->FilterToSubscriptions(&error)));
  CHECK(receiver->filtering());
  CHECK(receiver->direct() == direct);
  // Another bus of this process on the same port: its own socket, unfiltered.
  auto other = OpenBus();
  std::vector<Received> other_got;
  REQUIRE(other->Subscribe("OTHER", &Collect, &other_got) != nullptr);
  CHECK_FALSE(other->filtering());
  const std::int64_t drops_before = receiver->KernelDrops();
  REQUIRE(drops_before >= 0);

  auto sender = OpenBus();
  const auto small = Payload(100, 1);
  const auto empty = Payload(0, 0);
  const auto big = Payload(70000, 3);         // two fragments (LCM's datagram holds 65,499 bytes)
  Publish(sender.get(), "OTHER", small);      // dropped
  Publish(sender.get(), "WANTED", small);     // 1
  Publish(sender.get(), "WANTEDX", small);    // dropped: a longer name
  Publish(sender.get(), "WANTE", small);      // dropped: a shorter one
  Publish(sender.get(), "OTHER", big);        // fragment 0 dropped, fragment 1 passes
  Publish(sender.get(), "WANTED", big);       // 2
  Publish(sender.get(), "ROBO/ALSO", empty);  // 3: no payload at all
  Publish(sender.get(), "ROBO/ALS", small);   // dropped
  Publish(sender.get(), "WANTED", Payload(1, 9));  // 4
  HandleUntil(receiver.get(), got, 4);
  HandleUntil(other.get(), other_got, 2);

  REQUIRE(got.size() == 4);
  CHECK(got[0].channel == "WANTED");
  CHECK(got[0].data == small);
  CHECK(got[1].channel == "WANTED");
  CHECK(got[1].data == big);
  CHECK(got[2].channel == "ROBO/ALSO");
  CHECK(got[2].data.empty());
  CHECK(got[3].data == Payload(1, 9));
  CHECK(receiver->KernelDrops() - drops_before == 5);
  REQUIRE(other_got.size() == 2);
  CHECK(other_got[1].data == big);

  // A later subscription widens the filter.
  REQUIRE(receiver->Subscribe("OTHER", &Collect, &got) != nullptr);
  Publish(sender.get(), "OTHER", big);
  HandleUntil(receiver.get(), got, 5);
  REQUIRE(got.size() == 5);
  CHECK(got[4].channel == "OTHER");
  CHECK(got[4].data == big);

  // Unsubscribed: nothing more reaches that handler.
  std::vector<Received> late;
  lcm_subscription_t* s = receiver->Subscribe("LATE", &Collect, &late);
  REQUIRE(s != nullptr);
  Publish(sender.get(), "LATE", small);
  HandleUntil(receiver.get(), late, 1);
  REQUIRE(late.size() == 1);
  receiver->Unsubscribe(s);
  Publish(sender.get(), "LATE", small);
  Publish(sender.get(), "WANTED", small);
  HandleUntil(receiver.get(), got, 6);
  CHECK(got.size() == 6);
  CHECK(late.size() == 1);
}

TEST_CASE(
    "direct reception: every handler of a channel, in subscription order, with the "
    "kernel's receive time",
    "[receive_filter]") {
  auto receiver = OpenBus();
  std::vector<Received> first, second;
  REQUIRE(receiver->Subscribe("ORDER", &Collect, &first) != nullptr);
  REQUIRE(receiver->Subscribe("ORD.*", &Collect, &second) != nullptr);  // a pattern
  std::string error;
  REQUIRE(receiver->ReceiveDirect(&error));
  REQUIRE(receiver->direct());
  auto sender = OpenBus();
  const std::int64_t before_us = std::chrono::duration_cast<std::chrono::microseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count();
  for (std::uint8_t i = 0; i < 50; ++i) {
    Publish(sender.get(), i % 2 == 0 ? "ORDER" : "ORDERS", Payload(i % 7 == 0 ? 70000 : 10, i));
  }
  HandleUntil(receiver.get(), second, 50);
  REQUIRE(second.size() == 50);
  REQUIRE(first.size() == 25);
  for (std::uint8_t i = 0; i < 50; ++i) {
    CHECK(second[i].channel == (i % 2 == 0 ? "ORDER" : "ORDERS"));
    CHECK(second[i].data == Payload(i % 7 == 0 ? 70000 : 10, i));
  }
  for (std::uint8_t i = 0; i < 25; ++i) CHECK(first[i].data == second[2 * i].data);
  const std::int64_t after_us = std::chrono::duration_cast<std::chrono::microseconds>(
                                    std::chrono::system_clock::now().time_since_epoch())
                                    .count();
  for (const Received& r : second) {
    CHECK(r.utime >= before_us);
    CHECK(r.utime <= after_us);
  }
  // Nothing more waiting: Handle times out.
  CHECK(receiver->Handle(10) == 0);
  CHECK(receiver->Drain() == 0);
}

TEST_CASE("receive filter: a pattern subscription keeps every datagram", "[receive_filter]") {
  auto receiver = OpenBus();
  std::vector<Received> got;
  REQUIRE(receiver->Subscribe("WANTED", &Collect, &got) != nullptr);
  REQUIRE(receiver->Subscribe("ANY_.*", &Collect, &got) != nullptr);
  std::string error;
  REQUIRE(receiver->FilterToSubscriptions(&error));
  const std::int64_t drops_before = receiver->KernelDrops();
  auto sender = OpenBus();
  Publish(sender.get(), "NOBODY", Payload(10, 1));
  Publish(sender.get(), "ANY_ONE", Payload(10, 2));
  HandleUntil(receiver.get(), got, 1);
  REQUIRE(got.size() == 1);
  CHECK(got[0].channel == "ANY_ONE");
  CHECK(receiver->KernelDrops() == drops_before);  // NOBODY reached LCM, which dropped it
}

TEST_CASE("receive filter: a bus that is not udpm has nothing to filter", "[receive_filter]") {
  std::string error;
  auto bus = Bus::Open("memq://", &error);
  REQUIRE(bus != nullptr);
  std::vector<Received> got;
  REQUIRE(bus->Subscribe("WANTED", &Collect, &got) != nullptr);
  CHECK(bus->FilterToSubscriptions(&error));
  CHECK_FALSE(bus->filtering());
  CHECK(bus->KernelDrops() == -1);
}

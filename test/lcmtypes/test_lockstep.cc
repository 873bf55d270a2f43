// The lockstep rule of when an input is acted on (lcmtypes/bus/lockstep.h, docs/CONTRACTS.md):
// what a participant sent while acting on frame k waits for frame k + 1 even when it is already
// queued when the receiver acts on k (the receiver acts on k only at the frame's republication).

#include <catch2/catch.hpp>

#include <cstdint>
#include <vector>

#include "dbhg/power_t.hpp"
#include "dbhg/ubf_status_t.hpp"
#include "lcmtypes/bus/channels.h"
#include "lcmtypes/bus/lockstep.h"

namespace {

using dbhg::bus::ActedOnAt;
using dbhg::bus::TakeDue;

struct Queued {
  dbhg::header_t header;
  int id;
};

Queued Make(std::int64_t frame, int id) {
  Queued q{};
  q.header.frame = frame;
  q.header.utime = frame * 100'000;
  q.id = id;
  return q;
}

std::vector<int> Take(const char* channel, std::int64_t k, std::vector<Queued>* queue) {
  std::vector<int> taken;
  TakeDue(
      channel, k, queue, [](const Queued& q) { return q.header; },
      [&](const Queued& q) { taken.push_back(q.id); });
  return taken;
}

}  // namespace

TEST_CASE("lockstep: a simulator message of frame k is acted on at k, a participant's at k+1",
          "[lcmtypes]") {
  CHECK(ActedOnAt(dbhg::bus::kChannelPower, 7) == 7);
  CHECK(ActedOnAt(dbhg::bus::kChannelFrame, 7) == 7);
  CHECK(ActedOnAt(dbhg::bus::kChannelUbfStatus, 7) == 8);
  CHECK(ActedOnAt(dbhg::bus::kChannelOp, 7) == 8);
  CHECK(ActedOnAt(dbhg::bus::kChannelHierarchy, 7) == 8);
}

TEST_CASE("lockstep: TakeDue keeps what a participant sent at frame k for k+1, in order",
          "[lcmtypes]") {
  // The controller's statuses of frames 5 and 6 are queued when the sequencer acts on frame 6
  // (it missed frame 6's power report and acts at the republication): it takes 5 only.
  std::vector<Queued> statuses = {Make(5, 1), Make(6, 2)};
  CHECK(Take(dbhg::bus::kChannelUbfStatus, 6, &statuses) == std::vector<int>{1});
  REQUIRE(statuses.size() == 1);
  CHECK(statuses[0].id == 2);
  statuses.push_back(Make(7, 3));
  CHECK(Take(dbhg::bus::kChannelUbfStatus, 7, &statuses) == std::vector<int>{2});
  CHECK(Take(dbhg::bus::kChannelUbfStatus, 8, &statuses) == std::vector<int>{3});
  CHECK(statuses.empty());

  // The simulator's messages of frame k are due at k.
  std::vector<Queued> powers = {Make(6, 4)};
  CHECK(Take(dbhg::bus::kChannelPower, 6, &powers) == std::vector<int>{4});
  CHECK(powers.empty());

  // Stamps no participant can have sent yet (a later frame, or an old one) are not held.
  std::vector<Queued> odd = {Make(9, 5), Make(2, 6), Make(6, 7)};
  CHECK(Take(dbhg::bus::kChannelOp, 6, &odd) == std::vector<int>({5, 6}));
  REQUIRE(odd.size() == 1);
  CHECK(odd[0].id == 7);
}

// What crosses a lossy link must fit one datagram (issue 15, line 2; docs/LINKS.md): UBF_STATUS's
// size is what ubf_status.h says it is, it grows with what is in use only, and where it stops
// being one fragment at a 1,500-byte MTU.

#include <catch2/catch.hpp>

#include <string>

#include "dbhg/ubf_status_t.hpp"
#include "lcmtypes/bus/datagram.h"
#include "lcmtypes/bus/ubf_status.h"
#include "lcmtypes/bus/validate.h"
#include "test/lcmtypes/samples.h"

namespace {

using dbhg::bus::Fragments;
using dbhg::bus::OneFragmentPayload;
using dbhg::bus::UbfStatusBytes;

std::size_t Encoded(const dbhg::ubf_status_t& m) {
  return static_cast<std::size_t>(m.getEncodedSize());
}

}  // namespace

TEST_CASE("datagram arithmetic: what one fragment carries, as dbhg_linkemu counts fragments",
          "[lcmtypes][link]") {
  // 1,500 - 20 (IP) - 8 (UDP) - 8 (LCM) - "UBF_STATUS" and its NUL.
  CHECK(OneFragmentPayload("UBF_STATUS") == 1453);
  CHECK(OneFragmentPayload("DBHG_STATUS") == 1452);
  CHECK(Fragments(1453, "UBF_STATUS") == 1);
  CHECK(Fragments(1454, "UBF_STATUS") == 2);
  // The fixed-array status of before: 3,524 bytes, 3 fragments (results/link/sizes.json).
  CHECK(Fragments(3524, "UBF_STATUS") == 3);
}

TEST_CASE("UBF_STATUS encodes only the nodes, conditions and reject keys in use",
          "[lcmtypes][link]") {
  dbhg::ubf_status_t m{};
  dbhg::bus::ReserveUbfStatus(&m);
  for (auto& w : m.winner) w = -1;
  // Nothing in use: the fixed part only, although the storage holds every capacity.
  CHECK(Encoded(m) == dbhg::bus::status_wire::kFixed);
  CHECK(Encoded(m) == UbfStatusBytes(0, 0, 0, 0));

  SECTION("every capacity full is the largest status, 3 fragments") {
    dbhg::samples::Fill(&m);
    REQUIRE(dbhg::bus::Check(m) == nullptr);
    CHECK(Encoded(m) == dbhg::bus::kMaxUbfStatusBytes);
    CHECK(dbhg::bus::kMaxUbfStatusBytes == 3660);
    CHECK(Fragments(dbhg::bus::kMaxUbfStatusBytes, "UBF_STATUS") == 3);
  }
  SECTION("the size follows the counts") {
    m.node_count = 17;
    m.condition_count = 9;
    m.input_reject_count = 2;
    m.input_reject_key[0] = "P2AT_SONAR: sonar_t.range_m outside 0..max_range_m";
    m.input_reject_key[1] = "P2AT_POWER: header.utime older than the last accepted by > 0.5 s";
    const std::size_t keys = m.input_reject_key[0].size() + m.input_reject_key[1].size();
    CHECK(dbhg::bus::Check(m) == nullptr);
    CHECK(Encoded(m) == UbfStatusBytes(17, 9, 2, keys));
    CHECK(Fragments(Encoded(m), "UBF_STATUS") == 1);
  }
  SECTION("the bound: up to 176 nodes and 176 conditions stay one datagram without rejects") {
    CHECK(UbfStatusBytes(176, 176, 0, 0) <= OneFragmentPayload("UBF_STATUS"));
    CHECK(UbfStatusBytes(177, 177, 0, 0) > OneFragmentPayload("UBF_STATUS"));
    // 16 keys of 95 bytes take 1,728 bytes: more than one datagram on their own.
    CHECK(UbfStatusBytes(0, 0, 16, 16 * 95) > OneFragmentPayload("UBF_STATUS"));
  }
}

// DBHG_STATUS within one datagram whatever the queue holds (sequencer/status_fit.h, issue 15
// line 2): what is trimmed first, what always stays, and that the drop counts still add up.

#include <catch2/catch.hpp>

#include <numeric>
#include <string>

#include "dbhg/dbhg_status_t.hpp"
#include "lcmtypes/bus/datagram.h"
#include "lcmtypes/bus/validate.h"
#include "sequencer/status_fit.h"

namespace {

using dbhg::sequencer::FitStatus;

dbhg::dbhg_item_t Item(std::int64_t op_id, std::int8_t status, int explanations) {
  dbhg::dbhg_item_t item{};
  item.op_id = op_id;
  item.name = "Find/Get";
  item.status = status;
  item.hierarchy_id = 100 + op_id;
  item.arbiter = "highest_activation";
  item.behaviors = {"GoToXYT", "LaserAroundObstacle", "BlobFind", "GripperGet"};
  item.behavior_count = 4;
  for (int i = 0; i < explanations; ++i) {
    item.explanation.push_back("left out VFH: lacks the laser, switched off by policy " +
                               std::to_string(i));
  }
  item.explanation_count = static_cast<std::int16_t>(item.explanation.size());
  return item;
}

/// `history` finished items, the running one (op 50) and `queued` more.
dbhg::dbhg_status_t Status(int history, int queued, int explanations) {
  dbhg::dbhg_status_t m{};
  m.executive_state = dbhg::dbhg_status_t::EXEC_RUNNING;
  m.current_op_id = 50;
  m.hierarchy_id = 150;
  m.last_completed_op_id = history > 0 ? history : -1;
  m.last_failed_op_id = -1;
  m.charge_pct = 80.0;
  m.available_data = {"position", "odometry", "sonar", "laser"};
  m.available_count = 4;
  for (int i = 1; i <= history; ++i) {
    m.items.push_back(Item(i, dbhg::dbhg_item_t::COMPLETE, explanations));
  }
  m.items.push_back(Item(50, dbhg::dbhg_item_t::RUNNING, explanations));
  for (int i = 0; i < queued; ++i) {
    m.items.push_back(Item(51 + i, dbhg::dbhg_item_t::PLANNED, explanations));
  }
  m.item_count = static_cast<std::int16_t>(m.items.size());
  return m;
}

std::size_t Size(const dbhg::dbhg_status_t& m) {
  return static_cast<std::size_t>(m.getEncodedSize());
}

const std::size_t kBudget = dbhg::bus::OneFragmentPayload("DBHG_STATUS");

}  // namespace

TEST_CASE("a DBHG_STATUS that fits is left as it is", "[sequencer][link]") {
  dbhg::dbhg_status_t m = Status(2, 1, 1);
  const std::size_t before = Size(m);
  REQUIRE(before <= kBudget);
  CHECK(FitStatus(kBudget, 2, &m) == before);
  CHECK(m.items.size() == 4);
  CHECK(m.items_omitted == 0);
}

TEST_CASE("a long history goes first, oldest first; the current item stays", "[sequencer][link]") {
  dbhg::dbhg_status_t m = Status(16, 1, 0);
  REQUIRE(Size(m) > kBudget);
  const std::size_t size = FitStatus(kBudget, 16, &m);
  CHECK(size <= kBudget);
  CHECK(size == Size(m));
  REQUIRE(m.items.size() >= 2);
  CHECK(m.items[m.items.size() - 2].op_id == 50);  // running, then the queued one
  CHECK(m.items.back().op_id == 51);
  // What was left of the history is its newest end: ops 17 - kept .. 16.
  const int kept = static_cast<int>(m.items.size()) - 2;
  REQUIRE(kept > 0);
  CHECK(m.items.front().op_id == 17 - kept);
  CHECK(m.items[static_cast<std::size_t>(kept) - 1].op_id == 16);
  CHECK(m.items_omitted == 18 - static_cast<int>(m.items.size()));
  CHECK(m.item_count == static_cast<std::int16_t>(m.items.size()));
  CHECK(dbhg::bus::Check(m) == nullptr);
}

TEST_CASE("then explanations, reject keys folded with their totals, queued plans, the queue's tail",
          "[sequencer][link]") {
  dbhg::dbhg_status_t m = Status(0, 40, 3);
  for (int i = 0; i < 12; ++i) {
    m.input_reject_key.push_back("P2AT_SONAR: reason number " + std::to_string(i));
    m.input_reject_total.push_back(i + 1);
  }
  m.input_reject_count = 12;
  const std::int64_t total =
      std::accumulate(m.input_reject_total.begin(), m.input_reject_total.end(), std::int64_t{0});
  REQUIRE(Size(m) > 2 * kBudget);
  CHECK(FitStatus(kBudget, 0, &m) <= kBudget);
  for (const auto& item : m.items) CHECK(item.explanation.empty());
  REQUIRE(m.input_reject_key.size() == 1);
  CHECK(m.input_reject_key[0] == dbhg::sequencer::kRejectsOmittedKey);
  CHECK(m.input_reject_total[0] == total);
  CHECK(m.input_reject_count == 1);
  REQUIRE(m.items.size() > 2);
  CHECK(m.items.front().op_id == 50);
  CHECK(m.items.front().behaviors.size() == 4);  // the current item keeps its plan
  CHECK(m.items.back().behaviors.empty());
  CHECK(m.items.back().arbiter.empty());
  CHECK(m.items_omitted == 41 - static_cast<int>(m.items.size()));
  CHECK(m.items.back().op_id == 50 + static_cast<int>(m.items.size()) - 1);
  CHECK(dbhg::bus::Check(m) == nullptr);
}

TEST_CASE("a queue that fits once its plans are left out keeps every item", "[sequencer][link]") {
  dbhg::dbhg_status_t m = Status(0, 14, 0);
  REQUIRE(Size(m) > kBudget);
  CHECK(FitStatus(kBudget, 0, &m) <= kBudget);
  CHECK(m.items.size() == 15);
  CHECK(m.items_omitted == 0);
  CHECK(m.items[14].behaviors.empty());
}

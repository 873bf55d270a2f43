// objectives/: the names the deliberator and the sequencer share, each value once.

#include <catch2/catch.hpp>

#include <string>

#include "objectives/objectives.h"

namespace {

namespace obj = dbhg::objectives;

TEST_CASE("objectives: policy names parse back, unknown ones are refused", "[objectives]") {
  for (auto p : {obj::PowerPolicy::kNone, obj::PowerPolicy::kStrict, obj::PowerPolicy::kLenient}) {
    CHECK(obj::ParsePolicy(obj::PolicyName(p)) == p);
  }
  CHECK_FALSE(obj::ParsePolicy("predictive").has_value());
  CHECK(std::string(obj::PolicyName(static_cast<obj::PowerPolicy>(9))) == "unknown");
}

TEST_CASE("objectives: item and executive states are named as their LCM constants",
          "[objectives]") {
  CHECK(std::string(obj::ItemStatusName(obj::ItemStatus::kPlanFailed)) == "PLAN_FAILED");
  CHECK(std::string(obj::ItemStatusName(obj::ItemStatus::kCancelled)) == "CANCELLED");
  CHECK(std::string(obj::ItemStatusName(static_cast<obj::ItemStatus>(-1))) == "UNKNOWN");
  CHECK(std::string(obj::ExecStateName(obj::ExecState::kSwitchingOn)) == "SWITCHING_ON");
  CHECK(std::string(obj::ExecStateName(obj::ExecState::kAllStop)) == "ALL_STOP");
}

}  // namespace

// core::DurationHistogram and core::PhaseProfile: buckets within 1/32 of their values,
// percentiles over every sample, one record per phase and frame.

#include "core/phase_profile.h"

#include <catch2/catch.hpp>

#include <cstdint>
#include <iterator>
#include <memory>

#include "core/controller/phase_json.h"

using dbhg::core::DurationHistogram;
using dbhg::core::LogLinearNsScale;
using dbhg::core::Phase;
using dbhg::core::PhaseProfile;
using dbhg::json::Dump;

TEST_CASE("LogLinearNsScale: every value in a bucket within 1/32 of it, exact below 32 ns",
          "[core]") {
  for (std::uint64_t v = 0; v < 32; ++v) {
    CHECK(LogLinearNsScale::UpperEdge(LogLinearNsScale::Index(v)) == static_cast<std::int64_t>(v));
  }
  int last = -1;
  for (std::uint64_t v = 1; v < (std::uint64_t{1} << 34); v = v + 1 + v / 7) {
    const int i = LogLinearNsScale::Index(v);
    CHECK(i >= last);  // monotonic
    last = i;
    const std::int64_t upper = LogLinearNsScale::UpperEdge(i);
    REQUIRE(upper >= static_cast<std::int64_t>(v));
    CHECK(static_cast<double>(upper - static_cast<std::int64_t>(v)) <=
          static_cast<double>(v) / 32.0);
    if (i > 0) CHECK(LogLinearNsScale::UpperEdge(i - 1) < static_cast<std::int64_t>(v));
  }
  CHECK(LogLinearNsScale::Index(~std::uint64_t{0} >> 1) == LogLinearNsScale::kBuckets - 1);
}

TEST_CASE("DurationHistogram: percentiles over every sample, the exact maximum", "[core]") {
  auto h = std::make_unique<DurationHistogram>();
  CHECK(h->Percentile(0.5) == 0);
  for (int i = 1; i <= 100; ++i) h->Add(i * 1000);  // 1..100 us
  CHECK(h->count() == 100);
  CHECK(h->max_ns() == 100'000);
  const auto near = [](std::int64_t got, std::int64_t want) {
    return got >= want && static_cast<double>(got - want) <= static_cast<double>(want) / 32.0;
  };
  CHECK(near(h->Percentile(0.50), 50'000));
  CHECK(near(h->Percentile(0.99), 99'000));
  CHECK(h->Percentile(1.0) == 100'000);  // never above the maximum
  h->Add(-3);                            // a clock stepping back counts as 0
  CHECK(h->Percentile(0.0) == 0);
  h->Clear();
  CHECK(h->count() == 0);
}

TEST_CASE("PhaseProfile: a frame's time per phase summed, recorded once per frame", "[core]") {
  auto p = std::make_unique<PhaseProfile>();
  p->Add(Phase::kReceive, 10);
  p->Add(Phase::kReceive, 12);  // two messages of the frame
  p->Add(Phase::kTick, 30);
  p->EndFrame();
  p->Add(Phase::kTick, 5);
  p->EndFrame();
  CHECK(p->frames() == 2);
  CHECK(p->histogram(Phase::kReceive).count() == 2);  // 22, then 0 (not passed)
  CHECK(p->histogram(Phase::kReceive).max_ns() == 22);
  CHECK(p->histogram(Phase::kReceive).Percentile(0.0) == 0);
  CHECK(p->histogram(Phase::kTick).Percentile(1.0) == 30);
  CHECK(p->total().max_ns() == 52);
  CHECK(p->histogram(Phase::kPerception).max_ns() == 0);
  // As the controller prints it: parsed back, the keys in order, every phase then the total.
  const auto json = nlohmann::ordered_json::parse(Dump(dbhg::controller::PhasesJson(*p)));
  REQUIRE(json.size() == 1 + 3 * (dbhg::core::kPhaseCount + 1));
  CHECK(json.begin().key() == "frames");
  CHECK(json.at("frames") == 2);
  CHECK(std::next(json.begin()).key() == "receive_p50_us");
  CHECK(json.at("publish_p99_us") == 0.0);
  CHECK(json.at("tick_max_us") == 0.0);   // 30 ns to 0.1 us
  CHECK(json.at("total_max_us") == 0.1);  // 52 ns to 0.1 us
  CHECK((--json.end()).key() == "total_max_us");
  { dbhg::core::ScopedPhase t(p.get(), Phase::kPublish); }
  p->EndFrame();
  CHECK(p->histogram(Phase::kPublish).count() == 3);
}

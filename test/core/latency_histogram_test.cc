// core::LatencyHistogram: exact percentiles and maximum over everything recorded, in fixed memory.

#include "core/latency_histogram.h"

#include <catch2/catch.hpp>

#include <memory>

using dbhg::core::LatencyHistogram;

TEST_CASE("LatencyHistogram: percentiles over every sample, the overflow bucket, the maximum",
          "[core]") {
  auto h = std::make_unique<LatencyHistogram>();
  CHECK(h->count() == 0);
  CHECK(h->Percentile(0.99) == 0);
  for (int i = 1; i <= 100; ++i) h->Add(i);  // 1..100 us
  CHECK(h->count() == 100);
  CHECK(h->Percentile(0.0) == 1);
  CHECK(h->Percentile(0.50) == 50);
  CHECK(h->Percentile(0.99) == 99);
  CHECK(h->Percentile(1.0) == 100);
  CHECK(h->max_us() == 100);
  CHECK(h->Above(90) == 10);
  h->Add(-5);  // a tick early by the clock's jitter counts as on time
  CHECK(h->Percentile(0.0) == 0);
  h->Add(LatencyHistogram::kMaxUs * 3);  // beyond the buckets: kept in the last, maximum exact
  CHECK(h->max_us() == LatencyHistogram::kMaxUs * 3);
  CHECK(h->Percentile(1.0) == LatencyHistogram::kMaxUs);
  CHECK(h->Above(LatencyHistogram::kMaxUs - 1) == 1);
}

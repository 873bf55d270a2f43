#include "lcmtypes/bus/input_guard.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>

#include <unistd.h>

#include "lcmtypes/bus/limits.h"
#include "lcmtypes/bus/ubf_status.h"

namespace dbhg::bus {
namespace {

std::int64_t ClockUs(clockid_t id) noexcept {
  timespec t{};
  clock_gettime(id, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000 + t.tv_nsec / 1000;
}
std::int64_t RealtimeUs() noexcept { return ClockUs(CLOCK_REALTIME); }
std::int64_t MonotonicUs() noexcept { return ClockUs(CLOCK_MONOTONIC); }

void WriteStderr(const char* line) noexcept {
  // write(2) of a stack buffer: no stdio buffer, no allocation, one line per call.
  std::size_t left = std::strlen(line);
  while (left > 0) {
    const ssize_t n = write(STDERR_FILENO, line, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    line += n;
    left -= static_cast<std::size_t>(n);
  }
}

std::atomic<RejectLogSink> g_sink{&WriteStderr};

void Emit(const char* line) noexcept { g_sink.load(std::memory_order_relaxed)(line); }

const char* Program() noexcept {
  return program_invocation_short_name != nullptr ? program_invocation_short_name : "dbhg";
}

constexpr std::int64_t kLogIntervalUs = 1'000'000;

}  // namespace

InputClocks SystemInputClocks() noexcept { return InputClocks{&RealtimeUs, &MonotonicUs}; }

const char* StampGuard::Admit(std::int64_t utime, std::int64_t realtime_now_us) noexcept {
  if (utime > realtime_now_us + limits::kStampFutureToleranceUs) return kReasonStampFuture;
  const bool stale = have_last_ && utime < last_ - limits::kStampBackToleranceUs;
  // Stamps of 0 mean "no time yet" (the sequencer's before the robot spoke): the first real
  // stamp after them is no leap.
  const bool leap = have_last_ && last_ > 0 && utime > last_ + limits::kStampLeapUs;
  if (!stale && !leap) {
    have_last_ = true;
    last_ = std::max(last_, utime);
    run_ = 0;
    return nullptr;
  }
  // Off the timeline. A sender that restarted (or came back after a long silence) sends a run of
  // stamps that do not decrease: believe it after kStampRestartRun of them.
  if (run_ > 0 && utime >= run_last_) {
    ++run_;
  } else {
    run_ = 1;
  }
  run_last_ = utime;
  if (run_ >= limits::kStampRestartRun) {
    last_ = utime;
    run_ = 0;
    ++restarts_;
    return nullptr;
  }
  return stale ? kReasonStampStale : kReasonStampLeap;
}

RejectLogSink SetRejectLogSink(RejectLogSink sink) noexcept {
  return g_sink.exchange(sink == nullptr ? &WriteStderr : sink);
}

void RejectTable::Count(const char* reason, std::int64_t monotonic_us) noexcept {
  ++total_;
  Entry* e = nullptr;
  for (int i = 0; i < size_ && e == nullptr; ++i) {
    if (entries_[i].reason == reason || std::strcmp(entries_[i].reason, reason) == 0) {
      e = &entries_[i];
    }
  }
  if (e == nullptr && size_ < kCapacity) {
    e = &entries_[size_++];
    e->reason = reason;
    e->logged_us = monotonic_us - kLogIntervalUs;  // the first drop of a reason is logged
  }
  char line[256];
  if (e == nullptr) {
    ++other_;
    if (other_logged_us_ >= 0 && monotonic_us - other_logged_us_ < kLogIntervalUs) return;
    other_logged_us_ = monotonic_us;
    std::snprintf(line, sizeof line,
                  "%s: %s: dropped %llu messages for reasons beyond the first %d\n", Program(),
                  channel_, static_cast<unsigned long long>(other_), kCapacity);
    Emit(line);
    return;
  }
  ++e->count;
  if (monotonic_us - e->logged_us < kLogIntervalUs) return;
  std::snprintf(line, sizeof line, "%s: %s: dropped %llu (+%llu) messages: %s\n", Program(),
                channel_, static_cast<unsigned long long>(e->count),
                static_cast<unsigned long long>(e->count - e->count_logged), e->reason);
  e->logged_us = monotonic_us;
  e->count_logged = e->count;
  Emit(line);
}

std::uint64_t RejectTable::CountOf(const char* reason) const noexcept {
  for (int i = 0; i < size_; ++i) {
    if (std::strcmp(entries_[i].reason, reason) == 0) return entries_[i].count;
  }
  return 0;
}

RejectTable::~RejectTable() {
  char line[256];
  for (int i = 0; i < size_; ++i) {
    std::snprintf(line, sizeof line, "%s: %s: at exit, %llu messages dropped: %s\n", Program(),
                  channel_, static_cast<unsigned long long>(entries_[i].count), entries_[i].reason);
    Emit(line);
  }
  if (other_ > 0) {
    std::snprintf(line, sizeof line, "%s: %s: at exit, %llu messages dropped for other reasons\n",
                  Program(), channel_, static_cast<unsigned long long>(other_));
    Emit(line);
  }
}

namespace {
/// Calls `f(key, count)` for every (channel, reason) with drops, then returns the rest.
template <class F>
std::uint64_t ForEachKey(std::initializer_list<const RejectTable*> tables, F f) {
  std::uint64_t other = 0;
  for (const RejectTable* t : tables) {
    if (t == nullptr) continue;
    other += t->other();
    for (int i = 0; i < t->size(); ++i) {
      char key[128];
      std::snprintf(key, sizeof key, "%s: %s", t->channel(), t->entry(i).reason);
      if (!f(key, t->entry(i).count)) other += t->entry(i).count;
    }
  }
  return other;
}
}  // namespace

void FillInputRejects(std::initializer_list<const RejectTable*> tables,
                      dbhg::ubf_status_t* status) noexcept {
  // The keys' strings were reserved with room for MAX_INPUT_REJECT_KEY bytes (ubf_status.h):
  // assigning at most that many does not allocate. A status nobody reserved gets no keys.
  const bool reserved = UbfStatusReserved(*status);
  int n = 0;
  const std::uint64_t other = ForEachKey(tables, [&](const char* key, std::uint64_t count) {
    if (!reserved || n >= dbhg::ubf_status_t::MAX_INPUT_REJECTS) return false;
    const auto k = static_cast<std::size_t>(n);
    status->input_reject_key[k].assign(key, std::min(std::strlen(key), status_wire::kMaxKey));
    status->input_reject_total[k] = static_cast<std::int64_t>(count);
    ++n;
    return true;
  });
  status->input_reject_count = static_cast<std::int8_t>(n);
  status->input_reject_other = static_cast<std::int64_t>(other);
}

void FillInputRejects(std::initializer_list<const RejectTable*> tables,
                      dbhg::dbhg_status_t* status) {
  status->input_reject_key.clear();
  status->input_reject_total.clear();
  ForEachKey(tables, [&](const char* key, std::uint64_t count) {
    status->input_reject_key.emplace_back(key);
    status->input_reject_total.push_back(static_cast<std::int64_t>(count));
    return true;
  });
  // The drops whose reason found no slot in a table, per channel (DBHG_STATUS has no "other"
  // field; without this line they were missing from it, which the bus flood's accounting found).
  for (const RejectTable* t : tables) {
    if (t == nullptr || t->other() == 0) continue;
    status->input_reject_key.push_back(std::string(t->channel()) + ": " + kReasonOther);
    status->input_reject_total.push_back(static_cast<std::int64_t>(t->other()));
  }
  status->input_reject_count = static_cast<std::int16_t>(status->input_reject_key.size());
}

}  // namespace dbhg::bus

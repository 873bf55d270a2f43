#pragma once

// What every subscriber does with a message after it decoded and passed its type's meaning check
// (validate.h), and with what it drops (docs/RELIABILITY.md):
//  - StampGuard: the stamp rule. A stamp older than the last accepted from the same sender by
//    more than limits::kStampBackToleranceUs, ahead of it by more than limits::kStampLeapUs, or
//    ahead of CLOCK_REALTIME by more than limits::kStampFutureToleranceUs, is dropped; a
//    restarted sender is believed again after limits::kStampRestartRun consecutive stamps that
//    do not decrease among themselves.
//  - RejectTable: drops counted per reason (one table per channel), and logged on stderr at most
//    once per reason per second with the running count; a summary line per reason at exit.
// Everything here is fixed-size and allocation free (the controller's receive path uses it).

#include <cstdint>
#include <initializer_list>

#include "dbhg/dbhg_status_t.hpp"
#include "dbhg/ubf_status_t.hpp"

namespace dbhg::bus {

/// Reasons that are not a type's meaning check.
inline constexpr char kReasonUndecodable[] =
    "undecodable (fingerprint, truncated or trailing bytes)";
inline constexpr char kReasonException[] = "exception while decoding or handling";
inline constexpr char kReasonStampStale[] = "header.utime older than the last accepted by > 0.5 s";
inline constexpr char kReasonStampFuture[] = "header.utime ahead of this host's clock by > 0.25 s";
inline constexpr char kReasonStampLeap[] = "header.utime ahead of the last accepted by > 1 h";
/// DBHG_STATUS's key for a channel's drops whose reason did not fit in its table.
inline constexpr char kReasonOther[] = "reasons beyond the first 16";

/// The clocks the input checks read [us]; replaceable for tests.
struct InputClocks {
  std::int64_t (*realtime_us)() noexcept;
  std::int64_t (*monotonic_us)() noexcept;
};
/// CLOCK_REALTIME and CLOCK_MONOTONIC.
InputClocks SystemInputClocks() noexcept;

class StampGuard {
 public:
  /// @return nullptr when `utime` may be accepted (and then remembers it), else the reason.
  const char* Admit(std::int64_t utime, std::int64_t realtime_now_us) noexcept;
  std::int64_t last() const { return last_; }
  /// Times a restarted sender's stamps were adopted.
  std::uint64_t restarts() const { return restarts_; }

 private:
  bool have_last_ = false;
  std::int64_t last_ = 0;
  int run_ = 0;  // consecutive stale stamps, non-decreasing among themselves
  std::int64_t run_last_ = 0;
  std::uint64_t restarts_ = 0;
};

/// Where the rate-limited lines go: stderr by default; tests capture them.
using RejectLogSink = void (*)(const char* line) noexcept;
/// Replaces the sink for the whole process; nullptr restores stderr. @return the previous sink.
RejectLogSink SetRejectLogSink(RejectLogSink sink) noexcept;

class RejectTable {
 public:
  static constexpr int kCapacity = 16;
  struct Entry {
    const char* reason = nullptr;  // a static string (validate.h, the kReason* above)
    std::uint64_t count = 0;
    std::uint64_t count_logged = 0;  // count when the last line was written
    std::int64_t logged_us = 0;      // monotonic time of the last line
  };

  explicit RejectTable(const char* channel) noexcept : channel_(channel) {}
  /// Prints one summary line per reason that dropped anything.
  ~RejectTable();
  RejectTable(const RejectTable&) = delete;
  RejectTable& operator=(const RejectTable&) = delete;

  /// Counts one dropped message and writes a line when this reason has not had one for a second.
  void Count(const char* reason, std::int64_t monotonic_us) noexcept;

  const char* channel() const { return channel_; }
  int size() const { return size_; }
  const Entry& entry(int i) const { return entries_[i]; }
  /// Drops whose reason did not fit in the table.
  std::uint64_t other() const { return other_; }
  std::uint64_t total() const { return total_; }
  /// Drops counted for `reason` (compared by text), 0 when none.
  std::uint64_t CountOf(const char* reason) const noexcept;

 private:
  const char* channel_;
  Entry entries_[kCapacity];
  int size_ = 0;
  std::uint64_t other_ = 0;
  std::uint64_t total_ = 0;
  std::int64_t other_logged_us_ = -1;
};

/// Copies the tables' entries into UBF_STATUS's input_reject_* fields (allocation free).
void FillInputRejects(std::initializer_list<const RejectTable*> tables,
                      dbhg::ubf_status_t* status) noexcept;
/// Copies the tables' entries into DBHG_STATUS's input_reject_* fields.
void FillInputRejects(std::initializer_list<const RejectTable*> tables,
                      dbhg::dbhg_status_t* status);

}  // namespace dbhg::bus

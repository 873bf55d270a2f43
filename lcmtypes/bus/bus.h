#pragma once

// A small transport layer for real-time processes over LCM's C API.
//  - Publisher<T>: encodes into a buffer preallocated at construction and publishes raw.
//  - Subscriber<T>: raw handler that decodes into a preallocated message, checks what every field
//    means (validate.h) and the stamp rule (input_guard.h), catches everything, drops a failing
//    message whole, and counts and logs what it drops per reason (docs/RELIABILITY.md).
// Construction is configure time (may allocate, may throw); Publish() and message handling are
// noexcept and, for the fixed-array types, allocation free.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <lcm/lcm.h>

#include "lcmtypes/bus/auth.h"
#include "lcmtypes/bus/channels.h"
#include "lcmtypes/bus/direct_receive.h"
#include "lcmtypes/bus/input_guard.h"
#include "lcmtypes/bus/validate.h"

namespace dbhg::bus {

/// An LCM instance. Not thread-safe: one thread handles, any thread may publish.
class Bus {
 public:
  /// Connects to `url`; returns nullptr and sets `*error` when LCM refuses it.
  static std::unique_ptr<Bus> Open(const std::string& url, std::string* error);
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  lcm_t* lcm() const { return lcm_; }
  /// lcm_subscribe() through the bus, which remembers the subscription for the receive filter and
  /// for ReceiveDirect(). Every subscription of this project's code goes through here, and ends
  /// through Unsubscribe(). @return nullptr when LCM refused.
  lcm_subscription_t* Subscribe(const char* channel, lcm_msg_handler_t handler, void* user);
  /// lcm_unsubscribe() of a subscription of Subscribe(). Never inside a handler.
  void Unsubscribe(lcm_subscription_t* subscription);
  /// From now on the kernel drops every datagram of a channel no subscription of this bus names
  /// before anyone wakes for it (receive_filter.h; a regular-expression subscription, such as the
  /// recorder's every channel, keeps every datagram). What reaches the handlers is unchanged.
  /// Later subscriptions update the filter. Configure time; udpm only (elsewhere it does nothing
  /// and returns true). @return false with `*error` set when LCM's receive socket was not found
  /// or refused the filter: the bus then works unfiltered.
  bool FilterToSubscriptions(std::string* error);
  /// From now on this bus receives on a socket of its own, read by the thread that calls
  /// Handle() (direct_receive.h), filtered as FilterToSubscriptions() does; LCM's receive socket
  /// gets a filter that drops everything, so its thread sleeps. The handlers get what LCM would
  /// have given them, in the same order. Configure time; udpm only (elsewhere it does nothing
  /// and returns true). @return false with `*error` set when a socket call failed: the bus then
  /// stays on LCM's receive thread.
  bool ReceiveDirect(std::string* error);
  /// Whether the receive filter holds (on LCM's socket or, with ReceiveDirect(), on its own).
  bool filtering() const { return filtering_; }
  /// Whether ReceiveDirect() holds.
  bool direct() const { return direct_ != nullptr; }
  /// Datagrams the kernel dropped on the receiving socket (the filter's, and any for a full
  /// buffer), or -1 when unknown.
  std::int64_t KernelDrops() const;
  /// The file descriptor that becomes readable when messages are waiting.
  int fileno() const;
  /// Waits up to `timeout_ms` (0: poll) and dispatches one message. @return >0 handled, 0
  /// timeout, <0 error (a signal too).
  int Handle(int timeout_ms) noexcept;
  /// Dispatches everything already waiting without blocking. @return messages handled.
  int Drain() noexcept;

 private:
  struct Route;
  Bus(lcm_t* lcm, std::string url);
  bool ApplyFilter(std::string* error);
  int Dispatch() noexcept;  // direct: one waiting message to its handlers; 1, 0 none, -1 error
  lcm_t* lcm_;
  std::string url_;
  std::uint16_t udpm_port_;  // 0: not udpm
  int recv_fd_ = -1;         // LCM's receive socket, found at the first subscription
  std::vector<std::unique_ptr<Route>> routes_;  // every subscription, in order
  bool any_pattern_ = false;                    // a subscription is a pattern: keep every datagram
  bool filtering_ = false;
  std::unique_ptr<DirectReceiver> direct_;
};

/// How a process receives (docs/RUNTIME.md, "The lockstep stack"): on LCM's receive thread
/// behind the receive filter (Bus::FilterToSubscriptions()), or directly in the handling thread
/// (Bus::ReceiveDirect()). A process whose handling thread works hard (the simulator, the
/// controller) keeps LCM's light thread as its waker: on a loaded machine the scheduler lets a
/// thread that mostly sleeps preempt at once, a busy one waits out another task's slice.
enum class ReceiveMode { kFilter, kDirect };

/// For a process's main, once it has subscribed: `mode`, unless the environment's DBHG_RECEIVE
/// says otherwise (to measure what each step saves): `direct`, `filter`, or `lcm` (LCM's receive
/// thread and every datagram, as before both). A failure is said on stderr under `program`'s
/// name and the bus falls back to the next of these.
void ConfigureReceive(Bus* bus, const char* program, ReceiveMode mode);

/// Messages a subscription may hold before LCM drops new ones (LCM's default is 30). LCM's
/// receive thread keeps them in buffers it preallocates (2,000) and grows only beyond.
inline constexpr int kQueueCapacity = 2000;

/// What a subscriber saw.
struct SubscriberCounters {
  std::uint64_t received = 0;     ///< datagrams handed to the handler
  std::uint64_t accepted = 0;     ///< decoded, valid, delivered
  std::uint64_t undecodable = 0;  ///< wrong fingerprint, truncated, or trailing bytes
  std::uint64_t rejected = 0;     ///< decoded but failed the meaning check or the stamp rule
  std::uint64_t errors = 0;       ///< an exception was caught in decoding or in the callback
  std::uint64_t repeats = 0;      ///< with DropRepeats(): a republication of the last message
};

template <class T>
class Publisher {
 public:
  /// `channel` must outlive the publisher (use the constants of channels.h).
  Publisher(Bus* bus, const char* channel, std::size_t reserve_bytes = 0)
      : lcm_(bus->lcm()), channel_(channel) {
    const T probe{};
    buffer_.resize(
        std::max<std::size_t>(static_cast<std::size_t>(probe.getEncodedSize()), reserve_bytes));
  }

  /// From now on every message carries the trailer of `signer` (auth.h; owned by the caller,
  /// which keeps it alive). Configure time.
  void Authenticate(auth::Signer* signer) {
    signer_ = signer;
    buffer_.resize(buffer_.size() + auth::kTrailerBytes);
  }

  /// Encodes `msg` and publishes it. @return false when encoding or sending failed.
  bool Publish(const T& msg) noexcept {
    try {
      const int size = msg.getEncodedSize();
      if (size < 0) return Fail();
      const std::size_t room = signer_ != nullptr ? auth::kTrailerBytes : 0;
      if (static_cast<std::size_t>(size) + room > buffer_.size()) {
        // Only variable-length types get here; the fixed-array types are sized exactly.
        buffer_.resize(static_cast<std::size_t>(size) + room);
        ++regrows_;
      }
      if (msg.encode(buffer_.data(), 0, size) != size) return Fail();
      std::size_t total = static_cast<std::size_t>(size);
      if (signer_ != nullptr) total += signer_->Sign(channel_, buffer_.data(), total);
      if (lcm_publish(lcm_, channel_, buffer_.data(), static_cast<unsigned>(total)) != 0) {
        return Fail();
      }
      ++published_;
      return true;
    } catch (...) {
      return Fail();
    }
  }

  const char* channel() const { return channel_; }
  std::uint64_t published() const { return published_; }
  std::uint64_t failures() const { return failures_; }
  /// Times the buffer had to grow (always 0 for the fixed-array types).
  std::uint64_t regrows() const { return regrows_; }

 private:
  bool Fail() noexcept {
    ++failures_;
    return false;
  }
  lcm_t* lcm_;
  const char* channel_;
  auth::Signer* signer_ = nullptr;
  std::vector<std::uint8_t> buffer_;
  std::uint64_t published_ = 0;
  std::uint64_t failures_ = 0;
  std::uint64_t regrows_ = 0;
};

/// Where Subscriber::Receive() got to, for a caller that profiles its phases (ControllerNode):
/// steady-clock nanoseconds after decoding and after the checks; 0 when it did not get there.
struct ReceiveMarks {
  std::int64_t decoded_ns = 0;
  std::int64_t checked_ns = 0;
  static std::int64_t NowNs() noexcept {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
};

/// Storage a subscriber's message gets once, at construction, so that decoding later messages
/// into it reuses it: nothing for most types. UBF_STATUS's arrays are sized to their capacities
/// (ubf_status.h; its decoder is patched never to shrink the keys, patch_decoders.cmake), so a
/// receiver of the status decodes it without allocating, as it did when the arrays were fixed.
template <class T>
void ReserveDecoded(T* /*msg*/) {}
void ReserveDecoded(dbhg::ubf_status_t* msg);

/// Types whose decoded message must be cleared before each decode: lcm-gen's decoder leaves a
/// primitive variable-length array untouched when its count is 0, so a reused message would keep
/// the previous datagram's entries (DBHG_STATUS.input_reject_total did). The string-bearing types
/// and UBF_HIERARCHY have such arrays (its names and parameter indexes: in the bus flood the
/// recorder dropped hierarchies for the indexes of the one before). None reaches the controller
/// through this class (it reads UBF_HIERARCHY with the codec's decoder).
template <class T>
struct ClearBeforeDecode : std::false_type {};
template <>
struct ClearBeforeDecode<dbhg::op_t> : std::true_type {};
template <>
struct ClearBeforeDecode<dbhg::dbhg_status_t> : std::true_type {};
template <>
struct ClearBeforeDecode<dbhg::ubf_hierarchy_t> : std::true_type {};

template <class T>
class Subscriber {
 public:
  /// Called with each message that decoded and passed validation. Runs inside Bus::Handle().
  using OnMessage = std::function<void(const T& msg)>;
  /// Called with a message that decoded but failed validation, and the reason.
  using OnReject = std::function<void(const T& msg, const char* reason)>;

  /// Subscribes to exactly `channel` (which must outlive the subscriber).
  Subscriber(Bus* bus, const char* channel, OnMessage on_message, OnReject on_reject = nullptr)
      : bus_(bus),
        channel_(channel),
        on_message_(std::move(on_message)),
        on_reject_(std::move(on_reject)),
        msg_(std::make_unique<T>()),
        rejects_(channel) {
    ReserveDecoded(msg_.get());
    subscription_ = bus->Subscribe(channel_, &Subscriber::Dispatch, this);
    if (subscription_ == nullptr)
      throw std::runtime_error(std::string("cannot subscribe to ") + channel);
    // LCM drops a subscription's messages beyond 30 waiting to be handled; a process that falls
    // behind for a few frames (a loaded machine) must not lose any (docs/CONTRACTS.md).
    lcm_subscription_set_queue_capacity(subscription_, kQueueCapacity);
  }
  ~Subscriber() {
    // Never called from inside a handler (LCM 1.3.1 forbids unsubscribing there).
    bus_->Unsubscribe(subscription_);
  }
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  const SubscriberCounters& counters() const { return counters_; }
  /// From now on a message with the same header (seq, utime, frame) as the last one delivered is
  /// a republication (the lockstep simulator's, docs/CONTRACTS.md) and is dropped, counted.
  void DropRepeats() noexcept { drop_repeats_ = true; }
  const char* channel() const { return channel_; }
  /// The reason the last rejected message was rejected (a static string), or nullptr.
  const char* last_reject_reason() const { return last_reason_; }
  /// Drops per reason (undecodable, exceptions, meaning checks, stamps).
  const RejectTable& rejects() const { return rejects_; }
  const StampGuard& stamps() const { return stamps_; }
  /// Replaces the clocks the stamp rule and the log read (tests).
  void SetClocks(InputClocks clocks) noexcept { clocks_ = clocks; }
  /// From now on Receive() writes its progress there (nullptr: nowhere).
  void SetMarks(ReceiveMarks* marks) noexcept { marks_ = marks; }

  /// From now on a datagram is decoded only when `verifier` (auth.h; owned by the caller, which
  /// keeps it alive) accepts its trailer; what it refuses it counts per reason. Configure time.
  void Authenticate(auth::Verifier* verifier) noexcept { verifier_ = verifier; }
  /// The verifier of Authenticate(), or nullptr.
  const auth::Verifier* verifier() const noexcept { return verifier_; }

  /// What the LCM handler does: the authentication check when there is one, then Receive().
  void Deliver(const void* data, std::size_t size) noexcept {
    if (verifier_ != nullptr &&
        verifier_->Verify(channel_, data, &size) != auth::Verdict::kAccepted) {
      return;
    }
    Receive(data, size);
  }

  /// Decodes and delivers one datagram (already authenticated). Public for tests.
  void Receive(const void* data, std::size_t size) noexcept {
    ++counters_.received;
    try {
      const int max = static_cast<int>(size);
      if constexpr (ClearBeforeDecode<T>::value) *msg_ = T{};
      const int used = msg_->decode(data, 0, max);
      if (used < 0 || used != max) {
        ++counters_.undecodable;
        rejects_.Count(kReasonUndecodable, clocks_.monotonic_us());
        return;
      }
      if (marks_ != nullptr) marks_->decoded_ns = ReceiveMarks::NowNs();
      const char* reason = Check(*msg_);
      if (reason == nullptr) reason = stamps_.Admit(msg_->header.utime, clocks_.realtime_us());
      if (reason != nullptr) {
        ++counters_.rejected;
        last_reason_ = reason;
        rejects_.Count(reason, clocks_.monotonic_us());
        if (on_reject_) on_reject_(*msg_, reason);
        return;
      }
      if (drop_repeats_) {
        const auto& h = msg_->header;
        if (have_last_ && h.seq == last_.seq && h.utime == last_.utime && h.frame == last_.frame) {
          ++counters_.repeats;
          return;
        }
        last_ = h;
        have_last_ = true;
      }
      ++counters_.accepted;
      if (marks_ != nullptr) marks_->checked_ns = ReceiveMarks::NowNs();
      if (on_message_) on_message_(*msg_);
    } catch (...) {
      ++counters_.errors;
      rejects_.Count(kReasonException, clocks_.monotonic_us());
    }
  }

 private:
  static void Dispatch(const lcm_recv_buf_t* rbuf, const char* /*channel*/, void* self) {
    static_cast<Subscriber*>(self)->Deliver(rbuf->data, rbuf->data_size);
  }

  Bus* bus_;
  const char* channel_;
  OnMessage on_message_;
  OnReject on_reject_;
  auth::Verifier* verifier_ = nullptr;
  std::unique_ptr<T> msg_;  // heap: some messages are tens of kilobytes
  lcm_subscription_t* subscription_ = nullptr;
  SubscriberCounters counters_;
  const char* last_reason_ = nullptr;
  bool drop_repeats_ = false;
  bool have_last_ = false;
  dbhg::header_t last_{};
  RejectTable rejects_;
  StampGuard stamps_;
  InputClocks clocks_ = SystemInputClocks();
  ReceiveMarks* marks_ = nullptr;
};

/// Publishes bytes encoded elsewhere (UBF_HIERARCHY's codec). @return false when LCM refused.
inline bool PublishRaw(Bus* bus, const char* channel, const void* data, std::size_t size) noexcept {
  return lcm_publish(bus->lcm(), channel, data, static_cast<unsigned>(size)) == 0;
}

/// Publishes bytes encoded elsewhere on one channel, with the trailer of a signer when it has
/// one: the copy goes into a buffer allocated at construction, so publishing never allocates.
class RawPublisher {
 public:
  /// `channel` must outlive the publisher; `capacity` is the largest message it sends.
  RawPublisher(Bus* bus, const char* channel, std::size_t capacity)
      : lcm_(bus->lcm()), channel_(channel), buffer_(capacity + auth::kTrailerBytes) {}

  /// From now on every message carries the trailer of `signer` (owned by the caller, which
  /// keeps it alive). Configure time.
  void Authenticate(auth::Signer* signer) noexcept { signer_ = signer; }

  /// @return false when `size` exceeds the capacity or LCM refused.
  bool Publish(const void* data, std::size_t size) noexcept {
    if (size + auth::kTrailerBytes > buffer_.size()) return Fail();
    std::size_t total = size;
    const void* out = data;
    if (signer_ != nullptr) {
      std::memcpy(buffer_.data(), data, size);
      total += signer_->Sign(channel_, buffer_.data(), size);
      out = buffer_.data();
    }
    if (lcm_publish(lcm_, channel_, out, static_cast<unsigned>(total)) != 0) return Fail();
    ++published_;
    return true;
  }

  const char* channel() const { return channel_; }
  std::uint64_t published() const { return published_; }
  std::uint64_t failures() const { return failures_; }

 private:
  bool Fail() noexcept {
    ++failures_;
    return false;
  }
  lcm_t* lcm_;
  const char* channel_;
  auth::Signer* signer_ = nullptr;
  std::vector<std::uint8_t> buffer_;
  std::uint64_t published_ = 0;
  std::uint64_t failures_ = 0;
};

/// Copies a NUL-terminated name into a fixed int8 array of LCM (truncating, always terminated).
template <std::size_t N>
void SetName(std::int8_t (&dst)[N], const char* src) noexcept {
  std::size_t i = 0;
  for (; src != nullptr && src[i] != '\0' && i + 1 < N; ++i)
    dst[i] = static_cast<std::int8_t>(src[i]);
  for (; i < N; ++i) dst[i] = 0;
}

/// The bytes of a variable-length LCM name (`int8_t name[name_size]`) as text.
inline std::string_view GetName(const std::vector<std::int8_t>& src) noexcept {
  return std::string_view(reinterpret_cast<const char*>(src.data()), src.size());
}

/// The name in a fixed int8 array, or an empty view when it has no NUL terminator.
template <std::size_t N>
std::string_view GetName(const std::int8_t (&src)[N]) noexcept {
  for (std::size_t i = 0; i < N; ++i) {
    if (src[i] == 0) return std::string_view(reinterpret_cast<const char*>(src), i);
  }
  return {};
}

}  // namespace dbhg::bus

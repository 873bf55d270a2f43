#pragma once

// The one codec of UBF_HIERARCHY: core::HierarchyDescription to and from the LCM encoding of
// dbhg::ubf_hierarchy_t (same fingerprint, same bytes as lcm-gen's encoder would write, so
// lcm-spy and every Java or C++ reader of the type decode it). Written by hand because lcm-gen's
// C++ decoder of variable-length arrays fills std::vectors: this one decodes into the
// description's fixed capacities and never allocates (docs/CONTRACTS.md, "Hierarchy encoding").
//
// On the wire the parameters of a hierarchy are one table of distinct (name, value) entries that
// nodes and conditions name by index; names and texts carry their length; every array carries
// its count and only the used prefix.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/capacities.h"
#include "core/hierarchy_description.h"
#include "core/reject.h"
#include "lcmtypes/bus/bus.h"

namespace dbhg::bus {

/// What UBF_HIERARCHY carries besides the description: its header and the AllStop request.
struct HierarchyEnvelope {
  std::int64_t utime = 0;
  std::int64_t seq = 0;
  std::int64_t frame = 0;
  bool clear = false;  ///< drop the running hierarchy and run AllStop (the description is empty)
};

namespace wire {
inline constexpr std::size_t kName = 1 + core::ShortName::kMaxLength;  // size byte + bytes
inline constexpr std::size_t kTop = 8 /*fingerprint*/ + 3 * 8 /*header*/ + 8 /*id*/ + 1 /*clear*/ +
                                    kName + 4 /*data_mask*/ + 8 /*seed*/ + 3 * 2 /*counts*/;
inline constexpr std::size_t kParam = kName + 1 + 8 + kName;
inline constexpr std::size_t kNode = 1 + 2 + kName + kName + 4 + 2 + 4 + 4 + 1 + 2 + 2;
inline constexpr std::size_t kCondition = kName + 2;
inline constexpr std::size_t kParamRef = 2;
inline constexpr std::size_t kGate = 3;
}  // namespace wire

/// The largest encoded UBF_HIERARCHY: every capacity of core/capacities.h full, every name 31
/// bytes. It fits one LCM datagram (no fragments, which LCM reassembles with malloc).
inline constexpr std::size_t kMaxHierarchyBytes =
    wire::kTop + core::kMaxDistinctParams * wire::kParam + core::kMaxNodes * wire::kNode +
    core::kMaxConditions * wire::kCondition + core::kMaxParamRefs * wire::kParamRef +
    core::kMaxGates * wire::kGate;
// LCM 1.3.1 sends a message in one datagram when payload, channel name and its 8-byte short
// header stay under LCM_SHORT_MESSAGE_MAX_SIZE (65499).
static_assert(kMaxHierarchyBytes + kMaxChannelName + 1 + 8 < 65499,
              "a full UBF_HIERARCHY must stay one datagram");

/// Encodes `desc` (with `envelope`) into `buffer`. Allocation free.
/// @return the bytes written, or 0 with a static reason in `*error` when the description needs
/// more than the wire's totals (distinct parameters, parameter references, gate terms) or
/// `capacity` bytes.
std::size_t EncodeHierarchy(const HierarchyEnvelope& envelope,
                            const core::HierarchyDescription& desc, std::uint8_t* buffer,
                            std::size_t capacity, const char** error) noexcept;

/// The same into a vector sized to fit (the sequencer, tools and tests). Empty on failure.
std::vector<std::uint8_t> EncodeHierarchy(const HierarchyEnvelope& envelope,
                                          const core::HierarchyDescription& desc,
                                          std::string* error);

enum class DecodeStatus : std::uint8_t {
  kOk = 0,
  kUndecodable,  ///< wrong fingerprint, truncated, or trailing bytes: nothing is known
  kRejected,     ///< well-formed LCM, but a count, name or index outside what the controller
                 ///< holds; `desc->id` is the message's id and `*error` says why
};

/// Decodes one UBF_HIERARCHY datagram into `*desc` and `*envelope`. Allocation free.
DecodeStatus DecodeHierarchy(const void* data, std::size_t size, HierarchyEnvelope* envelope,
                             core::HierarchyDescription* desc, core::BuildError* error) noexcept;

/// Publishes descriptions on UBF_HIERARCHY from a buffer allocated at construction.
class HierarchyPublisher {
 public:
  HierarchyPublisher(Bus* bus, const char* channel)
      : raw_(bus, channel, kMaxHierarchyBytes), buffer_(kMaxHierarchyBytes) {}
  /// From now on every hierarchy carries the trailer of `signer` (auth.h). Configure time.
  void Authenticate(auth::Signer* signer) noexcept { raw_.Authenticate(signer); }
  /// Encodes and publishes. @return false (with the reason in last_error()) when it did not fit
  /// or LCM refused. Allocation free.
  bool Publish(const HierarchyEnvelope& envelope, const core::HierarchyDescription& desc) noexcept {
    const std::size_t n = EncodeHierarchy(envelope, desc, buffer_.data(), buffer_.size(), &error_);
    if (n == 0) return false;
    if (!raw_.Publish(buffer_.data(), n)) {
      error_ = "lcm_publish failed";
      return false;
    }
    last_size_ = n;
    return true;
  }
  const char* last_error() const { return error_; }
  /// Bytes of the last message published (without an authentication trailer).
  std::size_t last_size() const { return last_size_; }

 private:
  RawPublisher raw_;
  std::vector<std::uint8_t> buffer_;
  const char* error_ = "";
  std::size_t last_size_ = 0;
};

/// Subscribes to UBF_HIERARCHY and decodes with DecodeHierarchy into a description allocated
/// once here. Callbacks run inside Bus::Handle(); exceptions they throw are caught and counted.
/// Like bus::Subscriber, it drops a message that fails the header rule, has a negative id, is
/// rejected by the decoder (also handed to `on_reject`) or fails the stamp rule, and counts every
/// drop per reason (hierarchy_input.h, docs/RELIABILITY.md).
class HierarchySubscriber {
 public:
  using OnMessage =
      std::function<void(const HierarchyEnvelope& envelope, const core::HierarchyDescription& d)>;
  /// A rejected message: its id and why.
  using OnReject = std::function<void(std::int64_t id, const core::BuildError& error)>;

  HierarchySubscriber(Bus* bus, const char* channel, OnMessage on_message,
                      OnReject on_reject = nullptr);
  ~HierarchySubscriber();
  HierarchySubscriber(const HierarchySubscriber&) = delete;
  HierarchySubscriber& operator=(const HierarchySubscriber&) = delete;

  const SubscriberCounters& counters() const { return counters_; }
  /// From now on a datagram is decoded only when `verifier` (auth.h; owned by the caller, which
  /// keeps it alive) accepts its trailer; what it refuses it counts per reason. Configure time.
  void Authenticate(auth::Verifier* verifier) noexcept { verifier_ = verifier; }
  const auth::Verifier* verifier() const noexcept { return verifier_; }
  /// What the LCM handler does: the authentication check when there is one, then Receive().
  void Deliver(const void* data, std::size_t size) noexcept;
  /// Drops per reason (undecodable, header, id, the decoder's rejections, stamps, exceptions).
  const RejectTable& rejects() const { return rejects_; }
  /// Replaces the clocks the stamp rule and the log read (tests).
  void SetClocks(InputClocks clocks) noexcept { clocks_ = clocks; }
  /// Decodes and delivers one datagram (already authenticated). Public for tests.
  void Receive(const void* data, std::size_t size) noexcept;

 private:
  static void Dispatch(const lcm_recv_buf_t* rbuf, const char* channel, void* self);

  Bus* bus_;
  const char* channel_name_;  ///< must outlive the subscriber (the constants of channels.h)
  OnMessage on_message_;
  OnReject on_reject_;
  std::unique_ptr<core::HierarchyDescription> desc_;
  HierarchyEnvelope envelope_;
  core::BuildError error_;
  lcm_subscription_t* subscription_ = nullptr;
  auth::Verifier* verifier_ = nullptr;
  SubscriberCounters counters_;
  RejectTable rejects_;
  StampGuard stamps_;
  InputClocks clocks_ = SystemInputClocks();
};

}  // namespace dbhg::bus

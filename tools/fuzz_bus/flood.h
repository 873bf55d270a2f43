#pragma once

// The message generator of tools/fuzz-bus (docs/RELIABILITY.md, "Flood"): for every channel of
// the bus, mutated datagrams of its type, each with the verdict its receivers must reach, which
// the generator works out with the receivers' own code (lcm-gen's decoder and bus::Check), so the
// reject counters the processes report can be checked against what was sent.
//
// A run is a function of the seed and of the base messages: every choice (channel, kind, field,
// value, length, bytes) comes from the seeded generator below, and stamps are offsets from the
// clock at sending time. The base of a channel is the last message heard from its real sender
// that passed the checks (live traffic), or the tests' sample (test/lcmtypes/samples.h) until
// one is heard; --base samples keeps the samples, so the bytes depend on the seed and the clock
// only.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace dbhg::flood {

/// SplitMix64: fixed output for a seed on every platform (std distributions are not).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() noexcept;
  /// Uniform in [0, n); 0 when n is 0.
  std::uint64_t Below(std::uint64_t n) noexcept { return n == 0 ? 0 : Next() % n; }
  /// Uniform in [0, 1).
  double Unit() noexcept { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

/// How a datagram was made. The kinds that keep a real message's content with another stamp or
/// sequence number (kStaleStamp, kAncientStamp, kReplay, kReplayedSeq) are the only ones that may
/// be sent when they pass every check; a structural mutation that still passes is withheld (see
/// Verdict).
enum class Kind : int {
  kRandomBytes,         ///< random length and bytes
  kFingerprintGarbage,  ///< the type's fingerprint, then random bytes
  kTruncated,           ///< a valid encoding cut short
  kTrailing,            ///< a valid encoding with bytes after it
  kBitFlip,             ///< a valid encoding with 1 to 8 bits flipped after the fingerprint
  kExtremeCount,        ///< a count field set to an extreme value
  kNonFinite,           ///< a float or double field set to NaN or an infinity
  kFieldValue,          ///< a numeric field set to an extreme or random value
  kTextValue,           ///< a string too long, with a NUL inside, or empty
  kNegativeStamp,       ///< header.utime < 0
  kStaleStamp,          ///< header.utime 0.6 s to 1 h before the base's
  kAncientStamp,        ///< header.utime within the first 11 days of 1970
  kFutureStamp,         ///< header.utime 2 s or more ahead of the clock
  kReplay,              ///< the base message as it was sent (replayed stamp and sequence number)
  kReplayedSeq,         ///< the base message with an earlier sequence number and a current stamp
  kKindCount
};
const char* KindName(Kind kind) noexcept;

/// What a receiver will do with a datagram, as far as the sender can know it.
enum class Fate : int {
  kRejected,   ///< every receiver drops it: for `reason` (shape, meaning, or a future stamp), and
               ///< the controller for `controller_reason`
  kStampRule,  ///< passes shape and meaning: accepted or dropped by the receiver's stamp rule
  kWithheld,   ///< would pass every check with content nobody measured: not sent
};

struct Datagram {
  std::vector<std::uint8_t> bytes;
  Kind kind = Kind::kRandomBytes;
  Fate fate = Fate::kRejected;
  const char* reason = nullptr;  ///< kRejected: the reason the receivers count (a static string)
  /// kRejected: the reason ubf_controller counts, which differs on UBF_HIERARCHY only: the
  /// controller reads it with the codec's decoder (bus/hierarchy_input.h), every other receiver
  /// with bus::Subscriber.
  const char* controller_reason = nullptr;
};

/// One channel's generator. Not thread-safe.
class Channel {
 public:
  virtual ~Channel() = default;
  virtual const char* name() const noexcept = 0;
  /// A datagram heard on the bus. @return true when it passed the shape and meaning checks (and
  /// became this channel's base unless the base is fixed).
  virtual bool Observe(const void* data, std::size_t size) = 0;
  /// Makes one datagram of `kind` with its fate. `now_us` is CLOCK_REALTIME.
  virtual void Make(Kind kind, Rng* rng, std::int64_t now_us, Datagram* out) = 0;
  /// The shape and meaning verdict of `data`: nullptr when it passes, else the reason.
  virtual const char* Classify(const void* data, std::size_t size) const = 0;
  /// Whether the base is a message heard from the real sender.
  virtual bool live() const noexcept = 0;
  /// Keep the samples as bases (--base samples).
  virtual void FixBase() noexcept = 0;
};

/// Every channel of the bus (bus/channels.h), sample bases.
std::vector<std::unique_ptr<Channel>> AllChannels();

/// FNV-1a over the channel name and the bytes: tells the generator's own datagrams, heard back
/// on the bus, from the real senders'.
std::uint64_t Fingerprint(const char* channel, const void* data, std::size_t size) noexcept;

}  // namespace dbhg::flood

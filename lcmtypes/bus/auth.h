#pragma once

// Message authentication on the bus (docs/SECURITY.md). A message that must be authenticated
// carries a 48-byte trailer after its LCM encoding, so every LCM type and lcm-spy's decoding
// stay unchanged (LCM's Java decoders ignore trailing bytes):
//
//   magic "DBA1" | key id (u32, big endian) | counter (u64, big endian) | MAC (32 bytes)
//   MAC = keyed BLAKE2b-256(secret, channel | 0x00 | LCM bytes | magic | key id | counter)
//
// Configure time (KeyRing::Load, Session::Open, Signer/Verifier creation) may allocate and fail;
// Signer::Sign and Verifier::Verify are noexcept and allocation free.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace dbhg::bus::auth {

inline constexpr std::size_t kTrailerBytes = 48;
inline constexpr std::size_t kMacBytes = 32;
inline constexpr std::size_t kSecretBytes = 32;
/// Keys a key file may hold: the first signs, every one verifies (rotation, docs/SECURITY.md).
inline constexpr std::size_t kMaxKeys = 4;

struct Key {
  std::uint32_t id = 0;
  std::array<std::uint8_t, kSecretBytes> secret{};
};

/// The keys of one key file. The format (docs/SECURITY.md): lines `key ID HEX` (ID 1..2^32-1,
/// HEX 64 hex digits = 32 bytes), `#` comments and blank lines; the file must be mode 0600 or
/// 0400 (no group or other bits) and owned by the user.
struct KeyRing {
  std::vector<Key> keys;  ///< 1..kMaxKeys, distinct ids; keys[0] signs
  /// Reads `path`. @return false with `*error` naming the file (and line) when it is unusable.
  bool Load(const std::string& path, std::string* error);
  const Key* Find(std::uint32_t id) const noexcept;
};

/// How a sender's counter grows.
enum class CounterMode : std::uint8_t {
  /// max(last + 1, CLOCK_REALTIME in us): above any counter of an earlier run of the sender
  /// as long as the wall clock did not step back across the restart (docs/SECURITY.md).
  kClock,
  /// 1, 2, 3, ... per channel: a lockstep run is byte-for-byte reproducible (docs/SECURITY.md).
  kSequence,
};

/// Why a message was refused, or kAccepted.
enum class Verdict : std::uint8_t {
  kAccepted,
  kUnauthenticated,  ///< no trailer (too short or no magic)
  kWrongKeyId,       ///< a key id this process does not hold
  kBadMac,           ///< forged or altered
  kReplay,           ///< the counter of the last accepted message again, with another MAC
  kDuplicate,        ///< the last accepted message again, byte for byte: dropped, not an attack
                     ///< (a sender's retransmission, or a replay of it, which changes nothing)
  kStale,            ///< a counter below the last accepted (or below the floor of an earlier run)
};
const char* VerdictName(Verdict v) noexcept;

struct VerifierCounters {
  std::uint64_t accepted = 0;
  std::uint64_t unauthenticated = 0;
  std::uint64_t wrong_key_id = 0;
  std::uint64_t bad_mac = 0;
  std::uint64_t replay = 0;
  std::uint64_t stale = 0;
  std::uint64_t duplicates = 0;            ///< kDuplicate: dropped, not counted as rejected
  std::uint64_t state_write_failures = 0;  ///< accepted, but the state file was not updated
  std::uint64_t rejected() const noexcept {
    return unauthenticated + wrong_key_id + bad_mac + replay + stale;
  }
};

/// Appends trailers for one channel. A message byte-identical to the one signed just before (a
/// lockstep answer to a republished frame, a resent hierarchy) gets that message's trailer again,
/// counter included: a retransmission is the same datagram, which a receiver takes for a
/// duplicate (Verdict::kDuplicate), and a lockstep run stays byte-for-byte reproducible however
/// often frames were republished.
class Signer {
 public:
  /// The largest message whose repetition is recognised (larger ones are always signed anew).
  static constexpr std::size_t kMaxRepeatBytes = 65536;
  Signer(const Key& key, CounterMode mode) : key_(key), mode_(mode) {
    last_.reserve(kMaxRepeatBytes);
  }
  /// Writes the trailer of `data[0, size)` for `channel` at `data + size` (kTrailerBytes must
  /// fit there). @return kTrailerBytes. Allocation free.
  std::size_t Sign(const char* channel, std::uint8_t* data, std::size_t size) noexcept;
  std::uint64_t last_counter() const noexcept { return counter_; }
  /// Messages that repeated the one before and got its trailer again.
  std::uint64_t repeats() const noexcept { return repeats_; }

 private:
  Key key_;
  CounterMode mode_;
  std::uint64_t counter_ = 0;
  std::uint64_t repeats_ = 0;
  const char* last_channel_ = nullptr;
  std::vector<std::uint8_t> last_;  ///< the last message signed (capacity kMaxRepeatBytes)
  std::array<std::uint8_t, kTrailerBytes> last_trailer_{};
};

/// Checks trailers on one channel and keeps, per key id, the last counter accepted.
class Verifier {
 public:
  /// `state_path` empty: the counters live in memory only (lockstep). Otherwise the last
  /// accepted counter of each key is kept in that file (created 0600), read back at start, so a
  /// message of before the restart is refused as stale. @return nullptr with `*error`.
  static std::unique_ptr<Verifier> Create(const KeyRing& ring, const std::string& state_path,
                                          std::string* error);
  ~Verifier();
  Verifier(const Verifier&) = delete;
  Verifier& operator=(const Verifier&) = delete;

  /// Checks `data[0, *size)` received on `channel`; on acceptance `*size` loses the trailer.
  Verdict Verify(const char* channel, const void* data, std::size_t* size) noexcept;
  const VerifierCounters& counters() const noexcept { return counters_; }
  Verdict last_verdict() const noexcept { return last_; }

 private:
  Verifier() = default;
  struct Slot {
    Key key;
    std::uint64_t last = 0;
    std::array<std::uint8_t, kMacBytes> last_mac{};  ///< of the last accepted message
  };
  std::array<Slot, kMaxKeys> slots_{};
  std::size_t slot_count_ = 0;
  int state_fd_ = -1;
  VerifierCounters counters_;
  Verdict last_ = Verdict::kAccepted;
};

/// A process's keys and the signers and verifiers of its channels (owns them).
class Session {
 public:
  /// Loads `key_path`. `program` names the receivers' state files, which live beside the key:
  /// `KEY.PROGRAM.CHANNEL.last` (mode kClock only; kSequence keeps them in memory).
  static std::unique_ptr<Session> Open(const std::string& key_path, const std::string& program,
                                       CounterMode mode, std::string* error);
  /// Configure time.
  Signer* MakeSigner();
  /// Configure time; prints "PROGRAM: --key: reason" and exits 2 when the state file cannot be
  /// used.
  Verifier* MakeVerifier(const char* channel);
  /// The verifier of `channel` made by MakeVerifier, or nullptr.
  const Verifier* FindVerifier(const char* channel) const noexcept;
  /// One line per verified channel: the accepted count and the rejections per reason.
  std::string Report() const;
  const KeyRing& ring() const noexcept { return ring_; }
  CounterMode mode() const noexcept { return mode_; }

 private:
  Session() = default;
  KeyRing ring_;
  std::string key_path_;
  std::string program_;
  CounterMode mode_ = CounterMode::kClock;
  std::vector<std::unique_ptr<Signer>> signers_;
  std::vector<std::pair<std::string, std::unique_ptr<Verifier>>> verifiers_;
};

/// What the command-line programs share: loads `key_path` for `program` or prints
/// "PROGRAM: --key FILE: reason" and exits 2.
std::unique_ptr<Session> OpenOrExit(const std::string& key_path, const std::string& program,
                                    CounterMode mode);

}  // namespace dbhg::bus::auth

/// The usage lines of --key, for every program's --help (a macro: it joins string literals).
#define DBHG_KEY_USAGE                                                                        \
  "  --key FILE            authenticate: accept commands only with a valid MAC of a key of\n" \
  "                        FILE (mode 0600) and sign what is sent (docs/SECURITY.md)\n"

namespace dbhg::bus::auth {}  // namespace dbhg::bus::auth

#include "tools/fuzz_bus/flood.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <type_traits>

#include "dbhg/visit.hpp"
#include "lcmtypes/bus/channels.h"
#include "lcmtypes/bus/hierarchy_input.h"
#include "lcmtypes/bus/input_guard.h"
#include "lcmtypes/bus/limits.h"
#include "lcmtypes/bus/validate.h"
#include "test/lcmtypes/samples.h"

namespace dbhg::flood {

std::uint64_t Rng::Next() noexcept {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

const char* KindName(Kind kind) noexcept {
  switch (kind) {
    case Kind::kRandomBytes:
      return "random_bytes";
    case Kind::kFingerprintGarbage:
      return "fingerprint_garbage";
    case Kind::kTruncated:
      return "truncated";
    case Kind::kTrailing:
      return "trailing_bytes";
    case Kind::kBitFlip:
      return "bit_flip";
    case Kind::kExtremeCount:
      return "extreme_count";
    case Kind::kNonFinite:
      return "non_finite";
    case Kind::kFieldValue:
      return "field_value";
    case Kind::kTextValue:
      return "text_value";
    case Kind::kNegativeStamp:
      return "negative_stamp";
    case Kind::kStaleStamp:
      return "stale_stamp";
    case Kind::kAncientStamp:
      return "ancient_stamp";
    case Kind::kFutureStamp:
      return "future_stamp";
    case Kind::kReplay:
      return "replay";
    case Kind::kReplayedSeq:
      return "replayed_seq";
    case Kind::kKindCount:
      break;
  }
  return "?";
}

std::uint64_t Fingerprint(const char* channel, const void* data, std::size_t size) noexcept {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  auto mix = [&h](std::uint8_t b) {
    h ^= b;
    h *= 0x100000001B3ULL;
  };
  for (const char* c = channel; *c != '\0'; ++c) mix(static_cast<std::uint8_t>(*c));
  mix(0);
  const auto* p = static_cast<const std::uint8_t*>(data);
  for (std::size_t i = 0; i < size; ++i) mix(p[i]);
  return h;
}

namespace {

// A stamp this far ahead of the sender's clock is ahead of every receiver's when it arrives by
// more than the future tolerance (the receivers share the host's clock).
constexpr std::int64_t kFutureMarginUs = 2'000'000;
static_assert(kFutureMarginUs > bus::limits::kStampFutureToleranceUs + 1'000'000);

void RandomBytes(Rng* rng, std::uint8_t* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>(rng->Next());
}

/// Mostly short datagrams, some up to 8 KB.
std::size_t RandomLength(Rng* rng) {
  return static_cast<std::size_t>(rng->Below(8) == 0 ? rng->Below(8192) : rng->Below(256));
}

bool EndsWith(const char* s, const char* tail) {
  const std::size_t n = std::strlen(s);
  const std::size_t t = std::strlen(tail);
  return n >= t && std::strcmp(s + n - t, tail) == 0;
}

template <class X>
X ExtremeInteger(Rng* rng, X x) {
  using L = std::numeric_limits<X>;
  switch (rng->Below(7)) {
    case 0:
      return L::min();
    case 1:
      return L::max();
    case 2:
      return static_cast<X>(-1);
    case 3:
      return static_cast<X>(x + 1);
    case 4:
      return static_cast<X>(x - 1);
    case 5:
      return static_cast<X>(-x);
    default:
      return static_cast<X>(rng->Next());
  }
}

template <class X>
X ExtremeFloat(Rng* rng, X x) {
  using L = std::numeric_limits<X>;
  switch (rng->Below(9)) {
    case 0:
      return L::max();
    case 1:
      return L::lowest();
    case 2:
      return L::denorm_min();
    case 3:
      return static_cast<X>(1e9);
    case 4:
      return static_cast<X>(-1e9);
    case 5:
      return static_cast<X>(-x);
    case 6:
      return static_cast<X>(x * 1000);
    case 7:
      return static_cast<X>(static_cast<double>(x) + (rng->Unit() - 0.5) * 20.0);
    default:
      return static_cast<X>((rng->Unit() - 0.5) * 2e4);
  }
}

/// Hands one field, chosen among the eligible ones by its index, to the mutation of `kind`.
/// A first pass (apply = false) counts the eligible fields.
class Mutator {
 public:
  Mutator(Kind kind, Rng* rng, bool arrays) : kind_(kind), rng_(rng), arrays_(arrays) {}
  void Select(long target) {
    target_ = target;
    seen_ = 0;
  }
  long seen() const { return seen_; }

  template <class X>
  void Scalar(X& x, const char* name, bool in_array) {
    if constexpr (std::is_same_v<X, bool>) {
      return;
    } else {
      if (in_array && !arrays_) return;
      if constexpr (std::is_floating_point_v<X>) {
        if (kind_ != Kind::kNonFinite && kind_ != Kind::kFieldValue) return;
        if (!Hit()) return;
        if (kind_ == Kind::kNonFinite) {
          const X v[] = {std::numeric_limits<X>::quiet_NaN(), std::numeric_limits<X>::infinity(),
                         -std::numeric_limits<X>::infinity()};
          x = v[rng_->Below(3)];
        } else {
          x = ExtremeFloat(rng_, x);
        }
      } else {
        const bool count = EndsWith(name, "count") || EndsWith(name, "_size");
        if (kind_ == Kind::kExtremeCount ? !count : kind_ != Kind::kFieldValue) return;
        if (!Hit()) return;
        x = ExtremeInteger(rng_, x);
      }
    }
  }
  void Text(std::string& s) {
    if (kind_ != Kind::kTextValue || !Hit()) return;
    switch (rng_->Below(3)) {
      case 0:
        s.assign(static_cast<std::size_t>(bus::limits::kMaxTextLength + 1 + rng_->Below(64)), 'x');
        break;
      case 1:
        s.insert(s.begin() + static_cast<long>(rng_->Below(s.size() + 1)), '\0');
        break;
      default:
        s.clear();
        break;
    }
  }
  /// A count that sizes a variable-length array: only lowered (the encoder reads that many).
  template <class X>
  void Count(X& c) {
    if (kind_ != Kind::kExtremeCount || !Hit()) return;
    if (c > 0) c = static_cast<X>(rng_->Below(static_cast<std::uint64_t>(c)));
  }

 private:
  bool Hit() { return seen_++ == target_; }
  Kind kind_;
  Rng* rng_;
  bool arrays_;
  long target_ = -1;
  long seen_ = 0;
};

template <class T>
class TypedChannel final : public Channel {
 public:
  explicit TypedChannel(const char* name) : name_(name) {
    if constexpr (std::is_same_v<T, dbhg::ubf_hierarchy_t>) {
      // The sample is the largest datagram of the bus (60 KB at full capacity): until the
      // sequencer's own is heard, the base is its Drop.
      std::string error;
      base_bytes_ = bus::EncodeHierarchy({}, *samples::SmallHierarchy(), &error);
      base_.decode(base_bytes_.data(), 0, static_cast<int>(base_bytes_.size()));
    } else {
      samples::Fill(&base_);
    }
    Encode(base_, &base_bytes_);
  }
  const char* name() const noexcept override { return name_; }
  bool live() const noexcept override { return live_; }
  void FixBase() noexcept override { fixed_ = true; }

  const char* Classify(const void* data, std::size_t size) const override {
    return Decode(data, size, &scratch_);
  }

  bool Observe(const void* data, std::size_t size) override {
    if (Decode(data, size, &scratch_) != nullptr) return false;
    if (!fixed_) {
      base_ = scratch_;
      const auto* p = static_cast<const std::uint8_t*>(data);
      base_bytes_.assign(p, p + size);
      live_ = true;
    }
    return true;
  }

  void Make(Kind kind, Rng* rng, std::int64_t now_us, Datagram* out) override {
    std::vector<std::uint8_t>& b = out->bytes;
    out->kind = kind;
    switch (kind) {
      case Kind::kRandomBytes:
        b.resize(RandomLength(rng));
        RandomBytes(rng, b.data(), b.size());
        break;
      case Kind::kFingerprintGarbage: {
        b.assign(base_bytes_.begin(), base_bytes_.begin() + 8);
        const std::size_t tail = static_cast<std::size_t>(
            rng->Below(std::min<std::size_t>(2 * base_bytes_.size(), 8192)));
        b.resize(8 + tail);
        RandomBytes(rng, b.data() + 8, tail);
        break;
      }
      case Kind::kTruncated:
        b.assign(base_bytes_.begin(),
                 base_bytes_.begin() + static_cast<long>(rng->Below(base_bytes_.size())));
        break;
      case Kind::kTrailing: {
        b = base_bytes_;
        const std::size_t extra = 1 + static_cast<std::size_t>(rng->Below(64));
        b.resize(b.size() + extra);
        RandomBytes(rng, b.data() + b.size() - extra, extra);
        break;
      }
      case Kind::kBitFlip:
        b = base_bytes_;
        for (std::uint64_t n = 1 + rng->Below(8); n > 0; --n) {
          const std::size_t bit = 64 + static_cast<std::size_t>(rng->Below((b.size() - 8) * 8));
          b[bit / 8] = static_cast<std::uint8_t>(b[bit / 8] ^ (1u << (bit % 8)));
        }
        break;
      case Kind::kExtremeCount:
      case Kind::kNonFinite:
      case Kind::kFieldValue:
      case Kind::kTextValue: {
        T m = base_;
        m.header.utime = now_us;
        // Half of the time among the fields outside arrays, so that the header, counts and
        // scalars are not drowned by the array entries.
        Mutator mut(kind, rng, rng->Below(2) == 0);
        visit::Visit(m, mut);
        if (mut.seen() == 0) {  // the type has no such field
          Make(Kind::kBitFlip, rng, now_us, out);
          return;
        }
        mut.Select(static_cast<long>(rng->Below(static_cast<std::uint64_t>(mut.seen()))));
        visit::Visit(m, mut);
        Encode(m, &b);
        break;
      }
      case Kind::kNegativeStamp:
      case Kind::kStaleStamp:
      case Kind::kAncientStamp:
      case Kind::kFutureStamp:
      case Kind::kReplayedSeq: {
        T m = base_;
        std::int64_t& t = m.header.utime;
        const std::int64_t from = t > 0 ? t : now_us;
        if (kind == Kind::kNegativeStamp) {
          t = -1 - static_cast<std::int64_t>(rng->Below(10'000'000'000'000ULL));
        } else if (kind == Kind::kStaleStamp) {
          const std::int64_t back = bus::limits::kStampBackToleranceUs + 100'000;
          t = from - back -
              static_cast<std::int64_t>(
                  rng->Below(static_cast<std::uint64_t>(bus::limits::kStampLeapUs - back)));
        } else if (kind == Kind::kAncientStamp) {
          t = static_cast<std::int64_t>(rng->Below(1'000'000'000'000ULL));
        } else if (kind == Kind::kFutureStamp) {
          t = rng->Below(16) == 0 ? std::numeric_limits<std::int64_t>::max()
                                  : now_us + kFutureMarginUs +
                                        static_cast<std::int64_t>(rng->Below(1'000'000'000'000ULL));
        } else {
          m.header.seq = std::max<std::int64_t>(
              0, m.header.seq - 1 - static_cast<std::int64_t>(rng->Below(1000)));
          t = now_us - static_cast<std::int64_t>(rng->Below(100'000));
        }
        Encode(m, &b);
        break;
      }
      case Kind::kReplay:
      case Kind::kKindCount:
        out->kind = Kind::kReplay;
        b = base_bytes_;
        break;
    }
    Judge(now_us, out);
  }

 private:
  static void Encode(const T& m, std::vector<std::uint8_t>* out) {
    const int size = m.getEncodedSize();
    out->resize(static_cast<std::size_t>(size));
    m.encode(out->data(), 0, size);
  }

  /// What bus::Subscriber<T>::Receive does before the stamp rule.
  static const char* Decode(const void* data, std::size_t size, T* msg) {
    try {
      *msg = T{};
      const int max = static_cast<int>(size);
      const int used = msg->decode(data, 0, max);
      if (used < 0 || used != max) return bus::kReasonUndecodable;
      return bus::Check(*msg);
    } catch (...) {
      return bus::kReasonException;
    }
  }

  void Judge(std::int64_t now_us, Datagram* out) const {
    out->reason = Decode(out->bytes.data(), out->bytes.size(), &scratch_);
    if (out->reason == nullptr && scratch_.header.utime >= now_us + kFutureMarginUs) {
      out->reason = bus::kReasonStampFuture;
    }
    out->controller_reason = out->reason;
    if constexpr (std::is_same_v<T, dbhg::ubf_hierarchy_t>) {
      if (desc_ == nullptr) desc_ = std::make_unique<core::HierarchyDescription>();
      bus::HierarchyEnvelope envelope;
      core::BuildError error;
      const bus::HierarchyVerdict v = bus::CheckHierarchyInput(out->bytes.data(), out->bytes.size(),
                                                               &envelope, desc_.get(), &error);
      out->controller_reason = v.reason;
      if (v.reason == nullptr && envelope.utime >= now_us + kFutureMarginUs) {
        out->controller_reason = bus::kReasonStampFuture;
      }
    }
    if (out->reason != nullptr && out->controller_reason != nullptr) {
      out->fate = Fate::kRejected;
      return;
    }
    // Passes (for some receiver): sent only when it is a real message with another stamp or
    // sequence number, and every receiver takes it to its stamp rule.
    const Kind k = out->kind;
    const bool real_content = k == Kind::kReplay || k == Kind::kReplayedSeq ||
                              k == Kind::kStaleStamp || k == Kind::kAncientStamp;
    const bool all_pass = out->reason == nullptr && out->controller_reason == nullptr;
    out->fate = real_content && live_ && all_pass ? Fate::kStampRule : Fate::kWithheld;
  }

  const char* name_;
  T base_{};
  std::vector<std::uint8_t> base_bytes_;
  mutable T scratch_{};
  mutable std::unique_ptr<core::HierarchyDescription> desc_;  // UBF_HIERARCHY's controller view
  bool live_ = false;
  bool fixed_ = false;
};

}  // namespace

std::vector<std::unique_ptr<Channel>> AllChannels() {
  std::vector<std::unique_ptr<Channel>> out;
  auto add = [&out](const char* name, auto tag) {
    out.push_back(std::make_unique<TypedChannel<decltype(tag)>>(name));
  };
  add(bus::kChannelOp, dbhg::op_t{});
  add(bus::kChannelDbhgStatus, dbhg::dbhg_status_t{});
  add(bus::kChannelHierarchy, dbhg::ubf_hierarchy_t{});
  add(bus::kChannelUbfStatus, dbhg::ubf_status_t{});
  add(bus::kChannelCmd, dbhg::cmd_t{});
  add(bus::kChannelDeviceCmd, dbhg::device_cmd_t{});
  add(bus::kChannelPower, dbhg::power_t{});
  add(bus::kChannelOdometry, dbhg::odometry_t{});
  add(bus::kChannelSonar, dbhg::sonar_t{});
  add(bus::kChannelLaser, dbhg::laser_t{});
  add(bus::kChannelBlobs, dbhg::blobs_t{});
  add(bus::kChannelGripper, dbhg::gripper_t{});
  add(bus::kChannelBumpers, dbhg::bumpers_t{});
  add(bus::kChannelFrame, dbhg::frame_t{});
  add(bus::kChannelTruth, dbhg::truth_t{});
  add(bus::kChannelAck, dbhg::ack_t{});
  return out;
}

}  // namespace dbhg::flood

#pragma once

// Replay of a recorded run (docs/CONTRACTS.md, "Replay"): the recorded inputs of one process are
// fed, frame by frame, into a fresh instance of it, and every output it would publish is checked
// against the recorded one. OutputCheck does the checking: per channel, the replayed messages
// against the recorded ones in order, byte for byte; at the first difference it names the
// channel, the frame, the first field that differs and both values.

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "dbhg/fields.hpp"
#include "lcmtypes/bus/lcm_log.h"

namespace dbhg::bus {

struct Divergence {
  std::string channel;
  std::int64_t frame = -1;
  std::int64_t index = 0;  ///< which output of the channel (0-based)
  std::string field;       ///< the first field that differs ("" when only the bytes show it)
  std::string recorded;
  std::string replayed;
};

/// The lockstep inputs of a log, ready to replay: the frames in order (each P2AT_FRAME once) and,
/// per frame, the messages the live process acted on at that frame (bus::ActedOnAt), per channel
/// in recorded order.
struct FramedLog {
  struct Frame {
    const LogEvent* frame = nullptr;  ///< the P2AT_FRAME
    std::int64_t number = 0;
    std::map<std::string, std::vector<const LogEvent*>> inputs;
  };
  std::vector<Frame> frames;
  bool lockstep = false;  ///< the frames say lockstep
};
/// Groups `events` by the frame at which `channels` were acted on. Messages identical to the one
/// before them on their channel are kept: the replayed subscribers drop them as the live ones do.
FramedLog FrameInputs(const std::vector<LogEvent>& events,
                      const std::vector<std::string>& channels);

class OutputCheck {
 public:
  /// The recorded outputs of `channels` in `events` of frames `first_frame` to `last_frame`
  /// (lockstep: 1, the roll call left out, to the frame before the log's last, whose outputs
  /// were under way when it ended; real time: every frame). An output identical to the one
  /// before it on its channel (the answer to a republished frame) counts once.
  OutputCheck(const std::vector<LogEvent>& events, const std::vector<std::string>& channels,
              std::int64_t first_frame, std::int64_t last_frame);

  /// Checks one replayed output. Decodes the recorded counterpart into a T to name the field.
  template <class T>
  void Check(const std::string& channel, const T& replayed) {
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(replayed.getEncodedSize()));
    replayed.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    CheckBytes<T>(channel, bytes);
  }

  /// The same for an output already encoded (a hierarchy from the codec); T names the fields.
  template <class T>
  void CheckBytes(const std::string& channel, const std::vector<std::uint8_t>& bytes) {
    RawHeader h;
    if (!ReadHeader(bytes, &h)) return;
    const LogEvent* rec = Next(channel, h.frame);
    if (rec == nullptr) return;
    if (rec->data == bytes) {
      ++reproduced_;
      return;
    }
    T recorded{};
    T replayed{};
    replayed.decode(bytes.data(), 0, static_cast<int>(bytes.size()));
    Divergence d;
    d.channel = channel;
    d.frame = h.frame;
    d.index = static_cast<std::int64_t>(cursor_[channel] - 1);
    if (recorded.decode(rec->data.data(), 0, static_cast<int>(rec->data.size())) < 0) {
      d.field = "(the recorded message does not decode)";
    } else {
      fields::FieldList a;
      fields::FieldList b;
      fields::Fields(recorded, T::getTypeName(), &a);
      fields::Fields(replayed, T::getTypeName(), &b);
      bool only_ignored = true;
      for (std::size_t i = 0; i < a.size() || i < b.size(); ++i) {
        const std::string fa = i < a.size() ? a[i].first : "(none)";
        const std::string fb = i < b.size() ? b[i].first : "(none)";
        const std::string va = i < a.size() ? a[i].second : "(none)";
        const std::string vb = i < b.size() ? b[i].second : "(none)";
        if (fa != fb || va != vb) {
          if (fa == fb && ignored_.count(fa) != 0) continue;
          only_ignored = false;
          d.field = fa == fb ? fa : fa + " / " + fb;
          d.recorded = va;
          d.replayed = vb;
          break;
        }
      }
      if (only_ignored) {
        ++reproduced_;
        return;
      }
    }
    Diverged(std::move(d));
  }

  /// Differences in these fields ("ubf_status_t.tick_us_last") do not count: the wall-clock
  /// figures of a real-time run, which no replay reproduces.
  void Ignore(const std::string& field) { ignored_.insert(field); }
  /// Outputs recorded (up to the last frame) that the replay never produced count as diverged.
  void Finish();
  std::int64_t reproduced() const { return reproduced_; }
  std::int64_t diverged() const { return diverged_; }
  const std::vector<Divergence>& divergences() const { return divergences_; }
  static std::string Describe(const Divergence& d);

 private:
  const LogEvent* Next(const std::string& channel, std::int64_t frame);
  void Diverged(Divergence d);

  std::int64_t first_frame_;
  std::int64_t last_frame_;
  std::map<std::string, std::vector<const LogEvent*>> recorded_;
  std::map<std::string, std::size_t> cursor_;
  std::int64_t reproduced_ = 0;
  std::int64_t diverged_ = 0;
  std::vector<Divergence> divergences_;  // the first few
  std::set<std::string> ignored_;
};

}  // namespace dbhg::bus

#pragma once

// LCM event logs (the lcm-logger format): a writer for what a process sends or receives, and a
// reader for replay and comparison (docs/CONTRACTS.md, "Replay").

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <lcm/lcm.h>

namespace dbhg::bus {

class LcmLogWriter {
 public:
  LcmLogWriter() = default;
  ~LcmLogWriter() { Close(); }
  LcmLogWriter(const LcmLogWriter&) = delete;
  LcmLogWriter& operator=(const LcmLogWriter&) = delete;

  /// @return false when the file cannot be created.
  bool Open(const std::string& path) {
    log_ = lcm_eventlog_create(path.c_str(), "w");
    // A lockstep trial's log is 5-10 MB: written in 1 MiB blocks rather than stdio's 4 KiB, a
    // write(2) every hundred frames instead of every frame (before the first write, as setvbuf
    // requires).
    if (log_ != nullptr) std::setvbuf(log_->f, nullptr, _IOFBF, kBufferBytes);
    return log_ != nullptr;
  }
  void Close() {
    if (log_ != nullptr) lcm_eventlog_destroy(log_);
    log_ = nullptr;
  }
  bool is_open() const { return log_ != nullptr; }

  void WriteRaw(const char* channel, const void* data, std::size_t size, std::int64_t utime) {
    if (log_ == nullptr) return;
    lcm_eventlog_event_t ev{};
    ev.eventnum = events_++;
    ev.timestamp = utime;
    ev.channellen = static_cast<std::int32_t>(std::strlen(channel));
    ev.datalen = static_cast<std::int32_t>(size);
    ev.channel = const_cast<char*>(channel);
    ev.data = const_cast<void*>(data);
    lcm_eventlog_write_event(log_, &ev);
  }

  /// Encodes `msg` and writes it stamped with its own header time.
  template <class T>
  void Write(const char* channel, const T& msg) {
    if (log_ == nullptr) return;
    const int size = msg.getEncodedSize();
    if (size <= 0) return;
    buffer_.resize(static_cast<std::size_t>(size));
    if (msg.encode(buffer_.data(), 0, size) != size) return;
    WriteRaw(channel, buffer_.data(), buffer_.size(), msg.header.utime);
  }

  void Flush() {
    if (log_ != nullptr) std::fflush(log_->f);
  }

 private:
  static constexpr std::size_t kBufferBytes = 1 << 20;
  lcm_eventlog_t* log_ = nullptr;
  std::int64_t events_ = 0;
  std::vector<std::uint8_t> buffer_;
};

/// One event of a log.
struct LogEvent {
  std::int64_t timestamp = 0;  ///< the logger's receive time [us]
  std::string channel;
  std::vector<std::uint8_t> data;
};

/// Every event of the log at `path`; false with `*error` set when it cannot be read.
bool ReadLog(const std::string& path, std::vector<LogEvent>* events, std::string* error);

/// The header every one of the project's top-level types begins with, read from the encoded
/// bytes (after the 8-byte fingerprint). False when the data is too short.
struct RawHeader {
  std::int64_t utime = 0;
  std::int64_t seq = 0;
  std::int64_t frame = 0;
};
bool ReadHeader(const std::vector<std::uint8_t>& data, RawHeader* header);

/// The log's messages as traffic to compare (docs/CONTRACTS.md, "Determinism"): per channel, in
/// order, a message identical to the previous one on its channel (a republication) dropped, as
/// is every P2AT_FRAME after the first of its frame number, and every message of frame 0 (the
/// roll call, which a late participant may not have heard whole). LOCKSTEP_ACK is split into
/// one stream per participant ("LOCKSTEP_ACK/sequencer").
struct Traffic {
  std::vector<std::string> channels;                   ///< sorted
  std::vector<std::vector<const LogEvent*>> messages;  ///< per channel
};
Traffic CanonicalTraffic(const std::vector<LogEvent>& events);

}  // namespace dbhg::bus

#pragma once

// The SICK LMS200's serial telegrams (sources: SICK's LMS200 telegram listing as Player's
// sicklms200 driver and ROS's sicktoolbox implement it). Plain codecs with no I/O.
//
// A telegram is STX (0x02), an address (0x00 to the scanner, 0x80 | its address from it), a
// 16-bit length (little endian) counting the command byte and the data, the command byte, the
// data, and a CRC-16 (little endian) over everything before it, computed with SICK's routine
// (generator 0x8005). Replies from the scanner end their data with a status byte; a single
// ACK byte (0x06) precedes the reply to a request.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dbhg::wire::lms200 {

inline constexpr std::uint8_t kStx = 0x02;
inline constexpr std::uint8_t kAck = 0x06;
inline constexpr std::uint8_t kNak = 0x15;
inline constexpr std::uint8_t kHostAddress = 0x00;
inline constexpr std::uint8_t kReplyAddress = 0x80;
inline constexpr std::size_t kMaxData = 812;  // the longest telegram the LMS200 sends

/// Request (host to scanner) and reply command bytes.
namespace cmd {
inline constexpr std::uint8_t kModeChange = 0x20;       // data: mode [, password]
inline constexpr std::uint8_t kModeChangeReply = 0xA0;  // data: 0x00 done, then status
inline constexpr std::uint8_t kVariant = 0x3B;          // data: width [deg], resolution [0.01 deg]
inline constexpr std::uint8_t kVariantReply = 0xBB;     // data: 1 accepted, width, res, status
inline constexpr std::uint8_t kScanReply = 0xB0;        // data: count word, values, status
inline constexpr std::uint8_t kNotAcknowledged = 0x92;
}  // namespace cmd

/// Operating modes of the mode-change request.
namespace mode {
inline constexpr std::uint8_t kInstallation = 0x00;   // needs the password "SICK_LMS"
inline constexpr std::uint8_t kContinuousAll = 0x24;  // stream every scan
inline constexpr std::uint8_t kStopContinuous = 0x25;
inline constexpr std::uint8_t kBaud38400 = 0x40;
inline constexpr std::uint8_t kBaud19200 = 0x41;
inline constexpr std::uint8_t kBaud9600 = 0x42;
inline constexpr std::uint8_t kBaud500k = 0x48;
}  // namespace mode

/// Range values: the low 13 bits in millimetres (8 m mode); the count word's bits 14-15 give the
/// unit (01: mm).
inline constexpr std::uint16_t kRangeMask = 0x1FFF;
inline constexpr std::uint16_t kCountMask = 0x03FF;
inline constexpr std::uint16_t kUnitMm = 0x4000;

/// SICK's CRC of `n` bytes.
std::uint16_t Crc(const std::uint8_t* data, std::size_t n);

/// One telegram as the reader delivered it.
struct Telegram {
  std::uint8_t address = 0;
  std::uint8_t command = 0;
  std::array<std::uint8_t, kMaxData> data{};  // after the command byte, before the CRC
  std::size_t size = 0;
};

/// Appends the telegram (address, command, data) to `out`. @return false if the data is too long.
bool AppendTelegram(std::uint8_t address, std::uint8_t command, const std::uint8_t* data,
                    std::size_t n, std::vector<std::uint8_t>* out);

/// Host requests.
std::vector<std::uint8_t> EncodeModeChange(std::uint8_t mode);
std::vector<std::uint8_t> EncodeVariant(int width_deg, int resolution_cdeg);

/// A scan reply: ranges in millimetres, clamped to 13 bits; `status` is the trailing byte.
std::vector<std::uint8_t> EncodeScan(const std::uint16_t* ranges_mm, int count,
                                     std::uint8_t status = 0x10);
/// The ranges of a scan reply. @return false when it is not one or its count disagrees with its
/// length.
bool DecodeScan(const Telegram& t, std::vector<std::uint16_t>* ranges_mm);

/// Finds telegrams in a byte stream: skips the single ACK/NAK bytes and noise, checks the length
/// and the CRC, and resynchronizes on the next STX after a bad telegram.
class TelegramReader {
 public:
  struct Counters {
    std::uint64_t telegrams = 0;
    std::uint64_t bad_crc = 0;
    std::uint64_t bad_length = 0;
    std::uint64_t skipped_bytes = 0;
    std::uint64_t acks = 0;  // single ACK bytes seen between telegrams
    std::uint64_t naks = 0;
  };
  /// Accepts telegrams whose address byte is `address` (0x80 for a host reading the scanner,
  /// 0x00 for a scanner reading the host).
  explicit TelegramReader(std::uint8_t address) : address_(address) {}

  void Feed(const std::uint8_t* data, std::size_t n);
  bool Next(Telegram* telegram);
  void Reset() { buffer_.clear(); }
  const Counters& counters() const { return counters_; }

 private:
  std::uint8_t address_;
  std::vector<std::uint8_t> buffer_;
  Counters counters_;
};

}  // namespace dbhg::wire::lms200

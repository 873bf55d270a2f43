#include "sim_ode/wire/lms200.h"

#include <algorithm>

namespace dbhg::wire::lms200 {

std::uint16_t Crc(const std::uint8_t* data, std::size_t n) {
  // SICK's routine: shift the register left (folding the generator in when its top bit falls
  // out), then XOR in the current byte with the previous one above it.
  std::uint16_t crc = 0;
  std::uint8_t previous = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t current = data[i];
    if (crc & 0x8000) {
      crc = static_cast<std::uint16_t>(((crc & 0x7FFF) << 1) ^ 0x8005);
    } else {
      crc = static_cast<std::uint16_t>(crc << 1);
    }
    crc ^= static_cast<std::uint16_t>(current | (previous << 8));
    previous = current;
  }
  return crc;
}

bool AppendTelegram(std::uint8_t address, std::uint8_t command, const std::uint8_t* data,
                    std::size_t n, std::vector<std::uint8_t>* out) {
  if (n > kMaxData) return false;
  const std::size_t begin = out->size();
  const std::size_t length = n + 1;
  out->push_back(kStx);
  out->push_back(address);
  out->push_back(static_cast<std::uint8_t>(length & 0xFF));
  out->push_back(static_cast<std::uint8_t>(length >> 8));
  out->push_back(command);
  out->insert(out->end(), data, data + n);
  const std::uint16_t crc = Crc(out->data() + begin, out->size() - begin);
  out->push_back(static_cast<std::uint8_t>(crc & 0xFF));
  out->push_back(static_cast<std::uint8_t>(crc >> 8));
  return true;
}

std::vector<std::uint8_t> EncodeModeChange(std::uint8_t mode) {
  std::vector<std::uint8_t> data{mode};
  if (mode == mode::kInstallation) {
    for (char c : {'S', 'I', 'C', 'K', '_', 'L', 'M', 'S'})
      data.push_back(static_cast<std::uint8_t>(c));
  }
  std::vector<std::uint8_t> out;
  AppendTelegram(kHostAddress, cmd::kModeChange, data.data(), data.size(), &out);
  return out;
}

std::vector<std::uint8_t> EncodeVariant(int width_deg, int resolution_cdeg) {
  const std::uint8_t data[4] = {static_cast<std::uint8_t>(width_deg & 0xFF),
                                static_cast<std::uint8_t>(width_deg >> 8),
                                static_cast<std::uint8_t>(resolution_cdeg & 0xFF),
                                static_cast<std::uint8_t>(resolution_cdeg >> 8)};
  std::vector<std::uint8_t> out;
  AppendTelegram(kHostAddress, cmd::kVariant, data, sizeof(data), &out);
  return out;
}

std::vector<std::uint8_t> EncodeScan(const std::uint16_t* ranges_mm, int count,
                                     std::uint8_t status) {
  count = std::clamp(count, 0, static_cast<int>(kCountMask));
  std::vector<std::uint8_t> data;
  data.reserve(2 * static_cast<std::size_t>(count) + 3);
  const std::uint16_t word = static_cast<std::uint16_t>(count | kUnitMm);
  data.push_back(static_cast<std::uint8_t>(word & 0xFF));
  data.push_back(static_cast<std::uint8_t>(word >> 8));
  for (int i = 0; i < count; ++i) {
    const std::uint16_t v = std::min<std::uint16_t>(ranges_mm[i], kRangeMask);
    data.push_back(static_cast<std::uint8_t>(v & 0xFF));
    data.push_back(static_cast<std::uint8_t>(v >> 8));
  }
  data.push_back(status);
  std::vector<std::uint8_t> out;
  AppendTelegram(kReplyAddress, cmd::kScanReply, data.data(), data.size(), &out);
  return out;
}

bool DecodeScan(const Telegram& t, std::vector<std::uint16_t>* ranges_mm) {
  if (t.command != cmd::kScanReply || t.size < 3) return false;
  const std::uint16_t word = static_cast<std::uint16_t>(t.data[0] | (t.data[1] << 8));
  const std::size_t count = word & kCountMask;
  if (t.size != 2 + 2 * count + 1) return false;  // values, then the status byte
  ranges_mm->resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint16_t v =
        static_cast<std::uint16_t>(t.data[2 + 2 * i] | (t.data[3 + 2 * i] << 8));
    (*ranges_mm)[i] = static_cast<std::uint16_t>(v & kRangeMask);
  }
  return true;
}

void TelegramReader::Feed(const std::uint8_t* data, std::size_t n) {
  buffer_.insert(buffer_.end(), data, data + n);
}

bool TelegramReader::Next(Telegram* telegram) {
  for (;;) {
    std::size_t start = 0;
    while (start < buffer_.size() &&
           !(buffer_[start] == kStx &&
             (start + 1 == buffer_.size() || buffer_[start + 1] == address_))) {
      if (buffer_[start] == kAck) {
        ++counters_.acks;
      } else if (buffer_[start] == kNak) {
        ++counters_.naks;
      } else {
        ++counters_.skipped_bytes;
      }
      ++start;
    }
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start));
    if (buffer_.size() < 4) return false;
    const std::size_t length = buffer_[2] | (buffer_[3] << 8);
    if (length < 1 || length > kMaxData + 1) {
      ++counters_.bad_length;
      buffer_.erase(buffer_.begin());
      continue;
    }
    const std::size_t total = 4 + length + 2;
    if (buffer_.size() < total) return false;
    const std::uint16_t sent =
        static_cast<std::uint16_t>(buffer_[total - 2] | (buffer_[total - 1] << 8));
    if (Crc(buffer_.data(), total - 2) != sent) {
      ++counters_.bad_crc;
      buffer_.erase(buffer_.begin());
      continue;
    }
    telegram->address = buffer_[1];
    telegram->command = buffer_[4];
    telegram->size = length - 1;
    std::copy(buffer_.begin() + 5, buffer_.begin() + 5 + static_cast<std::ptrdiff_t>(length - 1),
              telegram->data.begin());
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(total));
    ++counters_.telegrams;
    return true;
  }
}

}  // namespace dbhg::wire::lms200

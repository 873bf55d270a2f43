#include "lcmtypes/bus/chunks.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "dbhg/header_t.hpp"
#include "lcmtypes/bus/validate.h"

namespace dbhg::bus {
namespace {

static_assert(kChunkData * static_cast<std::size_t>(kMaxChunks) < 0x7fffffff);

// Big-endian, as LCM.
void Put(std::uint8_t** p, std::uint64_t v, int bytes) noexcept {
  for (int i = bytes - 1; i >= 0; --i) *(*p)++ = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint64_t Get(const std::uint8_t** p, int bytes) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | *(*p)++;
  return v;
}

std::uint64_t Fingerprint() noexcept { return static_cast<std::uint64_t>(ubf_chunk_t::getHash()); }

// The size chunk `index` of a transfer of `total` bytes in `count` chunks has (0: none fits).
std::size_t ExpectedSize(std::size_t total, int count, int index) noexcept {
  const std::size_t each = ChunkSize(total, count);
  const std::size_t before = static_cast<std::size_t>(count - 1) * each;
  if (index + 1 < count) return each;
  return total > before ? total - before : 0;
}

bool Before(std::int64_t id_a, std::int64_t tr_a, std::int64_t id_b, std::int64_t tr_b) noexcept {
  return id_a < id_b || (id_a == id_b && tr_a < tr_b);
}

}  // namespace

std::size_t EncodeChunk(const ChunkView& c, std::uint8_t* out, std::size_t capacity) noexcept {
  if (c.size > 0x7fff || c.count < 0 || c.count > 127 || c.index < 0 || c.index > 127) return 0;
  const std::size_t n = kChunkOverhead + c.size;
  if (n > capacity || (c.size > 0 && c.data == nullptr)) return 0;
  std::uint8_t* p = out;
  Put(&p, Fingerprint(), 8);
  Put(&p, static_cast<std::uint64_t>(c.utime), 8);
  Put(&p, static_cast<std::uint64_t>(c.seq), 8);
  Put(&p, static_cast<std::uint64_t>(c.frame), 8);
  Put(&p, static_cast<std::uint64_t>(c.hierarchy_id), 8);
  Put(&p, static_cast<std::uint64_t>(c.transfer), 8);
  Put(&p, static_cast<std::uint32_t>(c.total_size), 4);
  Put(&p, static_cast<std::uint8_t>(c.count), 1);
  Put(&p, static_cast<std::uint8_t>(c.index), 1);
  Put(&p, static_cast<std::uint16_t>(c.size), 2);
  if (c.size > 0) std::memcpy(p, c.data, c.size);
  return n;
}

bool DecodeChunk(const void* data, std::size_t size, ChunkView* out) noexcept {
  if (size < kChunkOverhead) return false;
  const auto* p = static_cast<const std::uint8_t*>(data);
  if (Get(&p, 8) != Fingerprint()) return false;
  ChunkView c;
  c.utime = static_cast<std::int64_t>(Get(&p, 8));
  c.seq = static_cast<std::int64_t>(Get(&p, 8));
  c.frame = static_cast<std::int64_t>(Get(&p, 8));
  c.hierarchy_id = static_cast<std::int64_t>(Get(&p, 8));
  c.transfer = static_cast<std::int64_t>(Get(&p, 8));
  c.total_size = static_cast<std::int32_t>(static_cast<std::uint32_t>(Get(&p, 4)));
  // The wire's int8 fields, sign-extended on purpose: the reassembler refuses a negative count
  // or index.
  c.count = static_cast<std::int8_t>(Get(&p, 1));
  c.index = static_cast<std::int8_t>(Get(&p, 1));
  const auto data_size = static_cast<std::int16_t>(Get(&p, 2));
  if (data_size < 0 || size != kChunkOverhead + static_cast<std::size_t>(data_size)) return false;
  c.size = static_cast<std::size_t>(data_size);
  c.data = p;
  *out = c;
  return true;
}

ChunkAck ReadChunkAck(const dbhg::ubf_status_t& s) noexcept {
  return ChunkAck{s.chunk_hierarchy_id, s.chunk_transfer,
                  static_cast<std::uint64_t>(s.chunk_missing)};
}

void WriteChunkAck(const ChunkAck& ack, dbhg::ubf_status_t* s) noexcept {
  s->chunk_hierarchy_id = ack.hierarchy_id;
  s->chunk_transfer = ack.transfer;
  s->chunk_missing = static_cast<std::int64_t>(ack.missing);
}

// --- sender ---

ChunkSender::ChunkSender() : bytes_(kMaxChunkedBytes), chunk_(kMaxChunkBytes) {}

bool ChunkSender::Start(std::int64_t hierarchy_id, std::int64_t transfer,
                        const std::uint8_t* datagram, std::size_t size,
                        std::size_t max_chunk) noexcept {
  if (size > bytes_.size() || size == 0 || max_chunk == 0 || max_chunk > kChunkData) return false;
  const std::size_t count = (size + max_chunk - 1) / max_chunk;
  if (count > static_cast<std::size_t>(kMaxChunks)) return false;
  if (datagram != bytes_.data()) std::memcpy(bytes_.data(), datagram, size);
  size_ = size;
  id_ = hierarchy_id;
  transfer_ = transfer;
  count_ = static_cast<int>(count);
  return true;
}

ChunkSender::Route ChunkSender::Prepare(std::int64_t hierarchy_id, std::int64_t transfer,
                                        const std::uint8_t* bytes, std::size_t size,
                                        auth::Signer* signer, std::size_t chunk_above) noexcept {
  const std::size_t trailer = signer != nullptr ? auth::kTrailerBytes : 0;
  const bool whole =
      chunk_above == 0 ? FitsOneDatagram(size + trailer) : size + trailer <= chunk_above;
  if (whole) return Route::kWhole;
  if (size + trailer > bytes_.size()) return Route::kTooLarge;
  // The exact bytes UBF_HIERARCHY would carry: signed for its channel, then split.
  std::memcpy(bytes_.data(), bytes, size);
  if (signer != nullptr) size += signer->Sign(kChannelHierarchy, bytes_.data(), size);
  const std::size_t max_chunk = chunk_above == 0 ? kChunkData : std::min(chunk_above, kChunkData);
  return Start(hierarchy_id, transfer, bytes_.data(), size, max_chunk) ? Route::kChunks
                                                                       : Route::kTooLarge;
}

std::uint64_t ChunkSender::Missing(const ChunkAck& ack) const noexcept {
  if (!active() || ack.hierarchy_id != id_ || ack.transfer != transfer_) return 0;
  return ack.missing & all();
}

std::size_t ChunkSender::Encode(int index, std::int64_t utime, std::int64_t seq,
                                std::int64_t frame) noexcept {
  if (index < 0 || index >= count_) return 0;
  ChunkView c;
  c.utime = utime;
  c.seq = seq;
  c.frame = frame;
  c.hierarchy_id = id_;
  c.transfer = transfer_;
  c.total_size = static_cast<std::int32_t>(size_);
  c.count = count_;
  c.index = index;
  c.data = bytes_.data() + static_cast<std::size_t>(index) * ChunkSize(size_, count_);
  c.size = ExpectedSize(size_, count_, index);
  return EncodeChunk(c, chunk_.data(), chunk_.size());
}

// --- receiver ---

ChunkAssembler::ChunkAssembler(std::size_t capacity) : buffer_(capacity) {}

ChunkAck ChunkAssembler::Ack() const noexcept {
  if (id_ == 0) return {};
  return ChunkAck{id_, transfer_, AllChunks(count_) & ~have_};
}

ChunkAck ChunkAssembler::AckBefore(std::int64_t frame) const noexcept {
  return latest_frame_ < frame ? Ack() : before_latest_;
}

void ChunkAssembler::Snapshot(std::int64_t frame) noexcept {
  if (frame <= latest_frame_) return;
  before_latest_ = Ack();
  latest_frame_ = frame;
}

ChunkAssembler::Outcome ChunkAssembler::Offer(const ChunkView& c, const char** reason) noexcept {
  auto reject = [reason](const char* why) {
    *reason = why;
    return Outcome::kRejected;
  };
  const auto total = static_cast<std::size_t>(c.total_size);
  if (c.count < 1 || c.count > kMaxChunks || c.index < 0 || c.index >= c.count ||
      c.total_size <= 0 || total > buffer_.size() || ChunkSize(total, c.count) > kChunkData ||
      ExpectedSize(total, c.count, c.count - 1) == 0 ||
      c.size != ExpectedSize(total, c.count, c.index)) {
    return reject(kReasonChunkShape);
  }
  if (c.hierarchy_id <= 0) return reject(kReasonChunkId);
  if (done_ && (c.hierarchy_id < done_id_ ||
                (c.hierarchy_id == done_id_ &&
                 !Before(done_id_, done_transfer_, c.hierarchy_id, c.transfer)))) {
    return reject(kReasonChunkDelivered);
  }
  if (id_ == c.hierarchy_id && c.transfer < transfer_) return reject(kReasonChunkOlder);
  const bool same = id_ == c.hierarchy_id && c.transfer == transfer_;
  if (same && (count_ != c.count || size_ != total)) return reject(kReasonChunkTotals);
  const std::size_t offset = static_cast<std::size_t>(c.index) * ChunkSize(total, c.count);
  const std::uint64_t bit = std::uint64_t{1} << c.index;
  if (same && (have_ & bit) != 0) {
    if (std::memcmp(buffer_.data() + offset, c.data, c.size) != 0) {
      return reject(kReasonChunkTotals);
    }
    return Outcome::kDuplicate;
  }
  Snapshot(c.frame);
  if (!same) {
    // A newer transfer of this id, or another id (the sender moved on, or restarted): it
    // replaces what was being assembled. An older transfer of this id was dropped above.
    if (id_ != 0) ++abandoned_;
    id_ = c.hierarchy_id;
    transfer_ = c.transfer;
    count_ = c.count;
    size_ = total;
    have_ = 0;
  }
  std::memcpy(buffer_.data() + offset, c.data, c.size);
  have_ |= bit;
  if (have_ != AllChunks(count_)) return Outcome::kTaken;
  id_ = 0;
  have_ = 0;
  count_ = 0;
  ++completed_;
  return Outcome::kComplete;
}

void ChunkAssembler::MarkDelivered(std::int64_t hierarchy_id, std::int64_t transfer) noexcept {
  done_ = true;
  done_id_ = hierarchy_id;
  done_transfer_ = transfer;
}

// --- subscriber ---

ChunkSubscriber::ChunkSubscriber(Bus* bus, const char* channel, OnComplete on_complete,
                                 std::size_t capacity)
    : bus_(bus), on_complete_(std::move(on_complete)), assembler_(capacity), rejects_(channel) {
  subscription_ = bus->Subscribe(channel, &ChunkSubscriber::Dispatch, this);
  if (subscription_ == nullptr) {
    throw std::runtime_error(std::string("cannot subscribe to ") + channel);
  }
  lcm_subscription_set_queue_capacity(subscription_, kQueueCapacity);
}

ChunkSubscriber::~ChunkSubscriber() { bus_->Unsubscribe(subscription_); }

void ChunkSubscriber::Dispatch(const lcm_recv_buf_t* rbuf, const char* /*channel*/, void* self) {
  static_cast<ChunkSubscriber*>(self)->Receive(rbuf->data, rbuf->data_size);
}

void ChunkSubscriber::Receive(const void* data, std::size_t size) noexcept {
  ++counters_.received;
  try {
    ChunkView c;
    if (!DecodeChunk(data, size, &c)) {
      ++counters_.undecodable;
      rejects_.Count(kReasonUndecodable, clocks_.monotonic_us());
      return;
    }
    dbhg::header_t h{};
    h.utime = c.utime;
    h.seq = c.seq;
    h.frame = c.frame;
    const char* reason = Check(h);
    ChunkAssembler::Outcome outcome = ChunkAssembler::Outcome::kRejected;
    if (reason == nullptr) outcome = assembler_.Offer(c, &reason);
    switch (outcome) {
      case ChunkAssembler::Outcome::kRejected:
        ++counters_.rejected;
        rejects_.Count(reason, clocks_.monotonic_us());
        return;
      case ChunkAssembler::Outcome::kDuplicate:
        ++counters_.repeats;
        return;
      case ChunkAssembler::Outcome::kTaken:
        ++counters_.accepted;
        return;
      case ChunkAssembler::Outcome::kComplete:
        ++counters_.accepted;
        // Delivered only when the receive path took it (its authentication): a forged transfer
        // of a large id must not make the genuine ones look delivered.
        if (on_complete_ && on_complete_(assembler_.data(), assembler_.size())) {
          assembler_.MarkDelivered(c.hierarchy_id, c.transfer);
        }
        return;
    }
  } catch (...) {
    ++counters_.errors;
    rejects_.Count(kReasonException, clocks_.monotonic_us());
  }
}

}  // namespace dbhg::bus

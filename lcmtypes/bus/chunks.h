#pragma once

// Chunked, acknowledged delivery of a UBF_HIERARCHY datagram larger than one fragment
// (docs/CONTRACTS.md, "Chunked hierarchies"; docs/LINKS.md). A hierarchy that fits one datagram
// at a 1,500-byte MTU goes out on UBF_HIERARCHY as before. A larger one is split, as the exact
// bytes it would have been published as (the trailer of auth.h included), into UBF_CHUNK
// datagrams (ubf_chunk_t) of at most one fragment each; the controller reassembles them in memory
// fixed at start-up and hands the whole datagram to HierarchySubscriber::Deliver, so every check
// of UBF_HIERARCHY applies as before. UBF_STATUS acknowledges: the transfer being assembled and a
// mask of the chunks still missing; the sequencer's resend sends only those (every chunk, of a
// fresh encoding, when the status shows nothing of the transfer).
//
// The codec of ubf_chunk_t is written by hand (the same bytes as lcm-gen's encoder, checked by
// the tests) so that decoding points into the received datagram and never allocates.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

#include "dbhg/ubf_chunk_t.hpp"
#include "dbhg/ubf_status_t.hpp"
#include "lcmtypes/bus/auth.h"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/datagram.h"
#include "lcmtypes/bus/hierarchy_codec.h"

namespace dbhg::bus {

/// Bytes of every chunk but the last, and the most chunks of one transfer.
inline constexpr std::size_t kChunkData = static_cast<std::size_t>(dbhg::ubf_chunk_t::MAX_DATA);
inline constexpr int kMaxChunks = dbhg::ubf_chunk_t::MAX_CHUNKS;
/// ubf_chunk_t's encoding without its data: fingerprint, header, id, transfer, total_size,
/// chunk_count, chunk_index, data_size.
inline constexpr std::size_t kChunkOverhead = 8 + 3 * 8 + 8 + 8 + 4 + 1 + 1 + 2;
inline constexpr std::size_t kMaxChunkBytes = kChunkOverhead + kChunkData;
namespace internal {
inline constexpr char kLongestChannel[] = "ROBO/LONGSHORTN";
static_assert(sizeof(kLongestChannel) - 1 == kMaxChannelName);
}  // namespace internal
static_assert(kMaxChunkBytes <= OneFragmentPayload(internal::kLongestChannel),
              "a full chunk must be one fragment on any channel name the bus allows");
static_assert(kMaxChunks <= 64, "the acknowledgement is a 64-bit mask");
/// The largest datagram that is chunked: the largest UBF_HIERARCHY with its trailer.
inline constexpr std::size_t kMaxChunkedBytes = kMaxHierarchyBytes + auth::kTrailerBytes;
static_assert((kMaxChunkedBytes + kChunkData - 1) / kChunkData <= kMaxChunks,
              "the largest hierarchy must fit kMaxChunks chunks");

/// Chunks a datagram of `size` bytes takes at kChunkData bytes a chunk.
constexpr int ChunkCount(std::size_t size) {
  return static_cast<int>((size + kChunkData - 1) / kChunkData);
}
/// The bytes of every chunk but the last of a transfer of `total` bytes in `count` chunks: chunk
/// i holds bytes [i * ChunkSize, ...) of the datagram. At most kChunkData.
constexpr std::size_t ChunkSize(std::size_t total, int count) {
  return count <= 0
             ? 0
             : (total + static_cast<std::size_t>(count) - 1) / static_cast<std::size_t>(count);
}
/// Bit i set for each of `count` chunks.
constexpr std::uint64_t AllChunks(int count) {
  return count >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << count) - 1;
}
/// Whether a UBF_HIERARCHY datagram of `size` bytes (trailer included) goes out whole: one
/// fragment on this process's hierarchy channel.
inline bool FitsOneDatagram(std::size_t size) {
  return size <= OneFragmentPayload(kChannelHierarchy.name());
}

/// One chunk; `data` points into the datagram it was decoded from (or the sender's copy).
struct ChunkView {
  std::int64_t utime = 0;
  std::int64_t seq = 0;
  std::int64_t frame = 0;
  std::int64_t hierarchy_id = 0;
  std::int64_t transfer = 0;
  std::int32_t total_size = 0;
  int count = 0;
  int index = 0;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

/// Writes `c` as ubf_chunk_t into `out`. @return the bytes written, 0 when they do not fit
/// `capacity` or a field is outside its wire type. Allocation free.
std::size_t EncodeChunk(const ChunkView& c, std::uint8_t* out, std::size_t capacity) noexcept;
/// Reads one ubf_chunk_t datagram. @return false when it is not one (fingerprint, truncated,
/// a negative data_size, trailing bytes). Allocation free.
bool DecodeChunk(const void* data, std::size_t size, ChunkView* out) noexcept;

/// What UBF_STATUS acknowledges of the transfer being assembled.
struct ChunkAck {
  std::int64_t hierarchy_id = 0;  ///< 0: nothing being assembled
  std::int64_t transfer = 0;
  std::uint64_t missing = 0;  ///< bit i: chunk i not received yet
  bool operator==(const ChunkAck& o) const {
    return hierarchy_id == o.hierarchy_id && transfer == o.transfer && missing == o.missing;
  }
};
ChunkAck ReadChunkAck(const dbhg::ubf_status_t& status) noexcept;
void WriteChunkAck(const ChunkAck& ack, dbhg::ubf_status_t* status) noexcept;

/// The sender's side: keeps the bytes of the transfer under way, so a resend sends the same bytes
/// (same encoding, same trailer) of the chunks still missing. Buffers allocated at construction.
class ChunkSender {
 public:
  ChunkSender();
  /// A new transfer of `datagram[0, size)`, in chunks of at most `max_chunk` bytes (at most
  /// kChunkData). @return false when it is too large for kMaxChunks chunks or the memory.
  bool Start(std::int64_t hierarchy_id, std::int64_t transfer, const std::uint8_t* datagram,
             std::size_t size, std::size_t max_chunk = kChunkData) noexcept;
  enum class Route : std::uint8_t { kWhole, kChunks, kTooLarge };
  /// A fresh encoding of hierarchy `hierarchy_id` (`bytes[0, size)`: its LCM bytes, `transfer`:
  /// their header.seq). kWhole: it fits one fragment with the trailer `signer` (nullptr: none)
  /// adds, and goes out on UBF_HIERARCHY as it is. kChunks: a copy, signed, becomes the transfer
  /// under way; send all(). kTooLarge: beyond kMaxChunkedBytes. `chunk_above` > 0 (a test's knob,
  /// `dbhg_sequencer --chunk-above`): chunk every datagram above that many bytes, in chunks of at
  /// most that many.
  Route Prepare(std::int64_t hierarchy_id, std::int64_t transfer, const std::uint8_t* bytes,
                std::size_t size, auth::Signer* signer, std::size_t chunk_above = 0) noexcept;
  /// The chunks of this transfer that `ack` reports missing; 0 when it reports nothing of it
  /// (another id or transfer, or nothing at all): then the caller starts a fresh transfer.
  std::uint64_t Missing(const ChunkAck& ack) const noexcept;
  /// Encodes chunk `index` stamped (utime, seq, frame). @return its bytes (chunk()), or 0.
  std::size_t Encode(int index, std::int64_t utime, std::int64_t seq, std::int64_t frame) noexcept;
  const std::uint8_t* chunk() const noexcept { return chunk_.data(); }

  bool active() const noexcept { return count_ > 0; }
  std::int64_t hierarchy_id() const noexcept { return id_; }
  std::int64_t transfer() const noexcept { return transfer_; }
  int count() const noexcept { return count_; }
  std::uint64_t all() const noexcept { return AllChunks(count_); }

 private:
  std::vector<std::uint8_t> bytes_;
  std::vector<std::uint8_t> chunk_;
  std::size_t size_ = 0;
  std::int64_t id_ = 0;
  std::int64_t transfer_ = 0;
  int count_ = 0;
};

/// The receiver's side: one transfer at a time, in a buffer of `capacity` bytes allocated at
/// construction. A transfer is (hierarchy_id, transfer). A chunk of another id, or of a newer
/// transfer of the id, replaces the transfer being assembled (the sender moved on or restarted);
/// one of an older transfer of the id, of the transfer delivered last or of an id below it is
/// dropped.
class ChunkAssembler {
 public:
  enum class Outcome : std::uint8_t {
    kTaken,      ///< stored; the transfer is not complete yet
    kComplete,   ///< the transfer is complete: data(), size() until the next Offer()
    kDuplicate,  ///< a chunk already held, byte for byte: nothing changes
    kRejected,   ///< dropped; `*reason` (a static string) says why
  };
  explicit ChunkAssembler(std::size_t capacity = kMaxChunkedBytes);

  Outcome Offer(const ChunkView& c, const char** reason) noexcept;
  const std::uint8_t* data() const noexcept { return buffer_.data(); }
  std::size_t size() const noexcept { return size_; }

  /// The transfer being assembled now.
  ChunkAck Ack() const noexcept;
  /// Lockstep: the assembly as it stood before the first chunk sent at frame `frame` or later,
  /// which may or may not have arrived when the frame is answered (a deterministic status).
  ChunkAck AckBefore(std::int64_t frame) const noexcept;
  /// Chunks of this transfer and of every older id are dropped from now on.
  void MarkDelivered(std::int64_t hierarchy_id, std::int64_t transfer) noexcept;
  /// Transfers replaced by a newer one before they were complete.
  std::uint64_t abandoned() const noexcept { return abandoned_; }
  std::uint64_t completed() const noexcept { return completed_; }

 private:
  void Snapshot(std::int64_t frame) noexcept;

  std::vector<std::uint8_t> buffer_;
  std::size_t size_ = 0;
  std::int64_t id_ = 0;  ///< 0: nothing being assembled
  std::int64_t transfer_ = 0;
  int count_ = 0;
  std::uint64_t have_ = 0;
  std::int64_t done_id_ = 0;  ///< the transfer delivered last
  std::int64_t done_transfer_ = 0;
  bool done_ = false;
  std::int64_t latest_frame_ = -1;  ///< the latest frame a chunk was sent at
  ChunkAck before_latest_;          ///< Ack() before the first chunk of latest_frame_
  std::uint64_t abandoned_ = 0;
  std::uint64_t completed_ = 0;
};

/// Reasons a chunk is dropped (counted per reason like every input reject).
inline constexpr char kReasonChunkShape[] =
    "ubf_chunk_t: chunk_count, chunk_index, total_size or data_size out of range";
inline constexpr char kReasonChunkId[] = "ubf_chunk_t.hierarchy_id <= 0";
inline constexpr char kReasonChunkTotals[] =
    "ubf_chunk_t: totals or bytes differ from the transfer being assembled";
inline constexpr char kReasonChunkDelivered[] = "ubf_chunk_t: of a transfer already delivered";
inline constexpr char kReasonChunkOlder[] = "ubf_chunk_t: older than the transfer being assembled";

/// Subscribes to UBF_CHUNK: decodes, checks and assembles each chunk (ChunkAssembler) and hands a
/// complete datagram to `on_complete` (the controller: HierarchySubscriber::Deliver). Counts and
/// logs every drop per reason. Receiving never allocates.
class ChunkSubscriber {
 public:
  /// Returns whether the receive path took the datagram (passed its authentication): only then
  /// is the transfer delivered, and later chunks of it dropped as such.
  using OnComplete = std::function<bool(const std::uint8_t* data, std::size_t size)>;
  /// `channel` must outlive the subscriber (the constants of channels.h).
  ChunkSubscriber(Bus* bus, const char* channel, OnComplete on_complete,
                  std::size_t capacity = kMaxChunkedBytes);
  ~ChunkSubscriber();
  ChunkSubscriber(const ChunkSubscriber&) = delete;
  ChunkSubscriber& operator=(const ChunkSubscriber&) = delete;

  /// Decodes and assembles one datagram. Public for tests and replays.
  void Receive(const void* data, std::size_t size) noexcept;
  const SubscriberCounters& counters() const { return counters_; }
  const RejectTable& rejects() const { return rejects_; }
  const ChunkAssembler& assembler() const { return assembler_; }
  void SetClocks(InputClocks clocks) noexcept { clocks_ = clocks; }

 private:
  static void Dispatch(const lcm_recv_buf_t* rbuf, const char* channel, void* self);

  Bus* bus_;
  OnComplete on_complete_;
  ChunkAssembler assembler_;
  lcm_subscription_t* subscription_ = nullptr;
  SubscriberCounters counters_;
  RejectTable rejects_;
  InputClocks clocks_ = SystemInputClocks();
};

}  // namespace dbhg::bus

// Chunked delivery of a UBF_HIERARCHY datagram larger than one fragment (lcmtypes/bus/chunks.h):
// the hand-written ubf_chunk_t codec against lcm-gen's, split and reassembly in every order,
// with duplicates, loss and the resend of what the acknowledgement names missing, another id in
// between, and the chunks that must be dropped; the sender's route and signing.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "dbhg/ubf_chunk_t.hpp"
#include "lcmtypes/bus/auth.h"
#include "lcmtypes/bus/chunks.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "test/lcmtypes/samples.h"

namespace {

namespace bus = dbhg::bus;
namespace auth = dbhg::bus::auth;
using Outcome = bus::ChunkAssembler::Outcome;

std::vector<std::uint8_t> Pattern(std::size_t size, unsigned seed) {
  std::vector<std::uint8_t> v(size);
  std::mt19937 rng(seed);
  for (auto& b : v) b = static_cast<std::uint8_t>(rng());
  return v;
}

// The chunks of `datagram` as the sender encodes them, decoded again (views into `wire`).
struct Split {
  std::vector<std::vector<std::uint8_t>> wire;
  std::vector<bus::ChunkView> chunks;
};

Split SplitOf(const std::vector<std::uint8_t>& datagram, std::int64_t id, std::int64_t transfer,
              std::int64_t frame = 0) {
  bus::ChunkSender sender;
  REQUIRE(sender.Start(id, transfer, datagram.data(), datagram.size()));
  Split s;
  for (int i = 0; i < sender.count(); ++i) {
    const std::size_t n = sender.Encode(i, 1'000'000 + i, i, frame);
    REQUIRE(n > 0);
    REQUIRE(n <= bus::kMaxChunkBytes);
    s.wire.emplace_back(sender.chunk(), sender.chunk() + n);
  }
  for (const auto& w : s.wire) {
    bus::ChunkView c;
    REQUIRE(bus::DecodeChunk(w.data(), w.size(), &c));
    s.chunks.push_back(c);
  }
  return s;
}

// Offers `order`'s chunks; @return the outcome of the last.
Outcome OfferAll(bus::ChunkAssembler* a, const Split& s, const std::vector<int>& order) {
  Outcome last = Outcome::kRejected;
  for (int i : order) {
    const char* reason = nullptr;
    last = a->Offer(s.chunks[static_cast<std::size_t>(i)], &reason);
    INFO("chunk " << i << ": " << (reason != nullptr ? reason : ""));
    REQUIRE(last != Outcome::kRejected);
  }
  return last;
}

bool Holds(const bus::ChunkAssembler& a, const std::vector<std::uint8_t>& datagram) {
  return a.size() == datagram.size() && std::equal(datagram.begin(), datagram.end(), a.data());
}

}  // namespace

TEST_CASE("chunks: the hand-written ubf_chunk_t codec writes and reads lcm-gen's bytes",
          "[lcmtypes][chunks]") {
  dbhg::ubf_chunk_t m;
  dbhg::samples::Fill(&m);
  std::vector<std::uint8_t> lcm(static_cast<std::size_t>(m.getEncodedSize()));
  REQUIRE(m.encode(lcm.data(), 0, static_cast<int>(lcm.size())) == static_cast<int>(lcm.size()));
  CHECK(lcm.size() == bus::kChunkOverhead + m.data.size());

  bus::ChunkView c;
  REQUIRE(bus::DecodeChunk(lcm.data(), lcm.size(), &c));
  CHECK(c.utime == m.header.utime);
  CHECK(c.seq == m.header.seq);
  CHECK(c.frame == m.header.frame);
  CHECK(c.hierarchy_id == m.hierarchy_id);
  CHECK(c.transfer == m.transfer);
  CHECK(c.total_size == m.total_size);
  CHECK(c.count == m.chunk_count);
  CHECK(c.index == m.chunk_index);
  REQUIRE(c.size == m.data.size());
  CHECK(std::equal(m.data.begin(), m.data.end(), c.data));

  std::vector<std::uint8_t> ours(bus::kMaxChunkBytes);
  const std::size_t n = bus::EncodeChunk(c, ours.data(), ours.size());
  ours.resize(n);
  CHECK(ours == lcm);
  CHECK(bus::EncodeChunk(c, ours.data(), n - 1) == 0);  // does not fit

  // Truncated, padded, or another type: not a chunk.
  CHECK_FALSE(bus::DecodeChunk(lcm.data(), lcm.size() - 1, &c));
  std::vector<std::uint8_t> padded = lcm;
  padded.push_back(0);
  CHECK_FALSE(bus::DecodeChunk(padded.data(), padded.size(), &c));
  std::vector<std::uint8_t> foreign = lcm;
  foreign[0] ^= 1;
  CHECK_FALSE(bus::DecodeChunk(foreign.data(), foreign.size(), &c));
  CHECK_FALSE(bus::DecodeChunk(lcm.data(), bus::kChunkOverhead - 1, &c));
}

TEST_CASE("chunks: the bound, the largest hierarchy in 46 chunks of one fragment each",
          "[lcmtypes][chunks][link]") {
  const auto full = dbhg::samples::HierarchyBytes();
  REQUIRE(full.size() == bus::kMaxHierarchyBytes);
  CHECK(bus::ChunkCount(full.size() + auth::kTrailerBytes) == 46);
  CHECK(bus::ChunkCount(bus::kMaxChunkedBytes) <= bus::kMaxChunks);
  // Every chunk is one fragment on the longest channel name a robot's namespace makes.
  CHECK(bus::Fragments(bus::kMaxChunkBytes, "ROBO/LONGSHORTN") == 1);
  CHECK(bus::Fragments(bus::kMaxChunkBytes, "UBF_CHUNK") == 1);
  const Split s = SplitOf(full, 9, 1);
  REQUIRE(s.chunks.size() == 46);
  for (const auto& w : s.wire) CHECK(bus::Fragments(w.size(), "UBF_CHUNK") == 1);
}

TEST_CASE("chunks: reassembly in every order gives the datagram back", "[lcmtypes][chunks]") {
  SECTION("all 24 orders of 4 chunks") {
    const auto datagram = Pattern(3 * bus::kChunkData + 17, 1);
    const Split s = SplitOf(datagram, 5, 2);
    REQUIRE(s.chunks.size() == 4);
    std::vector<int> order{0, 1, 2, 3};
    int orders = 0;
    do {
      bus::ChunkAssembler a;
      CHECK(OfferAll(&a, s, order) == Outcome::kComplete);
      CHECK(Holds(a, datagram));
      CHECK(a.Ack() == bus::ChunkAck{});  // cleared once complete
      ++orders;
    } while (std::next_permutation(order.begin(), order.end()));
    CHECK(orders == 24);
  }
  SECTION("the largest hierarchy, 200 random orders") {
    const auto datagram = dbhg::samples::HierarchyBytes();
    const Split s = SplitOf(datagram, 1'700'000'000'007LL, 7);
    std::vector<int> order(s.chunks.size());
    std::iota(order.begin(), order.end(), 0);
    std::mt19937 rng(42);
    for (int trial = 0; trial < 200; ++trial) {
      std::shuffle(order.begin(), order.end(), rng);
      bus::ChunkAssembler a;
      REQUIRE(OfferAll(&a, s, order) == Outcome::kComplete);
      REQUIRE(Holds(a, datagram));
    }
  }
  SECTION("a datagram one byte over one chunk: two chunks of half of it each") {
    const auto datagram = Pattern(bus::kChunkData + 1, 2);
    const Split s = SplitOf(datagram, 5, 2);
    REQUIRE(s.chunks.size() == 2);
    CHECK(s.chunks[0].size == bus::kChunkData / 2 + 1);
    CHECK(s.chunks[1].size == bus::kChunkData / 2);
    bus::ChunkAssembler a;
    CHECK(OfferAll(&a, s, {1, 0}) == Outcome::kComplete);
    CHECK(Holds(a, datagram));
  }
}

TEST_CASE("chunks: duplicates change nothing; loss is acknowledged and the missing resent",
          "[lcmtypes][chunks]") {
  const auto datagram = dbhg::samples::HierarchyBytes();
  const Split s = SplitOf(datagram, 77, 3);
  const int count = static_cast<int>(s.chunks.size());
  const char* reason = nullptr;

  SECTION("every chunk twice") {
    bus::ChunkAssembler a;
    for (int i = 0; i + 1 < count; ++i) {
      CHECK(a.Offer(s.chunks[static_cast<std::size_t>(i)], &reason) == Outcome::kTaken);
      CHECK(a.Offer(s.chunks[static_cast<std::size_t>(i)], &reason) == Outcome::kDuplicate);
    }
    CHECK(a.Ack().missing == (std::uint64_t{1} << (count - 1)));
    CHECK(a.Offer(s.chunks.back(), &reason) == Outcome::kComplete);
    CHECK(Holds(a, datagram));
    // After delivery, a late copy is of a transfer already delivered.
    a.MarkDelivered(77, 3);
    CHECK(a.Offer(s.chunks[0], &reason) == Outcome::kRejected);
    CHECK(std::string(reason) == bus::kReasonChunkDelivered);
  }
  SECTION("10 % loss: resend what the acknowledgement names until complete") {
    std::mt19937 rng(7);
    std::bernoulli_distribution lost(0.10);
    bus::ChunkSender sender;
    REQUIRE(sender.Start(77, 3, datagram.data(), datagram.size()));
    bus::ChunkAssembler a;
    std::uint64_t send = sender.all();
    int rounds = 0;
    int sent = 0;
    Outcome last = Outcome::kTaken;
    while (last != Outcome::kComplete && rounds < 20) {
      ++rounds;
      for (int i = 0; i < sender.count(); ++i) {
        if (((send >> i) & 1U) == 0) continue;
        ++sent;
        const std::size_t n = sender.Encode(i, 5, i, 0);
        if (lost(rng)) continue;
        bus::ChunkView c;
        REQUIRE(bus::DecodeChunk(sender.chunk(), n, &c));
        last = a.Offer(c, &reason);
        REQUIRE(last != Outcome::kRejected);
      }
      if (last == Outcome::kComplete) break;
      const bus::ChunkAck ack = a.Ack();
      CHECK(ack.hierarchy_id == 77);
      CHECK(ack.transfer == 3);
      send = sender.Missing(ack);
      REQUIRE(send != 0);
      CHECK((send & ~sender.all()) == 0);
    }
    CHECK(last == Outcome::kComplete);
    CHECK(Holds(a, datagram));
    CHECK(rounds > 1);        // something was lost at this seed
    CHECK(sent < 2 * count);  // and only the missing went again
  }
  SECTION("the sender resends nothing of an acknowledgement of another transfer") {
    bus::ChunkSender sender;
    REQUIRE(sender.Start(77, 3, datagram.data(), datagram.size()));
    CHECK(sender.Missing(bus::ChunkAck{77, 3, 0x6}) == 0x6);
    CHECK(sender.Missing(bus::ChunkAck{77, 2, 0x6}) == 0);  // an older transfer
    CHECK(sender.Missing(bus::ChunkAck{78, 3, 0x6}) == 0);  // another id
    CHECK(sender.Missing(bus::ChunkAck{}) == 0);            // nothing being assembled
  }
}

TEST_CASE("chunks: another id or a newer transfer in between replaces; older ones are dropped",
          "[lcmtypes][chunks]") {
  const auto da = Pattern(3 * bus::kChunkData, 3);
  const auto db = Pattern(2 * bus::kChunkData + 5, 4);
  const Split a1 = SplitOf(da, 10, 1);
  const Split a2 = SplitOf(da, 10, 2);
  const Split b = SplitOf(db, 11, 3);
  const char* reason = nullptr;
  bus::ChunkAssembler a;

  REQUIRE(a.Offer(a1.chunks[0], &reason) == Outcome::kTaken);
  REQUIRE(a.Offer(a1.chunks[1], &reason) == Outcome::kTaken);
  CHECK(a.Ack() == bus::ChunkAck{10, 1, 0x4});
  // A newer transfer of the same id replaces it; the old transfer's chunks are dropped after.
  REQUIRE(a.Offer(a2.chunks[2], &reason) == Outcome::kTaken);
  CHECK(a.Ack() == bus::ChunkAck{10, 2, 0x3});
  CHECK(a.abandoned() == 1);
  CHECK(a.Offer(a1.chunks[0], &reason) == Outcome::kRejected);
  CHECK(std::string(reason) == bus::kReasonChunkOlder);
  // Another id replaces it too (the sender moved on).
  REQUIRE(a.Offer(b.chunks[1], &reason) == Outcome::kTaken);
  CHECK(a.Ack() == bus::ChunkAck{11, 3, 0x5});
  REQUIRE(a.Offer(b.chunks[0], &reason) == Outcome::kTaken);
  REQUIRE(a.Offer(b.chunks[2], &reason) == Outcome::kComplete);
  CHECK(Holds(a, db));
  a.MarkDelivered(11, 3);
  // Chunks of an id below the one delivered are stale.
  CHECK(a.Offer(a2.chunks[0], &reason) == Outcome::kRejected);
  CHECK(std::string(reason) == bus::kReasonChunkDelivered);
  CHECK(a.Ack() == bus::ChunkAck{});
  CHECK(a.completed() == 1);
}

TEST_CASE("chunks: chunks that cannot be are dropped with their reason", "[lcmtypes][chunks]") {
  const auto datagram = Pattern(3 * bus::kChunkData + 100, 5);
  const Split s = SplitOf(datagram, 20, 1);
  const char* reason = nullptr;
  bus::ChunkAssembler a;
  auto rejected = [&](bus::ChunkView c, const char* why) {
    reason = nullptr;
    const bool dropped = a.Offer(c, &reason) == Outcome::kRejected;
    return dropped && reason != nullptr && std::string(reason) == why;
  };
  bus::ChunkView c = s.chunks[1];
  c.index = 4;  // out of range
  CHECK(rejected(c, bus::kReasonChunkShape));
  c = s.chunks[1];
  c.index = -1;
  CHECK(rejected(c, bus::kReasonChunkShape));
  c = s.chunks[1];
  c.count = 1;
  CHECK(rejected(c, bus::kReasonChunkShape));
  c.count = 65;
  CHECK(rejected(c, bus::kReasonChunkShape));
  c = s.chunks[1];
  c.total_size += static_cast<std::int32_t>(bus::kChunkData);  // five chunks' worth, count 4
  CHECK(rejected(c, bus::kReasonChunkShape));
  c = s.chunks[3];
  c.size -= 1;  // the last chunk one byte short
  CHECK(rejected(c, bus::kReasonChunkShape));
  c = s.chunks[1];
  c.total_size = static_cast<std::int32_t>(bus::kMaxChunkedBytes + 1);  // beyond the memory
  CHECK(rejected(c, bus::kReasonChunkShape));
  c = s.chunks[1];
  c.hierarchy_id = 0;
  CHECK(rejected(c, bus::kReasonChunkId));
  CHECK(a.Ack() == bus::ChunkAck{});  // none of them started anything

  REQUIRE(a.Offer(s.chunks[0], &reason) == Outcome::kTaken);
  // Same transfer, other totals (one byte less: the same chunk size, a shorter last chunk).
  c = s.chunks[1];
  c.total_size -= 1;
  CHECK(rejected(c, bus::kReasonChunkTotals));
  // A copy of a chunk held, with other bytes.
  std::vector<std::uint8_t> altered(s.chunks[0].data, s.chunks[0].data + s.chunks[0].size);
  altered[10] ^= 0xff;
  c = s.chunks[0];
  c.data = altered.data();
  CHECK(rejected(c, bus::kReasonChunkTotals));
  CHECK(a.Ack() == bus::ChunkAck{20, 1, 0xe});  // still assembling, chunk 0 intact
  REQUIRE(OfferAll(&a, s, {1, 2, 3}) == Outcome::kComplete);
  CHECK(Holds(a, datagram));
}

TEST_CASE("chunks: in lockstep the acknowledgement is as of the chunks sent before the frame",
          "[lcmtypes][chunks][lockstep]") {
  const auto datagram = Pattern(3 * bus::kChunkData, 6);
  const Split at5 = SplitOf(datagram, 30, 1, 5);
  const Split at7 = SplitOf(datagram, 31, 2, 7);
  const char* reason = nullptr;
  bus::ChunkAssembler a;
  REQUIRE(a.Offer(at5.chunks[0], &reason) == Outcome::kTaken);
  // Answering frame 5 (the chunks sent while acting on 5 may or may not be here): nothing.
  CHECK(a.AckBefore(5) == bus::ChunkAck{});
  CHECK(a.AckBefore(6) == bus::ChunkAck{30, 1, 0x6});
  REQUIRE(a.Offer(at7.chunks[2], &reason) == Outcome::kTaken);
  // Answering 7: as before frame 7's chunk, whether it arrived first or not.
  CHECK(a.AckBefore(7) == bus::ChunkAck{30, 1, 0x6});
  CHECK(a.AckBefore(8) == bus::ChunkAck{31, 2, 0x3});
}

TEST_CASE("chunks: the sender sends a small hierarchy whole, a large one signed and in chunks",
          "[lcmtypes][chunks][auth]") {
  auth::KeyRing ring;
  ring.keys.push_back(auth::Key{7, {}});
  for (std::size_t i = 0; i < auth::kSecretBytes; ++i) ring.keys[0].secret[i] = 0x5a;
  auth::Signer signer(ring.keys[0], auth::CounterMode::kSequence);
  std::string error;
  auto verifier = auth::Verifier::Create(ring, "", &error);
  REQUIRE(verifier != nullptr);

  bus::ChunkSender sender;
  std::vector<std::uint8_t> small(bus::OneFragmentPayload("UBF_HIERARCHY") - auth::kTrailerBytes);
  CHECK(sender.Prepare(1, 1, small.data(), small.size(), &signer) ==
        bus::ChunkSender::Route::kWhole);
  small.push_back(0);  // one byte more than fits with the trailer
  CHECK(sender.Prepare(1, 1, small.data(), small.size(), &signer) ==
        bus::ChunkSender::Route::kChunks);
  CHECK(sender.count() == 2);

  auto full = dbhg::samples::HierarchyBytes();
  const auto plain = full;
  REQUIRE(sender.Prepare(2, 4, full.data(), full.size(), &signer) ==
          bus::ChunkSender::Route::kChunks);
  CHECK(full == plain);  // the caller's bytes stay as they were
  REQUIRE(sender.count() == 46);
  bus::ChunkAssembler a;
  Outcome last = Outcome::kTaken;
  const char* reason = nullptr;
  for (int i = sender.count() - 1; i >= 0; --i) {
    const std::size_t n = sender.Encode(i, 1, i, 0);
    bus::ChunkView c;
    REQUIRE(bus::DecodeChunk(sender.chunk(), n, &c));
    last = a.Offer(c, &reason);
  }
  REQUIRE(last == Outcome::kComplete);
  std::size_t size = a.size();
  CHECK(size == plain.size() + auth::kTrailerBytes);
  CHECK(verifier->Verify(bus::kChannelHierarchy, a.data(), &size) == auth::Verdict::kAccepted);
  CHECK(size == plain.size());
  CHECK(std::equal(plain.begin(), plain.end(), a.data()));

  std::vector<std::uint8_t> huge(bus::kMaxChunkedBytes + 1);
  CHECK(sender.Prepare(3, 5, huge.data(), huge.size(), nullptr) ==
        bus::ChunkSender::Route::kTooLarge);
}

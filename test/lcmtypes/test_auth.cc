// Authentication trailers (lcmtypes/bus/auth.h): key files, forged, altered, replayed,
// stale-counter, wrong-key and unauthenticated messages refused and counted per reason, the
// replay floor kept across a receiver's restart, and the hooks of bus::Publisher/Subscriber.

#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "lcmtypes/bus/auth.h"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "test/lcmtypes/samples.h"

namespace auth = dbhg::bus::auth;

namespace {

constexpr char kSecretA[] = "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff";
constexpr char kSecretB[] = "ffeeddccbbaa99887766554433221100ffeeddccbbaa99887766554433221100";

struct TempDir {
  std::string path;
  TempDir() {
    char name[] = "/tmp/dbhg_auth_XXXXXX";
    REQUIRE(mkdtemp(name) != nullptr);
    path = name;
  }
  ~TempDir() { (void)std::system(("rm -rf " + path).c_str()); }
  std::string Write(const std::string& name, const std::string& text, mode_t mode) const {
    const std::string file = path + "/" + name;
    std::ofstream(file) << text;
    chmod(file.c_str(), mode);
    return file;
  }
};

auth::KeyRing Ring(const std::string& text) {
  TempDir dir;
  auth::KeyRing ring;
  std::string error;
  REQUIRE(ring.Load(dir.Write("key", text, 0600), &error));
  return ring;
}

// A signed datagram: LCM bytes of `msg` and the trailer.
template <class T>
std::vector<std::uint8_t> Signed(auth::Signer* signer, const char* channel, const T& msg) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()) +
                                  auth::kTrailerBytes);
  const int size = msg.encode(bytes.data(), 0, msg.getEncodedSize());
  REQUIRE(size == msg.getEncodedSize());
  signer->Sign(channel, bytes.data(), static_cast<std::size_t>(size));
  return bytes;
}

auth::Verdict Check(auth::Verifier* v, const char* channel, std::vector<std::uint8_t> bytes) {
  std::size_t size = bytes.size();
  return v->Verify(channel, bytes.data(), &size);
}

}  // namespace

TEST_CASE("key files: format, mode 0600 and errors that name the line", "[auth]") {
  TempDir dir;
  auth::KeyRing ring;
  std::string error;
  const std::string good =
      "# the lab's key\nkey 7 " + std::string(kSecretA) + "\n\nkey 8 " + kSecretB + "\n";
  REQUIRE(ring.Load(dir.Write("good", good, 0600), &error));
  REQUIRE(ring.keys.size() == 2);
  CHECK(ring.keys[0].id == 7);
  CHECK(ring.keys[0].secret[1] == 0x11);
  CHECK(ring.keys[1].id == 8);
  CHECK(ring.Load(dir.Write("readonly", good, 0400), &error));

  CHECK_FALSE(ring.Load(dir.Write("open", good, 0644), &error));
  CHECK_THAT(error, Catch::Contains("mode 0644") && Catch::Contains("must be 0600"));
  CHECK_FALSE(ring.Load(dir.Write("group", good, 0640), &error));
  CHECK_THAT(error, Catch::Contains("mode 0640"));
  CHECK_FALSE(ring.Load(dir.path + "/missing", &error));
  CHECK_THAT(error, Catch::Contains("No such file"));
  CHECK_FALSE(ring.Load(dir.Write("short", "key 7 0011\n", 0600), &error));
  CHECK_THAT(error, Catch::Contains(":1: the secret has 4 hex digits, expected 64"));
  CHECK_FALSE(ring.Load(dir.Write("id0", "\nkey 0 " + std::string(kSecretA) + "\n", 0600), &error));
  CHECK_THAT(error, Catch::Contains(":2: key id '0'"));
  CHECK_FALSE(ring.Load(
      dir.Write("twice", "key 7 " + std::string(kSecretA) + "\nkey 7 " + kSecretB + "\n", 0600),
      &error));
  CHECK_THAT(error, Catch::Contains("appears twice"));
  CHECK_FALSE(ring.Load(dir.Write("empty", "# nothing\n", 0600), &error));
  CHECK_THAT(error, Catch::Contains("no `key ID HEX` line"));
  std::string bad_hex = "key 7 " + std::string(kSecretA) + "\n";
  bad_hex[8] = 'g';
  CHECK_FALSE(ring.Load(dir.Write("hex", bad_hex, 0600), &error));
  CHECK_THAT(error, Catch::Contains("not a hex digit"));
}

TEST_CASE("forged, altered, replayed, stale, wrong-key and plain messages are refused, counted",
          "[auth]") {
  const auth::KeyRing ring = Ring("key 7 " + std::string(kSecretA) + "\n");
  const auth::KeyRing other = Ring("key 9 " + std::string(kSecretB) + "\n");
  const auth::KeyRing same_id_other_secret = Ring("key 7 " + std::string(kSecretB) + "\n");
  std::string error;
  auto verifier = auth::Verifier::Create(ring, "", &error);
  REQUIRE(verifier != nullptr);
  auth::Signer signer(ring.keys[0], auth::CounterMode::kSequence);
  auth::Signer stranger(other.keys[0], auth::CounterMode::kSequence);
  auth::Signer forger(same_id_other_secret.keys[0], auth::CounterMode::kSequence);

  dbhg::ubf_hierarchy_t msg;
  dbhg::samples::Fill(&msg);
  const char* ch = dbhg::bus::kChannelHierarchy;
  const auto first = Signed(&signer, ch, msg);
  std::size_t size = first.size();
  REQUIRE(verifier->Verify(ch, first.data(), &size) == auth::Verdict::kAccepted);
  CHECK(size == first.size() - auth::kTrailerBytes);  // the trailer is cut off

  // The same datagram again (a retransmission, or its replay): dropped as a duplicate.
  CHECK(Check(verifier.get(), ch, first) == auth::Verdict::kDuplicate);
  // Its counter under another message (a signer that lost its counter, or a forger who cannot
  // make the MAC): a replay.
  auth::Signer restarted(ring.keys[0], auth::CounterMode::kSequence);
  msg.hierarchy_id += 1;
  CHECK(Check(verifier.get(), ch, Signed(&restarted, ch, msg)) == auth::Verdict::kReplay);
  auto second = Signed(&signer, ch, msg);
  msg.hierarchy_id += 1;
  auto third = Signed(&signer, ch, msg);
  CHECK(Check(verifier.get(), ch, third) == auth::Verdict::kAccepted);
  CHECK(Check(verifier.get(), ch, second) == auth::Verdict::kStale);  // older than the last

  msg.hierarchy_id += 1;
  auto altered = Signed(&signer, ch, msg);
  altered[100] ^= 0x01;
  CHECK(Check(verifier.get(), ch, altered) == auth::Verdict::kBadMac);
  msg.hierarchy_id += 1;
  auto bumped = Signed(&signer, ch, msg);
  bumped[bumped.size() - auth::kTrailerBytes + 15] ^= 0x40;  // the counter, raised by a forger
  CHECK(Check(verifier.get(), ch, bumped) == auth::Verdict::kBadMac);
  msg.hierarchy_id += 1;
  CHECK(Check(verifier.get(), dbhg::bus::kChannelOp, Signed(&signer, ch, msg)) ==
        auth::Verdict::kBadMac);  // moved to another channel
  CHECK(Check(verifier.get(), ch, Signed(&forger, ch, msg)) == auth::Verdict::kBadMac);
  CHECK(Check(verifier.get(), ch, Signed(&stranger, ch, msg)) == auth::Verdict::kWrongKeyId);

  std::vector<std::uint8_t> plain(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(plain.data(), 0, static_cast<int>(plain.size()));
  CHECK(Check(verifier.get(), ch, plain) == auth::Verdict::kUnauthenticated);
  CHECK(Check(verifier.get(), ch, {1, 2, 3}) == auth::Verdict::kUnauthenticated);

  // The rejections did not move the counter: the next genuine message passes.
  msg.hierarchy_id += 1;
  CHECK(Check(verifier.get(), ch, Signed(&signer, ch, msg)) == auth::Verdict::kAccepted);
  const auto& c = verifier->counters();
  CHECK(c.accepted == 3);
  CHECK(c.duplicates == 1);
  CHECK(c.replay == 1);
  CHECK(c.stale == 1);
  CHECK(c.bad_mac == 4);
  CHECK(c.wrong_key_id == 1);
  CHECK(c.unauthenticated == 2);
  CHECK(c.rejected() == 9);
}

TEST_CASE("a message repeated byte for byte gets the same trailer; any change a new counter",
          "[auth]") {
  const auth::KeyRing ring = Ring("key 7 " + std::string(kSecretA) + "\n");
  auth::Signer signer(ring.keys[0], auth::CounterMode::kSequence);
  dbhg::cmd_t cmd;
  dbhg::samples::Fill(&cmd);
  const char* ch = dbhg::bus::kChannelCmd;
  const auto a = Signed(&signer, ch, cmd);
  const auto again = Signed(&signer, ch, cmd);  // a lockstep answer to a republished frame
  CHECK(again == a);
  CHECK(signer.last_counter() == 1);
  CHECK(signer.repeats() == 1);
  cmd.velocity_m_s += 0.01;
  const auto b = Signed(&signer, ch, cmd);
  CHECK(signer.last_counter() == 2);
  CHECK(Signed(&signer, dbhg::bus::kChannelOp, cmd) != b);  // another channel: signed anew
  CHECK(signer.last_counter() == 3);
}

TEST_CASE("a rotated key ring verifies either key, each with its own counter", "[auth]") {
  const auth::KeyRing ring =
      Ring("key 8 " + std::string(kSecretB) + "\nkey 7 " + std::string(kSecretA) + "\n");
  const auth::KeyRing old_ring = Ring("key 7 " + std::string(kSecretA) + "\n");
  std::string error;
  auto verifier = auth::Verifier::Create(ring, "", &error);
  auth::Signer new_sender(ring.keys[0], auth::CounterMode::kSequence);
  auth::Signer old_sender(old_ring.keys[0], auth::CounterMode::kSequence);
  dbhg::op_t op;
  dbhg::samples::Fill(&op);
  const char* ch = dbhg::bus::kChannelOp;
  for (int i = 0; i < 3; ++i) {  // new_sender ahead: 4
    op.op_id += 1;
    (void)Signed(&new_sender, ch, op);
  }
  op.op_id += 1;
  CHECK(Check(verifier.get(), ch, Signed(&new_sender, ch, op)) == auth::Verdict::kAccepted);
  CHECK(Check(verifier.get(), ch, Signed(&old_sender, ch, op)) == auth::Verdict::kAccepted);
  CHECK(new_sender.last_counter() == 4);
  CHECK(old_sender.last_counter() == 1);
}

TEST_CASE("clock counters grow past the wall clock and a receiver's floor survives its restart",
          "[auth]") {
  TempDir dir;
  const auth::KeyRing ring = Ring("key 7 " + std::string(kSecretA) + "\n");
  const std::string state = dir.path + "/controller.last";
  dbhg::cmd_t cmd;
  dbhg::samples::Fill(&cmd);
  const char* ch = dbhg::bus::kChannelCmd;

  auth::Signer sender(ring.keys[0], auth::CounterMode::kClock);
  const auto early = Signed(&sender, ch, cmd);
  const std::uint64_t c1 = sender.last_counter();
  CHECK(c1 > 1'700'000'000'000'000ull);  // microseconds since 1970, after 2023
  cmd.header.utime += 100'000;
  const auto late = Signed(&sender, ch, cmd);
  CHECK(sender.last_counter() > c1);
  // A sender restarted: a fresh Signer starts from the clock, above every counter before.
  auth::Signer restarted(ring.keys[0], auth::CounterMode::kClock);
  const auto after_restart = Signed(&restarted, ch, cmd);
  CHECK(restarted.last_counter() > sender.last_counter());

  std::string error;
  {
    auto receiver = auth::Verifier::Create(ring, state, &error);
    REQUIRE(receiver != nullptr);
    CHECK(Check(receiver.get(), ch, late) == auth::Verdict::kAccepted);
    struct stat st {};
    REQUIRE(stat(state.c_str(), &st) == 0);
    CHECK((st.st_mode & 0777) == 0600);
  }
  // The receiver restarted: what it accepted before, and anything older, is still refused.
  {
    auto receiver = auth::Verifier::Create(ring, state, &error);
    REQUIRE(receiver != nullptr);
    CHECK(Check(receiver.get(), ch, late) == auth::Verdict::kReplay);
    CHECK(Check(receiver.get(), ch, early) == auth::Verdict::kStale);
    CHECK(Check(receiver.get(), ch, after_restart) == auth::Verdict::kAccepted);
  }
  // Without its state file it would accept the replay: the file is what protects the restart.
  {
    auto amnesiac = auth::Verifier::Create(ring, "", &error);
    CHECK(Check(amnesiac.get(), ch, late) == auth::Verdict::kAccepted);
  }
  chmod(state.c_str(), 0644);
  CHECK(auth::Verifier::Create(ring, state, &error) == nullptr);
  CHECK_THAT(error, Catch::Contains("must be 0600"));
  { std::ofstream(state, std::ios::trunc) << "xyz"; }
  chmod(state.c_str(), 0600);
  CHECK(auth::Verifier::Create(ring, state, &error) == nullptr);
  CHECK_THAT(error, Catch::Contains("3 bytes, expected 48"));
}

TEST_CASE("bus hooks: a signing Publisher and a verifying Subscriber over LCM", "[auth]") {
  TempDir dir;
  const std::string key = dir.Write("key", "key 7 " + std::string(kSecretA) + "\n", 0600);
  std::string error;
  auto session = auth::Session::Open(key, "test", auth::CounterMode::kSequence, &error);
  REQUIRE(session != nullptr);
  auto bus = dbhg::bus::Bus::Open("memq://", &error);
  REQUIRE(bus != nullptr);
  int delivered = 0;
  dbhg::bus::Publisher<dbhg::cmd_t> signed_pub(bus.get(), dbhg::bus::kChannelCmd);
  signed_pub.Authenticate(session->MakeSigner());
  dbhg::bus::Publisher<dbhg::cmd_t> plain_pub(bus.get(), dbhg::bus::kChannelCmd);
  dbhg::bus::Subscriber<dbhg::cmd_t> sub(
      bus.get(), dbhg::bus::kChannelCmd,
      [&](const dbhg::cmd_t& m) { delivered += m.header.frame == 42 ? 1 : 0; });
  sub.Authenticate(session->MakeVerifier(dbhg::bus::kChannelCmd));
  dbhg::cmd_t msg;
  dbhg::samples::Fill(&msg);
  msg.header.frame = 42;
  REQUIRE(signed_pub.Publish(msg));
  REQUIRE(plain_pub.Publish(msg));
  msg.header.utime += 100'000;  // not a republication: a new stamp
  REQUIRE(signed_pub.Publish(msg));
  while (bus->Handle(0) > 0) {
  }
  CHECK(delivered == 2);
  CHECK(signed_pub.regrows() == 0);
  CHECK(sub.counters().undecodable == 0);
  CHECK(sub.verifier()->counters().accepted == 2);
  CHECK(sub.verifier()->counters().unauthenticated == 1);
  CHECK_THAT(session->Report(), Catch::Contains("test: auth P2AT_CMD: accepted 2, rejected 1 "
                                                "(unauthenticated 1,"));
}

TEST_CASE("bus hooks: the hierarchy codec's publisher signs, its subscriber verifies", "[auth]") {
  TempDir dir;
  const std::string key = dir.Write("key", "key 7 " + std::string(kSecretA) + "\n", 0600);
  const std::string other = dir.Write("other", "key 9 " + std::string(64, 'b') + "\n", 0600);
  std::string error;
  auto session = auth::Session::Open(key, "test", auth::CounterMode::kSequence, &error);
  auto stranger = auth::Session::Open(other, "x", auth::CounterMode::kSequence, &error);
  REQUIRE((session != nullptr && stranger != nullptr));
  auto bus = dbhg::bus::Bus::Open("memq://", &error);
  REQUIRE(bus != nullptr);
  std::vector<std::int64_t> delivered;
  dbhg::bus::HierarchySubscriber sub(
      bus.get(), dbhg::bus::kChannelHierarchy,
      [&](const dbhg::bus::HierarchyEnvelope&, const dbhg::core::HierarchyDescription& d) {
        delivered.push_back(d.id);
      });
  sub.Authenticate(session->MakeVerifier(dbhg::bus::kChannelHierarchy));
  dbhg::bus::HierarchyPublisher genuine(bus.get(), dbhg::bus::kChannelHierarchy);
  genuine.Authenticate(session->MakeSigner());
  dbhg::bus::HierarchyPublisher foreign(bus.get(), dbhg::bus::kChannelHierarchy);
  foreign.Authenticate(stranger->MakeSigner());
  dbhg::bus::HierarchyPublisher plain(bus.get(), dbhg::bus::kChannelHierarchy);
  auto desc = dbhg::samples::FullHierarchy(3);
  desc->id = 42;
  REQUIRE(genuine.Publish({}, *desc));
  desc->id = 43;
  REQUIRE(foreign.Publish({}, *desc));
  REQUIRE(plain.Publish({}, *desc));
  desc->id = 44;
  REQUIRE(genuine.Publish({}, *desc));
  while (bus->Handle(0) > 0) {
  }
  CHECK(delivered == std::vector<std::int64_t>{42, 44});
  CHECK(sub.counters().undecodable == 0);
  const auto& c = sub.verifier()->counters();
  CHECK(c.accepted == 2);
  CHECK(c.wrong_key_id == 1);
  CHECK(c.unauthenticated == 1);
}

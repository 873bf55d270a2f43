#include "lcmtypes/bus/auth.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <sstream>

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

namespace dbhg::bus::auth {
namespace {

constexpr std::uint8_t kMagic[4] = {'D', 'B', 'A', '1'};
constexpr std::size_t kHeadBytes = 16;  // magic, key id, counter: the trailer before the MAC
constexpr std::size_t kStateRecordBytes = 12;
constexpr std::size_t kStateBytes = kMaxKeys * kStateRecordBytes;

void PutU32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 3; i >= 0; --i, v >>= 8) p[i] = static_cast<std::uint8_t>(v);
}
void PutU64(std::uint8_t* p, std::uint64_t v) noexcept {
  for (int i = 7; i >= 0; --i, v >>= 8) p[i] = static_cast<std::uint8_t>(v);
}
std::uint32_t GetU32(const std::uint8_t* p) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v = (v << 8) | p[i];
  return v;
}
std::uint64_t GetU64(const std::uint8_t* p) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return v;
}

void Mac(const Key& key, const char* channel, const std::uint8_t* data, std::size_t size,
         const std::uint8_t* head, std::uint8_t* mac) noexcept {
  // Keyed BLAKE2b-256 (RFC 7693's MAC mode): 3-4x the speed of libsodium's HMAC-SHA256 on a
  // 41,720-byte hierarchy here (tools/bench --only auth, docs/SECURITY.md).
  crypto_generichash_state st;
  crypto_generichash_init(&st, key.secret.data(), key.secret.size(), kMacBytes);
  // The channel with its NUL: a message cannot be moved to another channel, and "A" + "Bxx"
  // never authenticates as "AB" + "xx".
  crypto_generichash_update(&st, reinterpret_cast<const unsigned char*>(channel),
                            std::strlen(channel) + 1);
  crypto_generichash_update(&st, data, size);
  crypto_generichash_update(&st, head, kHeadBytes);
  crypto_generichash_final(&st, mac, kMacBytes);
  sodium_memzero(&st, sizeof st);
}

std::uint64_t RealtimeUs() noexcept {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return static_cast<std::uint64_t>(t.tv_sec) * 1'000'000u +
         static_cast<std::uint64_t>(t.tv_nsec) / 1000u;
}

// Key and state files hold secrets or the replay floor: a regular file of the user, no group
// or other permission bits.
bool PrivateFile(int fd, const std::string& path, std::string* error) {
  struct stat st {};
  if (fstat(fd, &st) != 0) {
    *error = path + ": " + std::strerror(errno);
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    *error = path + ": not a regular file";
    return false;
  }
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    *error = path + ": mode " + mode +
             " gives group or others access; it must be 0600 (chmod 600 " + path + ")";
    return false;
  }
  if (st.st_uid != geteuid()) {
    *error = path + ": owned by uid " + std::to_string(st.st_uid) + ", not by this user";
    return false;
  }
  return true;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

const char* VerdictName(Verdict v) noexcept {
  switch (v) {
    case Verdict::kAccepted:
      return "accepted";
    case Verdict::kUnauthenticated:
      return "unauthenticated";
    case Verdict::kWrongKeyId:
      return "wrong key id";
    case Verdict::kBadMac:
      return "bad mac";
    case Verdict::kReplay:
      return "replay";
    case Verdict::kStale:
      return "stale";
    case Verdict::kDuplicate:
      return "duplicate";
  }
  return "?";
}

bool KeyRing::Load(const std::string& path, std::string* error) {
  keys.clear();
  if (sodium_init() < 0) {
    *error = "libsodium failed to initialize";
    return false;
  }
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    *error = path + ": " + std::strerror(errno);
    return false;
  }
  std::string text;
  bool ok = PrivateFile(fd, path, error);
  char chunk[4096];
  for (ssize_t n = 0; ok && (n = read(fd, chunk, sizeof chunk)) != 0;) {
    if (n < 0) {
      *error = path + ": " + std::strerror(errno);
      ok = false;
    } else {
      text.append(chunk, static_cast<std::size_t>(n));
    }
  }
  close(fd);
  if (!ok) return false;

  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string where = path + ":" + std::to_string(number) + ": ";
    std::istringstream words(line);
    std::string word, id_text, hex, extra;
    if (!(words >> word) || word[0] == '#') continue;
    if (word != "key" || !(words >> id_text >> hex) || (words >> extra)) {
      *error = where + "expected `key ID HEX` (ID 1..4294967295, HEX 64 hex digits)";
      return false;
    }
    char* end = nullptr;
    errno = 0;
    const unsigned long long id = std::strtoull(id_text.c_str(), &end, 10);
    if (*end != '\0' || errno != 0 || id < 1 || id > 0xffffffffull || id_text[0] == '-') {
      *error = where + "key id '" + id_text + "' is not an integer in 1..4294967295";
      return false;
    }
    if (hex.size() != 2 * kSecretBytes) {
      *error = where + "the secret has " + std::to_string(hex.size()) +
               " hex digits, expected 64 (32 bytes)";
      return false;
    }
    Key key;
    key.id = static_cast<std::uint32_t>(id);
    for (std::size_t i = 0; i < kSecretBytes; ++i) {
      const int hi = HexDigit(hex[2 * i]), lo = HexDigit(hex[2 * i + 1]);
      if (hi < 0 || lo < 0) {
        *error = where + "the secret holds a character that is not a hex digit";
        return false;
      }
      key.secret[i] = static_cast<std::uint8_t>(hi * 16 + lo);
    }
    if (Find(key.id) != nullptr) {
      *error = where + "key id " + id_text + " appears twice";
      return false;
    }
    if (keys.size() == kMaxKeys) {
      *error = where + "more than " + std::to_string(kMaxKeys) + " keys";
      return false;
    }
    keys.push_back(key);
    sodium_memzero(hex.data(), hex.size());
  }
  sodium_memzero(text.data(), text.size());
  if (keys.empty()) {
    *error = path + ": no `key ID HEX` line";
    return false;
  }
  return true;
}

const Key* KeyRing::Find(std::uint32_t id) const noexcept {
  for (const auto& k : keys) {
    if (k.id == id) return &k;
  }
  return nullptr;
}

std::size_t Signer::Sign(const char* channel, std::uint8_t* data, std::size_t size) noexcept {
  std::uint8_t* trailer = data + size;
  if (counter_ > 0 && channel == last_channel_ && size == last_.size() &&
      std::memcmp(data, last_.data(), size) == 0) {
    std::memcpy(trailer, last_trailer_.data(), kTrailerBytes);
    ++repeats_;
    return kTrailerBytes;
  }
  std::uint64_t next = counter_ + 1;
  if (mode_ == CounterMode::kClock) next = std::max(next, RealtimeUs());
  counter_ = next;
  std::memcpy(trailer, kMagic, sizeof kMagic);
  PutU32(trailer + 4, key_.id);
  PutU64(trailer + 8, counter_);
  Mac(key_, channel, data, size, trailer, trailer + kHeadBytes);
  last_channel_ = channel;
  if (size <= last_.capacity()) {  // within the capacity reserved at construction: no allocation
    last_.assign(data, data + size);
    std::memcpy(last_trailer_.data(), trailer, kTrailerBytes);
  } else {
    last_.clear();
    last_channel_ = nullptr;
  }
  return kTrailerBytes;
}

std::unique_ptr<Verifier> Verifier::Create(const KeyRing& ring, const std::string& state_path,
                                           std::string* error) {
  std::unique_ptr<Verifier> v(new Verifier());
  for (const auto& k : ring.keys) v->slots_[v->slot_count_++].key = k;
  if (state_path.empty()) return v;
  v->state_fd_ = open(state_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (v->state_fd_ < 0) {
    *error = "state file " + state_path + ": " + std::strerror(errno);
    return nullptr;
  }
  if (!PrivateFile(v->state_fd_, state_path, error)) return nullptr;
  std::uint8_t state[kStateBytes];
  const ssize_t n = pread(v->state_fd_, state, sizeof state, 0);
  if (n != 0 && n != static_cast<ssize_t>(kStateBytes)) {
    *error = "state file " + state_path + ": " + std::to_string(n) + " bytes, expected " +
             std::to_string(kStateBytes) + " (remove it only if no replay can reach this process)";
    return nullptr;
  }
  for (std::size_t r = 0; n > 0 && r < kMaxKeys; ++r) {
    const std::uint32_t id = GetU32(state + r * kStateRecordBytes);
    for (std::size_t s = 0; s < v->slot_count_; ++s) {
      if (id != 0 && v->slots_[s].key.id == id)
        v->slots_[s].last = GetU64(state + r * kStateRecordBytes + 4);
    }
  }
  return v;
}

Verifier::~Verifier() {
  if (state_fd_ >= 0) close(state_fd_);
  sodium_memzero(slots_.data(), sizeof slots_);
}

Verdict Verifier::Verify(const char* channel, const void* data, std::size_t* size) noexcept {
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  const auto reject = [this](Verdict v, std::uint64_t* count) {
    ++*count;
    last_ = v;
    return v;
  };
  if (*size < kTrailerBytes) return reject(Verdict::kUnauthenticated, &counters_.unauthenticated);
  const std::size_t body = *size - kTrailerBytes;
  const std::uint8_t* trailer = bytes + body;
  if (std::memcmp(trailer, kMagic, sizeof kMagic) != 0)
    return reject(Verdict::kUnauthenticated, &counters_.unauthenticated);
  const std::uint32_t id = GetU32(trailer + 4);
  Slot* slot = nullptr;
  for (std::size_t s = 0; s < slot_count_; ++s) {
    if (slots_[s].key.id == id) slot = &slots_[s];
  }
  if (slot == nullptr) return reject(Verdict::kWrongKeyId, &counters_.wrong_key_id);
  std::uint8_t mac[kMacBytes];
  Mac(slot->key, channel, bytes, body, trailer, mac);
  if (crypto_verify_32(mac, trailer + kHeadBytes) != 0)
    return reject(Verdict::kBadMac, &counters_.bad_mac);
  const std::uint64_t counter = GetU64(trailer + 8);
  if (counter == slot->last) {
    if (std::memcmp(mac, slot->last_mac.data(), kMacBytes) == 0) {
      ++counters_.duplicates;
      last_ = Verdict::kDuplicate;
      return Verdict::kDuplicate;
    }
    return reject(Verdict::kReplay, &counters_.replay);
  }
  if (counter < slot->last) return reject(Verdict::kStale, &counters_.stale);
  slot->last = counter;
  std::memcpy(slot->last_mac.data(), mac, kMacBytes);
  if (state_fd_ >= 0) {
    std::uint8_t state[kStateBytes] = {};
    for (std::size_t s = 0; s < slot_count_; ++s) {
      PutU32(state + s * kStateRecordBytes, slots_[s].key.id);
      PutU64(state + s * kStateRecordBytes + 4, slots_[s].last);
    }
    // Written before the message is delivered: a restart never forgets what was acted on.
    // (A power loss may; docs/SECURITY.md.) A failed write refuses nothing: it is counted.
    if (pwrite(state_fd_, state, sizeof state, 0) != static_cast<ssize_t>(sizeof state))
      ++counters_.state_write_failures;
  }
  *size = body;
  ++counters_.accepted;
  last_ = Verdict::kAccepted;
  return Verdict::kAccepted;
}

std::unique_ptr<Session> Session::Open(const std::string& key_path, const std::string& program,
                                       CounterMode mode, std::string* error) {
  std::unique_ptr<Session> s(new Session());
  if (!s->ring_.Load(key_path, error)) return nullptr;
  s->key_path_ = key_path;
  s->program_ = program;
  s->mode_ = mode;
  return s;
}

Signer* Session::MakeSigner() {
  signers_.push_back(std::make_unique<Signer>(ring_.keys.front(), mode_));
  return signers_.back().get();
}

Verifier* Session::MakeVerifier(const char* channel) {
  const std::string state = mode_ == CounterMode::kClock
                                ? key_path_ + "." + program_ + "." + channel + ".last"
                                : std::string();
  std::string error;
  auto v = Verifier::Create(ring_, state, &error);
  if (v == nullptr) {
    std::fprintf(stderr, "%s: --key: %s\n", program_.c_str(), error.c_str());
    std::exit(2);
  }
  verifiers_.emplace_back(channel, std::move(v));
  return verifiers_.back().second.get();
}

const Verifier* Session::FindVerifier(const char* channel) const noexcept {
  for (const auto& [name, v] : verifiers_) {
    if (name == channel) return v.get();
  }
  return nullptr;
}

std::string Session::Report() const {
  std::ostringstream out;
  for (const auto& [channel, v] : verifiers_) {
    const auto& c = v->counters();
    out << program_ << ": auth " << channel << ": accepted " << c.accepted << ", rejected "
        << c.rejected() << " (unauthenticated " << c.unauthenticated << ", wrong key id "
        << c.wrong_key_id << ", bad mac " << c.bad_mac << ", replay " << c.replay << ", stale "
        << c.stale << ")";
    if (c.duplicates > 0) out << ", duplicates dropped " << c.duplicates;
    if (c.state_write_failures > 0) out << ", state file writes failed " << c.state_write_failures;
    out << "\n";
  }
  return out.str();
}

std::unique_ptr<Session> OpenOrExit(const std::string& key_path, const std::string& program,
                                    CounterMode mode) {
  std::string error;
  auto s = Session::Open(key_path, program, mode, &error);
  if (s == nullptr) {
    std::fprintf(stderr, "%s: --key: %s\n", program.c_str(), error.c_str());
    std::exit(2);
  }
  return s;
}

}  // namespace dbhg::bus::auth

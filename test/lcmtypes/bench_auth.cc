// bench_auth (tools/bench --only auth): what authentication costs per message. Signs and
// verifies full-capacity UBF_HIERARCHY (the codec's largest datagram) and P2AT_CMD datagrams
// with keyed BLAKE2b
// (lcmtypes/bus/auth.h), with the replay floor in memory (lockstep) and in a state file (real
// time), beside the cost of decoding the same hierarchy. Prints a report, then one JSON line.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "common/json.h"
#include "lcmtypes/bus/auth.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "test/lcmtypes/samples.h"

namespace {

namespace auth = dbhg::bus::auth;
using Clock = std::chrono::steady_clock;
constexpr int kSamples = 20000;

struct Stats {
  double p50 = 0, p99 = 0;
};

Stats Summarize(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
  };
  return {at(0.50), at(0.99)};
}

template <class F>
Stats Time(F f) {
  std::vector<double> us(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    const auto start = Clock::now();
    f(i);
    us[static_cast<std::size_t>(i)] =
        std::chrono::duration<double, std::micro>(Clock::now() - start).count();
  }
  return Summarize(std::move(us));
}

struct Figures {
  Stats sign, verify, verify_state, decode;
  std::size_t bytes = 0;
};

// `encoded`: the message's bytes; `decode` decodes them once (the cost beside which to read
// the verification's).
template <class Decode>
Figures Measure(const auth::KeyRing& ring, const char* channel, const std::string& state,
                const std::vector<std::uint8_t>& encoded, Decode decode) {
  const std::size_t size = encoded.size();
  std::vector<std::uint8_t> out(encoded);
  out.resize(size + auth::kTrailerBytes);
  Figures f;
  f.bytes = out.size();
  // Every datagram signed beforehand, so that each verification sees a new counter; each body
  // differs in its last 4 bytes (a signer gives a repeated body its last trailer again, auth.h).
  std::vector<std::vector<std::uint8_t>> signed_msgs(kSamples, out);
  for (std::size_t i = 0; i < signed_msgs.size() && size >= 4; ++i) {
    const auto tag = static_cast<std::uint32_t>(i);
    std::memcpy(signed_msgs[i].data() + size - 4, &tag, sizeof tag);
  }
  auth::Signer signer(ring.keys[0], auth::CounterMode::kClock);
  f.sign = Time(
      [&](int i) { signer.Sign(channel, signed_msgs[static_cast<std::size_t>(i)].data(), size); });
  std::string error;
  auto run_verify = [&](const std::string& path) {
    auto verifier = auth::Verifier::Create(ring, path, &error);
    if (!verifier) {
      std::fprintf(stderr, "bench_auth: %s\n", error.c_str());
      std::exit(1);
    }
    const Stats s = Time([&](int i) {
      std::size_t n = out.size();
      if (verifier->Verify(channel, signed_msgs[static_cast<std::size_t>(i)].data(), &n) !=
          auth::Verdict::kAccepted) {
        std::fprintf(stderr, "bench_auth: a genuine message was refused\n");
        std::exit(1);
      }
    });
    return s;
  };
  f.verify = run_verify("");
  f.verify_state = run_verify(state);
  f.decode = Time([&](int) { decode(out.data(), size); });
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) {
    std::printf(
        "usage: bench_auth\n  times keyed BLAKE2b sign and verify of UBF_HIERARCHY and "
        "P2AT_CMD (docs/SECURITY.md)\n");
    return std::string(argv[1]) == "--help" ? 0 : 2;
  }
  char dir[] = "/tmp/dbhg_bench_auth_XXXXXX";
  if (mkdtemp(dir) == nullptr) return 1;
  const std::string key = std::string(dir) + "/key";
  std::ofstream(key) << "key 1 " << std::string(64, '5') << "\n";
  chmod(key.c_str(), 0600);
  auth::KeyRing ring;
  std::string error;
  if (!ring.Load(key, &error)) {
    std::fprintf(stderr, "bench_auth: %s\n", error.c_str());
    return 1;
  }
  auto desc = std::make_unique<dbhg::core::HierarchyDescription>();
  dbhg::bus::HierarchyEnvelope envelope;
  dbhg::core::BuildError build_error;
  const Figures h =
      Measure(ring, "UBF_HIERARCHY", key + ".h.last", dbhg::samples::HierarchyBytes(),
              [&](const std::uint8_t* data, std::size_t size) {
                dbhg::bus::DecodeHierarchy(data, size, &envelope, desc.get(), &build_error);
              });
  dbhg::cmd_t cmd;
  dbhg::samples::Fill(&cmd);
  std::vector<std::uint8_t> cmd_bytes(static_cast<std::size_t>(cmd.getEncodedSize()));
  cmd.encode(cmd_bytes.data(), 0, static_cast<int>(cmd_bytes.size()));
  const Figures c = Measure(ring, "P2AT_CMD", key + ".c.last", cmd_bytes,
                            [&](const std::uint8_t* data, std::size_t size) {
                              cmd.decode(data, 0, static_cast<int>(size));
                            });
  (void)std::system((std::string("rm -rf ") + dir).c_str());
  for (const auto& [name, f] :
       {std::pair<const char*, const Figures&>{"UBF_HIERARCHY", h}, {"P2AT_CMD", c}}) {
    std::printf(
        "%s (%zu bytes with the trailer), %d samples: sign p50 %.2f us p99 %.2f us; "
        "verify p50 %.2f us p99 %.2f us (state file: p50 %.2f us p99 %.2f us); "
        "decode p50 %.2f us p99 %.2f us\n",
        name, f.bytes, kSamples, f.sign.p50, f.sign.p99, f.verify.p50, f.verify.p99,
        f.verify_state.p50, f.verify_state.p99, f.decode.p50, f.decode.p99);
  }
  using dbhg::json::Rounded;
  const dbhg::json::Json figures = {
      {"auth_sign_hierarchy_p50_us", Rounded(h.sign.p50, 3)},
      {"auth_sign_hierarchy_p99_us", Rounded(h.sign.p99, 3)},
      {"auth_verify_hierarchy_p50_us", Rounded(h.verify.p50, 3)},
      {"auth_verify_hierarchy_p99_us", Rounded(h.verify.p99, 3)},
      {"auth_verify_hierarchy_state_file_p50_us", Rounded(h.verify_state.p50, 3)},
      {"auth_verify_hierarchy_state_file_p99_us", Rounded(h.verify_state.p99, 3)},
      {"hierarchy_decode_p50_us", Rounded(h.decode.p50, 3)},
      {"hierarchy_decode_p99_us", Rounded(h.decode.p99, 3)},
      {"auth_verify_cmd_p50_us", Rounded(c.verify.p50, 3)},
      {"auth_verify_cmd_p99_us", Rounded(c.verify.p99, 3)},
      {"auth_verify_cmd_state_file_p50_us", Rounded(c.verify_state.p50, 3)},
      {"auth_verify_cmd_state_file_p99_us", Rounded(c.verify_state.p99, 3)}};
  std::printf("%s\n", dbhg::json::Dump(figures).c_str());
  return 0;
}

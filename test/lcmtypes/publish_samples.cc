// dbhg_publish_samples: publishes one filled message on every channel of the stack, for lcm-spy,
// lcm-logger and the Java decode checks. Not a simulator: the values are fixed test patterns.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <type_traits>

#include "lcmtypes/bus/bus.h"
#include "test/lcmtypes/samples.h"

namespace {

void Usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: dbhg_publish_samples [--lcm-url URL] [--rounds N] [--interval-ms MS]\n"
      "                            [--key F] [--robot NAME]\n"
      "Publishes one test-pattern message on each of the %d channels, N rounds (default 1)\n"
      "MS apart (default 200). Default URL: %s. --key F: DBHG_OP, UBF_HIERARCHY,\n"
      "P2AT_CMD and P2AT_DEVICE_CMD carry the trailer of docs/SECURITY.md\n",
      dbhg::samples::kChannelCount, dbhg::bus::kDefaultLcmUrl);
}

bool ParseInt(const char* s, int* out) {
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || v < 0 || v > 1'000'000) return false;
  *out = static_cast<int>(v);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  dbhg::bus::TakeRobotOption(&argc, argv, "dbhg_publish_samples");  // --robot NAME
  std::string url = dbhg::bus::kDefaultLcmUrl;
  int rounds = 1;
  int interval_ms = 200;
  std::string key;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--help" || arg == "-h") {
      Usage(stdout);
      return 0;
    } else if (arg == "--lcm-url" && has_value) {
      url = argv[++i];
    } else if (arg == "--key" && has_value) {
      key = argv[++i];
    } else if (arg == "--rounds" && has_value && ParseInt(argv[i + 1], &rounds)) {
      ++i;
    } else if (arg == "--interval-ms" && has_value && ParseInt(argv[i + 1], &interval_ms)) {
      ++i;
    } else {
      std::fprintf(stderr, "dbhg_publish_samples: bad argument '%s'\n", argv[i]);
      Usage(stderr);
      return 2;
    }
  }
  std::string error;
  auto bus = dbhg::bus::Bus::Open(url, &error);
  if (bus == nullptr) {
    std::fprintf(stderr, "dbhg_publish_samples: %s\n", error.c_str());
    return 2;
  }
  std::unique_ptr<dbhg::bus::auth::Session> auth;
  if (!key.empty()) {
    auth = dbhg::bus::auth::OpenOrExit(key, "dbhg_publish_samples",
                                       dbhg::bus::auth::CounterMode::kClock);
  }
  int failures = 0;
  for (int r = 0; r < rounds; ++r) {
    dbhg::samples::ForEachChannel(
        [&](const char* channel, const auto& msg) {
          using T = std::decay_t<decltype(msg)>;
          const std::string name = channel;
          const bool sign =
              auth && (name == dbhg::bus::kChannelOp || name == dbhg::bus::kChannelHierarchy ||
                       name == dbhg::bus::kChannelCmd || name == dbhg::bus::kChannelDeviceCmd);
          if constexpr (std::is_same_v<T, dbhg::ubf_hierarchy_t>) {
            // UBF_HIERARCHY as the sequencer sends it: the codec's bytes, not lcm-gen's.
            const auto bytes = dbhg::samples::HierarchyBytes(r);
            dbhg::bus::RawPublisher pub(bus.get(), channel, dbhg::bus::kMaxHierarchyBytes);
            if (sign) pub.Authenticate(auth->MakeSigner());
            if (bytes.empty() || !pub.Publish(bytes.data(), bytes.size())) ++failures;
          } else {
            dbhg::bus::Publisher<T> pub(bus.get(), channel);
            if (sign) pub.Authenticate(auth->MakeSigner());
            if (!pub.Publish(msg)) ++failures;
          }
        },
        r);
    std::printf("round %d: published %d channels\n", r + 1, dbhg::samples::kChannelCount);
    std::fflush(stdout);
    if (r + 1 < rounds) std::this_thread::sleep_for(std::chrono::milliseconds(interval_ms));
  }
  if (failures > 0) {
    std::fprintf(stderr, "dbhg_publish_samples: %d publishes failed\n", failures);
    return 1;
  }
  return 0;
}

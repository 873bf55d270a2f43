#include "lcmtypes/bus/receive_filter.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <arpa/inet.h>
#include <dirent.h>
#include <linux/sock_diag.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>

namespace dbhg::bus {
namespace {

constexpr std::uint32_t kUdpHeader = 8;
constexpr std::uint32_t kMagicShort = 0x4c433032;  // "LC02"
constexpr std::uint32_t kMagicLong = 0x4c433033;   // "LC03"
constexpr std::uint32_t kShortHeader = 8;          // magic, sequence number
constexpr std::uint32_t kLongHeader = 20;          // + size, offset, fragment no, fragments
constexpr std::uint32_t kFragmentNo = 16;          // offset of the fragment number (16 bits)
constexpr std::uint32_t kAccept = 0xffffffffu;     // keep the whole datagram
constexpr std::uint32_t kDrop = 0;

sock_filter Statement(std::uint16_t code, std::uint32_t k) { return {code, 0, 0, k}; }
sock_filter Jump(std::uint16_t code, std::uint32_t k, std::uint8_t jt, std::uint8_t jf) {
  return {code, jt, jf, k};
}

}  // namespace

std::vector<sock_filter> BuildChannelFilter(const std::vector<std::string>& channels) {
  std::vector<sock_filter> p;
  const bool fits = std::all_of(channels.begin(), channels.end(), [](const std::string& c) {
    return !c.empty() && c.size() <= 63 && c.find('\0') == std::string::npos;
  });
  if (channels.empty() || !fits) {
    p.push_back(Statement(BPF_RET | BPF_K, kAccept));
    return p;
  }
  // 0-2: the magic; a short message goes to 6, a fragment to 3, anything else is accepted (5).
  p.push_back(Statement(BPF_LD | BPF_W | BPF_ABS, kUdpHeader));
  p.push_back(Jump(BPF_JMP | BPF_JEQ | BPF_K, kMagicShort, 4, 0));  // 1: -> 6
  p.push_back(Jump(BPF_JMP | BPF_JEQ | BPF_K, kMagicLong, 0, 2));   // 2: -> 3 or 5
  // 3: a fragment: only fragment 0 names its channel (6); the others are accepted.
  p.push_back(Statement(BPF_LD | BPF_H | BPF_ABS, kUdpHeader + kFragmentNo));
  p.push_back(Jump(BPF_JMP | BPF_JEQ | BPF_K, 0, 3, 0));  // 4: fragment 0 -> 8
  p.push_back(Statement(BPF_RET | BPF_K, kAccept));       // 5
  p.push_back(Statement(BPF_LDX | BPF_W | BPF_IMM, kUdpHeader + kShortHeader));  // 6
  p.push_back(Statement(BPF_JMP | BPF_JA, 1));                                   // 7: -> 9
  p.push_back(Statement(BPF_LDX | BPF_W | BPF_IMM, kUdpHeader + kLongHeader));   // 8
  // 9...: X is the channel's offset. One block per name: each byte and the NUL, then accept; a
  // byte that differs jumps to the next block. A load past the datagram's end drops it (it
  // cannot hold the name).
  for (const std::string& name : channels) {
    const std::size_t n = name.size() + 1;  // with the NUL
    for (std::size_t i = 0; i < n; ++i) {
      const auto byte = static_cast<std::uint8_t>(i < name.size() ? name[i] : '\0');
      p.push_back(Statement(BPF_LD | BPF_B | BPF_IND, static_cast<std::uint32_t>(i)));
      // From this compare, the next block starts after the remaining compares and the return.
      const auto skip = static_cast<std::uint8_t>(2 * (n - i - 1) + 1);
      p.push_back(Jump(BPF_JMP | BPF_JEQ | BPF_K, byte, 0, skip));
    }
    p.push_back(Statement(BPF_RET | BPF_K, kAccept));
  }
  p.push_back(Statement(BPF_RET | BPF_K, kDrop));
  return p;
}

std::vector<sock_filter> DropAllFilter() { return {Statement(BPF_RET | BPF_K, kDrop)}; }

std::vector<int> SocketsBoundTo(std::uint16_t port) {
  std::vector<int> fds;
  DIR* d = opendir("/proc/self/fd");
  if (d == nullptr) return fds;
  const int own = dirfd(d);
  while (const dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    const int fd = std::atoi(e->d_name);
    if (fd == own) continue;
    struct stat st {};
    if (fstat(fd, &st) != 0 || !S_ISSOCK(st.st_mode)) continue;
    int type = 0;
    socklen_t len = sizeof(type);
    if (getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) != 0 || type != SOCK_DGRAM) continue;
    sockaddr_in addr{};
    len = sizeof(addr);
    if (getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) continue;
    if (addr.sin_family != AF_INET || ntohs(addr.sin_port) != port) continue;
    fds.push_back(fd);
  }
  closedir(d);
  return fds;
}

bool AttachFilter(int fd, const std::vector<sock_filter>& program, std::string* error) {
  if (program.empty()) {
    int unused = 0;
    if (setsockopt(fd, SOL_SOCKET, SO_DETACH_FILTER, &unused, sizeof(unused)) != 0 &&
        errno != ENOENT) {
      if (error != nullptr) *error = std::string("SO_DETACH_FILTER: ") + std::strerror(errno);
      return false;
    }
    return true;
  }
  sock_fprog prog{};
  prog.len = static_cast<unsigned short>(program.size());
  prog.filter = const_cast<sock_filter*>(program.data());  // the kernel copies it
  if (program.size() > BPF_MAXINSNS ||
      setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &prog, sizeof(prog)) != 0) {
    if (error != nullptr) {
      *error = program.size() > BPF_MAXINSNS
                   ? "the filter is longer than BPF_MAXINSNS"
                   : std::string("SO_ATTACH_FILTER: ") + std::strerror(errno);
    }
    return false;
  }
  return true;
}

std::int64_t SocketDrops(int fd) {
  std::uint32_t info[SK_MEMINFO_VARS] = {};
  socklen_t len = sizeof(info);
  if (getsockopt(fd, SOL_SOCKET, SO_MEMINFO, info, &len) != 0 ||
      len < sizeof(std::uint32_t) * (SK_MEMINFO_DROPS + 1)) {
    return -1;
  }
  return info[SK_MEMINFO_DROPS];
}

namespace {

std::string EffectiveUrl(const std::string& given) {
  if (!given.empty()) return given;
  const char* env = std::getenv("LCM_DEFAULT_URL");
  return env != nullptr && *env != '\0' ? env : "udpm://239.255.76.67:7667";
}

}  // namespace

bool UdpmGroup(const std::string& given, in_addr* group) {
  const std::string url = EffectiveUrl(given);
  const std::string scheme = "udpm://";
  if (url.compare(0, scheme.size(), scheme) != 0) return false;
  const std::string rest = url.substr(scheme.size());
  const std::string address = rest.substr(0, rest.find_first_of(":?"));
  return inet_pton(AF_INET, address.c_str(), group) == 1;
}

bool SilenceSocket(int fd, const std::string& url, std::string* error) {
  if (!AttachFilter(fd, DropAllFilter(), error)) return false;
  const int zero = 0;
  setsockopt(fd, IPPROTO_IP, IP_MULTICAST_ALL, &zero, sizeof(zero));
  ip_mreq mreq{};
  if (UdpmGroup(url, &mreq.imr_multiaddr)) {
    mreq.imr_interface.s_addr = htonl(INADDR_ANY);
    setsockopt(fd, IPPROTO_IP, IP_DROP_MEMBERSHIP, &mreq, sizeof(mreq));
  }
  return true;
}

std::uint16_t UdpmPort(const std::string& given) {
  const std::string url = EffectiveUrl(given);
  const std::string scheme = "udpm://";
  if (url.compare(0, scheme.size(), scheme) != 0) return 0;
  const std::string rest = url.substr(scheme.size());
  const std::size_t colon = rest.find(':');
  const std::size_t query = rest.find('?');
  if (colon == std::string::npos || (query != std::string::npos && colon > query)) return 7667;
  const long port = std::strtol(rest.c_str() + colon + 1, nullptr, 10);
  return port > 0 && port < 65536 ? static_cast<std::uint16_t>(port) : 0;
}

}  // namespace dbhg::bus

#include "lcmtypes/bus/direct_receive.h"

#include <cerrno>
#include <cstring>

#include <arpa/inet.h>
#include <fcntl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include "lcmtypes/bus/receive_filter.h"

namespace dbhg::bus {
namespace {

constexpr std::uint32_t kMagicShort = 0x4c433032;  // "LC02"
constexpr std::uint32_t kMagicLong = 0x4c433033;   // "LC03"
constexpr std::size_t kShortHeader = 8;
constexpr std::size_t kLongHeader = 20;
constexpr std::size_t kMaxChannel = 63;  // LCM_MAX_CHANNEL_NAME_LENGTH

std::uint32_t Be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}
std::uint16_t Be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }

// The channel at `p` (at most `room` bytes): its length, or -1 without a NUL within the limit.
long ChannelLength(const std::uint8_t* p, std::size_t room) {
  const std::size_t limit = room < kMaxChannel + 1 ? room : kMaxChannel + 1;
  const void* nul = std::memchr(p, 0, limit);
  return nul == nullptr ? -1 : static_cast<const std::uint8_t*>(nul) - p;
}

bool SameSender(const sockaddr_in& a, const sockaddr_in& b) {
  return a.sin_addr.s_addr == b.sin_addr.s_addr && a.sin_port == b.sin_port;
}

}  // namespace

std::unique_ptr<DirectReceiver> DirectReceiver::Open(const std::string& url, int rcvbuf_bytes,
                                                     std::string* error) {
  auto fail = [&](const std::string& what) -> std::unique_ptr<DirectReceiver> {
    if (error != nullptr) {
      *error = what + (errno != 0 ? std::string(": ") + std::strerror(errno) : std::string());
    }
    return nullptr;
  };
  errno = 0;
  const std::uint16_t port = UdpmPort(url);
  const std::string scheme = "udpm://";
  if (port == 0 || url.compare(0, scheme.size(), scheme) != 0) return fail("not a udpm URL");
  in_addr group_addr{};
  if (!UdpmGroup(url, &group_addr)) return fail("bad group in '" + url + "'");
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail("socket");
  std::unique_ptr<DirectReceiver> r(new DirectReceiver(fd));
  const int one = 1;
  if (setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one)) != 0) return fail("SO_REUSEADDR");
  // The kernel holds what arrives while the thread works (LCM's thread drained it into a ring
  // buffer): SO_RCVBUFFORCE where allowed (root in the namespace), else as much as rmem_max.
  if (rcvbuf_bytes > 0 &&
      setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf_bytes, sizeof(rcvbuf_bytes)) != 0) {
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf_bytes, sizeof(rcvbuf_bytes));
  }
  if (setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &one, sizeof(one)) != 0) return fail("SO_TIMESTAMP");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  addr.sin_port = htons(port);
  if (bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) return fail("bind");
  ip_mreq mreq{};
  mreq.imr_multiaddr = group_addr;
  mreq.imr_interface.s_addr = htonl(INADDR_ANY);
  if (setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof(mreq)) != 0) {
    return fail("IP_ADD_MEMBERSHIP");
  }
  return r;
}

DirectReceiver::DirectReceiver(int fd) : fd_(fd), datagram_(65536) {
  for (Slot& s : slots_) s.data.resize(kMaxFragmented);
}

DirectReceiver::~DirectReceiver() { close(fd_); }

int DirectReceiver::Next(Message* out) noexcept {
  for (;;) {
    sockaddr_in from{};
    iovec vec{datagram_.data(), datagram_.size() - 1};
    msghdr msg{};
    msg.msg_name = &from;
    msg.msg_namelen = sizeof(from);
    msg.msg_iov = &vec;
    msg.msg_iovlen = 1;
    msg.msg_control = control_;
    msg.msg_controllen = sizeof(control_);
    const ssize_t got = recvmsg(fd_, &msg, 0);
    if (got < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
      if (errno == EINTR) continue;
      return -1;
    }
    std::int64_t utime = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMP) {
        timeval tv{};
        std::memcpy(&tv, CMSG_DATA(c), sizeof(tv));
        utime = static_cast<std::int64_t>(tv.tv_sec) * 1000000 + tv.tv_usec;
      }
    }
    if (utime == 0) {
      timeval tv{};
      gettimeofday(&tv, nullptr);
      utime = static_cast<std::int64_t>(tv.tv_sec) * 1000000 + tv.tv_usec;
    }
    const auto size = static_cast<std::size_t>(got);
    if (size < kShortHeader) {
      ++discarded_;
      continue;
    }
    const std::uint32_t magic = Be32(datagram_.data());
    if (magic == kMagicShort) {
      std::uint8_t* channel = datagram_.data() + kShortHeader;
      const long len = ChannelLength(channel, size - kShortHeader);
      if (len <= 0) {
        ++discarded_;
        continue;
      }
      out->channel = reinterpret_cast<const char*>(channel);
      out->data = channel + len + 1;
      out->size = size - kShortHeader - static_cast<std::size_t>(len) - 1;
      out->recv_utime = utime;
      return 1;
    }
    if (magic == kMagicLong && size >= kLongHeader && Fragment(size, from, utime, out) == 1) {
      return 1;
    }
    if (magic != kMagicLong) ++discarded_;
  }
}

// A fragment, as LCM 1.3.1 reassembles them: one buffer per sender, started by fragment 0 and
// dropped when a fragment of another message from that sender arrives first.
int DirectReceiver::Fragment(std::size_t size, const sockaddr_in& from, std::int64_t utime,
                             Message* out) {
  const std::uint8_t* h = datagram_.data();
  const std::uint32_t seqno = Be32(h + 4);
  const std::uint32_t msg_size = Be32(h + 8);
  const std::uint32_t offset = Be32(h + 12);
  const std::uint16_t fragment_no = Be16(h + 16);
  const std::uint16_t fragments = Be16(h + 18);
  Slot* slot = nullptr;
  for (Slot& s : slots_) {
    if (s.used && SameSender(s.from, from)) slot = &s;
  }
  if (slot != nullptr && (slot->seqno != seqno || slot->size != msg_size)) {
    slot->used = false;  // a message from this sender lost fragments
    ++discarded_;
    slot = nullptr;
  }
  const std::uint8_t* payload = h + kLongHeader;
  std::size_t payload_size = size - kLongHeader;
  if (slot == nullptr) {
    if (fragment_no != 0) {
      ++discarded_;  // the rest of a message whose start this socket did not keep
      return 0;
    }
    const long len = ChannelLength(payload, payload_size);
    if (len <= 0 || msg_size > kMaxFragmented || fragments == 0) {
      ++discarded_;
      return 0;
    }
    // A free slot, or the one used longest ago.
    slot = &slots_[0];
    for (Slot& s : slots_) {
      if (!s.used) {
        slot = &s;
        break;
      }
      if (s.last_use < slot->last_use) slot = &s;
    }
    if (slot->used) ++discarded_;
    slot->used = true;
    slot->from = from;
    slot->seqno = seqno;
    slot->size = msg_size;
    slot->remaining = fragments;
    std::memcpy(slot->channel, payload, static_cast<std::size_t>(len) + 1);
    payload += len + 1;
    payload_size -= static_cast<std::size_t>(len) + 1;
  }
  slot->last_use = ++uses_;
  if (std::size_t{offset} + payload_size > slot->size) {
    slot->used = false;
    ++discarded_;
    return 0;
  }
  std::memcpy(slot->data.data() + offset, payload, payload_size);
  if (--slot->remaining > 0) return 0;
  slot->used = false;
  out->channel = slot->channel;
  out->data = slot->data.data();
  out->size = slot->size;
  out->recv_utime = utime;
  return 1;
}

}  // namespace dbhg::bus

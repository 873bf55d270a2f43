// dbhg_linkemu: an impaired link between two network interfaces, for the two-host harness
// (tools/twohost-run). The machines' kernels have no netem qdisc, so this process is the link:
// it receives every datagram of one multicast group and port on each interface and sends it out
// of the other, after a seeded delay and jitter, and drops it with the probability that at least
// one of its IP fragments is lost, each fragment independently with --loss (a datagram larger
// than the MTU is lost whenever any fragment is, as on a real lossy link).
//   dbhg_linkemu --a IFACE --b IFACE [--group ADDR] [--port N] [--loss P] [--delay-ms D]
//                [--jitter-ms J] [--seed N] [--mtu BYTES] [--stats FILE]
// Runs until SIGINT/SIGTERM; prints its counts on stderr (and as JSON to --stats) at the end.
//
// A datagram's delay runs from when the kernel received it (SO_TIMESTAMPNS), not from when this
// process read it: on a loaded machine the process may not run for seconds, and a backlog read in
// one burst would otherwise get one arrival time, the jitter would shuffle datagrams sent
// seconds apart, and the receivers' stamp rule would drop the older ones (docs/LINKS.md, "The
// stamps that went back"). A link delays and reorders by its jitter only.

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include <arpa/inet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "common/cli.h"
#include "common/json.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

[[noreturn]] void Bad(const std::string& what) { dbhg::cli::Fail("dbhg_linkemu", what); }

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "dbhg_linkemu: %s: %s\n", what.c_str(), std::strerror(errno));
  std::exit(1);
}

constexpr char kAbout[] =
    "usage: dbhg_linkemu --a IFACE --b IFACE [--group ADDR] [--port N] [--loss P]\n"
    "                    [--delay-ms D] [--jitter-ms J] [--seed N] [--mtu BYTES] [--stats FILE]\n"
    "Forwards every datagram of the multicast group (default 239.255.76.67) and port (default\n"
    "7667, LCM's) between interfaces A and B, each direction with the same impairment.";

using Clock = std::chrono::steady_clock;

struct Side {
  std::string iface;
  unsigned index = 0;
  int recv_fd = -1;
  int send_fd = -1;
  in_addr address{};  // the interface's own address (datagrams from it are not forwarded)
};

struct Pending {
  Clock::time_point due;
  std::uint64_t order;  // ties keep arrival order
  int to;               // 0: out of A, 1: out of B
  std::vector<std::uint8_t> data;
  bool operator>(const Pending& o) const { return due != o.due ? due > o.due : order > o.order; }
};

struct Counts {
  std::uint64_t received = 0, forwarded = 0, dropped = 0, bytes = 0, fragments = 0;
};

in_addr InterfaceAddress(const std::string& iface) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  ifreq req{};
  std::snprintf(req.ifr_name, IFNAMSIZ, "%s", iface.c_str());
  if (ioctl(fd, SIOCGIFADDR, &req) != 0) Fail("interface " + iface + " has no IPv4 address");
  close(fd);
  return reinterpret_cast<sockaddr_in*>(&req.ifr_addr)->sin_addr;
}

void Open(Side* s, in_addr group, std::uint16_t port) {
  s->index = if_nametoindex(s->iface.c_str());
  if (s->index == 0) Bad("no interface '" + s->iface + "'");
  s->address = InterfaceAddress(s->iface);
  s->recv_fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (s->recv_fd < 0) Fail("socket");
  const int one = 1;
  setsockopt(s->recv_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (setsockopt(s->recv_fd, SOL_SOCKET, SO_BINDTODEVICE, s->iface.c_str(),
                 static_cast<socklen_t>(s->iface.size())) != 0) {
    Fail("SO_BINDTODEVICE " + s->iface);
  }
  const int big = 4 << 20;
  setsockopt(s->recv_fd, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
  if (setsockopt(s->recv_fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) != 0) {
    Fail("SO_TIMESTAMPNS on " + s->iface);
  }
  sockaddr_in bind_addr{};
  bind_addr.sin_family = AF_INET;
  bind_addr.sin_port = htons(port);
  bind_addr.sin_addr.s_addr = htonl(INADDR_ANY);
  if (bind(s->recv_fd, reinterpret_cast<sockaddr*>(&bind_addr), sizeof bind_addr) != 0) {
    Fail("bind port " + std::to_string(port) + " on " + s->iface);
  }
  ip_mreqn join{};
  join.imr_multiaddr = group;
  join.imr_ifindex = static_cast<int>(s->index);
  if (setsockopt(s->recv_fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &join, sizeof join) != 0) {
    Fail("joining the group on " + s->iface);
  }
  s->send_fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (s->send_fd < 0) Fail("socket");
  ip_mreqn out{};
  out.imr_ifindex = static_cast<int>(s->index);
  if (setsockopt(s->send_fd, IPPROTO_IP, IP_MULTICAST_IF, &out, sizeof out) != 0) {
    Fail("IP_MULTICAST_IF " + s->iface);
  }
  const unsigned char ttl = 1, loop = 0;
  setsockopt(s->send_fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
  setsockopt(s->send_fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop);
  setsockopt(s->send_fd, SOL_SOCKET, SO_SNDBUF, &big, sizeof big);
}

// IP fragments of a UDP datagram of `payload` bytes over a link of `mtu`: the IP payload is
// the UDP header and the data, each fragment carries a multiple of 8 bytes of it.
int Fragments(std::size_t payload, int mtu) {
  const std::size_t per = static_cast<std::size_t>((mtu - 20) / 8 * 8);
  return static_cast<int>((payload + 8 + per - 1) / per);
}

/// Reads one datagram into `buffer`; `*arrival` is when the kernel received it, on Clock.
ssize_t Receive(int fd, std::vector<std::uint8_t>* buffer, sockaddr_in* from,
                Clock::time_point* arrival) {
  iovec iov{buffer->data(), buffer->size()};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  msghdr msg{};
  msg.msg_name = from;
  msg.msg_namelen = sizeof *from;
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = recvmsg(fd, &msg, 0);
  const Clock::time_point now = Clock::now();
  *arrival = now;
  if (n < 0) return n;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_TIMESTAMPNS) continue;
    timespec stamp{};
    std::memcpy(&stamp, CMSG_DATA(c), sizeof stamp);
    timespec wall{};
    clock_gettime(CLOCK_REALTIME, &wall);
    // How long the datagram waited in the socket (the kernel stamps with CLOCK_REALTIME).
    const long long waited_ns =
        (static_cast<long long>(wall.tv_sec) - stamp.tv_sec) * 1'000'000'000LL +
        (wall.tv_nsec - stamp.tv_nsec);
    if (waited_ns > 0) *arrival = now - std::chrono::nanoseconds(waited_ns);
  }
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  Side sides[2];
  std::string group_text = "239.255.76.67";
  int port = 7667;
  double loss = 0.0, delay_ms = 0.0, jitter_ms = 0.0;
  std::uint64_t seed = 1;
  int mtu = 1500;
  std::string stats;
  dbhg::cli::Program program("dbhg_linkemu", kAbout);
  CLI::App& app = program.app();
  app.add_option("--a", sides[0].iface, "interface A (required)");
  app.add_option("--b", sides[1].iface, "interface B (required)");
  app.add_option("--group", group_text, "the multicast group (default 239.255.76.67)");
  app.add_option("--port", port, "the UDP port (default 7667)")
      ->check(dbhg::cli::Integer(1, 65535));
  app.add_option("--loss", loss,
                 "each IP fragment lost with probability P (0..1, default 0); a datagram of n "
                 "fragments arrives with probability (1-P)^n")
      ->check(dbhg::cli::Number(0.0, 1.0));
  app.add_option("--delay-ms", delay_ms, "one-way delay (default 0)")
      ->check(dbhg::cli::Number(0.0, 10000.0));
  app.add_option("--jitter-ms", jitter_ms,
                 "added to each datagram's delay, uniform in [-J, J] (default 0; datagrams may "
                 "overtake each other, as with netem)")
      ->check(dbhg::cli::Number(0.0, 10000.0));
  app.add_option("--seed", seed, "the random draws (default 1)")
      ->check(dbhg::cli::Integer(0, 1'000'000'000'000'000));
  app.add_option("--mtu", mtu, "the link's MTU for the fragment count (default 1500)")
      ->check(dbhg::cli::Integer(576, 65535));
  app.add_option("--stats", stats, "write the counts there as JSON when stopped");
  if (auto rc = program.Parse(argc, argv)) return *rc;
  if (sides[0].iface.empty() || sides[1].iface.empty()) Bad("--a and --b are required");
  if (jitter_ms > delay_ms) Bad("--jitter-ms must not exceed --delay-ms");
  in_addr group{};
  if (inet_pton(AF_INET, group_text.c_str(), &group) != 1) Bad("--group: not an IPv4 address");
  for (Side& s : sides) Open(&s, group, static_cast<std::uint16_t>(port));
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::fprintf(stderr,
               "dbhg_linkemu: %s <-> %s, group %s:%d, loss %.3f per fragment, delay %.1f ms, "
               "jitter %.1f ms, seed %llu, MTU %d\n",
               sides[0].iface.c_str(), sides[1].iface.c_str(), group_text.c_str(), port, loss,
               delay_ms, jitter_ms, static_cast<unsigned long long>(seed), mtu);

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::priority_queue<Pending, std::vector<Pending>, std::greater<Pending>> queue;
  Counts counts[2];  // by direction: [0] A to B, [1] B to A
  std::uint64_t order = 0;
  std::vector<std::uint8_t> buffer(65536);
  sockaddr_in dest{};
  dest.sin_family = AF_INET;
  dest.sin_port = htons(static_cast<std::uint16_t>(port));
  dest.sin_addr = group;
  while (g_stop == 0) {
    int timeout_ms = 100;
    if (!queue.empty()) {
      const auto wait =
          std::chrono::duration_cast<std::chrono::milliseconds>(queue.top().due - Clock::now());
      timeout_ms = static_cast<int>(std::clamp<long long>(wait.count(), 0, 100));
    }
    pollfd fds[2] = {{sides[0].recv_fd, POLLIN, 0}, {sides[1].recv_fd, POLLIN, 0}};
    const int ready = poll(fds, 2, timeout_ms);
    if (ready < 0 && errno != EINTR) Fail("poll");
    for (int s = 0; s < 2 && ready > 0; ++s) {
      if ((fds[s].revents & POLLIN) == 0) continue;
      sockaddr_in from{};
      Clock::time_point arrival;
      const ssize_t n = Receive(sides[s].recv_fd, &buffer, &from, &arrival);
      if (n < 0) continue;
      // Our own sends never come back (IP_MULTICAST_LOOP off); skip anything from this host.
      if (from.sin_addr.s_addr == sides[0].address.s_addr ||
          from.sin_addr.s_addr == sides[1].address.s_addr) {
        continue;
      }
      Counts& c = counts[s];
      ++c.received;
      const int frags = Fragments(static_cast<std::size_t>(n), mtu);
      c.fragments += static_cast<std::uint64_t>(frags);
      bool lost = false;
      for (int f = 0; f < frags; ++f) lost = (unit(rng) < loss) || lost;  // one draw a fragment
      const double jitter = jitter_ms > 0 ? (2.0 * unit(rng) - 1.0) * jitter_ms : 0.0;
      if (lost) {
        ++c.dropped;
        continue;
      }
      Pending p;
      p.due =
          arrival + std::chrono::microseconds(static_cast<long long>((delay_ms + jitter) * 1000.0));
      p.order = order++;
      p.to = 1 - s;
      p.data.assign(buffer.begin(), buffer.begin() + n);
      queue.push(std::move(p));
    }
    while (!queue.empty() && queue.top().due <= Clock::now()) {
      const Pending& p = queue.top();
      if (sendto(sides[p.to].send_fd, p.data.data(), p.data.size(), 0,
                 reinterpret_cast<const sockaddr*>(&dest), sizeof dest) >= 0) {
        Counts& c = counts[1 - p.to];
        ++c.forwarded;
        c.bytes += p.data.size();
      }
      queue.pop();
    }
  }
  const char* names[2] = {"a_to_b", "b_to_a"};
  dbhg::json::Json json = dbhg::json::Json::object();
  for (int d = 0; d < 2; ++d) {
    const Counts& c = counts[d];
    std::fprintf(
        stderr,
        "dbhg_linkemu: %s: %llu datagrams received (%llu fragments), %llu forwarded "
        "(%llu bytes), %llu dropped\n",
        names[d], static_cast<unsigned long long>(c.received),
        static_cast<unsigned long long>(c.fragments), static_cast<unsigned long long>(c.forwarded),
        static_cast<unsigned long long>(c.bytes), static_cast<unsigned long long>(c.dropped));
    json[names[d]] = {{"received", c.received},
                      {"fragments", c.fragments},
                      {"forwarded", c.forwarded},
                      {"dropped", c.dropped}};
  }
  if (!stats.empty()) std::ofstream(stats) << dbhg::json::Dump(json) << "\n";
  return 0;
}

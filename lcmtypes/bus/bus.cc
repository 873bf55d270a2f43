#include "lcmtypes/bus/bus.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <poll.h>
#include <regex.h>

#include "lcmtypes/bus/receive_filter.h"

namespace dbhg::bus {
namespace {

// LCM subscribes to a regular expression; a name of these characters matches only itself.
bool IsPlainName(const char* channel) {
  if (*channel == '\0') return false;
  for (const char* c = channel; *c != '\0'; ++c) {
    const bool plain = (*c >= 'A' && *c <= 'Z') || (*c >= 'a' && *c <= 'z') ||
                       (*c >= '0' && *c <= '9') || *c == '_' || *c == '/' || *c == '-';
    if (!plain) return false;
  }
  return true;
}

// LCM's receive buffer request is the kernel's default; the direct socket holds a frame's burst
// while its thread works (a lockstep frame is tens of kilobytes, republications included).
constexpr int kDirectReceiveBufferBytes = 4 * 1024 * 1024;

}  // namespace

/// One subscription: LCM's, and what direct reception dispatches to.
struct Bus::Route {
  std::string channel;
  bool pattern = false;
  regex_t regex{};  // when `pattern`: `^(channel)$`, as LCM matches
  lcm_subscription_t* subscription = nullptr;
  lcm_msg_handler_t handler = nullptr;
  void* user = nullptr;
  ~Route() {
    if (pattern) regfree(&regex);
  }
};

Bus::Bus(lcm_t* lcm, std::string url)
    : lcm_(lcm), url_(std::move(url)), udpm_port_(UdpmPort(url_)) {}

std::unique_ptr<Bus> Bus::Open(const std::string& url, std::string* error) {
  lcm_t* lcm = lcm_create(url.c_str());
  if (lcm == nullptr) {
    if (error != nullptr) *error = "LCM refused the URL '" + url + "' (see lcm_create)";
    return nullptr;
  }
  return std::unique_ptr<Bus>(new Bus(lcm, url));
}

Bus::~Bus() {
  direct_.reset();
  lcm_destroy(lcm_);
}

lcm_subscription_t* Bus::Subscribe(const char* channel, lcm_msg_handler_t handler, void* user) {
  auto route = std::make_unique<Route>();
  route->channel = channel;
  route->handler = handler;
  route->user = user;
  if (!IsPlainName(channel)) {
    route->pattern = true;
    const std::string anchored = "^(" + route->channel + ")$";
    if (regcomp(&route->regex, anchored.c_str(), REG_EXTENDED | REG_NOSUB) != 0) {
      route->pattern = false;  // LCM will refuse it too
      return nullptr;
    }
  }
  // LCM opens its receive socket at the first subscription: the one socket bound to the port
  // that was not there before is this bus's (another bus of this process has its own).
  const bool find_socket = recv_fd_ < 0 && udpm_port_ != 0;
  std::vector<int> before;
  if (find_socket) before = SocketsBoundTo(udpm_port_);
  route->subscription = lcm_subscribe(lcm_, channel, handler, user);
  if (route->subscription == nullptr) return nullptr;
  if (find_socket) {
    std::vector<int> fresh;
    for (int fd : SocketsBoundTo(udpm_port_)) {
      if (std::find(before.begin(), before.end(), fd) == before.end()) fresh.push_back(fd);
    }
    if (fresh.size() == 1) recv_fd_ = fresh.front();
    // Direct reception: LCM's socket, new at this subscription, must not wake its thread.
    if (direct_ != nullptr && recv_fd_ >= 0) SilenceSocket(recv_fd_, url_, nullptr);
  }
  if (route->pattern) any_pattern_ = true;
  lcm_subscription_t* s = route->subscription;
  routes_.push_back(std::move(route));
  if (filtering_ && !ApplyFilter(nullptr)) filtering_ = false;
  return s;
}

void Bus::Unsubscribe(lcm_subscription_t* subscription) {
  if (subscription == nullptr) return;
  lcm_unsubscribe(lcm_, subscription);
  routes_.erase(std::remove_if(routes_.begin(), routes_.end(),
                               [&](const std::unique_ptr<Route>& r) {
                                 return r->subscription == subscription;
                               }),
                routes_.end());
  // The filter keeps the channel: accepting more than needed is always safe.
}

bool Bus::FilterToSubscriptions(std::string* error) {
  if (udpm_port_ == 0) return true;
  filtering_ = ApplyFilter(error);
  return filtering_;
}

bool Bus::ReceiveDirect(std::string* error) {
  if (udpm_port_ == 0) return true;
  direct_ = DirectReceiver::Open(url_, kDirectReceiveBufferBytes, error);
  if (direct_ == nullptr) return false;
  if (!ApplyFilter(error)) {
    direct_.reset();
    return false;
  }
  filtering_ = true;
  // LCM's thread keeps its socket (lcm_t has no way to stop it) but gets nothing more. Without
  // a subscription yet it has no socket; Subscribe() silences the one it opens.
  if (recv_fd_ >= 0 && !SilenceSocket(recv_fd_, url_, error)) {
    direct_.reset();
    return false;
  }
  return true;
}

bool Bus::ApplyFilter(std::string* error) {
  std::vector<std::string> channels;
  if (!any_pattern_) {
    for (const auto& r : routes_) {
      if (std::find(channels.begin(), channels.end(), r->channel) == channels.end()) {
        channels.push_back(r->channel);
      }
    }
  }
  // Nothing subscribed yet: keep everything rather than nothing (the filter is an optimisation).
  const std::vector<sock_filter> program = BuildChannelFilter(channels);
  if (direct_ != nullptr) return AttachFilter(direct_->fd(), program, error);
  if (recv_fd_ < 0) {
    if (error != nullptr) *error = "LCM's receive socket was not found (no subscription yet?)";
    return false;
  }
  return AttachFilter(recv_fd_, program, error);
}

std::int64_t Bus::KernelDrops() const {
  if (direct_ != nullptr) return SocketDrops(direct_->fd());
  return recv_fd_ < 0 ? -1 : SocketDrops(recv_fd_);
}

int Bus::fileno() const { return direct_ != nullptr ? direct_->fd() : lcm_get_fileno(lcm_); }

int Bus::Dispatch() noexcept {
  DirectReceiver::Message m;
  const int r = direct_->Next(&m);
  if (r <= 0) return r;
  lcm_recv_buf_t rbuf{};
  rbuf.data = const_cast<std::uint8_t*>(m.data);  // LCM's type; handlers only read it
  rbuf.data_size = static_cast<std::uint32_t>(m.size);
  rbuf.recv_utime = m.recv_utime;
  rbuf.lcm = lcm_;
  // In subscription order, as lcm_dispatch_handlers does. Handlers never subscribe or
  // unsubscribe (DESIGN.md section 8); the index is re-checked anyway.
  for (std::size_t i = 0; i < routes_.size(); ++i) {
    const Route& route = *routes_[i];
    const bool match = route.pattern ? regexec(&route.regex, m.channel, 0, nullptr, 0) == 0
                                     : std::strcmp(route.channel.c_str(), m.channel) == 0;
    if (match) route.handler(&rbuf, m.channel, route.user);
  }
  return 1;
}

int Bus::Handle(int timeout_ms) noexcept {
  if (direct_ == nullptr) return lcm_handle_timeout(lcm_, timeout_ms);
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    const int r = Dispatch();
    if (r != 0) return r;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          end - std::chrono::steady_clock::now())
                          .count();
    pollfd p{direct_->fd(), POLLIN, 0};
    const int ready = poll(&p, 1, left > 0 ? static_cast<int>(left) : 0);
    if (ready < 0) return -1;
    if (ready == 0) return 0;
  }
}

int Bus::Drain() noexcept {
  int handled = 0;
  while (Handle(0) > 0) ++handled;
  return handled;
}

void ConfigureReceive(Bus* bus, const char* program, ReceiveMode mode) {
  const char* how_env = std::getenv("DBHG_RECEIVE");
  std::string how = mode == ReceiveMode::kDirect ? "direct" : "filter";
  if (how_env != nullptr && *how_env != '\0') how = how_env;
  if (how == "lcm") return;
  std::string error;
  if (how == "direct") {
    if (bus->ReceiveDirect(&error)) return;
    std::fprintf(stderr, "%s: no direct reception (%s); LCM's receive thread instead\n", program,
                 error.c_str());
  } else if (how != "filter") {
    std::fprintf(stderr, "%s: DBHG_RECEIVE='%s' is not direct, filter or lcm; filter\n", program,
                 how.c_str());
  }
  if (!bus->FilterToSubscriptions(&error)) {
    std::fprintf(stderr, "%s: no receive filter (%s); every datagram reaches LCM\n", program,
                 error.c_str());
  }
}

}  // namespace dbhg::bus

#include "lcmtypes/bus/bus.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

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

}  // namespace

std::unique_ptr<Bus> Bus::Open(const std::string& url, std::string* error) {
  lcm_t* lcm = lcm_create(url.c_str());
  if (lcm == nullptr) {
    if (error != nullptr) *error = "LCM refused the URL '" + url + "' (see lcm_create)";
    return nullptr;
  }
  return std::unique_ptr<Bus>(new Bus(lcm, UdpmPort(url)));
}

lcm_subscription_t* Bus::Subscribe(const char* channel, lcm_msg_handler_t handler, void* user) {
  // LCM opens its receive socket at the first subscription: the one socket bound to the port
  // that was not there before is this bus's (another bus of this process has its own).
  const bool find_socket = recv_fd_ < 0 && udpm_port_ != 0;
  std::vector<int> before;
  if (find_socket) before = SocketsBoundTo(udpm_port_);
  lcm_subscription_t* s = lcm_subscribe(lcm_, channel, handler, user);
  if (s == nullptr) return nullptr;
  if (find_socket) {
    std::vector<int> fresh;
    for (int fd : SocketsBoundTo(udpm_port_)) {
      if (std::find(before.begin(), before.end(), fd) == before.end()) fresh.push_back(fd);
    }
    if (fresh.size() == 1) recv_fd_ = fresh.front();
  }
  if (!IsPlainName(channel)) {
    any_pattern_ = true;
  } else if (std::find(channels_.begin(), channels_.end(), channel) == channels_.end()) {
    channels_.emplace_back(channel);
  }
  if (filtering_ && !ApplyFilter(nullptr)) filtering_ = false;
  return s;
}

bool Bus::FilterToSubscriptions(std::string* error) {
  if (udpm_port_ == 0) return true;
  filtering_ = ApplyFilter(error);
  return filtering_;
}

bool Bus::ApplyFilter(std::string* error) {
  if (recv_fd_ < 0) {
    if (error != nullptr) *error = "LCM's receive socket was not found (no subscription yet?)";
    return false;
  }
  const std::vector<std::string> none;
  return AttachFilter(recv_fd_, BuildChannelFilter(any_pattern_ ? none : channels_), error);
}

void FilterReceive(Bus* bus, const char* program) {
  const char* off = std::getenv("DBHG_NO_RECEIVE_FILTER");
  if (off != nullptr && std::string(off) == "1") return;
  std::string error;
  if (!bus->FilterToSubscriptions(&error)) {
    std::fprintf(stderr, "%s: no receive filter (%s); every datagram reaches LCM\n", program,
                 error.c_str());
  }
}

std::int64_t Bus::KernelDrops() const { return recv_fd_ < 0 ? -1 : SocketDrops(recv_fd_); }

Bus::~Bus() { lcm_destroy(lcm_); }

int Bus::Handle(int timeout_ms) noexcept { return lcm_handle_timeout(lcm_, timeout_ms); }

int Bus::Drain() noexcept {
  int handled = 0;
  while (lcm_handle_timeout(lcm_, 0) > 0) ++handled;
  return handled;
}

}  // namespace dbhg::bus

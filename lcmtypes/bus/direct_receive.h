#pragma once

// Receiving a udpm bus in the thread that handles it (docs/RUNTIME.md, "The lockstep stack").
//
// LCM 1.3.1 receives in a thread of its own: each datagram wakes that thread (select, recvmsg,
// a ring buffer, a mutex), which then writes a pipe that wakes the handling thread (select, read,
// the mutex again). A DirectReceiver is a socket of its own on the bus's group and port, read by
// the handling thread itself: one wake-up per burst of datagrams instead of two per datagram, no
// pipe, no lock. It speaks LCM's wire format (the "LC02" message in one datagram; "LC03"
// fragments, reassembled per sender as LCM does), so that what a handler gets is what LCM would
// have given it, in the same order: the datagrams of one socket, in the order the kernel queued
// them. Sending stays LCM's (lcm_publish): the bus traffic does not change.
//
// Fixed memory: the datagram buffer and kFragmentSlots reassembly buffers of kMaxFragmented
// bytes are allocated when it opens; reading never allocates. A fragmented message larger than
// kMaxFragmented (none of this project's: every one fits a datagram) is dropped and counted.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <netinet/in.h>

namespace dbhg::bus {

class DirectReceiver {
 public:
  static constexpr std::size_t kFragmentSlots = 4;
  static constexpr std::size_t kMaxFragmented = 256 * 1024;

  /// One complete message; the pointers stay valid until the next Next().
  struct Message {
    const char* channel = nullptr;
    const std::uint8_t* data = nullptr;
    std::size_t size = 0;
    std::int64_t recv_utime = 0;  ///< the kernel's receive time (SO_TIMESTAMP), wall clock [us]
  };

  /// Joins the group of a udpm URL (`udpm://GROUP:PORT?...`) on a socket of its own, bound as
  /// LCM binds (any address, the port, SO_REUSEADDR), non-blocking, with a receive buffer of
  /// `rcvbuf_bytes`. @return nullptr with `*error` set when the URL is not udpm or a socket call
  /// failed.
  static std::unique_ptr<DirectReceiver> Open(const std::string& url, int rcvbuf_bytes,
                                              std::string* error);
  ~DirectReceiver();
  DirectReceiver(const DirectReceiver&) = delete;
  DirectReceiver& operator=(const DirectReceiver&) = delete;

  int fd() const { return fd_; }
  /// Reads what is waiting until a message is complete. @return 1 with `*out` filled, 0 when the
  /// socket has nothing more (a fragment may be pending), -1 on a socket error.
  int Next(Message* out) noexcept;
  /// Datagrams that were not LCM's, or were malformed, or fragments dropped.
  std::uint64_t discarded() const { return discarded_; }

 private:
  struct Slot {
    bool used = false;
    sockaddr_in from{};
    std::uint32_t seqno = 0;
    std::uint32_t size = 0;
    std::uint32_t remaining = 0;
    std::uint64_t last_use = 0;
    char channel[64] = {};
    std::vector<std::uint8_t> data;
  };
  explicit DirectReceiver(int fd);
  int Fragment(std::size_t size, const sockaddr_in& from, std::int64_t utime, Message* out);

  int fd_;
  std::vector<std::uint8_t> datagram_;
  Slot slots_[kFragmentSlots];
  std::uint64_t uses_ = 0;
  std::uint64_t discarded_ = 0;
  alignas(8) char control_[64] = {};
};

}  // namespace dbhg::bus

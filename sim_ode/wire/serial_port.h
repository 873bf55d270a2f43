#pragma once

// Serial lines for the wire protocols: a raw, non-blocking port (a real /dev/ttyS* or a
// pseudo-terminal) and the pseudo-terminal pair p2at_sim --serial-pty offers to clients.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace dbhg::wire {

/// A file descriptor in raw mode (8N1, no echo, no flow control), non-blocking, closed on
/// destruction.
class SerialPort {
 public:
  SerialPort() = default;
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  /// Opens `path` at `baud` (9600, 19200, 38400, 57600, 115200, 500000). @return false with the
  /// reason in `*error`.
  bool Open(const std::string& path, int baud, std::string* error);
  /// Changes the line speed (the LMS200 switches after its mode change). @return false if refused.
  bool SetBaud(int baud);
  /// Reads what is waiting, at most `max`, appending to `out`. @return bytes read (0: none
  /// waiting), -1 on an error such as the other side of a pseudo-terminal hanging up.
  int Read(std::vector<std::uint8_t>* out, std::size_t max = 4096);
  /// Writes all of `data` (waiting up to 200 ms for room). @return false if it could not.
  bool Write(const std::vector<std::uint8_t>& data);
  /// Discards unread input and unsent output.
  void Flush();
  int fd() const { return fd_; }
  bool is_open() const { return fd_ >= 0; }
  void Close();

 private:
  friend class PtyPair;
  int fd_ = -1;
};

/// A pseudo-terminal: the master side (this process plays the device) and the slave path a
/// client opens as it would a serial port. The slave is held open in raw mode so that reading
/// the master never sees a hang-up while no client is attached.
class PtyPair {
 public:
  ~PtyPair();
  /// @return false with the reason in `*error`.
  bool Open(std::string* error);
  SerialPort& master() { return master_; }
  const std::string& slave_path() const { return slave_path_; }

 private:
  SerialPort master_;
  int slave_fd_ = -1;
  std::string slave_path_;
};

/// True when `baud` is one SerialPort accepts.
bool SupportedBaud(int baud);

}  // namespace dbhg::wire

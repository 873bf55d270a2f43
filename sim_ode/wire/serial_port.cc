#include "sim_ode/wire/serial_port.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

namespace dbhg::wire {
namespace {

speed_t SpeedOf(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 500000:
      return B500000;
    default:
      return B0;
  }
}

bool MakeRaw(int fd, int baud) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) return false;
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (baud > 0) {
    cfsetispeed(&t, SpeedOf(baud));
    cfsetospeed(&t, SpeedOf(baud));
  }
  return tcsetattr(fd, TCSANOW, &t) == 0;
}

}  // namespace

bool SupportedBaud(int baud) { return SpeedOf(baud) != B0; }

SerialPort::~SerialPort() { Close(); }

void SerialPort::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool SerialPort::Open(const std::string& path, int baud, std::string* error) {
  Close();
  if (!SupportedBaud(baud)) {
    *error = "unsupported baud rate " + std::to_string(baud);
    return false;
  }
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    *error = std::strerror(errno);
    return false;
  }
  if (!MakeRaw(fd_, baud)) {
    *error = std::string("not a serial line: ") + std::strerror(errno);
    Close();
    return false;
  }
  Flush();
  return true;
}

bool SerialPort::SetBaud(int baud) { return fd_ >= 0 && SupportedBaud(baud) && MakeRaw(fd_, baud); }

int SerialPort::Read(std::vector<std::uint8_t>* out, std::size_t max) {
  if (fd_ < 0) return -1;
  std::uint8_t buf[4096];
  const ssize_t n = ::read(fd_, buf, std::min(max, sizeof(buf)));
  if (n > 0) {
    out->insert(out->end(), buf, buf + n);
    return static_cast<int>(n);
  }
  // A raw tty with VMIN = VTIME = 0 reads 0 bytes when nothing waits: not an end of file.
  if (n == 0 || errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return 0;
  return -1;  // EIO: the other side hung up
}

bool SerialPort::Write(const std::vector<std::uint8_t>& data) {
  if (fd_ < 0) return false;
  std::size_t done = 0;
  int waits = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd_, data.data() + done, data.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) && waits++ < 4) {
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, 50);
      continue;
    }
    return false;
  }
  return true;
}

void SerialPort::Flush() {
  if (fd_ >= 0) tcflush(fd_, TCIOFLUSH);
}

PtyPair::~PtyPair() {
  if (slave_fd_ >= 0) ::close(slave_fd_);
}

bool PtyPair::Open(std::string* error) {
  const int m = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (m < 0 || ::grantpt(m) != 0 || ::unlockpt(m) != 0) {
    *error = std::string("cannot create a pseudo-terminal: ") + std::strerror(errno);
    if (m >= 0) ::close(m);
    return false;
  }
  const char* name = ::ptsname(m);
  if (name == nullptr) {
    *error = std::string("ptsname: ") + std::strerror(errno);
    ::close(m);
    return false;
  }
  slave_path_ = name;
  master_.fd_ = m;
  slave_fd_ = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (slave_fd_ < 0 || !MakeRaw(slave_fd_, 9600)) {
    *error = "cannot open " + slave_path_ + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

}  // namespace dbhg::wire

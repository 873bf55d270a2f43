#include "core/controller/pose_state.h"

#include <cerrno>
#include <cmath>
#include <cstring>

#include <fcntl.h>
#include <unistd.h>

namespace dbhg::controller {
namespace {

constexpr std::uint64_t kMagic = 0x31534f5047425544ULL;  // "DUBGPOS1"

struct Record {
  std::uint64_t magic;
  double x_m;
  double y_m;
  double theta_rad;
  std::uint64_t check;
};

std::uint64_t Check(const Record& r) {
  std::uint64_t words[4];
  std::memcpy(&words[0], &r.magic, 8);
  std::memcpy(&words[1], &r.x_m, 8);
  std::memcpy(&words[2], &r.y_m, 8);
  std::memcpy(&words[3], &r.theta_rad, 8);
  std::uint64_t h = 0x9e3779b97f4a7c15ULL;
  for (std::uint64_t w : words) h = (h ^ w) * 0x100000001b3ULL;
  return h;
}

}  // namespace

PoseStateFile::~PoseStateFile() {
  if (fd_ >= 0) ::close(fd_);
}

bool PoseStateFile::Open(const std::string& path, std::optional<core::Pose2>* saved,
                         std::string* error) {
  saved->reset();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    *error = path + ": " + std::strerror(errno);
    return false;
  }
  Record r{};
  if (::pread(fd_, &r, sizeof r, 0) == static_cast<ssize_t>(sizeof r) && r.magic == kMagic &&
      r.check == Check(r) && std::isfinite(r.x_m) && std::isfinite(r.y_m) &&
      std::isfinite(r.theta_rad)) {
    *saved = core::Pose2{r.x_m, r.y_m, r.theta_rad};
  }
  return true;
}

bool PoseStateFile::Save(const core::Pose2& c) noexcept {
  if (fd_ < 0) return false;
  Record r{kMagic, c.x_m, c.y_m, c.theta_rad, 0};
  r.check = Check(r);
  return ::pwrite(fd_, &r, sizeof r, 0) == static_cast<ssize_t>(sizeof r);
}

}  // namespace dbhg::controller

#include "core/controller/pose_state.h"

#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <type_traits>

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

std::uint64_t Hash(const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = 0x9e3779b97f4a7c15ULL;
  for (std::size_t i = 0; i < bytes; i += 8) {
    std::uint64_t w = 0;
    std::memcpy(&w, p + i, bytes - i < 8 ? bytes - i : 8);
    h = (h ^ w) * 0x100000001b3ULL;
  }
  return h;
}

std::uint64_t Check(const Record& r) { return Hash(&r, offsetof(Record, check)); }

// The visit grid's record follows the correction's. Its magic carries the grid's size, so a
// file written by a build with another grid layout is not taken.
static_assert(std::is_trivially_copyable_v<core::VisitGrid>, "the grid is saved as its bytes");
constexpr std::uint64_t kVisitsMagic = 0x3153495647425544ULL ^ (sizeof(core::VisitGrid) << 40);
constexpr off_t kVisitsOffset = 64;
static_assert(sizeof(Record) <= kVisitsOffset, "the records do not overlap");

}  // namespace

struct PoseStateFile::VisitsRecord {
  std::uint64_t magic{};
  core::VisitGrid grid;
  std::uint64_t check{};

  std::uint64_t Sum() const noexcept {
    return Hash(&magic, sizeof magic) ^ Hash(&grid, sizeof grid);
  }
};

PoseStateFile::PoseStateFile() = default;

PoseStateFile::~PoseStateFile() {
  if (fd_ >= 0) ::close(fd_);
}

bool PoseStateFile::Open(const std::string& path, std::optional<core::Pose2>* saved,
                         std::string* error) {
  saved->reset();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  visits_ = std::make_unique<VisitsRecord>();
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

bool PoseStateFile::LoadVisits(core::VisitGrid* visits) const noexcept {
  if (fd_ < 0) return false;
  VisitsRecord& r = *visits_;
  if (::pread(fd_, &r, sizeof r, kVisitsOffset) != static_cast<ssize_t>(sizeof r) ||
      r.magic != kVisitsMagic || r.check != r.Sum()) {
    return false;
  }
  *visits = r.grid;
  return true;
}

bool PoseStateFile::Save(const core::Pose2& c, const core::VisitGrid* visits) noexcept {
  if (fd_ < 0) return false;
  Record r{kMagic, c.x_m, c.y_m, c.theta_rad, 0};
  r.check = Check(r);
  bool ok = ::pwrite(fd_, &r, sizeof r, 0) == static_cast<ssize_t>(sizeof r);
  if (visits != nullptr) {
    VisitsRecord& v = *visits_;
    v.magic = kVisitsMagic;
    std::memcpy(static_cast<void*>(&v.grid), visits, sizeof v.grid);
    v.check = v.Sum();
    ok = ::pwrite(fd_, &v, sizeof v, kVisitsOffset) == static_cast<ssize_t>(sizeof v) && ok;
  }
  return ok;
}

}  // namespace dbhg::controller

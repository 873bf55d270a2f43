#pragma once

// ubf_controller --state-file PATH: the laser odometry's correction (estimate = correction x
// odometry, core/perception/laser_odometry.h), saved at every status the controller publishes
// and loaded when it starts, so that a controller killed and started again keeps its pose
// estimate instead of falling back to the raw odometry (which had drifted by up to a metre in
// the fault trials, docs/RELIABILITY.md). The visit grid and the keyframe are not kept.
// One pwrite of a fixed record per save (magic, x, y, theta, check): no allocation.

#include <cstdint>
#include <optional>
#include <string>

#include "core/state.h"

namespace dbhg::controller {

class PoseStateFile {
 public:
  PoseStateFile() = default;
  ~PoseStateFile();
  PoseStateFile(const PoseStateFile&) = delete;
  PoseStateFile& operator=(const PoseStateFile&) = delete;

  /// Opens (creating) PATH; false with *error when it cannot. *saved: the correction PATH held
  /// (nullopt when it was new, empty or not a whole record).
  bool Open(const std::string& path, std::optional<core::Pose2>* saved, std::string* error);
  /// Overwrites the record. False when the write failed.
  bool Save(const core::Pose2& correction) noexcept;

 private:
  int fd_ = -1;
};

}  // namespace dbhg::controller

#pragma once

// ubf_controller --state-file PATH: the laser odometry's correction (estimate = correction x
// odometry, core/perception/laser_odometry.h), saved at every status the controller publishes
// and loaded when it starts, so that a controller killed and started again keeps its pose
// estimate instead of falling back to the raw odometry (which had drifted by up to a metre in
// the fault trials, docs/RELIABILITY.md). The visit grid (where the robot has been and what its
// laser has seen) is kept too, so a restarted controller does not search again the ground its
// predecessor covered; the keyframe and the scan map are not kept (they are rebuilt from the next
// scans, in the frame the correction restores). Two fixed records, each with a magic and a check
// word, one pwrite each per save: no allocation. A torn or foreign record is not taken.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/state.h"

namespace dbhg::controller {

class PoseStateFile {
 public:
  PoseStateFile();
  ~PoseStateFile();
  PoseStateFile(const PoseStateFile&) = delete;
  PoseStateFile& operator=(const PoseStateFile&) = delete;

  /// Opens (creating) PATH; false with *error when it cannot. *saved: the correction PATH held
  /// (nullopt when it was new, empty or not a whole record).
  bool Open(const std::string& path, std::optional<core::Pose2>* saved, std::string* error);
  /// The visit grid PATH held, into *visits; false (and *visits untouched) when it held none or
  /// not a whole one of this build's layout. Call after Open().
  bool LoadVisits(core::VisitGrid* visits) const noexcept;
  /// Overwrites the records: the correction, and the visit grid when `visits` is given. False
  /// when a write failed.
  bool Save(const core::Pose2& correction, const core::VisitGrid* visits = nullptr) noexcept;

 private:
  struct VisitsRecord;
  int fd_ = -1;
  std::unique_ptr<VisitsRecord> visits_;  ///< a save's grid record, allocated by Open()
};

}  // namespace dbhg::controller

#include "test/fuzz/targets.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace dbhg::fuzz {

const Target* Targets() noexcept {
  static const Target kTargets[] = {
      {"lcm_odometry_t", &FuzzOdometry},
      {"lcm_sonar_t", &FuzzSonar},
      {"lcm_laser_t", &FuzzLaser},
      {"lcm_blobs_t", &FuzzBlobs},
      {"lcm_gripper_t", &FuzzGripper},
      {"lcm_bumpers_t", &FuzzBumpers},
      {"lcm_frame_t", &FuzzFrame},
      {"lcm_cmd_t", &FuzzCmd},
      {"lcm_device_cmd_t", &FuzzDeviceCmd},
      {"lcm_power_t", &FuzzPower},
      {"lcm_truth_t", &FuzzTruth},
      {"lcm_ubf_hierarchy_t", &FuzzHierarchy},
      {"lcm_ubf_chunk_t", &FuzzChunk},
      {"lcm_ubf_status_t", &FuzzUbfStatus},
      {"lcm_op_t", &FuzzOp},
      {"lcm_dbhg_status_t", &FuzzDbhgStatus},
      {"library", &FuzzLibrary},
      {"op_plan", &FuzzOpPlan},
      {"world", &FuzzWorld},
      {"script", &FuzzScript},
      {nullptr, nullptr},
  };
  return kTargets;
}

const Target* FindTarget(const char* name) noexcept {
  for (const Target* t = Targets(); t->name != nullptr; ++t) {
    if (std::strcmp(t->name, name) == 0) return t;
  }
  return nullptr;
}

void Fail(const char* what) noexcept {
  std::fprintf(stderr, "fuzz property broken: %s\n", what);
  std::abort();
}

}  // namespace dbhg::fuzz

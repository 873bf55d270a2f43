#pragma once

// Channel names of DESIGN.md section 2. Each stays at 15 characters or fewer so that LCM's
// handler never allocates a std::string for it (libstdc++'s short-string buffer is 15 chars).

#include <cstddef>

namespace dbhg::bus {

inline constexpr char kChannelOp[] = "DBHG_OP";
inline constexpr char kChannelDbhgStatus[] = "DBHG_STATUS";
inline constexpr char kChannelHierarchy[] = "UBF_HIERARCHY";
inline constexpr char kChannelUbfStatus[] = "UBF_STATUS";
inline constexpr char kChannelCmd[] = "P2AT_CMD";
inline constexpr char kChannelDeviceCmd[] = "P2AT_DEVICE_CMD";
inline constexpr char kChannelPower[] = "P2AT_POWER";
inline constexpr char kChannelOdometry[] = "P2AT_ODOMETRY";
inline constexpr char kChannelSonar[] = "P2AT_SONAR";
inline constexpr char kChannelLaser[] = "P2AT_LASER";
inline constexpr char kChannelBlobs[] = "P2AT_BLOBS";
inline constexpr char kChannelGripper[] = "P2AT_GRIPPER";
inline constexpr char kChannelBumpers[] = "P2AT_BUMPERS";
inline constexpr char kChannelFrame[] = "P2AT_FRAME";
inline constexpr char kChannelTruth[] = "SIM_TRUTH";
/// Lockstep acknowledgements of the participants other than the controller (ack_t).
inline constexpr char kChannelAck[] = "LOCKSTEP_ACK";

/// The default LCM URL of every process: multicast that never leaves the host (ttl=0).
inline constexpr char kDefaultLcmUrl[] = "udpm://239.255.76.67:7667?ttl=0";

namespace internal {
template <std::size_t N>
constexpr bool ShortName(const char (&)[N]) {
  return N - 1 <= 15;
}
}  // namespace internal

static_assert(internal::ShortName(kChannelOp) && internal::ShortName(kChannelDbhgStatus) &&
                  internal::ShortName(kChannelHierarchy) && internal::ShortName(kChannelUbfStatus) &&
                  internal::ShortName(kChannelCmd) && internal::ShortName(kChannelDeviceCmd) &&
                  internal::ShortName(kChannelPower) && internal::ShortName(kChannelOdometry) &&
                  internal::ShortName(kChannelSonar) && internal::ShortName(kChannelLaser) &&
                  internal::ShortName(kChannelBlobs) && internal::ShortName(kChannelGripper) &&
                  internal::ShortName(kChannelBumpers) && internal::ShortName(kChannelFrame) &&
                  internal::ShortName(kChannelTruth) && internal::ShortName(kChannelAck),
              "channel names must fit libstdc++'s short-string buffer");

}  // namespace dbhg::bus

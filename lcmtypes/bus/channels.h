#pragma once

// Channel names of DESIGN.md section 2, and their namespace per robot for a fleet on one bus
// (`--robot NAME`, docs/CONTRACTS.md "A fleet on one bus"). Every name on the bus stays at 15
// characters or fewer so that LCM's handler never allocates a std::string for it (libstdc++'s
// short-string buffer is 15 chars): a robot's channel is `ROBOT/SHORT`, with ROBOT of at most
// 4 characters and SHORT of at most 10, checked here at compile time and at SetRobot().

#include <cstddef>
#include <cstring>
#include <string>
#include <string_view>

namespace dbhg::bus {

inline constexpr std::size_t kMaxChannelName = 15;
inline constexpr std::size_t kMaxRobotName = 4;
inline constexpr std::size_t kMaxShortName = kMaxChannelName - kMaxRobotName - 1;
inline constexpr int kChannelCount = 17;

namespace internal {
constexpr std::size_t Length(const char* s) {
  std::size_t n = 0;
  while (s[n] != '\0') ++n;
  return n;
}
/// The names of this process's robot's channels; set once by SetRobot() before any bus exists.
extern char g_robot_names[kChannelCount][kMaxChannelName + 1];
extern bool g_robot_set;
}  // namespace internal

/// One channel: its name when the bus carries one robot (`base`, DESIGN.md section 2) and its
/// short name under a robot's namespace. Converts to the name this process uses on the bus.
class Channel {
 public:
  constexpr Channel(int index, const char* base, const char* short_name)
      : index_(index), base_(base), short_(short_name) {}

  /// The name on the bus: `base` without a robot, `ROBOT/short` after SetRobot(). The pointer
  /// stays valid for the whole process.
  const char* name() const noexcept {
    return internal::g_robot_set ? internal::g_robot_names[index_] : base_;
  }
  operator const char*() const noexcept { return name(); }  // NOLINT: used as a C string
  constexpr const char* base() const { return base_; }
  constexpr const char* short_name() const { return short_; }
  constexpr int index() const { return index_; }

 private:
  int index_;
  const char* base_;
  const char* short_;
};

// Compare by content (a bare `const char* == Channel` would otherwise compare pointers).
inline bool operator==(std::string_view a, const Channel& b) {
  return a == std::string_view(b.name());
}
inline bool operator==(const char* a, const Channel& b) {
  return a != nullptr && std::string_view(a) == b;
}
inline bool operator==(const std::string& a, const Channel& b) { return std::string_view(a) == b; }
template <class T>
bool operator==(const Channel& a, const T& b) {
  return b == a;
}
template <class T>
bool operator!=(const T& a, const Channel& b) {
  return !(a == b);
}
template <class T>
bool operator!=(const Channel& a, const T& b) {
  return !(b == a);
}

inline constexpr Channel kChannelOp{0, "DBHG_OP", "OP"};
inline constexpr Channel kChannelDbhgStatus{1, "DBHG_STATUS", "SEQ_STATUS"};
inline constexpr Channel kChannelHierarchy{2, "UBF_HIERARCHY", "HIERARCHY"};
inline constexpr Channel kChannelUbfStatus{3, "UBF_STATUS", "UBF_STATUS"};
inline constexpr Channel kChannelCmd{4, "P2AT_CMD", "CMD"};
inline constexpr Channel kChannelDeviceCmd{5, "P2AT_DEVICE_CMD", "DEVICE_CMD"};
inline constexpr Channel kChannelPower{6, "P2AT_POWER", "POWER"};
inline constexpr Channel kChannelOdometry{7, "P2AT_ODOMETRY", "ODOMETRY"};
inline constexpr Channel kChannelSonar{8, "P2AT_SONAR", "SONAR"};
inline constexpr Channel kChannelLaser{9, "P2AT_LASER", "LASER"};
inline constexpr Channel kChannelBlobs{10, "P2AT_BLOBS", "BLOBS"};
inline constexpr Channel kChannelGripper{11, "P2AT_GRIPPER", "GRIPPER"};
inline constexpr Channel kChannelBumpers{12, "P2AT_BUMPERS", "BUMPERS"};
inline constexpr Channel kChannelFrame{13, "P2AT_FRAME", "FRAME"};
inline constexpr Channel kChannelTruth{14, "SIM_TRUTH", "SIM_TRUTH"};
/// Lockstep acknowledgements of the participants other than the controller (ack_t).
inline constexpr Channel kChannelAck{15, "LOCKSTEP_ACK", "ACK"};
/// A UBF_HIERARCHY datagram larger than one fragment, in pieces (ubf_chunk_t, bus/chunks.h).
inline constexpr Channel kChannelHierarchyChunk{16, "UBF_CHUNK", "CHUNK"};

/// Every channel, in index order.
inline constexpr const Channel* kAllChannels[kChannelCount] = {
    &kChannelOp,        &kChannelDbhgStatus,    &kChannelHierarchy,
    &kChannelUbfStatus, &kChannelCmd,           &kChannelDeviceCmd,
    &kChannelPower,     &kChannelOdometry,      &kChannelSonar,
    &kChannelLaser,     &kChannelBlobs,         &kChannelGripper,
    &kChannelBumpers,   &kChannelFrame,         &kChannelTruth,
    &kChannelAck,       &kChannelHierarchyChunk};

namespace internal {
constexpr bool NamesFit() {
  for (int i = 0; i < kChannelCount; ++i) {
    const Channel& c = *kAllChannels[i];
    if (c.index() != i || Length(c.base()) > kMaxChannelName) return false;
    if (Length(c.short_name()) == 0 || Length(c.short_name()) > kMaxShortName) return false;
  }
  return true;
}
}  // namespace internal
static_assert(internal::NamesFit(),
              "channel names must fit libstdc++'s short-string buffer, also under a robot's name");

/// The default LCM URL of every process: multicast that never leaves the host (ttl=0).
inline constexpr char kDefaultLcmUrl[] = "udpm://239.255.76.67:7667?ttl=0";

/// Whether `robot` may name a robot: 1 to kMaxRobotName characters, a lowercase letter first,
/// then lowercase letters or digits. Otherwise false with the reason in `*error`.
bool ValidRobotName(std::string_view robot, std::string* error);

/// Puts this process's channels under `robot` (`ROBOT/SHORT`). Call once, before any bus,
/// subscriber or publisher exists (configure time, one thread). False with `*error` when the
/// name is not valid or another robot was set already.
bool SetRobot(std::string_view robot, std::string* error);

/// The robot set by SetRobot(), or "" (one robot on the bus, DESIGN.md's names).
const char* Robot();

/// The LCM subscription pattern of every channel of this process's robot: `.*` without a robot.
std::string AllChannelsPattern();

/// For every process's main: takes `--robot NAME` (or `--robot=NAME`) out of argv, before the
/// process's own parser sees the rest, and calls SetRobot(). On a bad name prints
/// "PROGRAM: --robot 'NAME': reason" and exits 2.
void TakeRobotOption(int* argc, char** argv, const char* program);

}  // namespace dbhg::bus

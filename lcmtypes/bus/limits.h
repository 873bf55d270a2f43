#pragma once

// What a field of a message can physically or logically be (docs/RELIABILITY.md). validate.cc
// checks every received message against these before it reaches any state. Sources: "ref" is
// /work/shared/p2at_reference.yaml (ARIA's params/p2at.p, Player's sicklms200 notes); "model" is
// the simulator's model (sim_ode/p2at.h, docs/SIMULATOR.md); "margin" says how much room a
// measured value gets beyond the sensor's nominal figure, and why.

#include <cstdint>

#include "common/geometry.h"

namespace dbhg::bus::limits {

using geometry::kPi;

// Time. A stamp may go back by at most kStampBackToleranceUs against the last one accepted from
// the same sender (one channel has one sender), may leap ahead of it by at most kStampLeapUs,
// and may be at most kStampFutureToleranceUs ahead of this host's CLOCK_REALTIME (sim time in
// lockstep starts at 0, so it is always behind). The future tolerance is below the back
// tolerance, so that a stamp accepted from the near future never makes the real sender's current
// stamps look stale (with 0.25 s left for the age of the data). A sender that restarted, or came
// back after a silence of more than the leap, is believed after kStampRestartRun consecutive
// messages whose stamps do not decrease among themselves.
inline constexpr std::int64_t kStampBackToleranceUs = 500'000;
inline constexpr std::int64_t kStampFutureToleranceUs = 250'000;
inline constexpr std::int64_t kStampLeapUs = 3'600'000'000LL;
inline constexpr int kStampRestartRun = 5;

// Space. Worlds are tens of metres; 1 km bounds any pose the robot can reach on a battery.
inline constexpr double kMaxWorldM = 1000.0;
/// A heading in any representation within one turn either side of zero.
inline constexpr double kMaxHeadingRad = 2.0 * kPi + 1e-6;
/// A mount or transducer position in the robot frame (the body is 0.626 m x 0.505 m, ref).
inline constexpr double kMaxMountM = 1.0;

// Drive (ref robot.max_velocity_mm_s 1200, max_rot_velocity_deg_s 300). Commands must stay within
// them; measured values get a margin of two for noise, slip and the skid-steer wheel speeds
// (a wheel runs at v + w * track / 2 = 1.2 + 5.24 * 0.29 = 2.7 m/s at most).
inline constexpr double kMaxVelocityMS = 1.2;
inline constexpr double kMaxRotVelocityRadS = 300.0 * kPi / 180.0;
inline constexpr double kMaxMeasuredVelocityMS = 2.0 * 2.7;
inline constexpr double kMaxMeasuredRotVelocityRadS = 2.0 * kMaxRotVelocityRadS;

// Sonar (ref sonar.max_range_mm 4335; issue 5's 0.1 m minimum): a board may declare limits up to
// 5 m; every reading lies within 0 and the declared maximum ("nothing seen" is the maximum).
inline constexpr double kSonarMaxRangeCeilingM = 5.0;
inline constexpr double kSonarMaxConeRad = kPi / 2;

// SICK LMS200 (ref laser): 181 or 361 readings over 180 degrees, 8.191 m in mm mode. A scan may
// carry fewer readings (a partial scan) but never spans more than the field of view.
inline constexpr double kLaserMaxRangeCeilingM = 8.191 + 1e-3;  // margin: float rounding
inline constexpr double kLaserMaxFovRad = kPi + 1e-3;           // margin: float rounding

// Camera (model: Sony EVI-D30, 320 x 240 blobfinder images). Limits bound what any blobfinder
// could report; a centroid may sit up to kBlobCentroidSlackPx outside the image (pixel noise on a
// blob clipped at the edge).
inline constexpr int kMaxImageSidePx = 4096;
inline constexpr double kMaxCameraFovRad = kPi;
inline constexpr double kMaxPanRad = kPi;
inline constexpr double kMaxTiltRad = kPi / 2;
inline constexpr double kMaxBlobRangeM = 100.0;
inline constexpr double kBlobCentroidSlackPx = 16.0;

// Gripper (model: Pioneer 2-DOF gripper, 0.22 m paddle gap, 0.09 m lift). Ceilings with room for
// any Pioneer gripper.
inline constexpr double kMaxPaddleGapM = 0.3;
inline constexpr double kMaxLiftHeightM = 0.15;

// Frames: between 1 ms and 10 s of simulated time; the HAS_* bits of frame_t only.
inline constexpr std::int64_t kMinFramePeriodUs = 1'000;
inline constexpr std::int64_t kMaxFramePeriodUs = 10'000'000;
inline constexpr std::int32_t kFrameChannelBits = 0xFF;

// Power: a 12 V lead-acid pack (model: 11.5 V empty, 13 V full); ceilings bound any P2AT pack.
inline constexpr double kMaxChargePct = 100.0;
inline constexpr double kMaxCapacityWh = 10'000.0;
inline constexpr double kMaxVoltageV = 30.0;
inline constexpr double kMaxDrawW = 1'000.0;  // Table 4's whole robot draws under 100 W
/// Energy may exceed the capacity by rounding only.
inline constexpr double kEnergyRoundingWh = 1e-6;

// Hierarchy and status bit masks (ubf_hierarchy_t DATA_* and CONTROL_*).
inline constexpr std::int32_t kDataMaskBits = 0x1FF;  // 9 data sources, incl. the derived
inline constexpr std::int32_t kControlBits = 0x0F;

// Text-bearing messages (decoded into std::string and std::vector by lcm-gen, so capacity is not
// the issue; these bound what the sequencer and deliberator accept as plausible).
inline constexpr int kMaxTextLength = 256;
inline constexpr int kMaxOpTasks = 64;
inline constexpr int kMaxOpParams = 32;
inline constexpr int kMaxOpStrings = 256;
inline constexpr int kMaxStatusItems = 4096;

}  // namespace dbhg::bus::limits

#pragma once

// Facts about the Pioneer 2-AT used by the model. Sources are given per line; "ref" is
// /work/shared/p2at_reference.yaml (ARIA's params/p2at.p, the paper's Table 4). Values that no
// reference gives are marked "model" and explained in docs/SIMULATOR.md.

#include <array>

#include "common/geometry.h"

namespace dbhg::sim::p2at {

using geometry::kPi;
inline constexpr double kDeg = geometry::kDegToRad;

// Body and drive.
inline constexpr double kLengthM = 0.626;                    // ref robot.length_mm
inline constexpr double kWidthM = 0.505;                     // ref robot.width_mm
inline constexpr double kMaxVelocityMS = 1.2;                // ref robot.max_velocity_mm_s
inline constexpr double kMaxRotVelocityRadS = 300.0 * kDeg;  // ref robot.max_rot_velocity_deg_s
inline constexpr double kPeriodS = 0.1;                      // ref robot.control_cycle_ms
inline constexpr double kWatchdogS = 2.0;                    // ref robot.firmware_watchdog_s
inline constexpr double kMassKg = 14.0;                 // model: ActivMedia P2-AT spec sheet, 14 kg
inline constexpr double kWheelMassKg = 1.0;             // model: part of kMassKg
inline constexpr double kWheelRadiusM = 0.110;          // model: 220 mm tyres (P2-AT/P3-AT family)
inline constexpr double kAxleHalfSeparationM = 0.1335;  // model: front and rear axles 267 mm apart
inline constexpr double kTrackHalfM = 0.197;            // model: wheel centres 394 mm apart
// ARIA DiffConvFactor 0.0034 (params/p2at.p): rot_vel = (v_r - v_l) * 0.0034 / 2 [mm/s], an
// effective skid-steer track of 2 / 0.0034 mm = 0.588 m on the floor ActivMedia calibrated on.
inline constexpr double kAriaEffectiveTrackM = 2.0 / 0.0034 / 1000.0;
// The firmware and the odometry use the track calibrated on the simulated floor, as ARIA's
// calibration would: 0.575 m, measured (sim_tests "turning in place"; docs/SIMULATOR.md).
inline constexpr double kEffectiveTrackM = 0.575;
// P2OS flash defaults (Pioneer operations manual): TransAccel 300 mm/s^2, RotAccel 100 deg/s^2.
inline constexpr double kTransAccelMS2 = 0.3;
inline constexpr double kRotAccelRadS2 = 100.0 * kDeg;
inline constexpr double kChassisBottomM = 0.065;  // model: ground clearance
inline constexpr double kChassisHeightM = 0.17;   // model

// Sonar: 16 Polaroid transducers, poses from ref sonar.poses, [x_m, y_m, yaw_rad].
inline constexpr int kSonarCount = 16;
inline constexpr double kSonarMaxRangeM = 4.335;      // ref sonar.max_range_mm
inline constexpr double kSonarMinRangeM = 0.1;        // issue 5: 0.1 m
inline constexpr double kSonarConeRad = 15.0 * kDeg;  // model: Stage's pioneer sonar fov
inline constexpr double kSonarHeightM = 0.23;         // model: above the targets (<= 0.22 m)
// Echoes return only from surfaces within this angle of normal incidence (specular reflection).
inline constexpr double kSonarCriticalAngleRad = 40.0 * kDeg;  // model
inline constexpr std::array<std::array<double, 3>, kSonarCount> kSonarPoses = {{
    {0.147, 0.136, 90 * kDeg},
    {0.193, 0.119, 50 * kDeg},
    {0.227, 0.079, 30 * kDeg},
    {0.245, 0.027, 10 * kDeg},
    {0.245, -0.027, -10 * kDeg},
    {0.227, -0.079, -30 * kDeg},
    {0.193, -0.119, -50 * kDeg},
    {0.147, -0.136, -90 * kDeg},
    {-0.144, -0.136, -90 * kDeg},
    {-0.189, -0.119, -130 * kDeg},
    {-0.223, -0.079, -150 * kDeg},
    {-0.241, -0.027, -170 * kDeg},
    {-0.241, 0.027, 170 * kDeg},
    {-0.223, 0.079, 150 * kDeg},
    {-0.189, 0.119, 130 * kDeg},
    {-0.144, 0.136, 90 * kDeg},
}};

// SICK LMS200.
inline constexpr double kLaserMountXM = 0.160;  // ref laser.mount_mm
inline constexpr double kLaserMountYM = 0.007;
inline constexpr double kLaserHeightM = 0.35;     // model: on the top plate
inline constexpr double kLaserMaxRangeM = 8.191;  // ref laser.max_range_mm
inline constexpr double kLaserFovRad = kPi;       // ref laser.field_of_view_deg

// Camera (ARIA p2at.p PTZType sony: Sony EVI-D30, 48.8 deg horizontal at the wide end).
inline constexpr double kCameraXM = 0.15;       // model: front deck
inline constexpr double kCameraHeightM = 0.30;  // model
inline constexpr double kCameraFovHRad = 48.8 * kDeg;
inline constexpr int kImageWidthPx = 320;  // CMVision's usual 320 x 240
inline constexpr int kImageHeightPx = 240;
inline constexpr double kCameraMaxRangeM = 8.0;  // model: blobs below kBlobMinAreaPx beyond
inline constexpr int kBlobMinAreaPx = 6;
inline constexpr double kPanLimitRad = 100.0 * kDeg;  // EVI-D30 pan range
inline constexpr double kTiltLimitRad = 25.0 * kDeg;  // EVI-D30 tilt range
inline constexpr double kPanRateRadS = 80.0 * kDeg;   // model
inline constexpr double kTiltRateRadS = 50.0 * kDeg;  // model

// Gripper (Pioneer 2-DOF gripper, on the front; model dimensions in docs/SIMULATOR.md).
inline constexpr double kPaddleBaseXM = 0.33;
inline constexpr double kPaddleTipXM = 0.50;
inline constexpr double kInnerBeamXM = 0.36;
inline constexpr double kOuterBeamXM = 0.48;
inline constexpr double kPaddleMaxGapM = 0.22;
inline constexpr double kPaddleSpeedMS = 0.15;  // gap change rate
inline constexpr double kLiftMaxM = 0.09;
inline constexpr double kLiftSpeedMS = 0.06;

// Bumpers: 5 front, 5 rear (ARIA NumFrontBumpers / NumRearBumpers).
inline constexpr int kBumperCount = 10;

}  // namespace dbhg::sim::p2at

#pragma once

// The shared vocabulary of DESIGN.md section 4: data sources (D) and controls (C), with their
// bit positions, which UBF_HIERARCHY's data_mask and controls fields use. Goals and condition
// names are free strings; only these two vocabularies are closed.
//
// Two data sources are made by the controller's perception (core/perception/), not by a device:
// `pose-estimate` (the odometry corrected by scan matching and the walls) and `map` (the visit
// grid, its sightings and the frontier). A behavior that reads them declares them like any other
// data (docs/LIBRARY.md, "Derived data"); each is made from the odometry (DerivedFrom), so it is
// available, allowed and fresh exactly when the odometry is, and its device is the encoders.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace dbhg::core {

enum class DataSource : std::uint8_t {
  kPosition = 0,
  kOdometry,
  kSonar,
  kLaser,
  kBlobfinder,
  kGripper,
  kBumpers,
  kPoseEstimate,  ///< derived: the controller's pose estimate
  kMap,           ///< derived: the visit grid with its sightings and frontier
};
inline constexpr int kDataSourceCount = 9;
using DataMask = std::uint32_t;

enum class Control : std::uint8_t {
  kVelocity = 0,
  kRotationVelocity,
  kGripper,
  kCamera,
};
inline constexpr int kControlCount = 4;
using ControlMask = std::uint8_t;

inline constexpr std::array<std::string_view, kDataSourceCount> kDataSourceNames = {
    "position", "odometry", "sonar",         "laser", "blobfinder",
    "gripper",  "bumpers",  "pose-estimate", "map"};
inline constexpr std::array<std::string_view, kControlCount> kControlNames = {
    "velocity", "rotation_velocity", "gripper", "camera"};

constexpr DataMask Bit(DataSource d) { return DataMask{1} << static_cast<unsigned>(d); }
constexpr ControlMask Bit(Control c) {
  return static_cast<ControlMask>(1U << static_cast<unsigned>(c));
}
constexpr std::string_view Name(DataSource d) { return kDataSourceNames[static_cast<int>(d)]; }
constexpr std::string_view Name(Control c) { return kControlNames[static_cast<int>(c)]; }

/// The data source a derived one is made from (both from the odometry); nullopt for a device's.
constexpr std::optional<DataSource> DerivedFrom(DataSource d) {
  if (d == DataSource::kPoseEstimate || d == DataSource::kMap) return DataSource::kOdometry;
  return std::nullopt;
}

constexpr std::optional<DataSource> ParseDataSource(std::string_view name) {
  for (int i = 0; i < kDataSourceCount; ++i) {
    if (kDataSourceNames[i] == name) return static_cast<DataSource>(i);
  }
  return std::nullopt;
}
/// "position, odometry, ..., map": the valid names, for error messages.
inline std::string DataSourceNameList() {
  std::string list;
  for (const auto name : kDataSourceNames) {
    if (!list.empty()) list += ", ";
    list += name;
  }
  return list;
}

constexpr std::optional<Control> ParseControl(std::string_view name) {
  for (int i = 0; i < kControlCount; ++i) {
    if (kControlNames[i] == name) return static_cast<Control>(i);
  }
  return std::nullopt;
}

/// Longest name (bytes, without terminator) that travels in a fixed 32-byte field.
inline constexpr int kMaxNameLength = 31;

}  // namespace dbhg::core

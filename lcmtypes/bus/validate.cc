#include "lcmtypes/bus/validate.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "lcmtypes/bus/limits.h"

namespace dbhg::bus {
namespace {

namespace L = limits;

// Templates so that float fields are widened explicitly (no implicit promotion).
template <class F>
bool Finite(F v) {
  return std::isfinite(static_cast<double>(v));
}
/// Finite and within [lo, hi] (NaN and infinities fail).
template <class F>
bool Within(F v, double lo, double hi) {
  const double d = static_cast<double>(v);
  return std::isfinite(d) && d >= lo && d <= hi;
}
template <class F>
bool Abs(F v, double max) {
  return Within(v, -max, max);
}
template <class F>
bool Coordinate(F v) {
  return Abs(v, L::kMaxWorldM);
}
template <class F>
bool Heading(F v) {
  return Abs(v, L::kMaxHeadingRad);
}
template <class F>
bool Mount(F v) {
  return Abs(v, L::kMaxMountM);
}

template <std::size_t N>
bool Terminated(const std::int8_t (&name)[N]) {
  for (std::size_t i = 0; i < N; ++i) {
    if (name[i] == 0) return true;
  }
  return false;
}

// LCM encodes a string up to its first NUL but decodes one with NULs inside: such a string does
// not survive being sent on (fuzzing found it: the sequencer's DBHG_STATUS no longer encoded).
bool Text(const std::string& s) { return s.find('\0') == std::string::npos; }
bool Texts(const std::vector<std::string>& v) {
  for (const auto& s : v) {
    if (!Text(s)) return false;
  }
  return true;
}
bool ShortText(const std::string& s) {
  return Text(s) && s.size() <= static_cast<std::size_t>(L::kMaxTextLength);
}
bool ShortTexts(const std::vector<std::string>& v) {
  for (const auto& s : v) {
    if (!ShortText(s)) return false;
  }
  return true;
}

const char* CheckHeader(const dbhg::header_t& h) {
  if (h.utime < 0) return "header.utime < 0";
  if (h.seq < 0) return "header.seq < 0";
  // -1: no frame yet (the controller's status before its first P2AT_FRAME).
  if (h.frame < -1) return "header.frame < -1";
  return nullptr;
}

bool ValidDevice(std::int8_t id) { return id >= 0 && id < dbhg::device_t::COUNT; }

/// `count` device ids in `ids`, each known and none twice.
bool UniqueDevices(int count, const std::int8_t* ids) {
  unsigned seen = 0;
  for (int i = 0; i < count; ++i) {
    if (!ValidDevice(ids[i])) return false;
    const unsigned bit = 1U << static_cast<unsigned>(ids[i]);
    if ((seen & bit) != 0) return false;
    seen |= bit;
  }
  return true;
}

// A decoded variable-length name: its size as lcm-gen sized the vector, no NUL inside.
bool ValidName(std::int8_t size, const std::vector<std::int8_t>& bytes) {
  if (size < 0 || size > dbhg::ubf_hierarchy_t::MAX_NAME) return false;
  for (std::int8_t c : bytes) {
    if (c == 0) return false;
  }
  return true;
}

bool ValidRefs(const std::vector<std::int16_t>& refs, std::int16_t table_size) {
  if (refs.size() > static_cast<std::size_t>(dbhg::ubf_hierarchy_t::MAX_NODE_PARAMS)) return false;
  for (std::int16_t k : refs) {
    if (k < 0 || k >= table_size) return false;
  }
  return true;
}

}  // namespace

const char* Check(const dbhg::header_t& m) noexcept { return CheckHeader(m); }

const char* Check(const dbhg::odometry_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (!Coordinate(m.x_m) || !Coordinate(m.y_m))
    return "odometry_t position not finite or beyond 1 km";
  if (!Heading(m.theta_rad)) return "odometry_t.theta_rad not finite or beyond 2 pi";
  if (!Abs(m.velocity_m_s, L::kMaxMeasuredVelocityMS) ||
      !Abs(m.left_wheel_m_s, L::kMaxMeasuredVelocityMS) ||
      !Abs(m.right_wheel_m_s, L::kMaxMeasuredVelocityMS)) {
    return "odometry_t velocity not finite or beyond 5.4 m/s";
  }
  if (!Abs(m.rotation_velocity_rad_s, L::kMaxMeasuredRotVelocityRadS)) {
    return "odometry_t.rotation_velocity_rad_s not finite or beyond 600 deg/s";
  }
  return nullptr;
}

const char* Check(const dbhg::sonar_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.count < 0 || m.count > dbhg::sonar_t::MAX_SONARS) return "sonar_t.count outside 0..16";
  if (!Within(m.max_range_m, 0.0, L::kSonarMaxRangeCeilingM)) {
    return "sonar_t.max_range_m outside 0..5 m";
  }
  if (!Within(m.min_range_m, 0.0, static_cast<double>(m.max_range_m)))
    return "sonar_t.min_range_m outside 0..max_range_m";
  if (!Within(m.cone_rad, 0.0, L::kSonarMaxConeRad)) return "sonar_t.cone_rad outside 0..pi/2";
  for (int i = 0; i < m.count; ++i) {
    if (!Within(m.range_m[i], 0.0, static_cast<double>(m.max_range_m)))
      return "sonar_t.range_m outside 0..max_range_m";
    if (!Mount(m.pose_x_m[i]) || !Mount(m.pose_y_m[i]) || !Heading(m.pose_yaw_rad[i])) {
      return "sonar_t transducer pose outside the robot";
    }
  }
  return nullptr;
}

const char* Check(const dbhg::laser_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.count < 0 || m.count > dbhg::laser_t::MAX_RANGES) return "laser_t.count outside 0..361";
  if (!Abs(m.angle_min_rad, L::kPi)) return "laser_t.angle_min_rad outside -pi..pi";
  if (!Within(m.angle_increment_rad, 0.0, L::kLaserMaxFovRad) ||
      (m.count > 1 && m.angle_increment_rad <= 0.0F)) {
    return "laser_t.angle_increment_rad not positive or beyond pi";
  }
  // Counts against each other: the scan spans at most the LMS200's 180 degrees.
  const double span = static_cast<double>(m.angle_increment_rad) * (m.count > 0 ? m.count - 1 : 0);
  if (span > L::kLaserMaxFovRad) return "laser_t count * angle_increment_rad beyond 180 deg";
  if (!Within(m.range_max_m, 0.0, L::kLaserMaxRangeCeilingM) || m.range_max_m <= 0.0F) {
    return "laser_t.range_max_m outside 0..8.191 m";
  }
  if (!Mount(m.mount_x_m) || !Mount(m.mount_y_m) || !Heading(m.mount_yaw_rad)) {
    return "laser_t mount outside the robot";
  }
  for (int i = 0; i < m.count; ++i) {
    if (!Within(m.range_m[i], 0.0, static_cast<double>(m.range_max_m)))
      return "laser_t.range_m outside 0..range_max_m";
  }
  return nullptr;
}

const char* Check(const dbhg::blobs_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.count < 0 || m.count > dbhg::blobs_t::MAX_BLOBS) return "blobs_t.count outside 0..16";
  if (m.image_width_px <= 0 || m.image_height_px <= 0 || m.image_width_px > L::kMaxImageSidePx ||
      m.image_height_px > L::kMaxImageSidePx) {
    return "blobs_t image size outside 1..4096 px";
  }
  if (!Within(m.fov_h_rad, 0.0, L::kMaxCameraFovRad) || m.fov_h_rad <= 0.0F) {
    return "blobs_t.fov_h_rad outside 0..pi";
  }
  if (!Abs(m.camera_pan_rad, L::kMaxPanRad) || !Abs(m.camera_tilt_rad, L::kMaxTiltRad)) {
    return "blobs_t camera pan or tilt not finite or beyond its range";
  }
  const double w = m.image_width_px;
  const double h = m.image_height_px;
  const double slack = L::kBlobCentroidSlackPx;
  for (int i = 0; i < m.count; ++i) {
    const auto& b = m.blobs[i];
    if (b.color_rgb < 0 || b.color_rgb > 0xFFFFFF) return "blobs_t.blobs.color_rgb not 0xRRGGBB";
    if (!Within(b.x_px, -slack, w + slack) || !Within(b.y_px, -slack, h + slack)) {
      return "blobs_t.blobs centroid outside the image";
    }
    if (b.left_px < 0 || b.left_px > b.right_px || b.right_px >= m.image_width_px || b.top_px < 0 ||
        b.top_px > b.bottom_px || b.bottom_px >= m.image_height_px) {
      return "blobs_t.blobs bounding box outside the image or inverted";
    }
    // The box's sides are rounded to whole pixels, the area is not: a pixel of slack per side
    // (the simulator's blobs exceeded the rounded box by up to a row and a column).
    const double box = (b.right_px - b.left_px + 2.0) * (b.bottom_px - b.top_px + 2.0);
    if (b.area_px < 0 || b.area_px > box) return "blobs_t.blobs.area_px outside 0..its box";
    // range_m < 0 means "unknown" (blob_t.lcm).
    if (std::isnan(b.range_m) || static_cast<double>(b.range_m) > L::kMaxBlobRangeM) {
      return "blobs_t.blobs.range_m NaN or beyond 100 m";
    }
    if (!Abs(b.bearing_rad, L::kPi)) return "blobs_t.blobs.bearing_rad outside -pi..pi";
  }
  return nullptr;
}

const char* Check(const dbhg::gripper_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.paddles < 0 || m.paddles > dbhg::gripper_t::PADDLES_MOVING)
    return "gripper_t.paddles unknown";
  if (m.lift < 0 || m.lift > dbhg::gripper_t::LIFT_MOVING) return "gripper_t.lift unknown";
  if (!Within(m.paddle_gap_m, 0.0, L::kMaxPaddleGapM))
    return "gripper_t.paddle_gap_m outside 0..0.3 m";
  if (!Within(m.lift_height_m, 0.0, L::kMaxLiftHeightM)) {
    return "gripper_t.lift_height_m outside 0..0.15 m";
  }
  return nullptr;
}

const char* Check(const dbhg::bumpers_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.count < 0 || m.count > dbhg::bumpers_t::MAX_BUMPERS) return "bumpers_t.count outside 0..10";
  for (int i = 0; i < m.count; ++i) {
    if (!Mount(m.pose_x_m[i]) || !Mount(m.pose_y_m[i])) {
      return "bumpers_t switch pose outside the robot";
    }
  }
  return nullptr;
}

const char* Check(const dbhg::frame_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.period_us < L::kMinFramePeriodUs || m.period_us > L::kMaxFramePeriodUs) {
    return "frame_t.period_us outside 1 ms..10 s";
  }
  if ((m.channels & ~L::kFrameChannelBits) != 0) return "frame_t.channels has unknown bits";
  if (m.republished < 0) return "frame_t.republished < 0";
  return nullptr;
}

const char* Check(const dbhg::cmd_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.hierarchy_id < 0) return "cmd_t.hierarchy_id < 0";
  if (!Abs(m.velocity_m_s, L::kMaxVelocityMS))
    return "cmd_t.velocity_m_s not finite or beyond 1.2 m/s";
  if (!Abs(m.rotation_velocity_rad_s, L::kMaxRotVelocityRadS)) {
    return "cmd_t.rotation_velocity_rad_s not finite or beyond 300 deg/s";
  }
  if (m.gripper < dbhg::cmd_t::GRIPPER_NONE || m.gripper > dbhg::cmd_t::GRIPPER_STOP) {
    return "cmd_t.gripper unknown";
  }
  if (!Abs(m.camera_pan_rad, L::kMaxPanRad) || !Abs(m.camera_tilt_rad, L::kMaxTiltRad)) {
    return "cmd_t camera pan or tilt not finite or beyond its range";
  }
  return nullptr;
}

const char* Check(const dbhg::device_cmd_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.request_id < 0) return "device_cmd_t.request_id < 0";
  if (m.count < 0 || m.count > dbhg::device_t::COUNT) return "device_cmd_t.count outside 0..8";
  if (!UniqueDevices(m.count, m.device)) return "device_cmd_t.device unknown or given twice";
  return nullptr;
}

const char* Check(const dbhg::power_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (!Within(m.charge_pct, 0.0, L::kMaxChargePct)) return "power_t.charge_pct outside 0..100";
  if (!Within(m.capacity_wh, 0.0, L::kMaxCapacityWh) || m.capacity_wh <= 0.0) {
    return "power_t.capacity_wh outside 0..10 kWh";
  }
  if (!Within(m.energy_wh, 0.0, m.capacity_wh + L::kEnergyRoundingWh)) {
    return "power_t.energy_wh outside 0..capacity_wh";
  }
  if (!Within(m.voltage_v, 0.0, L::kMaxVoltageV)) return "power_t.voltage_v outside 0..30 V";
  if (!Within(m.draw_w, 0.0, L::kMaxDrawW)) return "power_t.draw_w outside 0..1000 W";
  if (m.last_request_id < 0) return "power_t.last_request_id < 0";
  if (m.count < 0 || m.count > dbhg::device_t::COUNT) return "power_t.count outside 0..8";
  if (!UniqueDevices(m.count, m.device)) return "power_t.device unknown or given twice";
  for (int i = 0; i < m.count; ++i) {
    if (m.state[i] < dbhg::device_t::STATE_OFF || m.state[i] > dbhg::device_t::STATE_FAILED) {
      return "power_t.state unknown";
    }
    if (!Within(m.device_draw_w[i], 0.0, L::kMaxDrawW))
      return "power_t.device_draw_w outside 0..1000 W";
  }
  return nullptr;
}

const char* Check(const dbhg::truth_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (!Coordinate(m.x_m) || !Coordinate(m.y_m)) return "truth_t position not finite or beyond 1 km";
  if (!Heading(m.theta_rad)) return "truth_t.theta_rad not finite or beyond 2 pi";
  if (!Abs(m.velocity_m_s, L::kMaxMeasuredVelocityMS) ||
      !Abs(m.rotation_velocity_rad_s, L::kMaxMeasuredRotVelocityRadS)) {
    return "truth_t velocity not finite or beyond the measured limits";
  }
  if (!Within(m.odometry_error_m, 0.0, 2 * L::kMaxWorldM) ||
      !Within(m.path_length_m, 0.0, std::numeric_limits<double>::max())) {
    return "truth_t odometry error or path length negative or not finite";
  }
  if (!Within(m.charge_pct, 0.0, L::kMaxChargePct)) return "truth_t.charge_pct outside 0..100";
  if (m.collisions < 0) return "truth_t.collisions < 0";
  if (m.target_count < 0 || m.target_count > 16) return "truth_t.target_count outside 0..16";
  for (int i = 0; i < m.target_count; ++i) {
    if (!Coordinate(m.target_x_m[i]) || !Coordinate(m.target_y_m[i])) {
      return "truth_t target position not finite or beyond 1 km";
    }
    if (m.target_state[i] < dbhg::truth_t::TARGET_FREE ||
        m.target_state[i] > dbhg::truth_t::TARGET_DELIVERED) {
      return "truth_t.target_state unknown";
    }
  }
  if (m.delivered < 0 || m.delivered > m.target_count)
    return "truth_t.delivered outside 0..target_count";
  return nullptr;
}

// lcm-gen's decoder (the tools' and tests' readers; the controller decodes with
// hierarchy_codec.h) sized every vector from its count; what remains is capacities, indexes and
// values. The tree's shape (root, parents, gates naming a condition, behaviors and predicates the
// controller has) is checked by the controller's conversion, which reports it in UBF_STATUS with
// its own reject codes.
const char* Check(const dbhg::ubf_hierarchy_t& m) noexcept {
  using H = dbhg::ubf_hierarchy_t;
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.hierarchy_id < 0) return "ubf_hierarchy_t.hierarchy_id < 0";
  if (m.param_count < 0 || m.param_count > H::MAX_PARAMS) {
    return "ubf_hierarchy_t.param_count outside 0..128";
  }
  if (m.node_count < 0 || m.node_count > H::MAX_NODES) {
    return "ubf_hierarchy_t.node_count outside 0..256";
  }
  if (m.condition_count < 0 || m.condition_count > H::MAX_CONDITIONS) {
    return "ubf_hierarchy_t.condition_count outside 0..256";
  }
  if (!ValidName(m.name_size, m.name))
    return "ubf_hierarchy_t.name longer than 31 bytes or with a NUL";
  if ((m.data_mask & ~L::kDataMaskBits) != 0) return "ubf_hierarchy_t.data_mask has unknown bits";
  for (const auto& p : m.params) {
    if (!ValidName(p.name_size, p.name) || !ValidName(p.text_size, p.text)) {
      return "ubf_param_t name or text longer than 31 bytes or with a NUL";
    }
    if (!p.is_text && !Finite(p.value)) return "ubf_param_t.value not finite";
  }
  int refs = 0;
  int gates = 0;
  for (const auto& n : m.nodes) {
    if (!ValidName(n.type_size, n.type) || !ValidName(n.name_size, n.name)) {
      return "ubf_node_t name longer than 31 bytes or with a NUL";
    }
    if (!ValidRefs(n.params, m.param_count)) return "ubf_node_t.params: too many or out of range";
    if (n.gate_count < 0 || n.gate_count > H::MAX_NODE_GATES)
      return "ubf_node_t.gate_count outside 0..128";
    if (!Finite(n.vote_min) || !Finite(n.vote_max) || n.vote_min > n.vote_max) {
      return "ubf_node_t vote range not finite or inverted";
    }
    if ((n.controls & ~L::kControlBits) != 0) return "ubf_node_t.controls has unknown bits";
    refs += n.param_count;
    gates += n.gate_count;
  }
  for (const auto& c : m.conditions) {
    if (!ValidName(c.name_size, c.name))
      return "ubf_condition_t.name longer than 31 bytes or with a NUL";
    if (!ValidRefs(c.params, m.param_count))
      return "ubf_condition_t.params: too many or out of range";
    refs += c.param_count;
  }
  if (refs > H::MAX_PARAM_REFS) return "ubf_hierarchy_t: more than 2048 parameter references";
  if (gates > H::MAX_GATES) return "ubf_hierarchy_t: more than 6144 gate terms";
  return nullptr;
}

const char* Check(const dbhg::ubf_status_t& m) noexcept {
  using S = dbhg::ubf_status_t;
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.tick < 0) return "ubf_status_t.tick < 0";
  if (m.mode != S::MODE_REALTIME && m.mode != S::MODE_LOCKSTEP) return "ubf_status_t.mode unknown";
  if (m.state < S::STATE_ALL_STOP || m.state > S::STATE_STALE_STOP)
    return "ubf_status_t.state unknown";
  if (m.hierarchy_id < 0 || m.last_rejected_id < 0) return "ubf_status_t hierarchy id < 0";
  if (m.chunk_hierarchy_id < 0 || (m.chunk_hierarchy_id == 0 && m.chunk_missing != 0)) {
    return "ubf_status_t.chunk_hierarchy_id < 0, or chunks missing of no hierarchy";
  }
  if (m.reject_reason < S::REJECT_NONE || m.reject_reason > S::REJECT_NAME) {
    return "ubf_status_t.reject_reason unknown";
  }
  if (m.hierarchies_accepted < 0 || m.hierarchies_rejected < 0 || m.undecodable_messages < 0 ||
      m.rejected_messages < 0 || m.deadline_misses < 0 || m.scan_matches < 0 ||
      m.scan_rejects < 0 || m.votes_clamped < 0) {
    return "ubf_status_t counter < 0";
  }
  if (m.node_count < 0 || m.node_count > dbhg::ubf_hierarchy_t::MAX_NODES) {
    return "ubf_status_t.node_count outside 0..256";
  }
  if (m.condition_count < 0 || m.condition_count > dbhg::ubf_hierarchy_t::MAX_CONDITIONS) {
    return "ubf_status_t.condition_count outside 0..256";
  }
  // lcm-gen's decoder leaves a vector as it was when its count is 0, and a sender's vectors may
  // be larger than its counts (ubf_status.h): the counts are what is in use, and must be held.
  const auto nodes = static_cast<std::size_t>(m.node_count);
  if (m.node_vote.size() < nodes || m.node_gate.size() < nodes ||
      m.condition_value.size() < static_cast<std::size_t>(m.condition_count)) {
    return "ubf_status_t arrays shorter than their counts";
  }
  if (!Terminated(m.hierarchy_name) || !Terminated(m.reject_detail)) {
    return "ubf_status_t text has no NUL terminator";
  }
  for (int i = 0; i < m.node_count; ++i) {
    if (!Finite(m.node_vote[i])) return "ubf_status_t.node_vote not finite";
  }
  for (const std::int16_t w : m.winner) {
    if (w < -1 || w >= m.node_count) return "ubf_status_t.winner outside -1..node_count-1";
  }
  for (int i = 0; i < m.condition_count; ++i) {
    if (m.condition_value[i] < S::COND_UNKNOWN || m.condition_value[i] > S::COND_TRUE) {
      return "ubf_status_t.condition_value unknown";
    }
  }
  if (((m.data_mask | m.stale_mask | m.off_mask) & ~L::kDataMaskBits) != 0) {
    return "ubf_status_t data masks have unknown bits";
  }
  if (!Within(m.tick_us_last, 0.0, 1e12) || !Within(m.tick_us_p50, 0.0, 1e12) ||
      !Within(m.tick_us_p99, 0.0, 1e12) || !Within(m.tick_us_max, 0.0, 1e12)) {
    return "ubf_status_t tick durations negative or not finite";
  }
  for (int i = 0; i < S::PHASE_COUNT; ++i) {
    if (!Within(m.phase_us_p50[i], 0.0, 1e12) || !Within(m.phase_us_p99[i], 0.0, 1e12)) {
      return "ubf_status_t phase durations negative or not finite";
    }
  }
  if (!Coordinate(m.pose_x_m) || !Coordinate(m.pose_y_m) || !Heading(m.pose_theta_rad)) {
    return "ubf_status_t pose not finite or beyond 1 km";
  }
  if (m.input_reject_count < 0 || m.input_reject_count > S::MAX_INPUT_REJECTS) {
    return "ubf_status_t.input_reject_count outside 0..16";
  }
  const auto rejects = static_cast<std::size_t>(m.input_reject_count);
  if (m.input_reject_key.size() < rejects || m.input_reject_total.size() < rejects) {
    return "ubf_status_t input_reject arrays shorter than input_reject_count";
  }
  for (std::size_t i = 0; i < rejects; ++i) {
    const std::string& key = m.input_reject_key[i];
    if (!Text(key) || key.empty() ||
        key.size() > static_cast<std::size_t>(S::MAX_INPUT_REJECT_KEY)) {
      return "ubf_status_t.input_reject_key empty, longer than 95 bytes or with a NUL";
    }
    if (m.input_reject_total[i] < 0) return "ubf_status_t.input_reject_total < 0";
  }
  if (m.input_reject_other < 0) return "ubf_status_t.input_reject_other < 0";
  return nullptr;
}

// The string-bearing types are decoded into std::vector; lcm-gen sizes the vectors from the
// counts, so a negative count throws inside decode (caught by the subscriber) and a decoded
// message always has matching sizes. What remains is the meaning of the values.
const char* Check(const dbhg::op_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.op_id < 0) return "op_t.op_id < 0";
  if (m.command < dbhg::op_t::COMMAND_ENQUEUE || m.command > dbhg::op_t::COMMAND_RESET) {
    return "op_t.command unknown";
  }
  if (m.policy < dbhg::op_t::POLICY_NONE || m.policy > dbhg::op_t::POLICY_LENIENT)
    return "op_t.policy unknown";
  if (!ShortText(m.name) || !ShortTexts(m.allowed_data) || !ShortTexts(m.state)) {
    return "op_t text longer than 256 characters or with a NUL inside";
  }
  if (m.task_count > L::kMaxOpTasks) return "op_t.task_count beyond 64";
  if (m.allowed_count > L::kMaxOpStrings || m.state_count > L::kMaxOpStrings) {
    return "op_t allowed_data or state beyond 256 entries";
  }
  for (const auto& t : m.tasks) {
    if (!ShortText(t.goal)) return "op_task_t.goal longer than 256 characters or with a NUL";
    if (t.seq < 0 || t.rank < 0) return "op_task_t seq or rank < 0";
    if (t.param_count > L::kMaxOpParams) return "op_task_t.param_count beyond 32";
    for (const auto& p : t.params) {
      if (!ShortText(p.name) || !ShortText(p.text))
        return "op_param_t text longer than 256 characters or with a NUL";
      if (!p.is_text && !Finite(p.value)) return "op_param_t.value not finite";
    }
  }
  return nullptr;
}

const char* Check(const dbhg::dbhg_status_t& m) noexcept {
  using D = dbhg::dbhg_status_t;
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.executive_state < D::EXEC_IDLE || m.executive_state > D::EXEC_ALL_STOP) {
    return "dbhg_status_t.executive_state unknown";
  }
  if (m.current_op_id < -1 || m.last_completed_op_id < -1 || m.last_failed_op_id < -1 ||
      m.hierarchy_id < 0) {
    return "dbhg_status_t id below its none value";
  }
  if (m.policy < dbhg::op_t::POLICY_NONE || m.policy > dbhg::op_t::POLICY_LENIENT) {
    return "dbhg_status_t.policy unknown";
  }
  if (!Within(m.charge_pct, 0.0, L::kMaxChargePct))
    return "dbhg_status_t.charge_pct outside 0..100";
  if (m.item_count > L::kMaxStatusItems || m.available_count > L::kMaxOpStrings) {
    return "dbhg_status_t item or data count beyond its limit";
  }
  if (m.items_omitted < 0) return "dbhg_status_t.items_omitted < 0";
  if (!ShortTexts(m.available_data) || !Texts(m.input_reject_key)) {
    return "dbhg_status_t text longer than 256 characters or with a NUL inside";
  }
  for (const auto& item : m.items) {
    if (item.status < dbhg::dbhg_item_t::QUEUED || item.status > dbhg::dbhg_item_t::CANCELLED) {
      return "dbhg_item_t.status unknown";
    }
    if (item.op_id < 0 || item.hierarchy_id < 0) return "dbhg_item_t id < 0";
    if (!ShortText(item.name) || !ShortText(item.arbiter) || !ShortTexts(item.behaviors) ||
        !Texts(item.ordering) || !Texts(item.explanation)) {
      return "dbhg_item_t text too long or with a NUL inside";
    }
  }
  // Decoded messages have vectors of their counts' sizes; one built in the process may not.
  const auto n = static_cast<std::size_t>(m.input_reject_count);
  if (m.input_reject_count < 0 || m.input_reject_key.size() != n ||
      m.input_reject_total.size() != n ||
      m.available_data.size() != static_cast<std::size_t>(std::max<int>(m.available_count, 0)) ||
      m.items.size() != static_cast<std::size_t>(std::max<int>(m.item_count, 0))) {
    return "dbhg_status_t counts differ from their arrays";
  }
  for (const std::int64_t total : m.input_reject_total) {
    if (total < 0) return "dbhg_status_t.input_reject_total < 0";
  }
  return nullptr;
}

const char* Check(const dbhg::ack_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.header.frame < 0) return "ack_t.header.frame < 0";
  if (!Terminated(m.participant) || m.participant[0] == 0)
    return "ack_t.participant empty or unterminated";
  if (m.published < 0) return "ack_t.published < 0";
  return nullptr;
}

}  // namespace dbhg::bus

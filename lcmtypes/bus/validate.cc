#include "lcmtypes/bus/validate.h"

#include <cmath>
#include <cstdint>
#include <vector>

namespace dbhg::bus {
namespace {

bool Finite(double v) { return std::isfinite(v); }
// A range may be +inf ("nothing seen") but never NaN or negative.
bool ValidRange(float r) { return !std::isnan(r) && r >= 0.0F; }

template <std::size_t N>
bool Terminated(const std::int8_t (&name)[N]) {
  for (std::size_t i = 0; i < N; ++i) {
    if (name[i] == 0) return true;
  }
  return false;
}

const char* CheckHeader(const dbhg::header_t& h) {
  if (h.seq < 0) return "header.seq < 0";
  return nullptr;
}

bool ValidDevice(std::int8_t id) { return id >= 0 && id < dbhg::device_t::COUNT; }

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

const char* Check(const dbhg::odometry_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (!Finite(m.x_m) || !Finite(m.y_m) || !Finite(m.theta_rad)) return "odometry_t pose not finite";
  if (!Finite(m.velocity_m_s) || !Finite(m.rotation_velocity_rad_s)) {
    return "odometry_t velocity not finite";
  }
  return nullptr;
}

const char* Check(const dbhg::sonar_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.count < 0 || m.count > dbhg::sonar_t::MAX_SONARS) return "sonar_t.count outside 0..16";
  if (!ValidRange(m.max_range_m) || !ValidRange(m.min_range_m)) return "sonar_t range limits invalid";
  for (int i = 0; i < m.count; ++i) {
    if (!ValidRange(m.range_m[i])) return "sonar_t.range_m NaN or negative";
  }
  return nullptr;
}

const char* Check(const dbhg::laser_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.count < 0 || m.count > dbhg::laser_t::MAX_RANGES) return "laser_t.count outside 0..361";
  if (!std::isfinite(m.angle_min_rad) || !std::isfinite(m.angle_increment_rad)) {
    return "laser_t angles not finite";
  }
  if (!ValidRange(m.range_max_m)) return "laser_t.range_max_m invalid";
  for (int i = 0; i < m.count; ++i) {
    if (!ValidRange(m.range_m[i])) return "laser_t.range_m NaN or negative";
  }
  return nullptr;
}

const char* Check(const dbhg::blobs_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.count < 0 || m.count > dbhg::blobs_t::MAX_BLOBS) return "blobs_t.count outside 0..16";
  if (m.image_width_px <= 0 || m.image_height_px <= 0) return "blobs_t image size not positive";
  for (int i = 0; i < m.count; ++i) {
    const auto& b = m.blobs[i];
    if (!std::isfinite(b.x_px) || !std::isfinite(b.y_px) || !std::isfinite(b.bearing_rad) ||
        std::isnan(b.range_m)) {
      return "blobs_t.blobs value not finite";
    }
    if (b.area_px < 0) return "blobs_t.blobs.area_px < 0";
  }
  return nullptr;
}

const char* Check(const dbhg::gripper_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.paddles < 0 || m.paddles > dbhg::gripper_t::PADDLES_MOVING) return "gripper_t.paddles unknown";
  if (m.lift < 0 || m.lift > dbhg::gripper_t::LIFT_MOVING) return "gripper_t.lift unknown";
  return nullptr;
}

const char* Check(const dbhg::bumpers_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.count < 0 || m.count > dbhg::bumpers_t::MAX_BUMPERS) return "bumpers_t.count outside 0..10";
  return nullptr;
}

const char* Check(const dbhg::frame_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.period_us <= 0) return "frame_t.period_us not positive";
  if (m.republished < 0) return "frame_t.republished < 0";
  return nullptr;
}

const char* Check(const dbhg::cmd_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (!Finite(m.velocity_m_s) || !Finite(m.rotation_velocity_rad_s)) return "cmd_t velocity not finite";
  if (m.gripper < 0 || m.gripper > dbhg::cmd_t::GRIPPER_STOP) return "cmd_t.gripper unknown";
  if (!std::isfinite(m.camera_pan_rad) || !std::isfinite(m.camera_tilt_rad)) {
    return "cmd_t camera not finite";
  }
  return nullptr;
}

const char* Check(const dbhg::device_cmd_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.count < 0 || m.count > dbhg::device_t::COUNT) return "device_cmd_t.count outside 0..8";
  for (int i = 0; i < m.count; ++i) {
    if (!ValidDevice(m.device[i])) return "device_cmd_t.device unknown";
  }
  return nullptr;
}

const char* Check(const dbhg::power_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.count < 0 || m.count > dbhg::device_t::COUNT) return "power_t.count outside 0..8";
  if (!Finite(m.charge_pct) || !Finite(m.energy_wh) || !Finite(m.capacity_wh) || !Finite(m.draw_w)) {
    return "power_t battery not finite";
  }
  for (int i = 0; i < m.count; ++i) {
    if (!ValidDevice(m.device[i])) return "power_t.device unknown";
    if (m.state[i] < dbhg::device_t::STATE_OFF || m.state[i] > dbhg::device_t::STATE_FAILED) {
      return "power_t.state unknown";
    }
  }
  return nullptr;
}

const char* Check(const dbhg::truth_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.target_count < 0 || m.target_count > 16) return "truth_t.target_count outside 0..16";
  if (!Finite(m.x_m) || !Finite(m.y_m) || !Finite(m.theta_rad)) return "truth_t pose not finite";
  return nullptr;
}

// lcm-gen's decoder (the tools' and tests' readers; the controller decodes with
// hierarchy_codec.h) sized every vector from its count; what remains is capacities and indexes.
const char* Check(const dbhg::ubf_hierarchy_t& m) noexcept {
  using H = dbhg::ubf_hierarchy_t;
  if (const char* e = CheckHeader(m.header)) return e;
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
  for (const auto& p : m.params) {
    if (!ValidName(p.name_size, p.name) || !ValidName(p.text_size, p.text)) {
      return "ubf_param_t name or text longer than 31 bytes or with a NUL";
    }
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
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.node_count < 0 || m.node_count > dbhg::ubf_hierarchy_t::MAX_NODES) {
    return "ubf_status_t.node_count outside 0..256";
  }
  if (m.condition_count < 0 || m.condition_count > dbhg::ubf_hierarchy_t::MAX_CONDITIONS) {
    return "ubf_status_t.condition_count outside 0..256";
  }
  if (!Terminated(m.hierarchy_name) || !Terminated(m.reject_detail)) {
    return "ubf_status_t text has no NUL terminator";
  }
  for (int i = 0; i < m.condition_count; ++i) {
    if (m.condition_value[i] < -1 || m.condition_value[i] > 1) return "ubf_status_t.condition_value unknown";
  }
  return nullptr;
}

// The string-bearing types are decoded into std::vector; lcm-gen sizes the vectors from the
// counts, so a negative count throws inside decode (caught by the subscriber) and a decoded
// message always has matching sizes. What remains is the meaning of the values.
const char* Check(const dbhg::op_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.command < dbhg::op_t::COMMAND_ENQUEUE || m.command > dbhg::op_t::COMMAND_RESET) {
    return "op_t.command unknown";
  }
  if (m.policy < dbhg::op_t::POLICY_NONE || m.policy > dbhg::op_t::POLICY_LENIENT) return "op_t.policy unknown";
  for (const auto& t : m.tasks) {
    for (const auto& p : t.params) {
      if (!p.is_text && !Finite(p.value)) return "op_param_t.value not finite";
    }
  }
  return nullptr;
}

const char* Check(const dbhg::dbhg_status_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  for (const auto& item : m.items) {
    if (item.status < dbhg::dbhg_item_t::QUEUED || item.status > dbhg::dbhg_item_t::CANCELLED) {
      return "dbhg_item_t.status unknown";
    }
  }
  return nullptr;
}

const char* Check(const dbhg::ack_t& m) noexcept {
  if (const char* e = CheckHeader(m.header)) return e;
  if (m.header.frame < 0) return "ack_t.header.frame < 0";
  if (!Terminated(m.participant) || m.participant[0] == 0) return "ack_t.participant empty or unterminated";
  if (m.published < 0) return "ack_t.published < 0";
  return nullptr;
}

}  // namespace dbhg::bus

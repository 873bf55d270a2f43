#pragma once

// One filled message of every channel's type, at full capacity where a type has counts, so that
// tests see the largest datagrams the stack sends. Shared by the round-trip tests, the sample
// publisher that lcm-spy and the log check listen to, and the allocation test.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "core/assert.h"
#include "core/hierarchy_description.h"
#include "dbhg/ack_t.hpp"
#include "dbhg/blobs_t.hpp"
#include "dbhg/bumpers_t.hpp"
#include "dbhg/cmd_t.hpp"
#include "dbhg/dbhg_status_t.hpp"
#include "dbhg/device_cmd_t.hpp"
#include "dbhg/device_t.hpp"
#include "dbhg/frame_t.hpp"
#include "dbhg/gripper_t.hpp"
#include "dbhg/laser_t.hpp"
#include "dbhg/odometry_t.hpp"
#include "dbhg/op_t.hpp"
#include "dbhg/power_t.hpp"
#include "dbhg/sonar_t.hpp"
#include "dbhg/truth_t.hpp"
#include "dbhg/ubf_chunk_t.hpp"
#include "dbhg/ubf_hierarchy_t.hpp"
#include "dbhg/ubf_status_t.hpp"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/channels.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "lcmtypes/bus/ubf_status.h"

namespace dbhg::samples {

inline void Fill(dbhg::header_t* h, std::int64_t seq) {
  h->utime = 1'000'000 + seq * 100'000;
  h->seq = seq;
  h->frame = seq;
}

inline void Fill(dbhg::odometry_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  m->x_m = 1.25;
  m->y_m = -0.5;
  m->theta_rad = 0.75;
  m->velocity_m_s = 0.4;
  m->rotation_velocity_rad_s = -0.1;
  m->left_wheel_m_s = 0.38;
  m->right_wheel_m_s = 0.42;
  m->motors_enabled = true;
  m->stalled = false;
}

inline void Fill(dbhg::sonar_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  m->count = dbhg::sonar_t::MAX_SONARS;
  m->max_range_m = 4.335F;
  m->min_range_m = 0.1F;
  m->cone_rad = 0.2618F;
  for (int i = 0; i < m->count; ++i) {
    m->range_m[i] = 0.5F + 0.25F * static_cast<float>(i);
    m->pose_x_m[i] = 0.1F * static_cast<float>(i % 4);
    m->pose_y_m[i] = -0.1F * static_cast<float>(i % 3);
    m->pose_yaw_rad[i] = 0.39F * static_cast<float>(i);
  }
}

inline void Fill(dbhg::laser_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  m->count = dbhg::laser_t::MAX_RANGES;
  m->angle_min_rad = -1.5707964F;
  m->angle_increment_rad = 0.0087266F;
  m->range_max_m = 8.191F;
  m->mount_x_m = 0.16F;
  m->mount_y_m = 0.007F;
  m->mount_yaw_rad = 0.0F;
  for (int i = 0; i < m->count; ++i) m->range_m[i] = 1.0F + 0.01F * static_cast<float>(i);
}

inline void Fill(dbhg::blobs_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  m->image_width_px = 320;
  m->image_height_px = 240;
  m->fov_h_rad = 0.8F;
  m->camera_pan_rad = 0.0F;
  m->camera_tilt_rad = 0.0F;
  m->count = dbhg::blobs_t::MAX_BLOBS;
  for (int i = 0; i < m->count; ++i) {
    auto& b = m->blobs[i];
    b.color_rgb = 0xFFFF00;
    b.area_px = 100 + i;
    b.x_px = 10.0F * static_cast<float>(i);
    b.y_px = 120.0F;
    b.left_px = static_cast<std::int16_t>(10 * i);
    b.right_px = static_cast<std::int16_t>(10 * i + 8);
    b.top_px = 110;
    b.bottom_px = 130;
    b.range_m = 2.0F;
    b.bearing_rad = 0.1F;
  }
}

inline void Fill(dbhg::gripper_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  m->paddles = dbhg::gripper_t::PADDLES_CLOSED;
  m->lift = dbhg::gripper_t::LIFT_UP;
  m->paddle_gap_m = 0.05F;
  m->lift_height_m = 0.02F;
  m->inner_beam_broken = true;
  m->outer_beam_broken = true;
  m->holding = true;
}

inline void Fill(dbhg::bumpers_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  m->count = dbhg::bumpers_t::MAX_BUMPERS;
  for (int i = 0; i < m->count; ++i) {
    m->pressed[i] = (i == 2);
    m->pose_x_m[i] = i < 5 ? 0.3F : -0.3F;
    m->pose_y_m[i] = 0.1F * static_cast<float>(i % 5 - 2);
  }
}

inline void Fill(dbhg::frame_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  m->period_us = 100'000;
  m->channels = dbhg::frame_t::HAS_ODOMETRY | dbhg::frame_t::HAS_SONAR | dbhg::frame_t::HAS_LASER;
  m->lockstep = true;
  m->republished = 0;
}

inline void Fill(dbhg::ack_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  bus::SetName(m->participant, "sequencer");
  m->leaving = false;
  m->published = 2;
}

inline void Fill(dbhg::ubf_chunk_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  m->hierarchy_id = 1'700'000'000'009LL;
  m->transfer = 3;
  m->total_size = 3000;
  m->chunk_count = 3;
  m->chunk_index = 2;
  m->data_size = 3000 - 2 * dbhg::ubf_chunk_t::MAX_DATA;
  m->data.resize(static_cast<std::size_t>(m->data_size));
  for (std::size_t i = 0; i < m->data.size(); ++i) m->data[i] = static_cast<std::uint8_t>(i * 7);
}

inline void Fill(dbhg::cmd_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  m->hierarchy_id = 42;
  m->velocity_m_s = 0.3;
  m->rotation_velocity_rad_s = 0.2;
  m->gripper_set = true;
  m->gripper = dbhg::cmd_t::GRIPPER_CLOSE;
  m->camera_set = false;
  m->camera_pan_rad = 0.0F;
  m->camera_tilt_rad = 0.0F;
  m->stale_stop = false;
}

inline void Fill(dbhg::device_cmd_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  m->request_id = 3;
  m->count = dbhg::device_t::COUNT;
  for (int i = 0; i < m->count; ++i) {
    m->device[i] = static_cast<std::int8_t>(i);
    m->on[i] = (i % 2) == 0;
  }
}

inline void Fill(dbhg::power_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  m->charge_pct = 87.5;
  m->energy_wh = 8.75;
  m->capacity_wh = 10.0;
  m->voltage_v = 12.6;
  m->draw_w = 45.2;
  m->last_request_id = 3;
  m->count = dbhg::device_t::COUNT;
  for (int i = 0; i < m->count; ++i) {
    m->device[i] = static_cast<std::int8_t>(i);
    m->state[i] = static_cast<std::int8_t>(i % 4);
    m->device_draw_w[i] = 1.5F * static_cast<float>(i);
  }
}

inline void Fill(dbhg::truth_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  m->x_m = 1.3;
  m->y_m = -0.45;
  m->theta_rad = 0.74;
  m->velocity_m_s = 0.4;
  m->rotation_velocity_rad_s = -0.1;
  m->odometry_error_m = 0.07;
  m->charge_pct = 87.4;
  m->path_length_m = 12.5;
  m->collisions = 1;
  m->stuck = false;
  m->target_count = 16;
  for (int i = 0; i < m->target_count; ++i) {
    m->target_x_m[i] = static_cast<float>(i);
    m->target_y_m[i] = -static_cast<float>(i);
    m->target_state[i] = static_cast<std::int8_t>(i % 3);
  }
  m->delivered = 2;
}

// A 31-byte name: `stem` padded with its index.
inline std::string Name31(const std::string& stem, int i) {
  std::string n = stem + std::to_string(i);
  n.resize(31, '_');
  return n;
}

/// A new entry of a fixed-capacity list the samples never fill beyond capacity (aborts if one
/// did: GCC's -Wnull-dereference cannot see that emplace() succeeds).
template <class List>
auto* Emplace(List* list) {
  auto* p = list->emplace();
  if (p == nullptr) std::abort();
  return p;
}

/// The sequencer's Drop: a highest_activation root over one release behavior, gated on one
/// condition (carrying).
inline std::unique_ptr<core::HierarchyDescription> SmallHierarchy(std::int64_t id = 5) {
  auto d = std::make_unique<core::HierarchyDescription>();
  d->id = id;
  d->name.Assign("Drop");
  core::NodeDescription* root = Emplace(&d->nodes);
  root->kind = core::NodeKind::kArbiter;
  root->type.Assign("highest_activation");
  core::NodeDescription* leaf = Emplace(&d->nodes);
  leaf->parent = 0;
  leaf->type.Assign("release");
  leaf->name.Assign("Release");
  Emplace(&d->conditions)->name.Assign("carrying");
  leaf->gates.push({0, true});
  return d;
}

/// A full-capacity hierarchy: 256 nodes, 256 conditions, 128 distinct text parameters, 2048
/// parameter references and 6144 gate terms, every name and text 31 bytes: the largest
/// UBF_HIERARCHY (bus::kMaxHierarchyBytes).
inline std::unique_ptr<core::HierarchyDescription> FullHierarchy(std::int64_t seq = 7) {
  auto p = std::make_unique<core::HierarchyDescription>();
  core::HierarchyDescription& d = *p;
  d.id = 1'700'000'000'000LL + seq;
  d.name.Assign(Name31("Find/Get", 0));
  d.data_mask = dbhg::ubf_hierarchy_t::DATA_LASER | dbhg::ubf_hierarchy_t::DATA_SONAR;
  d.seed = 1234;
  const int refs_each = core::kMaxParamRefs / (core::kMaxNodes + core::kMaxConditions);
  const int gates_each = core::kMaxGates / core::kMaxNodes;
  auto param = [](int k, core::Params* out) {
    k %= core::kMaxDistinctParams;
    out->AddText(Name31("param_", k), Name31("yellow_", k));
  };
  for (int i = 0; i < core::kMaxNodes; ++i) {
    core::NodeDescription* n = d.nodes.emplace();
    DBHG_ASSERT(n != nullptr, "kMaxNodes nodes fit");  // (and GCC's -Wnull-dereference knows it)
    n->kind = i == 0 ? core::NodeKind::kArbiter : core::NodeKind::kBehavior;
    n->parent = i == 0 ? -1 : 0;
    n->type.Assign(Name31(i == 0 ? "utility_fusion" : "around_obstacle", i));
    n->name.Assign(Name31("Behavior", i));
    n->rank = i % 3;
    n->seq = 1;
    n->vote_min = 0.0;
    n->vote_max = 7.0;
    n->controls =
        dbhg::ubf_hierarchy_t::CONTROL_VELOCITY | dbhg::ubf_hierarchy_t::CONTROL_ROTATION_VELOCITY;
    for (int k = 0; k < refs_each; ++k) param(i * refs_each + k, &n->params);
    for (int g = 0; g < gates_each; ++g) {
      n->gates.push(core::GateTerm{static_cast<std::int16_t>((i + g * 32) % core::kMaxConditions),
                                   g % 2 == 0});
    }
  }
  for (int i = 0; i < core::kMaxConditions; ++i) {
    core::ConditionDescription* c = d.conditions.emplace();
    DBHG_ASSERT(c != nullptr, "kMaxConditions conditions fit");
    c->name.Assign(Name31("condition-", i));
    for (int k = 0; k < refs_each; ++k) param(i * refs_each + k + 1, &c->params);
  }
  return p;
}

/// FullHierarchy's datagram, as the codec writes it.
inline std::vector<std::uint8_t> HierarchyBytes(std::int64_t seq = 7) {
  bus::HierarchyEnvelope envelope;
  envelope.utime = 1'000'000 + seq * 100'000;
  envelope.seq = seq;
  envelope.frame = seq;
  std::string error;
  return bus::EncodeHierarchy(envelope, *FullHierarchy(seq), &error);
}

/// The same read by lcm-gen's decoder (what lcm-spy's C++ and Java peers read).
inline void Fill(dbhg::ubf_hierarchy_t* m, std::int64_t seq = 7) {
  const std::vector<std::uint8_t> bytes = HierarchyBytes(seq);
  m->decode(bytes.data(), 0, static_cast<int>(bytes.size()));
}

/// Every capacity full (the largest UBF_STATUS there is), in storage sized like the controller's.
inline void Fill(dbhg::ubf_status_t* m, std::int64_t seq = 7) {
  bus::ReserveUbfStatus(m);
  Fill(&m->header, seq);
  m->tick = seq;
  m->mode = dbhg::ubf_status_t::MODE_LOCKSTEP;
  m->state = dbhg::ubf_status_t::STATE_RUNNING;
  m->hierarchy_id = 1'700'000'000'007LL;
  bus::SetName(m->hierarchy_name, "Find/Get");
  m->last_rejected_id = 1'700'000'000'003LL;
  m->reject_reason = dbhg::ubf_status_t::REJECT_UNKNOWN_PREDICATE;
  bus::SetName(m->reject_detail, "condition 4 'target-visible': no predicate");
  m->hierarchies_accepted = 2;
  m->hierarchies_rejected = 1;
  m->chunk_hierarchy_id = 1'700'000'000'009LL;
  m->chunk_transfer = 3;
  m->chunk_missing = 0x5;
  m->node_count = dbhg::ubf_hierarchy_t::MAX_NODES;
  for (int i = 0; i < m->node_count; ++i) {
    m->node_vote[i] = static_cast<float>(i % 8);
    m->node_gate[i] = (i % 2) == 0;
  }
  for (int c = 0; c < 4; ++c) m->winner[c] = static_cast<std::int16_t>(c + 1);
  m->condition_count = dbhg::ubf_hierarchy_t::MAX_CONDITIONS;
  for (int i = 0; i < m->condition_count; ++i)
    m->condition_value[i] = static_cast<std::int8_t>(i % 3 - 1);
  m->data_mask = 15;
  m->stale_mask = 0;
  m->off_mask = 0;
  m->undecodable_messages = 1;
  m->rejected_messages = 2;
  m->deadline_misses = 0;
  m->tick_us_last = 4.0F;
  m->tick_us_p50 = 3.5F;
  m->tick_us_p99 = 9.0F;
  m->tick_us_max = 20.0F;
  for (int i = 0; i < dbhg::ubf_status_t::PHASE_COUNT; ++i) {
    m->phase_us_p50[i] = 1.0F + static_cast<float>(i);
    m->phase_us_p99[i] = 5.0F + static_cast<float>(i);
  }
  m->input_reject_count = dbhg::ubf_status_t::MAX_INPUT_REJECTS;
  for (int i = 0; i < m->input_reject_count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    // 95 bytes each: the longest key there is.
    m->input_reject_key[k] = "P2AT_SONAR: reason " + std::to_string(i) + " ";
    m->input_reject_key[k].resize(dbhg::ubf_status_t::MAX_INPUT_REJECT_KEY, 'x');
    m->input_reject_total[k] = 3 + i;
  }
  m->input_reject_other = 4;
}

inline void Fill(dbhg::op_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  m->op_id = 11;
  m->name = "Deliver";
  m->command = dbhg::op_t::COMMAND_ENQUEUE;
  m->policy = dbhg::op_t::POLICY_LENIENT;
  m->allowed_data = {"position", "odometry", "sonar", "laser"};
  m->allowed_count = static_cast<std::int16_t>(m->allowed_data.size());
  dbhg::op_task_t avoid;
  avoid.goal = "AVOID_OBSTACLE_TARGET";
  avoid.seq = 1;
  avoid.rank = 2;
  avoid.maintain = true;
  avoid.param_count = 0;
  dbhg::op_task_t go;
  go.goal = "GOTO_XYT";
  go.seq = 1;
  go.rank = 1;
  go.maintain = false;
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"x", 5.5}, {"y", -5.5}, {"theta", 0.0}}) {
    dbhg::op_param_t p;
    p.name = name;
    p.is_text = false;
    p.value = value;
    go.params.push_back(p);
  }
  go.param_count = static_cast<std::int16_t>(go.params.size());
  m->tasks = {avoid, go};
  m->task_count = static_cast<std::int16_t>(m->tasks.size());
  m->state = {"carrying"};
  m->state_count = 1;
}

inline void Fill(dbhg::dbhg_status_t* m, std::int64_t seq = 7) {
  Fill(&m->header, seq);
  m->executive_state = dbhg::dbhg_status_t::EXEC_RUNNING;
  m->current_op_id = 11;
  m->hierarchy_id = 1'700'000'000'007LL;
  m->last_completed_op_id = 10;
  m->last_failed_op_id = -1;
  m->policy = dbhg::op_t::POLICY_LENIENT;
  m->charge_pct = 87.5;
  m->available_data = {"position", "odometry", "sonar", "laser"};
  m->available_count = static_cast<std::int16_t>(m->available_data.size());
  dbhg::dbhg_item_t item;
  item.op_id = 11;
  item.name = "Deliver";
  item.status = dbhg::dbhg_item_t::RUNNING;
  item.hierarchy_id = m->hierarchy_id;
  item.arbiter = "highest_activation";
  item.behaviors = {"GoToXY", "LaserAroundObstacle", "SonarAroundObstacle"};
  item.behavior_count = 3;
  item.ordering = {};
  item.ordering_count = 0;
  item.explanation = {"left out VFH: lacks laser"};
  item.explanation_count = 1;
  m->items = {item};
  m->item_count = 1;
}

/// Calls `f(channel, msg)` with one filled message of every channel's type.
template <class F>
void ForEachChannel(F&& f, std::int64_t seq = 7) {
  auto one = [&](const char* channel, auto msg) {
    Fill(&msg, seq);
    f(channel, msg);
  };
  one(bus::kChannelOp, dbhg::op_t{});
  one(bus::kChannelDbhgStatus, dbhg::dbhg_status_t{});
  one(bus::kChannelHierarchy, dbhg::ubf_hierarchy_t{});
  one(bus::kChannelUbfStatus, dbhg::ubf_status_t{});
  one(bus::kChannelCmd, dbhg::cmd_t{});
  one(bus::kChannelDeviceCmd, dbhg::device_cmd_t{});
  one(bus::kChannelPower, dbhg::power_t{});
  one(bus::kChannelOdometry, dbhg::odometry_t{});
  one(bus::kChannelSonar, dbhg::sonar_t{});
  one(bus::kChannelLaser, dbhg::laser_t{});
  one(bus::kChannelBlobs, dbhg::blobs_t{});
  one(bus::kChannelGripper, dbhg::gripper_t{});
  one(bus::kChannelBumpers, dbhg::bumpers_t{});
  one(bus::kChannelFrame, dbhg::frame_t{});
  one(bus::kChannelTruth, dbhg::truth_t{});
  one(bus::kChannelAck, dbhg::ack_t{});
  one(bus::kChannelHierarchyChunk, dbhg::ubf_chunk_t{});
}

inline constexpr int kChannelCount = 17;

}  // namespace dbhg::samples

#pragma once

// A scripted sensor frame generator for the benchmarks and the zero-allocation test: every
// channel the controller reads, at full capacity (361 laser beams, 16 sonars, blobs), varying
// from frame to frame with a fixed-seed generator so that behaviors take different branches.

#include <cmath>
#include <cstdint>

#include "dbhg/blobs_t.hpp"
#include "dbhg/bumpers_t.hpp"
#include "dbhg/device_t.hpp"
#include "dbhg/frame_t.hpp"
#include "dbhg/gripper_t.hpp"
#include "dbhg/laser_t.hpp"
#include "dbhg/odometry_t.hpp"
#include "dbhg/power_t.hpp"
#include "dbhg/sonar_t.hpp"
#include "lcmtypes/bus/bus.h"

namespace dbhg::test {

struct SensorFrame {
  dbhg::odometry_t odometry{};
  dbhg::sonar_t sonar{};
  dbhg::laser_t laser{};
  dbhg::blobs_t blobs{};
  dbhg::gripper_t gripper{};
  dbhg::bumpers_t bumpers{};
  dbhg::power_t power{};
  dbhg::frame_t frame{};

  /// Fills frame `k` (sim time k * period).
  void Make(std::int64_t k, std::int64_t period_us = 100'000) {
    const std::int64_t t = k * period_us;
    auto header = [&](dbhg::header_t* h) {
      h->utime = t;
      h->seq = k;
      h->frame = k;
    };
    header(&odometry.header);
    odometry.x_m = 0.01 * static_cast<double>(k % 500);
    odometry.y_m = -0.005 * static_cast<double>(k % 300);
    odometry.theta_rad = std::remainder(0.01 * static_cast<double>(k), 2.0 * M_PI);
    odometry.velocity_m_s = 0.3;
    odometry.motors_enabled = true;

    header(&sonar.header);
    sonar.count = 16;
    sonar.max_range_m = 4.335F;
    sonar.min_range_m = 0.1F;
    sonar.cone_rad = 0.26F;
    for (int i = 0; i < 16; ++i) {
      const float yaw = static_cast<float>(i < 8 ? 1.57 - 0.4485 * i : -1.57 - 0.4485 * (i - 8));
      sonar.pose_yaw_rad[i] = yaw;
      sonar.pose_x_m[i] = 0.2F * std::cos(yaw);
      sonar.pose_y_m[i] = 0.2F * std::sin(yaw);
      sonar.range_m[i] = 0.3F + 4.0F * Uniform();
    }

    header(&laser.header);
    laser.count = 361;
    laser.angle_min_rad = static_cast<float>(-M_PI / 2.0);
    laser.angle_increment_rad = static_cast<float>(M_PI / 360.0);
    laser.range_max_m = 8.19F;
    laser.mount_x_m = 0.16F;
    const bool obstacle = (k / 20) % 3 == 0;  // an obstacle ahead one third of the time
    for (int i = 0; i < 361; ++i) {
      float r = 1.0F + 7.0F * Uniform();
      if (obstacle && i > 150 && i < 210) r = 0.3F + 0.2F * Uniform();
      laser.range_m[i] = r;
    }

    header(&blobs.header);
    blobs.image_width_px = 640;
    blobs.image_height_px = 480;
    blobs.fov_h_rad = 0.84F;
    blobs.count = static_cast<std::int8_t>((k / 10) % 4);  // 0..3 blobs
    for (int i = 0; i < blobs.count; ++i) {
      dbhg::blob_t& b = blobs.blobs[i];
      b.color_rgb = i == 0 ? 0xFFFF00 : 0x0000FF;
      b.area_px = 400 + 100 * i;
      b.x_px = 320.0F + 100.0F * (Uniform() - 0.5F);
      b.y_px = 240.0F;
      b.left_px = 300;
      b.right_px = 340;
      b.top_px = 220;
      b.bottom_px = 260;
      b.range_m = 0.2F + 2.0F * Uniform();
      b.bearing_rad = 0.4F * (Uniform() - 0.5F);
    }

    header(&gripper.header);
    gripper.outer_beam_broken = (k / 7) % 5 == 0;
    gripper.holding = (k / 50) % 2 == 1;
    gripper.paddles =
        gripper.holding ? dbhg::gripper_t::PADDLES_CLOSED : dbhg::gripper_t::PADDLES_OPEN;

    header(&bumpers.header);
    bumpers.count = 10;
    for (auto& pressed : bumpers.pressed) pressed = false;

    header(&power.header);
    power.charge_pct = 90.0;
    power.capacity_wh = 259.2;
    power.energy_wh = 233.28;
    power.voltage_v = 12.8;
    power.count = dbhg::device_t::COUNT;
    for (int i = 0; i < power.count; ++i) {
      power.device[i] = static_cast<std::int8_t>(i);
      power.state[i] = dbhg::device_t::STATE_PUBLISHING;
    }

    header(&frame.header);
    frame.period_us = period_us;
    frame.channels = 0x7F;
    frame.lockstep = true;
    frame.republished = 0;
  }

 private:
  float Uniform() {
    state_ = state_ * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<float>(state_ >> 40U) / static_cast<float>(1U << 24U);
  }
  std::uint64_t state_ = 12345;
};

/// A publisher for every sensor channel of a SensorFrame (P2AT_FRAME aside).
struct SensorPublishers {
  explicit SensorPublishers(bus::Bus* b)
      : odometry(b, bus::kChannelOdometry),
        sonar(b, bus::kChannelSonar),
        laser(b, bus::kChannelLaser),
        blobs(b, bus::kChannelBlobs),
        gripper(b, bus::kChannelGripper),
        bumpers(b, bus::kChannelBumpers),
        power(b, bus::kChannelPower) {}
  /// The frame's sensor messages, in the simulator's order.
  void Publish(const SensorFrame& f) {
    odometry.Publish(f.odometry);
    sonar.Publish(f.sonar);
    laser.Publish(f.laser);
    blobs.Publish(f.blobs);
    gripper.Publish(f.gripper);
    bumpers.Publish(f.bumpers);
    power.Publish(f.power);
  }
  bus::Publisher<dbhg::odometry_t> odometry;
  bus::Publisher<dbhg::sonar_t> sonar;
  bus::Publisher<dbhg::laser_t> laser;
  bus::Publisher<dbhg::blobs_t> blobs;
  bus::Publisher<dbhg::gripper_t> gripper;
  bus::Publisher<dbhg::bumpers_t> bumpers;
  bus::Publisher<dbhg::power_t> power;
};

}  // namespace dbhg::test

#pragma once

// Helpers for the simulator tests: small inline worlds and a driver that steps a Simulator.

#include <cmath>
#include <memory>
#include <string>

#include "sim_ode/simulator.h"
#include "sim_ode/world.h"

namespace dbhg::sim::test {

using geometry::kPi;

/// A world from YAML text, with all noise off unless `keep_noise`.
inline WorldSpec MakeWorld(const std::string& yaml, bool keep_noise = false) {
  WorldSpec w = ParseWorld(yaml, "test-world");
  if (!keep_noise) {
    w.noise = NoiseSpec{0, 0, 0, 0, 0, 0, 0, 0};
  }
  return w;
}

/// Steps a simulator with a constant command and keeps the last frame.
class Driver {
 public:
  explicit Driver(const WorldSpec& world, std::uint64_t seed = 1)
      : sim_(std::make_unique<Simulator>(world, SimOptions{seed, 10})),
        msgs_(std::make_unique<FrameMessages>()) {
    sim_->BuildFrame(true, msgs_.get());
  }
  /// Sends `cmd` and steps one frame.
  void Step(const dbhg::cmd_t& cmd) {
    sim_->SetCommand(cmd);
    StepNoCommand();
  }
  void StepNoCommand() {
    sim_->Step();
    sim_->BuildFrame(true, msgs_.get());
  }
  void Drive(double v, double w, int frames) {
    dbhg::cmd_t c{};
    c.velocity_m_s = v;
    c.rotation_velocity_rad_s = w;
    for (int i = 0; i < frames; ++i) Step(c);
  }
  Simulator& sim() { return *sim_; }
  const FrameMessages& msgs() const { return *msgs_; }
  bool Has(std::int32_t bit) const { return (msgs_->channels & bit) != 0; }

 private:
  std::unique_ptr<Simulator> sim_;
  std::unique_ptr<FrameMessages> msgs_;
};

inline double Wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

}  // namespace dbhg::sim::test

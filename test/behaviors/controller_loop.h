#pragma once

// The behaviors in closed loop with the ODE simulator through the real controller, no bus: each
// simulator frame's messages go into controller::Controller as ubf_controller receives them (in
// lockstep, as the experiments run it: laser odometry, conditions, gates, stale-data watchdog),
// one Controller::Tick per frame, and its P2AT_CMD is the simulator's command.

#include <catch2/catch.hpp>

#include <memory>

#include "core/controller/controller.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "lcmtypes/bus/ubf_status.h"
#include "sim_ode/simulator.h"

namespace dbhg::behaviors::test {

class ControllerLoop {
 public:
  /// `registry` must outlive the loop.
  explicit ControllerLoop(const core::Registry* registry)
      : controller_(std::make_unique<controller::Controller>(
            registry,
            controller::ControllerConfig{controller::Mode::kLockstep, 100'000, 500'000, {}})),
        cmd_(std::make_unique<dbhg::cmd_t>()),
        status_(bus::MakeUbfStatus()) {}

  /// Hands `desc` to the controller as a UBF_HIERARCHY it received; it runs from the next tick.
  void Dispatch(const core::HierarchyDescription& desc) {
    controller_->OnHierarchy(bus::HierarchyEnvelope{}, desc);
  }

  /// One frame: the simulator's messages into the controller, one tick, its command into the
  /// simulator, one simulator step. Fails the test when the controller rejected the hierarchy.
  void Step(sim::Simulator* sim) {
    sim::FrameMessages m;
    sim->BuildFrame(true, &m);
    const std::int64_t t = m.frame.header.utime;
    if (m.channels & dbhg::frame_t::HAS_ODOMETRY) controller_->OnOdometry(m.odometry, t);
    if (m.channels & dbhg::frame_t::HAS_SONAR) controller_->OnSonar(m.sonar, t);
    if (m.channels & dbhg::frame_t::HAS_LASER) controller_->OnLaser(m.laser, t);
    if (m.channels & dbhg::frame_t::HAS_BLOBS) controller_->OnBlobs(m.blobs, t);
    if (m.channels & dbhg::frame_t::HAS_GRIPPER) controller_->OnGripper(m.gripper, t);
    if (m.channels & dbhg::frame_t::HAS_BUMPERS) controller_->OnBumpers(m.bumpers, t);
    if (m.channels & dbhg::frame_t::HAS_POWER) controller_->OnPower(m.power);
    controller_->Tick(t, t, m.frame.header.frame, cmd_.get(), status_.get());
    INFO("rejected hierarchy " << status_->last_rejected_id << ": reason "
                               << static_cast<int>(status_->reject_reason) << " "
                               << reinterpret_cast<const char*>(status_->reject_detail));
    REQUIRE(status_->last_rejected_id == 0);
    sim->SetCommand(*cmd_);
    sim->Step();
  }

  /// The running hierarchy's monitored condition `i`, as the last UBF_STATUS reported it.
  core::ConditionValue condition(int i) const {
    return static_cast<core::ConditionValue>(status_->condition_value[i]);
  }
  /// The node winning `control` at the last tick, -1 for none.
  int winner(core::Control control) const { return status_->winner[static_cast<int>(control)]; }
  const dbhg::ubf_status_t& status() const { return *status_; }
  const dbhg::cmd_t& cmd() const { return *cmd_; }
  const controller::Controller& controller() const { return *controller_; }

 private:
  std::unique_ptr<controller::Controller> controller_;
  std::unique_ptr<dbhg::cmd_t> cmd_;
  std::unique_ptr<dbhg::ubf_status_t> status_;
};

}  // namespace dbhg::behaviors::test

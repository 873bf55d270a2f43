#include "behaviors/gripper.h"

#include "behaviors/common.h"

namespace dbhg::behaviors {

using core::ConfigureResult;
using core::GripperCommand;
using core::Lift;
using core::Paddles;

namespace {
ConfigureResult ReadVote(const core::Params& params, double* vote) noexcept {
  if (!ReadNumber(params, "vote", 0.0, 100.0, vote))
    return ConfigureResult::Bad("vote: a number in [0, 100]");
  return ConfigureResult::Ok();
}
}  // namespace

core::ConfigureResult Grab::DoConfigure(const core::Params& params) noexcept {
  vote_ = 5.0;
  ready_vote_ = 1.0;
  if (!ReadNumber(params, "ready_vote", 0.0, 100.0, &ready_vote_)) {
    return ConfigureResult::Bad("ready_vote: a number in [0, 100]");
  }
  return ReadVote(params, &vote_);
}

double Grab::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!state.Has(core::DataSource::kGripper)) return 0.0;
  const core::GripperData& g = state.gripper;
  if (g.holding) {
    if (g.lift == Lift::kUp) return 0.0;  // carrying: done
    action->SetGripper(GripperCommand::kLiftUp);
    return vote_;
  }
  if (g.inner_beam_broken) {
    // The target is between the paddles: close on it (lowering first if the lift is not down
    // would push it away, so close where it is).
    action->SetGripper(GripperCommand::kClose);
    return vote_;
  }
  if (g.outer_beam_broken && g.paddles == Paddles::kOpen) return 0.0;  // entering: let it come in
  if (g.lift != Lift::kDown) {
    action->SetGripper(GripperCommand::kLiftDown);
    return ready_vote_;
  }
  if (g.paddles != Paddles::kOpen) {
    action->SetGripper(GripperCommand::kOpen);
    return ready_vote_;
  }
  return 0.0;  // ready and empty
}

core::ConfigureResult Release::DoConfigure(const core::Params& params) noexcept {
  vote_ = 5.0;
  return ReadVote(params, &vote_);
}

double Release::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!state.Has(core::DataSource::kGripper)) return 0.0;
  const core::GripperData& g = state.gripper;
  if (g.lift != Lift::kDown) {
    // Set the object down before opening, so it is placed rather than dropped.
    action->SetGripper(GripperCommand::kLiftDown);
    return vote_;
  }
  if (g.holding || g.paddles != Paddles::kOpen) {
    action->SetGripper(GripperCommand::kOpen);
    return vote_;
  }
  return 0.0;  // released: paddles open, lift down, nothing held
}

core::ConfigureResult GripperLift::DoConfigure(const core::Params& params) noexcept {
  const auto direction = params.Text("direction");
  if (!direction || (*direction != "up" && *direction != "down")) {
    return ConfigureResult::Missing("direction: up or down");
  }
  up_ = *direction == "up";
  vote_ = 2.0;
  return ReadVote(params, &vote_);
}

double GripperLift::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!state.Has(core::DataSource::kGripper)) return 0.0;
  if (state.gripper.lift == (up_ ? Lift::kUp : Lift::kDown)) return 0.0;
  action->SetGripper(up_ ? GripperCommand::kLiftUp : GripperCommand::kLiftDown);
  return vote_;
}

core::ConfigureResult GripperPaddles::DoConfigure(const core::Params& params) noexcept {
  const auto command = params.Text("command");
  if (!command || (*command != "open" && *command != "close")) {
    return ConfigureResult::Missing("command: open or close");
  }
  open_ = *command == "open";
  vote_ = 2.0;
  return ReadVote(params, &vote_);
}

double GripperPaddles::DoTick(const core::State& state, core::Action* action) noexcept {
  if (!state.Has(core::DataSource::kGripper)) return 0.0;
  if (state.gripper.paddles == (open_ ? Paddles::kOpen : Paddles::kClosed)) return 0.0;
  action->SetGripper(open_ ? GripperCommand::kOpen : GripperCommand::kClose);
  return vote_;
}

}  // namespace dbhg::behaviors

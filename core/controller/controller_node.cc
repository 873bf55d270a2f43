#include "core/controller/controller_node.h"

#include <cerrno>
#include <cstring>
#include <ctime>

#include <poll.h>

#include "lcmtypes/bus/chunks.h"
#include "lcmtypes/bus/ubf_status.h"

namespace dbhg::controller {

std::int64_t MonotonicUs() noexcept {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000 + t.tv_nsec / 1000;
}

std::int64_t RealtimeUs() noexcept {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000 + t.tv_nsec / 1000;
}

struct ControllerNode::Subscriptions {
  bus::Subscriber<dbhg::odometry_t> odometry;
  bus::Subscriber<dbhg::sonar_t> sonar;
  bus::Subscriber<dbhg::laser_t> laser;
  bus::Subscriber<dbhg::blobs_t> blobs;
  bus::Subscriber<dbhg::gripper_t> gripper;
  bus::Subscriber<dbhg::bumpers_t> bumpers;
  bus::Subscriber<dbhg::power_t> power;
  bus::Subscriber<dbhg::frame_t> frame;
  bus::HierarchySubscriber hierarchy;
  // A hierarchy larger than one fragment, in pieces: each complete datagram goes to `hierarchy`.
  bus::ChunkSubscriber chunks;

  Subscriptions(bus::Bus* b, ControllerNode* n)
      : odometry(
            b, bus::kChannelOdometry,
            [n](const dbhg::odometry_t& m) {
              n->Seen(dbhg::frame_t::HAS_ODOMETRY, m.header);
              n->controller_->OnOdometry(m, n->monotonic_());
            },
            [n](const auto& m, const char*) { n->Seen(dbhg::frame_t::HAS_ODOMETRY, m.header); }),
        sonar(
            b, bus::kChannelSonar,
            [n](const dbhg::sonar_t& m) {
              n->Seen(dbhg::frame_t::HAS_SONAR, m.header);
              n->controller_->OnSonar(m, n->monotonic_());
            },
            [n](const auto& m, const char*) { n->Seen(dbhg::frame_t::HAS_SONAR, m.header); }),
        laser(
            b, bus::kChannelLaser,
            [n](const dbhg::laser_t& m) {
              n->Seen(dbhg::frame_t::HAS_LASER, m.header);
              n->controller_->OnLaser(m, n->monotonic_());
            },
            [n](const auto& m, const char*) { n->Seen(dbhg::frame_t::HAS_LASER, m.header); }),
        blobs(
            b, bus::kChannelBlobs,
            [n](const dbhg::blobs_t& m) {
              n->Seen(dbhg::frame_t::HAS_BLOBS, m.header);
              n->controller_->OnBlobs(m, n->monotonic_());
            },
            [n](const auto& m, const char*) { n->Seen(dbhg::frame_t::HAS_BLOBS, m.header); }),
        gripper(
            b, bus::kChannelGripper,
            [n](const dbhg::gripper_t& m) {
              n->Seen(dbhg::frame_t::HAS_GRIPPER, m.header);
              n->controller_->OnGripper(m, n->monotonic_());
            },
            [n](const auto& m, const char*) { n->Seen(dbhg::frame_t::HAS_GRIPPER, m.header); }),
        bumpers(
            b, bus::kChannelBumpers,
            [n](const dbhg::bumpers_t& m) {
              n->Seen(dbhg::frame_t::HAS_BUMPERS, m.header);
              n->controller_->OnBumpers(m, n->monotonic_());
            },
            [n](const auto& m, const char*) { n->Seen(dbhg::frame_t::HAS_BUMPERS, m.header); }),
        power(
            b, bus::kChannelPower,
            [n](const dbhg::power_t& m) {
              n->Seen(dbhg::frame_t::HAS_POWER, m.header);
              n->controller_->OnPower(m);
            },
            [n](const auto& m, const char*) { n->Seen(dbhg::frame_t::HAS_POWER, m.header); }),
        frame(b, bus::kChannelFrame, [n](const dbhg::frame_t& m) { n->OnFrame(m); }),
        hierarchy(
            b, bus::kChannelHierarchy,
            [n](const bus::HierarchyEnvelope& e, const core::HierarchyDescription& d) {
              n->controller_->OnHierarchy(e, d);
            },
            [n](std::int64_t id, const core::BuildError& error) {
              n->controller_->OnInvalidHierarchy(id, error);
            }),
        chunks(b, bus::kChannelHierarchyChunk, [this](const std::uint8_t* data, std::size_t size) {
          hierarchy.Deliver(data, size);
          const bus::auth::Verifier* v = hierarchy.verifier();
          return v == nullptr || v->last_verdict() == bus::auth::Verdict::kAccepted;
        }) {
    // Where each message's receive and checks end (the node's phases).
    odometry.SetMarks(&n->marks_);
    sonar.SetMarks(&n->marks_);
    laser.SetMarks(&n->marks_);
    blobs.SetMarks(&n->marks_);
    gripper.SetMarks(&n->marks_);
    bumpers.SetMarks(&n->marks_);
    power.SetMarks(&n->marks_);
    frame.SetMarks(&n->marks_);
    // A republished frame repeats its sensor messages: the state takes each once (a scan
    // counted twice in the visit grid would make two runs of one seed differ).
    odometry.DropRepeats();
    sonar.DropRepeats();
    laser.DropRepeats();
    blobs.DropRepeats();
    gripper.DropRepeats();
    bumpers.DropRepeats();
    power.DropRepeats();
  }

  void Inject(const char* channel, const void* data, std::size_t size) noexcept {
    auto is = [channel](const char* c) { return std::strcmp(channel, c) == 0; };
    if (is(bus::kChannelOdometry)) odometry.Receive(data, size);
    if (is(bus::kChannelSonar)) sonar.Receive(data, size);
    if (is(bus::kChannelLaser)) laser.Receive(data, size);
    if (is(bus::kChannelBlobs)) blobs.Receive(data, size);
    if (is(bus::kChannelGripper)) gripper.Receive(data, size);
    if (is(bus::kChannelBumpers)) bumpers.Receive(data, size);
    if (is(bus::kChannelPower)) power.Receive(data, size);
    if (is(bus::kChannelFrame)) frame.Receive(data, size);
    if (is(bus::kChannelHierarchy)) hierarchy.Receive(data, size);
    if (is(bus::kChannelHierarchyChunk)) chunks.Receive(data, size);
  }

  template <class F>
  void ForEach(F f) const {
    f(odometry.counters());
    f(sonar.counters());
    f(laser.counters());
    f(blobs.counters());
    f(gripper.counters());
    f(bumpers.counters());
    f(power.counters());
    f(frame.counters());
    f(hierarchy.counters());
    f(chunks.counters());
  }
  void FillInputRejects(dbhg::ubf_status_t* s) const noexcept {
    bus::FillInputRejects(
        {&odometry.rejects(), &sonar.rejects(), &laser.rejects(), &blobs.rejects(),
         &gripper.rejects(), &bumpers.rejects(), &power.rejects(), &frame.rejects(),
         &hierarchy.rejects(), &chunks.rejects()},
        s);
  }
};

std::unique_ptr<ControllerNode> ControllerNode::Create(const std::string& lcm_url,
                                                       const core::Registry* registry,
                                                       const ControllerConfig& config,
                                                       std::string* error) {
  std::unique_ptr<bus::Bus> b = bus::Bus::Open(lcm_url, error);
  if (b == nullptr) return nullptr;
  return std::unique_ptr<ControllerNode>(new ControllerNode(std::move(b), registry, config));
}

ControllerNode::ControllerNode(std::unique_ptr<bus::Bus> b, const core::Registry* registry,
                               const ControllerConfig& config)
    : bus_(std::move(b)),
      controller_(std::make_unique<Controller>(registry, config)),
      cmd_(std::make_unique<dbhg::cmd_t>()),
      status_(bus::MakeUbfStatus()),
      cmd_pub_(bus_.get(), bus::kChannelCmd),
      status_pub_(bus_.get(), bus::kChannelUbfStatus, bus::kMaxUbfStatusBytes) {
  subs_ = std::make_unique<Subscriptions>(bus_.get(), this);
  bus::ConfigureReceive(bus_.get(), "ubf_controller", bus::ReceiveMode::kFilter);
}

ControllerNode::~ControllerNode() = default;

void ControllerNode::AccountReceive() noexcept {
  if (marks_.decoded_ns == 0 || handle_start_ns_ == 0) return;  // not a measured sensor message
  const std::int64_t checked =
      marks_.checked_ns != 0 ? marks_.checked_ns : bus::ReceiveMarks::NowNs();
  core::PhaseProfile& p = controller_->phases();
  p.Add(core::Phase::kReceive, marks_.decoded_ns - handle_start_ns_);
  p.Add(core::Phase::kChecks, checked - marks_.decoded_ns);
  marks_ = {};
  handle_start_ns_ = 0;
}

int ControllerNode::HandleMeasured() noexcept {
  marks_ = {};
  handle_start_ns_ = bus::ReceiveMarks::NowNs();
  const int rc = bus_->Handle(0);
  AccountReceive();  // a message dropped before its handler (refused, a repeat)
  handle_start_ns_ = 0;
  return rc;
}

void ControllerNode::Seen(std::int32_t bit, const dbhg::header_t& h) noexcept {
  AccountReceive();
  core::ScopedPhase t(&controller_->phases(), core::Phase::kChecks);
  for (int i = 0; i < kSeenChannels; ++i) {
    if (bit == (1 << i)) {
      seen_frame_[static_cast<std::size_t>(i)] = h.frame;
      seen_utime_[static_cast<std::size_t>(i)] = h.utime;
    }
  }
}

bool ControllerNode::Complete(const dbhg::frame_t& frame) const noexcept {
  for (int i = 0; i < kSeenChannels; ++i) {
    if ((frame.channels & (1 << i)) == 0) continue;
    const auto k = static_cast<std::size_t>(i);
    if (seen_frame_[k] != frame.header.frame || seen_utime_[k] != frame.header.utime) return false;
  }
  return true;
}

void ControllerNode::Authenticate(bus::auth::Session* session) {
  cmd_pub_.Authenticate(session->MakeSigner());
  subs_->hierarchy.Authenticate(session->MakeVerifier(bus::kChannelHierarchy));
}

void ControllerNode::Inject(const char* channel, const void* data, std::size_t size) noexcept {
  marks_ = {};
  handle_start_ns_ = bus::ReceiveMarks::NowNs();
  subs_->Inject(channel, data, size);
  AccountReceive();
  handle_start_ns_ = 0;
}

void ControllerNode::UpdateCounters() noexcept {
  std::uint64_t undecodable = 0;
  std::uint64_t rejected = 0;
  subs_->ForEach([&](const bus::SubscriberCounters& c) {
    undecodable += c.undecodable + c.errors;
    rejected += c.rejected;
  });
  controller_->SetMessageCounters(undecodable, rejected);
}

void ControllerNode::Publish() noexcept {
  core::ScopedPhase t(&controller_->phases(), core::Phase::kPublish);
  subs_->FillInputRejects(status_.get());
  if (controller_->config().mode == Mode::kLockstep) {
    // P2AT_CMD is the controller's acknowledgement of the frame: everything else it publishes
    // for the frame goes first, so it has reached every socket before the simulator steps.
    status_pub_.Publish(*status_);
    cmd_pub_.Publish(*cmd_);
    return;
  }
  cmd_pub_.Publish(*cmd_);  // real time: the command first, it bounds the reaction time
  status_pub_.Publish(*status_);
}

void ControllerNode::OnFrame(const dbhg::frame_t& frame) noexcept {
  AccountReceive();
  last_frame_seen_ = frame.header.frame;
  if (controller_->config().mode != Mode::kLockstep) return;
  if (answered_ && frame.header.frame == answered_frame_ && frame.header.utime == answered_utime_) {
    // A republication: the same answer, no tick (docs/CONTRACTS.md, lockstep step 2).
    ++repeated_frames_;
    cmd_pub_.Publish(*cmd_);
    return;
  }
  // Tick only on the whole frame: a controller that joined while the frame was being published,
  // or lost one of its datagrams, waits for the republication instead of acting on part of it.
  bool complete = false;
  {
    core::ScopedPhase t(&controller_->phases(), core::Phase::kChecks);
    complete = Complete(frame);
  }
  if (!complete) {
    ++incomplete_frames_;
    return;
  }
  UpdateCounters();
  controller_->Tick(frame.header.utime, frame.header.utime, frame.header.frame, cmd_.get(),
                    status_.get());
  // The chunks as of those sent before this frame: the ones sent while acting on it may or may
  // not be here yet (docs/CONTRACTS.md, "Chunked hierarchies").
  bus::WriteChunkAck(subs_->chunks.assembler().AckBefore(frame.header.frame), status_.get());
  answered_ = true;
  answered_frame_ = frame.header.frame;
  answered_utime_ = frame.header.utime;
  Publish();
  // The command is out: now the perception the frame left for after it (it takes effect at the
  // next frame's tick; docs/RUNTIME.md).
  controller_->Perceive();
  // The correction as the frame's scan left it (a restarted controller takes it up).
  if (pose_state_ != nullptr) {
    pose_state_->Save(controller_->laser_odometry().correction(), &controller_->state().visits);
  }
  controller_->phases().EndFrame();
}

void ControllerNode::TickNow() noexcept {
  UpdateCounters();
  controller_->Tick(monotonic_(), realtime_(), last_frame_seen_, cmd_.get(), status_.get());
  bus::WriteChunkAck(subs_->chunks.assembler().Ack(), status_.get());
  Publish();
  if (pose_state_ != nullptr) {
    pose_state_->Save(controller_->laser_odometry().correction(), &controller_->state().visits);
  }
  controller_->phases().EndFrame();
}

int ControllerNode::Run(const std::atomic<bool>& stop, std::int64_t max_ticks) noexcept {
  return controller_->config().mode == Mode::kLockstep ? RunLockstep(stop, max_ticks)
                                                       : RunRealtime(stop, max_ticks);
}

int ControllerNode::RunLockstep(const std::atomic<bool>& stop, std::int64_t max_ticks) noexcept {
  pollfd fd{bus_->fileno(), POLLIN, 0};
  while (!stop.load(std::memory_order_relaxed)) {
    if (max_ticks > 0 && controller_->ticks() >= max_ticks) return 0;
    // Wait outside the measured phases, then handle what arrived.
    fd.revents = 0;
    const int ready = poll(&fd, 1, 50);
    if (ready < 0 && errno != EINTR) return 1;
    if (ready > 0 && (fd.revents & POLLIN) != 0 && HandleMeasured() < 0) return 1;
  }
  return 0;
}

int ControllerNode::RunRealtime(const std::atomic<bool>& stop, std::int64_t max_ticks) noexcept {
  const std::int64_t period_us = controller_->config().period_us;
  std::int64_t deadline = MonotonicUs() + period_us;
  pollfd fd{bus_->fileno(), POLLIN, 0};
  while (!stop.load(std::memory_order_relaxed)) {
    if (max_ticks > 0 && controller_->ticks() >= max_ticks) return 0;
    const std::int64_t now = MonotonicUs();
    if (now < deadline) {
      // Absolute deadline: wait for messages until it, handling them as they come.
      const std::int64_t wait_us = deadline - now;
      timespec timeout{static_cast<time_t>(wait_us / 1'000'000),
                       static_cast<long>((wait_us % 1'000'000) * 1000)};
      fd.revents = 0;
      const int ready = ppoll(&fd, 1, &timeout, nullptr);
      if (ready > 0 && (fd.revents & POLLIN) != 0) {
        if (HandleMeasured() < 0) return 1;
      } else if (ready < 0 && errno != EINTR) {
        return 1;
      }
      continue;
    }
    lateness_.Add(MonotonicUs() - deadline);
    TickNow();
    deadline += period_us;
    if (deadline <= MonotonicUs()) {
      // Missed a whole period: count it and re-anchor instead of ticking in a burst.
      controller_->CountDeadlineMiss();
      deadline = MonotonicUs() + period_us;
    }
  }
  return 0;
}

}  // namespace dbhg::controller

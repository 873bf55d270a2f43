// LCM targets: the bytes go through bus::Subscriber<T>::Receive exactly as a datagram from the
// bus would (decode, meaning check, stamp rule, drop counters); what it delivers must survive an
// encode/decode round trip unchanged and still pass its check, and is then handed to the process
// that receives it in the stack: the controller (sensors, frames, hierarchies), the simulator
// (commands), the sequencer's executive (OPs, power, controller status). SIM_TRUTH and
// DBHG_STATUS are read by tools only: decode and check.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "behaviors/registry.h"
#include "core/controller/controller.h"
#include "lcmtypes/bus/bus.h"
#include "lcmtypes/bus/chunks.h"
#include "lcmtypes/bus/hierarchy_codec.h"
#include "lcmtypes/bus/ubf_status.h"
#include "sequencer/executive.h"
#include "sequencer/hierarchy_msg.h"
#include "sequencer/library_loader.h"
#include "sequencer/planner.h"
#include "sim_ode/simulator.h"
#include "sim_ode/world.h"
#include "test/fuzz/targets.h"

namespace dbhg::fuzz {
namespace {

void Quiet(const char*) noexcept {}

bus::Bus* FuzzBus() {
  static std::unique_ptr<bus::Bus> b = [] {
    bus::SetRejectLogSink(&Quiet);  // a million drops would be a million lines
    std::string error;
    auto opened = bus::Bus::Open("memq://", &error);
    if (!opened) Fail("memq:// refused");
    return opened;
  }();
  return b.get();
}

template <class T>
std::vector<std::uint8_t> Encode(const T& m) {
  const int size = m.getEncodedSize();
  if (size < 0) Fail("getEncodedSize < 0 for a decoded message");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  if (m.encode(bytes.data(), 0, size) != size) Fail("a decoded message does not encode");
  return bytes;
}

/// A delivered message encodes, decodes to the same bytes, and still passes its check.
template <class T>
void RoundTrip(const T& m) {
  const auto a = Encode(m);
  auto again = std::make_unique<T>();
  if (again->decode(a.data(), 0, static_cast<int>(a.size())) != static_cast<int>(a.size())) {
    Fail("a delivered message does not decode after encoding");
  }
  if (bus::Check(*again) != nullptr) Fail("a delivered message fails its check after a round trip");
  if (Encode(*again) != a) Fail("encode(decode(encode(m))) != encode(m)");
}

/// One subscriber per type; `consume` is the receiving process's handling.
template <class T>
class LcmTarget {
 public:
  using Consume = void (*)(const T&);
  using Reject = void (*)(const T&, const char*);
  explicit LcmTarget(Consume consume, Reject reject = nullptr)
      : sub_(
            FuzzBus(), "FUZZ",
            [consume](const T& m) {
              RoundTrip(m);
              try {
                if (consume != nullptr) consume(m);
              } catch (const std::exception& e) {
                std::fprintf(stderr, "consumer threw: %s\n", e.what());
                Fail("the receiving process threw on a checked message");
              }
            },
            [reject](const T& m, const char* reason) {
              if (reason == nullptr) Fail("rejected without a reason");
              if (reject != nullptr) reject(m, reason);
            }) {}

  int Run(const std::uint8_t* d, std::size_t n) {
    sub_.Receive(d, n);
    const auto& c = sub_.counters();
    if (c.received != c.accepted + c.undecodable + c.rejected + c.errors) {
      Fail("subscriber counters do not add up");
    }
    if (sub_.rejects().total() != c.undecodable + c.rejected + c.errors) {
      Fail("reject table total differs from the counters");
    }
    return 0;
  }

 private:
  bus::Subscriber<T> sub_;
};

// The controller, as ubf_controller runs it in lockstep (stamps are the messages').
controller::Controller& TheController() {
  static std::unique_ptr<core::Registry> registry = [] {
    auto r = std::make_unique<core::Registry>();
    if (!behaviors::RegisterAll(r.get())) Fail("behaviors::RegisterAll failed");
    return r;
  }();
  static std::unique_ptr<controller::Controller> c = [] {
    controller::ControllerConfig config;
    config.mode = controller::Mode::kLockstep;
    return std::make_unique<controller::Controller>(registry.get(), config);
  }();
  return *c;
}

void Tick(std::int64_t utime, std::int64_t frame) {
  static dbhg::cmd_t cmd;
  static const std::unique_ptr<dbhg::ubf_status_t> status = bus::MakeUbfStatus();
  TheController().Tick(utime, utime, frame, &cmd, status.get());
  // What the controller publishes must pass the checks of those who receive it.
  if (const char* e = bus::Check(cmd)) {
    std::fprintf(stderr, "P2AT_CMD: %s\n", e);
    Fail("the controller published a command its receiver drops");
  }
  if (const char* e = bus::Check(*status)) {
    std::fprintf(stderr, "UBF_STATUS: %s\n", e);
    Fail("the controller published a status its receiver drops");
  }
}

// Sensor input as the controller node hands it on (lockstep: stamped with the message's time).
void ToController(const dbhg::odometry_t& m) { TheController().OnOdometry(m, m.header.utime); }
void ToController(const dbhg::sonar_t& m) { TheController().OnSonar(m, m.header.utime); }
void ToController(const dbhg::laser_t& m) { TheController().OnLaser(m, m.header.utime); }
void ToController(const dbhg::blobs_t& m) { TheController().OnBlobs(m, m.header.utime); }
void ToController(const dbhg::gripper_t& m) { TheController().OnGripper(m, m.header.utime); }
void ToController(const dbhg::bumpers_t& m) { TheController().OnBumpers(m, m.header.utime); }
template <class T>
void SensorThenTick(const T& m) {
  ToController(m);
  Tick(m.header.utime, m.header.frame);
}

// The simulator, as p2at_sim runs it: the command for the next step, device commands before it.
sim::Simulator& TheSimulator() {
  static std::unique_ptr<sim::Simulator> s = [] {
    const sim::WorldSpec world = sim::LoadWorld(DBHG_SOURCE_DIR "/sim_ode/worlds/power.yaml");
    return std::make_unique<sim::Simulator>(world, sim::SimOptions{});
  }();
  return *s;
}
void StepSimulator() {
  static auto frame = std::make_unique<sim::FrameMessages>();
  TheSimulator().Step();
  TheSimulator().BuildFrame(true, frame.get());
  // What the simulator publishes must pass its receivers' checks.
  if (bus::Check(frame->odometry) || bus::Check(frame->power) || bus::Check(frame->frame)) {
    Fail("the simulator published a message its receivers drop");
  }
}

// The sequencer's executive, as dbhg_sequencer runs it (with the shipped library).
class NullOutput : public sequencer::ExecutiveOutput {
 public:
  void SendHierarchy(const sequencer::HierarchyDispatch&) override {}
  void SendDevices(const sequencer::DeviceCommand&) override {}
  void Log(const sequencer::LogEntry&) override {}
};
sequencer::Executive& TheExecutive() {
  static const sequencer::Library library =
      sequencer::LoadLibrary({DBHG_SOURCE_DIR "/behaviors/lib.yaml"});
  static NullOutput output;
  static std::unique_ptr<sequencer::Executive> e;
  static int uses = 0;
  // A fresh executive now and then: the queue of a long run would only slow the fuzzer down.
  if (e == nullptr || ++uses % 512 == 0) {
    e = std::make_unique<sequencer::Executive>(
        &library,
        [](const sequencer::Library& lib, const sequencer::Op& op,
           const sequencer::PlanContext& context) { return sequencer::PlanOp(lib, op, context); },
        &output);
  }
  return *e;
}
std::int64_t g_executive_now_us = 0;
std::int64_t ExecutiveNow() { return g_executive_now_us += 100'000; }

/// What the sequencer publishes next must encode and pass its receivers' checks.
void CheckExecutiveStatus() {
  static dbhg::dbhg_status_t msg;
  sequencer::ToStatusMessage(TheExecutive(), g_executive_now_us, 0, &msg);
  if (const char* e = bus::Check(msg)) {
    std::fprintf(stderr, "DBHG_STATUS: %s\n", e);
    Fail("the sequencer's DBHG_STATUS would be dropped by its receivers");
  }
  (void)Encode(msg);
}

}  // namespace

template <class T>
int FuzzSensor(const std::uint8_t* d, std::size_t n) {
  static LcmTarget<T> t(&SensorThenTick<T>);
  return t.Run(d, n);
}

int FuzzOdometry(const std::uint8_t* d, std::size_t n) {
  return FuzzSensor<dbhg::odometry_t>(d, n);
}
int FuzzSonar(const std::uint8_t* d, std::size_t n) { return FuzzSensor<dbhg::sonar_t>(d, n); }
int FuzzLaser(const std::uint8_t* d, std::size_t n) { return FuzzSensor<dbhg::laser_t>(d, n); }
int FuzzBlobs(const std::uint8_t* d, std::size_t n) { return FuzzSensor<dbhg::blobs_t>(d, n); }
int FuzzGripper(const std::uint8_t* d, std::size_t n) { return FuzzSensor<dbhg::gripper_t>(d, n); }
int FuzzBumpers(const std::uint8_t* d, std::size_t n) { return FuzzSensor<dbhg::bumpers_t>(d, n); }
int FuzzFrame(const std::uint8_t* d, std::size_t n) {
  static LcmTarget<dbhg::frame_t> t(
      [](const dbhg::frame_t& m) { Tick(m.header.utime, m.header.frame); });
  return t.Run(d, n);
}
int FuzzHierarchy(const std::uint8_t* d, std::size_t n) {
  // The controller's own path: the codec's allocation-free decoder, then the controller.
  static auto desc = std::make_unique<core::HierarchyDescription>();
  bus::HierarchyEnvelope envelope;
  core::BuildError error;
  switch (bus::DecodeHierarchy(d, n, &envelope, desc.get(), &error)) {
    case bus::DecodeStatus::kOk:
      TheController().OnHierarchy(envelope, *desc);
      // A staged hierarchy is swapped in and ticked at the next frames. Ticks come from
      // P2AT_FRAME, whose stamps passed their own check, never from a hierarchy's stamp (a
      // negative one made this target tick at a negative time: a harness artifact).
      for (int i = 0; i < 2; ++i) {
        static std::int64_t frame = 0;
        ++frame;
        Tick(frame * 100'000, frame);
      }
      break;
    case bus::DecodeStatus::kRejected:
      TheController().OnInvalidHierarchy(desc->id, error);
      break;
    case bus::DecodeStatus::kUndecodable:
      break;
  }
  return 0;
}
int FuzzChunk(const std::uint8_t* d, std::size_t n) {
  // The controller's UBF_CHUNK path: the hand-written decoder, the assembler, and a complete
  // datagram into the UBF_HIERARCHY target (what HierarchySubscriber::Deliver does).
  static bus::ChunkAssembler assembler;
  bus::ChunkView c;
  if (!bus::DecodeChunk(d, n, &c)) return 0;
  const char* reason = nullptr;
  const bus::ChunkAssembler::Outcome outcome = assembler.Offer(c, &reason);
  if (outcome == bus::ChunkAssembler::Outcome::kRejected && reason == nullptr) {
    Fail("a chunk rejected without a reason");
  }
  const bus::ChunkAck ack = assembler.Ack();
  if (ack.hierarchy_id < 0 || (ack.hierarchy_id == 0 && ack.missing != 0)) {
    Fail("the acknowledgement names chunks missing of no transfer");
  }
  if (outcome == bus::ChunkAssembler::Outcome::kComplete) {
    if (assembler.size() != static_cast<std::size_t>(c.total_size)) Fail("a complete size");
    assembler.MarkDelivered(c.hierarchy_id, c.transfer);
    return FuzzHierarchy(assembler.data(), assembler.size());
  }
  return 0;
}
int FuzzPower(const std::uint8_t* d, std::size_t n) {
  static LcmTarget<dbhg::power_t> t([](const dbhg::power_t& m) {
    TheController().OnPower(m);
    Tick(m.header.utime, m.header.frame);
    TheExecutive().OnPower(ExecutiveNow(), sequencer::FromMessage(m));
    CheckExecutiveStatus();
  });
  return t.Run(d, n);
}
int FuzzCmd(const std::uint8_t* d, std::size_t n) {
  static LcmTarget<dbhg::cmd_t> t([](const dbhg::cmd_t& m) {
    TheSimulator().SetCommand(m);
    StepSimulator();
  });
  return t.Run(d, n);
}
int FuzzDeviceCmd(const std::uint8_t* d, std::size_t n) {
  static LcmTarget<dbhg::device_cmd_t> t([](const dbhg::device_cmd_t& m) {
    TheSimulator().ApplyDeviceCommand(m);
    StepSimulator();
  });
  return t.Run(d, n);
}
int FuzzTruth(const std::uint8_t* d, std::size_t n) {
  static LcmTarget<dbhg::truth_t> t(nullptr);
  return t.Run(d, n);
}
int FuzzUbfStatus(const std::uint8_t* d, std::size_t n) {
  static LcmTarget<dbhg::ubf_status_t> t([](const dbhg::ubf_status_t& m) {
    auto& e = TheExecutive();
    const std::int64_t now = ExecutiveNow();
    e.OnStatus(now, sequencer::FromMessage(m));
    e.Tick(now);
    CheckExecutiveStatus();
  });
  return t.Run(d, n);
}
int FuzzOp(const std::uint8_t* d, std::size_t n) {
  static LcmTarget<dbhg::op_t> t(
      [](const dbhg::op_t& m) {
        sequencer::Op op;
        sequencer::OpCommand command{};
        std::string why;
        auto& e = TheExecutive();
        const std::int64_t now = ExecutiveNow();
        if (sequencer::FromMessage(m, &op, &command, &why)) {
          e.OnOp(now, op, command);
        } else {
          e.OnBadOp(now, m.op_id, m.name, why);
        }
        e.Tick(now);
        CheckExecutiveStatus();
      },
      [](const dbhg::op_t& m, const char* reason) {
        TheExecutive().OnBadOp(ExecutiveNow(), m.op_id, m.name, reason);
        CheckExecutiveStatus();
      });
  return t.Run(d, n);
}
int FuzzDbhgStatus(const std::uint8_t* d, std::size_t n) {
  static LcmTarget<dbhg::dbhg_status_t> t(nullptr);
  return t.Run(d, n);
}

}  // namespace dbhg::fuzz

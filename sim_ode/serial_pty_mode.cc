#include "sim_ode/serial_pty_mode.h"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <poll.h>

#include "dbhg/device_t.hpp"
#include "sim_ode/wall_clock.h"
#include "sim_ode/wire/serial_port.h"
#include "sim_ode/wire_devices.h"

namespace dbhg::sim {
namespace {

// Reads what a client wrote on `port` into `device` and writes its replies back.
template <class Device>
void Service(wire::SerialPort* port, Device* device, std::vector<std::uint8_t>* in,
             std::vector<std::uint8_t>* out) {
  in->clear();
  if (port->Read(in) <= 0) return;
  out->clear();
  device->Receive(in->data(), in->size(), out);
  if (!out->empty()) port->Write(*out);
}

}  // namespace

int RunSerialPty(Simulator* sim, bus::Bus* bus, const SerialPtyOptions& options,
                 const std::atomic<bool>& stop) {
  wire::PtyPair p2os_pty;
  wire::PtyPair lms_pty;
  std::string error;
  if (!p2os_pty.Open(&error) || !lms_pty.Open(&error)) {
    std::fprintf(stderr, "p2at_sim: --serial-pty: %s\n", error.c_str());
    return 1;
  }
  std::printf("p2os: %s\nlms200: %s\n", p2os_pty.slave_path().c_str(),
              lms_pty.slave_path().c_str());
  std::fflush(stdout);

  P2osDevice robot(sim);
  Lms200Device laser(sim, sim->world().laser_readings);
  bus::Publisher<dbhg::blobs_t> blobs_pub(bus, bus::kChannelBlobs);
  bus::Publisher<dbhg::truth_t> truth_pub(bus, bus::kChannelTruth);
  // The camera is no serial device of the P2AT: it keeps its LCM commands.
  bus::Subscriber<dbhg::cmd_t> cmd_sub(bus, bus::kChannelCmd, [sim](const dbhg::cmd_t& c) {
    if (c.camera_set) sim->SetCamera(c.camera_pan_rad, c.camera_tilt_rad);
  });
  bus::Subscriber<dbhg::device_cmd_t> dev_sub(bus, bus::kChannelDeviceCmd,
                                              [sim](const dbhg::device_cmd_t& d) {
                                                dbhg::device_cmd_t camera{};
                                                for (int i = 0; i < d.count && i < 8; ++i) {
                                                  if (d.device[i] != dbhg::device_t::CAMERA)
                                                    continue;
                                                  camera.device[camera.count] = d.device[i];
                                                  camera.on[camera.count] = d.on[i];
                                                  ++camera.count;
                                                }
                                                camera.request_id = d.request_id;
                                                if (camera.count > 0)
                                                  sim->ApplyDeviceCommand(camera);
                                              });

  auto msgs = std::make_unique<FrameMessages>();
  std::vector<std::uint8_t> in;
  std::vector<std::uint8_t> out;
  auto publish_frame = [&] {
    sim->BuildFrame(false, msgs.get());
    const std::int64_t utime = RealtimeUs();
    if (msgs->channels & dbhg::frame_t::HAS_BLOBS) {
      msgs->blobs.header.utime = utime;
      blobs_pub.Publish(msgs->blobs);
    }
    msgs->truth.header.utime = utime;
    truth_pub.Publish(msgs->truth);
    // The scan first: a client reading both lines then has it when the SIP of its frame comes.
    out.clear();
    laser.AppendScan(*msgs, &out);
    if (!out.empty()) lms_pty.master().Write(out);
    out.clear();
    robot.AppendSip(*msgs, &out);
    if (!out.empty()) p2os_pty.master().Write(out);
  };
  auto done = [&] {
    return stop.load() || (options.duration_s > 0.0 && sim->now_s() >= options.duration_s - 1e-9);
  };

  std::int64_t next = MonotonicUs();
  std::int64_t overruns = 0;
  publish_frame();
  while (!done()) {
    next += Simulator::kPeriodUs;
    for (;;) {
      const std::int64_t left = next - MonotonicUs();
      if (left <= 0 || stop.load()) break;
      pollfd fds[3] = {{bus->fileno(), POLLIN, 0},
                       {p2os_pty.master().fd(), POLLIN, 0},
                       {lms_pty.master().fd(), POLLIN, 0}};
      const int ready = ::poll(fds, 3, static_cast<int>((left + 999) / 1000));
      if (ready <= 0) continue;  // timeout, or a signal (the loop checks `stop`)
      if (fds[0].revents & POLLIN) bus->Drain();
      if (fds[1].revents & POLLIN) Service(&p2os_pty.master(), &robot, &in, &out);
      if (fds[2].revents & POLLIN) Service(&lms_pty.master(), &laser, &in, &out);
    }
    if (stop.load()) break;
    sim->Step();
    publish_frame();
    if (MonotonicUs() - next > Simulator::kPeriodUs) {
      next = MonotonicUs();  // a stalled machine: restart the schedule, no burst
      ++overruns;
    }
  }
  if (!options.quiet) {
    const auto& rc = robot.reader_counters();
    const auto& lc = laser.reader_counters();
    std::fprintf(stderr,
                 "p2at_sim: serial: %.1f s simulated, p2os %llu SIPs %llu commands (%llu bad "
                 "checksums, %llu unknown), lms200 %llu scans %llu requests (%llu bad CRCs), %lld "
                 "overruns\n",
                 sim->now_s(), static_cast<unsigned long long>(robot.counters().sips),
                 static_cast<unsigned long long>(robot.counters().commands),
                 static_cast<unsigned long long>(rc.bad_checksum),
                 static_cast<unsigned long long>(robot.counters().unknown_commands),
                 static_cast<unsigned long long>(laser.counters().scans),
                 static_cast<unsigned long long>(laser.counters().requests),
                 static_cast<unsigned long long>(lc.bad_crc), static_cast<long long>(overruns));
  }
  return 0;
}

}  // namespace dbhg::sim

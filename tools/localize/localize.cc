// dbhg_localize: the controller's localization (laser odometry, scan-to-map, the walls' heading)
// replayed offline from a recorded lockstep run's bus.lcmlog, each frame's estimate against the
// simulator's truth (SIM_TRUTH). The sensor messages go through a fresh controller::Controller
// in the order the live controller received them, so the estimate is the live code's on the
// recorded path; what the robot would have done with another estimate is not replayed (the
// path is the recorded one). For working on the localization without running trials, and for
// asking of a run where its estimate went wrong.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "common/cli.h"
#include "core/controller/controller.h"
#include "core/registry.h"
#include "dbhg/frame_t.hpp"
#include "dbhg/laser_t.hpp"
#include "dbhg/odometry_t.hpp"
#include "dbhg/sonar_t.hpp"
#include "dbhg/truth_t.hpp"
#include "lcmtypes/bus/channels.h"
#include "lcmtypes/bus/lcm_log.h"
#include "nlohmann/json.hpp"

namespace {

constexpr char kAbout[] =
    "usage: dbhg_localize --log RUN/bus.lcmlog [--csv FILE] [--json] [--no-scan-to-map]\n"
    "                     [--no-walls] [--no-scan-heading] [--no-laser-odometry]\n"
    "                     [tuning options: see --help]\n"
    "\n"
    "Replays a recorded lockstep run's odometry, sonar and laser through the controller's\n"
    "localization and compares each frame's estimate with SIM_TRUTH: position error p50, p99\n"
    "and max over all frames, the frames with a scan and those without, and the raw odometry's.\n"
    "--csv writes one line per frame (t_s, truth, estimate, odometry, error, laser).\n"
    "Exit: 0 done, 1 the log holds no frames with truth, 2 bad input or unreadable log.";

template <class T>
bool DecodeEvent(const dbhg::bus::LogEvent& e, T* out) {
  return out->decode(e.data.data(), 0, static_cast<int>(e.data.size())) ==
         static_cast<int>(e.data.size());
}

struct Errors {
  std::vector<double> e;
  void Add(double v) { e.push_back(v); }
  double Quantile(double q) {
    if (e.empty()) return 0.0;
    std::sort(e.begin(), e.end());
    const auto i = static_cast<std::size_t>(
        std::min<double>(static_cast<double>(e.size() - 1),
                         std::floor(q * static_cast<double>(e.size() - 1) + 0.5)));
    return e[i];
  }
  nlohmann::json Json() {
    return {{"frames", e.size()},
            {"p50_m", Quantile(0.5)},
            {"p99_m", Quantile(0.99)},
            {"max_m", e.empty() ? 0.0 : *std::max_element(e.begin(), e.end())}};
  }
};

}  // namespace

int Main(int argc, char** argv) {
  dbhg::controller::ControllerConfig config;
  std::string log_path;
  std::string csv_path;
  bool json = false;
  bool no_map = false;
  bool no_walls = false;
  bool no_lo = false;
  bool no_scan_heading = false;
  dbhg::cli::Program program("dbhg_localize", kAbout);
  CLI::App& app = program.app();
  app.add_option("--log", log_path, "a lockstep run's bus.lcmlog (required)");
  app.add_option("--csv", csv_path, "write the per-frame errors here");
  app.add_flag("--json", json, "print the figures as JSON");
  app.add_flag("--no-scan-to-map", no_map, "keyframe matching only");
  app.add_flag("--no-walls", no_walls, "no heading from the sonar's walls");
  app.add_flag("--no-scan-heading", no_scan_heading, "no heading from the scans' walls");
  app.add_flag("--no-laser-odometry", no_lo, "the raw odometry (no correction at all)");
  auto& walls = config.laser_odometry.walls;
  app.add_option("--scan-gain", walls.scan_gain,
                 "fraction of a scan's heading error taken out before it extends the map");
  app.add_option("--scan-min-support-m", walls.scan_min_support_m,
                 "straight length a scan needs to correct the heading [m]");
  app.add_option("--scan-max-error-rad", walls.scan_max_error_rad,
                 "largest heading error a scan's walls may show [rad]");
  if (auto rc = program.Parse(argc, argv)) return *rc;
  if (log_path.empty()) program.Fail("--log is required");

  std::vector<dbhg::bus::LogEvent> events;
  std::string error;
  if (!dbhg::bus::ReadLog(log_path, &events, &error)) {
    std::cerr << "dbhg_localize: " << error << "\n";
    return 2;
  }
  config.mode = dbhg::controller::Mode::kLockstep;
  config.perceive_after_command = false;
  if (no_map) config.laser_odometry.scan_to_map = false;
  if (no_walls) config.laser_odometry.walls.enabled = false;
  if (no_scan_heading) config.laser_odometry.walls.scan_heading = false;
  if (no_lo) config.laser_odometry.enabled = false;
  static dbhg::core::Registry registry;
  auto controller = std::make_unique<dbhg::controller::Controller>(&registry, config);

  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    if (!csv) program.Fail("--csv '" + csv_path + "': cannot be written");
    csv << "t_s,truth_x_m,truth_y_m,truth_theta_rad,est_x_m,est_y_m,est_theta_rad,odom_x_m,"
           "odom_y_m,odom_theta_rad,error_m,odom_error_m,laser\n";
  }
  Errors all;
  Errors with_scan;
  Errors without_scan;
  Errors odometry;
  dbhg::truth_t truth{};
  bool have_truth = false;
  bool have_odometry = false;
  std::int64_t last_frame = -1;
  bool scan_seen = false;  // in this frame
  for (const auto& e : events) {
    const std::string& ch = e.channel;
    if (ch == dbhg::bus::kChannelOdometry.name()) {
      dbhg::odometry_t m{};
      if (DecodeEvent(e, &m)) {
        controller->OnOdometry(m, m.header.utime);
        have_odometry = true;
      }
    } else if (ch == dbhg::bus::kChannelSonar.name()) {
      dbhg::sonar_t m{};
      if (DecodeEvent(e, &m)) controller->OnSonar(m, m.header.utime);
    } else if (ch == dbhg::bus::kChannelLaser.name()) {
      dbhg::laser_t m{};
      if (DecodeEvent(e, &m)) {
        controller->OnLaser(m, m.header.utime);
        scan_seen = true;
      }
    } else if (ch == dbhg::bus::kChannelTruth.name()) {
      have_truth = DecodeEvent(e, &truth);
    } else if (ch == dbhg::bus::kChannelFrame.name()) {
      dbhg::frame_t f{};
      if (!DecodeEvent(e, &f) || f.header.frame <= last_frame) continue;  // a republication
      last_frame = f.header.frame;
      if (have_truth && have_odometry && truth.header.frame == f.header.frame) {
        const auto& lo = controller->laser_odometry();
        const dbhg::core::Pose2 est = lo.estimate();
        const dbhg::core::Pose2 odo = lo.odometry();
        const double err = std::hypot(est.x_m - truth.x_m, est.y_m - truth.y_m);
        const double odo_err = std::hypot(odo.x_m - truth.x_m, odo.y_m - truth.y_m);
        all.Add(err);
        (scan_seen ? with_scan : without_scan).Add(err);
        odometry.Add(odo_err);
        if (csv) {
          csv << static_cast<double>(truth.header.utime) * 1e-6 << "," << truth.x_m << ","
              << truth.y_m << "," << truth.theta_rad << "," << est.x_m << "," << est.y_m << ","
              << est.theta_rad << "," << odo.x_m << "," << odo.y_m << "," << odo.theta_rad << ","
              << err << "," << odo_err << "," << (scan_seen ? 1 : 0) << "\n";
        }
      }
      scan_seen = false;
    }
  }
  if (all.e.empty()) {
    std::cerr << "dbhg_localize: " << log_path << ": no lockstep frame with SIM_TRUTH\n";
    return 1;
  }
  nlohmann::json out = {{"log", log_path},
                        {"all_frames", all.Json()},
                        {"laser_on_frames", with_scan.Json()},
                        {"laser_off_frames", without_scan.Json()},
                        {"odometry", odometry.Json()}};
  const auto& lo = controller->laser_odometry();
  out["scan_matches"] = lo.matches();
  out["map_matches"] = lo.map_matches();
  out["map_rejects"] = lo.map_rejects();
  out["scan_heading_corrections"] = lo.scan_heading_corrections();

  if (json) {
    std::cout << out.dump(2) << "\n";
  } else {
    for (const char* k : {"all_frames", "laser_on_frames", "laser_off_frames", "odometry"}) {
      const auto& j = out[k];
      std::printf("%-17s frames %6d  p50 %.3f  p99 %.3f  max %.3f m\n", k, j["frames"].get<int>(),
                  j["p50_m"].get<double>(), j["p99_m"].get<double>(), j["max_m"].get<double>());
    }
    std::printf("scan matches %lld, map matches %lld, map rejects %lld, walls' heading %lld\n",
                static_cast<long long>(lo.matches()), static_cast<long long>(lo.map_matches()),
                static_cast<long long>(lo.map_rejects()),
                static_cast<long long>(lo.scan_heading_corrections()));
  }
  return 0;
}

int main(int argc, char** argv) { return dbhg::cli::Guarded("dbhg_localize", Main, argc, argv); }

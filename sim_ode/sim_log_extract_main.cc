// sim_log_extract: reads an LCM log of a run (p2at_sim --log, p2at_drive --record, lcm-logger)
// and a world file, and writes one JSON document with the world's geometry and the run's
// trajectories (truth and odometry, one point per frame), for tools/plot_run.py to draw.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <string>

#include <lcm/lcm.h>

#include "common/cli.h"
#include "common/json.h"
#include "dbhg/odometry_t.hpp"
#include "dbhg/power_t.hpp"
#include "dbhg/truth_t.hpp"
#include "sim_ode/world.h"

namespace {

constexpr char kAbout[] =
    "Usage: sim_log_extract --log RUN.lcmlog [--world WORLD.yaml] [--out OUT.json]\n"
    "Writes {\"world\": {...}, \"truth\": [[t, x, y, theta], ...], \"odometry\": [...],\n"
    "\"charge\": [[t, pct], ...], \"final\": {...}} (to stdout without --out).\n"
    "Republished frames are counted once.";

[[noreturn]] void BadInput(const std::string& what) { dbhg::cli::Fail("sim_log_extract", what); }

using dbhg::json::Json;

// A coordinate to 0.1 mm (four decimals, as before the writer was on nlohmann-json).
Json Num(double v) { return dbhg::json::Rounded(v, 4); }

// Seconds of a frame (frames are 100 ms apart in lockstep and in real time alike).
Json FrameTime(std::int64_t frame) { return static_cast<double>(frame) / 10.0; }

Json WorldJson(const dbhg::sim::WorldSpec& w) {
  Json o = {{"name", w.name},
            {"start", {Num(w.start.x_m), Num(w.start.y_m), Num(w.start.theta_rad)}}};
  if (w.goal) o["goal"] = {Num(w.goal->x), Num(w.goal->y)};
  Json walls = Json::array();
  for (const auto& s : w.walls) {
    walls.push_back({Num(s.from.x), Num(s.from.y), Num(s.to.x), Num(s.to.y), Num(s.thickness_m)});
  }
  o["walls"] = std::move(walls);
  Json boxes = Json::array();
  for (const auto& b : w.boxes) {
    boxes.push_back(
        {Num(b.center.x), Num(b.center.y), Num(b.size_x_m), Num(b.size_y_m), Num(b.yaw_rad)});
  }
  o["boxes"] = std::move(boxes);
  Json cylinders = Json::array();
  for (const auto& c : w.cylinders) {
    cylinders.push_back({Num(c.center.x), Num(c.center.y), Num(c.radius_m)});
  }
  o["cylinders"] = std::move(cylinders);
  Json targets = Json::array();
  for (const auto& t : w.targets) {
    char rgb[16];
    std::snprintf(rgb, sizeof(rgb), "#%06X", static_cast<unsigned>(t.color_rgb) & 0xFFFFFFU);
    targets.push_back({{"name", t.name},
                       {"x", Num(t.position.x)},
                       {"y", Num(t.position.y)},
                       {"radius", Num(t.radius_m)},
                       {"color", rgb}});
  }
  o["targets"] = std::move(targets);
  if (w.delivery) {
    o["delivery"] = {Num(w.delivery->center.x), Num(w.delivery->center.y),
                     Num(w.delivery->size_x_m), Num(w.delivery->size_y_m)};
  }
  return o;
}

}  // namespace

namespace {

int Main(int argc, char** argv) {
  std::string log_path, world_path, out_path;
  dbhg::cli::Program program("sim_log_extract", kAbout);
  CLI::App& app = program.app();
  app.add_option("--log", log_path, "the run's LCM log (required)");
  app.add_option("--world", world_path, "the world file, for its geometry");
  app.add_option("--out", out_path, "write the JSON here (default: stdout)");
  if (auto rc = program.Parse(argc, argv)) return *rc;
  if (log_path.empty()) BadInput("--log is required");
  Json world_json = nullptr;
  if (!world_path.empty()) {
    try {
      world_json = WorldJson(dbhg::sim::LoadWorld(world_path));
    } catch (const dbhg::sim::WorldError& e) {
      BadInput(e.what());
    }
  }
  lcm_eventlog_t* log = lcm_eventlog_create(log_path.c_str(), "r");
  if (log == nullptr) BadInput("--log '" + log_path + "': cannot open the log");

  std::map<std::int64_t, dbhg::truth_t> truth;
  std::map<std::int64_t, dbhg::odometry_t> odometry;
  std::map<std::int64_t, double> charge;
  std::int64_t undecodable = 0;
  while (lcm_eventlog_event_t* ev = lcm_eventlog_read_next_event(log)) {
    const std::string channel(ev->channel, static_cast<std::size_t>(ev->channellen));
    if (channel == "SIM_TRUTH") {
      dbhg::truth_t m{};
      if (m.decode(ev->data, 0, ev->datalen) == ev->datalen) {
        truth.emplace(m.header.frame, m);
      } else {
        ++undecodable;
      }
    } else if (channel == "P2AT_ODOMETRY") {
      dbhg::odometry_t m{};
      if (m.decode(ev->data, 0, ev->datalen) == ev->datalen) {
        odometry.emplace(m.header.frame, m);
      } else {
        ++undecodable;
      }
    } else if (channel == "P2AT_POWER") {
      dbhg::power_t m{};
      if (m.decode(ev->data, 0, ev->datalen) == ev->datalen) {
        charge.emplace(m.header.frame, m.charge_pct);
      } else {
        ++undecodable;
      }
    }
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  if (truth.empty() && odometry.empty())
    BadInput("--log '" + log_path + "': no SIM_TRUTH or P2AT_ODOMETRY in it");

  Json truth_json = Json::array();
  for (const auto& [frame, m] : truth) {
    truth_json.push_back({FrameTime(frame), Num(m.x_m), Num(m.y_m), Num(m.theta_rad)});
  }
  Json odometry_json = Json::array();
  for (const auto& [frame, m] : odometry) {
    odometry_json.push_back({FrameTime(frame), Num(m.x_m), Num(m.y_m), Num(m.theta_rad)});
  }
  Json charge_json = Json::array();
  for (const auto& [frame, pct] : charge) charge_json.push_back({FrameTime(frame), Num(pct)});
  Json final_json = Json::object();
  if (!truth.empty()) {
    const dbhg::truth_t& t = truth.rbegin()->second;
    Json targets = Json::array();
    for (int i = 0; i < t.target_count && i < 16; ++i) {
      targets.push_back({Num(static_cast<double>(t.target_x_m[i])),
                         Num(static_cast<double>(t.target_y_m[i])),
                         static_cast<int>(t.target_state[i])});
    }
    final_json = {{"t", FrameTime(truth.rbegin()->first)},
                  {"x", Num(t.x_m)},
                  {"y", Num(t.y_m)},
                  {"theta", Num(t.theta_rad)},
                  {"odometry_error_m", Num(t.odometry_error_m)},
                  {"path_length_m", Num(t.path_length_m)},
                  {"collisions", t.collisions},
                  {"delivered", t.delivered},
                  {"charge_pct", Num(t.charge_pct)},
                  {"stuck", static_cast<bool>(t.stuck)},
                  {"targets", std::move(targets)}};
  }
  const Json o = {{"world", std::move(world_json)},       {"truth", std::move(truth_json)},
                  {"odometry", std::move(odometry_json)}, {"charge", std::move(charge_json)},
                  {"final", std::move(final_json)},       {"undecodable", undecodable}};
  const std::string text = dbhg::json::Dump(o) + "\n";

  if (out_path.empty()) {
    std::cout << text;
  } else {
    std::ofstream out(out_path);
    if (!out) BadInput("--out '" + out_path + "': cannot write");
    out << text;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return dbhg::cli::Guarded("sim_log_extract", Main, argc, argv); }

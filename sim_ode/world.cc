#include "sim_ode/world.h"

#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "common/yaml_reader.h"

namespace dbhg::sim {
namespace {

using geometry::kDegToRad;

constexpr std::array<const char*, kDeviceCount> kDeviceNames = {
    "encoders", "sonar", "laser", "camera", "gripper", "bumpers", "motors", "controller_pc"};

// Everything the loader reads goes through here so that every error carries the position
// (common/yaml_reader.h: "FILE:LINE:COLUMN: FIELD: message").
class Reader : public yaml::Reader {
 public:
  using yaml::Reader::Number;
  explicit Reader(std::string origin) : yaml::Reader(std::move(origin)) {}

  double Number(const YAML::Node& parent, const char* key, const std::string& field,
                double fallback) const {
    const YAML::Node n = parent[key];
    if (!n) return fallback;
    return Number(n, Field(field, key));
  }

  double Positive(const YAML::Node& parent, const char* key, const std::string& field,
                  double fallback) const {
    const double v = Number(parent, key, field, fallback);
    if (!(v > 0.0)) Fail(parent[key] ? parent[key] : parent, Field(field, key), "must be > 0");
    return v;
  }

  double NonNegative(const YAML::Node& parent, const char* key, const std::string& field,
                     double fallback) const {
    const double v = Number(parent, key, field, fallback);
    if (v < 0.0) Fail(parent[key], Field(field, key), "must be >= 0");
    return v;
  }

  // A required point `key` of mapping `parent`; a missing one is reported at the parent.
  Vec2 Point(const YAML::Node& parent, const char* key, const std::string& field) const {
    const YAML::Node node = parent[key];
    if (!node) Fail(parent, field, "is required: a point [x, y] in metres");
    return Point(node, field);
  }

  Vec2 Point(const YAML::Node& node, const std::string& field) const {
    if (!node.IsSequence() || node.size() != 2) {
      Fail(node, field, "must be a point [x, y] in metres");
    }
    return Vec2{Number(node[0], field + "[0]"), Number(node[1], field + "[1]")};
  }

  bool OnOff(const YAML::Node& node, const std::string& field) const {
    const std::string s = node.IsScalar() ? node.Scalar() : std::string();
    if (s == "on" || s == "true") return true;
    if (s == "off" || s == "false") return false;
    Fail(node, field, "must be on or off");
  }
};

std::string Index(const std::string& list, std::size_t i) {
  return list + "[" + std::to_string(i) + "]";
}

void ReadStart(const Reader& r, const YAML::Node& node, WorldSpec* w) {
  r.CheckMap(node, "start", {"x_m", "y_m", "theta_deg"});
  w->start.x_m = r.Number(node, "x_m", "start", 0.0);
  w->start.y_m = r.Number(node, "y_m", "start", 0.0);
  w->start.theta_rad = r.Number(node, "theta_deg", "start", 0.0) * kDegToRad;
}

void ReadWalls(const Reader& r, const YAML::Node& node, WorldSpec* w) {
  if (!node.IsSequence()) r.Fail(node, "walls", "must be a list");
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string f = Index("walls", i);
    const YAML::Node n = node[i];
    r.CheckMap(n, f, {"from", "to", "thickness_m", "height_m"});
    WallSpec wall;
    wall.from = r.Point(n, "from", f + ".from");
    wall.to = r.Point(n, "to", f + ".to");
    wall.thickness_m = r.Positive(n, "thickness_m", f, wall.thickness_m);
    wall.height_m = r.Positive(n, "height_m", f, wall.height_m);
    if (std::hypot(wall.to.x - wall.from.x, wall.to.y - wall.from.y) < 1e-6) {
      r.Fail(n, f, "from and to must differ");
    }
    w->walls.push_back(wall);
  }
}

void ReadBoxes(const Reader& r, const YAML::Node& node, WorldSpec* w) {
  if (!node.IsSequence()) r.Fail(node, "boxes", "must be a list");
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string f = Index("boxes", i);
    const YAML::Node n = node[i];
    r.CheckMap(n, f, {"center", "size", "yaw_deg", "height_m"});
    BoxSpec box;
    box.center = r.Point(n, "center", f + ".center");
    const Vec2 size = r.Point(n, "size", f + ".size");
    if (!(size.x > 0.0) || !(size.y > 0.0))
      r.Fail(n["size"], f + ".size", "both sides must be > 0");
    box.size_x_m = size.x;
    box.size_y_m = size.y;
    box.yaw_rad = r.Number(n, "yaw_deg", f, 0.0) * kDegToRad;
    box.height_m = r.Positive(n, "height_m", f, box.height_m);
    w->boxes.push_back(box);
  }
}

void ReadCylinders(const Reader& r, const YAML::Node& node, WorldSpec* w) {
  if (!node.IsSequence()) r.Fail(node, "cylinders", "must be a list");
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string f = Index("cylinders", i);
    const YAML::Node n = node[i];
    r.CheckMap(n, f, {"center", "radius_m", "height_m"});
    CylinderSpec c;
    c.center = r.Point(n, "center", f + ".center");
    c.radius_m = r.Positive(n, "radius_m", f, c.radius_m);
    c.height_m = r.Positive(n, "height_m", f, c.height_m);
    w->cylinders.push_back(c);
  }
}

void ReadTargets(const Reader& r, const YAML::Node& node, WorldSpec* w) {
  if (!node.IsSequence()) r.Fail(node, "targets", "must be a list");
  if (node.size() > 16) r.Fail(node, "targets", "at most 16 targets (SIM_TRUTH capacity)");
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string f = Index("targets", i);
    const YAML::Node n = node[i];
    r.CheckMap(n, f, {"name", "position", "color", "radius_m", "height_m"});
    TargetSpec t;
    t.name = n["name"] ? r.String(n["name"], f + ".name") : "target" + std::to_string(i);
    t.position = r.Point(n, "position", f + ".position");
    t.color_name = n["color"] ? r.String(n["color"], f + ".color") : "yellow";
    if (!ParseColor(t.color_name, &t.color_rgb)) {
      r.Fail(n["color"], f + ".color",
             "unknown colour '" + t.color_name +
                 "'; valid: yellow, red, green, blue, orange, magenta, cyan, white or #RRGGBB");
    }
    t.radius_m = r.Positive(n, "radius_m", f, t.radius_m);
    if (t.radius_m > 0.1)
      r.Fail(n["radius_m"], f + ".radius_m", "must be <= 0.1 (the gripper opens 0.22 m)");
    t.height_m = r.Positive(n, "height_m", f, t.height_m);
    if (t.height_m > 0.22) {
      r.Fail(n["height_m"], f + ".height_m",
             "must be <= 0.22 (targets stay below the sonar plane)");
    }
    w->targets.push_back(t);
  }
}

void ReadDelivery(const Reader& r, const YAML::Node& n, WorldSpec* w) {
  r.CheckMap(n, "delivery", {"center", "size"});
  AreaSpec a;
  a.center = r.Point(n, "center", "delivery.center");
  if (n["size"]) {
    const Vec2 size = r.Point(n, "size", "delivery.size");
    if (!(size.x > 0.0) || !(size.y > 0.0))
      r.Fail(n["size"], "delivery.size", "both sides must be > 0");
    a.size_x_m = size.x;
    a.size_y_m = size.y;
  }
  w->delivery = a;
}

void ReadBattery(const Reader& r, const YAML::Node& n, WorldSpec* w) {
  r.CheckMap(n, "battery", {"capacity_wh", "initial_pct"});
  w->battery.capacity_wh = r.Positive(n, "capacity_wh", "battery", w->battery.capacity_wh);
  w->battery.initial_pct = r.Number(n, "initial_pct", "battery", w->battery.initial_pct);
  if (w->battery.initial_pct < 0.0 || w->battery.initial_pct > 100.0) {
    r.Fail(n["initial_pct"], "battery.initial_pct", "must be within 0..100");
  }
}

void ReadNoise(const Reader& r, const YAML::Node& n, WorldSpec* w) {
  r.CheckMap(n, "noise",
             {"sonar_m", "laser_m", "odometry_scale", "odometry_slip", "blob_px", "blob_range_frac",
              "power_scale", "battery_pct"});
  NoiseSpec& s = w->noise;
  s.sonar_m = r.NonNegative(n, "sonar_m", "noise", s.sonar_m);
  s.laser_m = r.NonNegative(n, "laser_m", "noise", s.laser_m);
  s.odometry_scale = r.NonNegative(n, "odometry_scale", "noise", s.odometry_scale);
  s.odometry_slip = r.NonNegative(n, "odometry_slip", "noise", s.odometry_slip);
  s.blob_px = r.NonNegative(n, "blob_px", "noise", s.blob_px);
  s.blob_range_frac = r.NonNegative(n, "blob_range_frac", "noise", s.blob_range_frac);
  s.power_scale = r.NonNegative(n, "power_scale", "noise", s.power_scale);
  s.battery_pct = r.NonNegative(n, "battery_pct", "noise", s.battery_pct);
}

Device ReadDevice(const Reader& r, const YAML::Node& n, const std::string& field) {
  const std::string name = r.String(n, field);
  const auto d = ParseDevice(name);
  if (!d) {
    r.Fail(n, field,
           "unknown device '" + name +
               "'; valid: encoders, sonar, laser, camera, gripper, bumpers, motors");
  }
  if (*d == Device::kControllerPc) r.Fail(n, field, "controller_pc cannot fail or be switched");
  return *d;
}

void ReadFaults(const Reader& r, const YAML::Node& node, WorldSpec* w) {
  if (!node.IsSequence()) r.Fail(node, "faults", "must be a list");
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string f = Index("faults", i);
    const YAML::Node n = node[i];
    r.CheckMap(n, f, {"device", "at_s", "until_s"});
    if (!n["device"]) r.Fail(n, f + ".device", "is required");
    FaultSpec fault;
    fault.device = ReadDevice(r, n["device"], f + ".device");
    fault.at_s = r.NonNegative(n, "at_s", f, 0.0);
    if (n["until_s"]) {
      fault.until_s = r.Number(n["until_s"], f + ".until_s");
      if (fault.until_s <= fault.at_s) r.Fail(n["until_s"], f + ".until_s", "must be > at_s");
    }
    w->faults.push_back(fault);
  }
}

void ReadDevices(const Reader& r, const YAML::Node& n, WorldSpec* w) {
  r.CheckMap(n, "devices", {"sonar", "laser", "camera", "gripper", "bumpers", "motors"});
  for (const auto& kv : n) {
    const std::string key = kv.first.as<std::string>();
    const Device d = *ParseDevice(key);
    w->initially_on[static_cast<int>(d)] = r.OnOff(kv.second, "devices." + key);
  }
}

WorldSpec Parse(const YAML::Node& root, const Reader& r) {
  WorldSpec w;
  w.path = r.file();
  if (!root.IsMap()) r.Fail(root, "(top level)", "a world file is a mapping");
  r.CheckMap(root, "",
             {"name", "description", "start", "goal", "walls", "boxes", "cylinders", "targets",
              "delivery", "battery", "noise", "faults", "devices", "laser", "stuck"});
  w.name = root["name"] ? r.String(root["name"], "name") : std::string("world");
  if (root["start"]) ReadStart(r, root["start"], &w);
  if (root["goal"]) w.goal = r.Point(root, "goal", "goal");
  if (root["walls"]) ReadWalls(r, root["walls"], &w);
  if (root["boxes"]) ReadBoxes(r, root["boxes"], &w);
  if (root["cylinders"]) ReadCylinders(r, root["cylinders"], &w);
  if (root["targets"]) ReadTargets(r, root["targets"], &w);
  if (root["delivery"]) ReadDelivery(r, root["delivery"], &w);
  if (root["battery"]) ReadBattery(r, root["battery"], &w);
  if (root["noise"]) ReadNoise(r, root["noise"], &w);
  if (root["faults"]) ReadFaults(r, root["faults"], &w);
  if (root["devices"]) ReadDevices(r, root["devices"], &w);
  if (const YAML::Node laser = root["laser"]) {
    r.CheckMap(laser, "laser", {"readings"});
    const double n = r.Number(laser, "readings", "laser", 181);
    if (n != 181.0 && n != 361.0) {
      r.Fail(laser["readings"], "laser.readings",
             "must be 181 (1 deg at 10 Hz) or 361 (0.5 deg at 5 Hz)");
    }
    w.laser_readings = static_cast<int>(n);
  }
  if (const YAML::Node stuck = root["stuck"]) {
    r.CheckMap(stuck, "stuck", {"window_s", "distance_m"});
    w.stuck.window_s = r.Positive(stuck, "window_s", "stuck", w.stuck.window_s);
    if (w.stuck.window_s > 60.0) r.Fail(stuck["window_s"], "stuck.window_s", "must be <= 60");
    w.stuck.distance_m = r.Positive(stuck, "distance_m", "stuck", w.stuck.distance_m);
  }
  return w;
}

}  // namespace

const char* DeviceName(Device d) { return kDeviceNames[static_cast<int>(d)]; }

std::optional<Device> ParseDevice(const std::string& name) {
  for (int i = 0; i < kDeviceCount; ++i) {
    if (name == kDeviceNames[i]) return static_cast<Device>(i);
  }
  return std::nullopt;
}

bool ParseColor(const std::string& text, std::int32_t* rgb) {
  struct Named {
    const char* name;
    std::int32_t rgb;
  };
  static constexpr Named kNamed[] = {
      {"yellow", 0xFFFF00}, {"red", 0xFF0000},     {"green", 0x00FF00}, {"blue", 0x0000FF},
      {"orange", 0xFF8000}, {"magenta", 0xFF00FF}, {"cyan", 0x00FFFF},  {"white", 0xFFFFFF}};
  for (const Named& n : kNamed) {
    if (text == n.name) {
      *rgb = n.rgb;
      return true;
    }
  }
  if (text.size() == 7 && text[0] == '#') {
    char* end = nullptr;
    const long v = std::strtol(text.c_str() + 1, &end, 16);
    if (end != nullptr && *end == '\0') {
      *rgb = static_cast<std::int32_t>(v);
      return true;
    }
  }
  return false;
}

WorldSpec ParseWorld(const std::string& yaml_text, const std::string& origin) {
  try {
    const Reader r(origin);
    return Parse(yaml::Parse(yaml_text, origin), r);
  } catch (const yaml::Error& e) {
    throw WorldError(e.what());
  } catch (const YAML::Exception& e) {
    throw WorldError(
        yaml::Error(yaml::Mark{origin, e.mark.line + 1, e.mark.column + 1}, "(document)", e.msg)
            .what());
  }
}

WorldSpec LoadWorld(const std::string& path) {
  try {
    return ParseWorld(yaml::ReadFile(path), path);
  } catch (const yaml::Error& e) {
    throw WorldError(e.what());
  }
}

FaultSpec ParseFaultOverride(const std::string& text) {
  const auto at = text.find('@');
  if (at == std::string::npos) {
    throw WorldError("--fail '" + text + "': expected DEVICE@SECONDS or DEVICE@SECONDS:UNTIL");
  }
  const auto d = ParseDevice(text.substr(0, at));
  if (!d || *d == Device::kControllerPc) {
    throw WorldError(
        "--fail '" + text +
        "': unknown device; valid: encoders, sonar, laser, camera, gripper, bumpers, motors");
  }
  FaultSpec f;
  f.device = *d;
  const std::string times = text.substr(at + 1);
  const auto colon = times.find(':');
  char* end = nullptr;
  const std::string at_text = times.substr(0, colon);
  f.at_s = std::strtod(at_text.c_str(), &end);
  if (at_text.empty() || *end != '\0' || !std::isfinite(f.at_s) || f.at_s < 0.0) {
    throw WorldError("--fail '" + text + "': the time must be a number of seconds >= 0");
  }
  if (colon != std::string::npos) {
    const std::string until_text = times.substr(colon + 1);
    f.until_s = std::strtod(until_text.c_str(), &end);
    if (until_text.empty() || *end != '\0' || !(f.until_s > f.at_s)) {
      throw WorldError("--fail '" + text + "': UNTIL must be a number of seconds > the start");
    }
  }
  return f;
}

void ApplyNoiseOverrides(const std::string& text, NoiseSpec* noise) {
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq);
    double* field = nullptr;
    if (key == "sonar_m") field = &noise->sonar_m;
    if (key == "laser_m") field = &noise->laser_m;
    if (key == "odometry_scale") field = &noise->odometry_scale;
    if (key == "odometry_slip") field = &noise->odometry_slip;
    if (key == "blob_px") field = &noise->blob_px;
    if (key == "blob_range_frac") field = &noise->blob_range_frac;
    if (key == "power_scale") field = &noise->power_scale;
    if (key == "battery_pct") field = &noise->battery_pct;
    if (field == nullptr || eq == std::string::npos) {
      throw WorldError("--noise '" + item +
                       "': expected KEY=VALUE with KEY one of sonar_m, laser_m, odometry_scale, "
                       "odometry_slip, blob_px, blob_range_frac, power_scale, battery_pct");
    }
    char* end = nullptr;
    const std::string value = item.substr(eq + 1);
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(v) || v < 0.0) {
      throw WorldError("--noise '" + item + "': the value must be a number >= 0");
    }
    *field = v;
  }
}

}  // namespace dbhg::sim
